"""The sweep driver: designs onto Dask workers, outcomes into the sweep's files.

Cluster: by default a ``distributed.LocalCluster`` with one single-threaded worker
process per core (each solve is single-threaded; the workers are started with
``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` and ``OPENBLAS_NUM_THREADS`` at 1, since two
solvers each spawning a thread per core would oversubscribe the machine); or an
existing cluster by its scheduler's address (``dask scheduler`` and ``dask worker``,
or a ``dask_jobqueue`` cluster; docs/sweeps.md).

Scheduling: the driver keeps as many designs in flight as the cluster has worker
threads and submits the next when one finishes, so a worker holds one design at a
time: a design that kills its worker takes no other design with it, and is recorded
as failed at once on a local cluster (its scheduler allows no retry of a task whose
worker died; ``--retry-failed`` on the next run tries again). Finished designs
rewrite the summary table (at most every :data:`TABLE_INTERVAL` s, and always at the
end and on Ctrl-C), so the table is close to current whenever the driver stops.
Ctrl-C (SIGINT) and SIGTERM only set a flag while designs are in flight; the driver
polls its futures and stops at its next check (within :data:`POLL_INTERVAL` s), so the
interrupt never lands inside Dask's client code (where it was once lost: a sweep that
went on after Ctrl-C).

Starts: with ``continuation`` (``golfpin sweep``'s default) each design starts from
the optimum of a neighbour fixed in advance (:mod:`golfpin.sweep.continuation`), so
the designs follow one family of optima and no result depends on the order in which
designs finished; the first design starts from the sweep's own start. Without it,
every design starts from the swing's heuristic guess, or all from one saved result
(``guess``, ``golfpin sweep --guess DIR``).
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import threading
import time
import uuid
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from golfpin import __version__
from golfpin.errors import SpecError
from golfpin.ocp.interrupt import active, signal_name
from golfpin.sweep import table
from golfpin.sweep.worker import HEURISTIC, DesignTask, solve_design, start_of

#: Least time between two rewrites of the summary table while designs finish (s).
TABLE_INTERVAL = 2.0
#: Seconds between the driver's checks of its designs in flight (and of Ctrl-C).
POLL_INTERVAL = 0.05
#: Environment of every local worker process: one thread each, and no background
#: compiles (one worker per core leaves no core to spare for them: the quick sweep
#: ran no faster with them; docs/benchmarks.md).
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "GOLFPIN_BACKGROUND_COMPILE": "0"}


@dataclass
class SweepRun:
    """What a run of a sweep did.

    Attributes
    ----------
    rows : list of dict
        The summary table's rows, in design order.
    ran, ok, failed : int
        Designs solved in this run, and how many of all designs are ok or failed.
    skipped : int
        Designs already finished (ok, or failed and not retried) before this run.
    interrupted : bool
        The run stopped on Ctrl-C or SIGTERM.
    stopped_by : int or None
        The signal that stopped it (None: not interrupted, or not known).
    wall_time : float
        From the first submission to the last outcome (s).
    files : list of Path
        Summary tables and figures written.
    """

    rows: list = field(default_factory=list)
    ran: int = 0
    ok: int = 0
    failed: int = 0
    skipped: int = 0
    interrupted: bool = False
    stopped_by: int | None = None
    wall_time: float = 0.0
    files: list = field(default_factory=list)

    @property
    def rate(self) -> float:
        """Designs solved per minute in this run."""
        return 60.0 * self.ran / self.wall_time if self.wall_time > 0 else 0.0


def cpu_count() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def connect(workers: int | None = None, scheduler: str | None = None,
            timeout: float = 10.0):
    """A ``distributed.Client``: to the scheduler at ``scheduler``, or to a new
    LocalCluster of ``workers`` single-threaded worker processes (default: one per
    core), closed on exit.

    Raises
    ------
    SpecError
        When no scheduler answers at ``scheduler`` within ``timeout`` (s).
    """
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SpecError("--scheduler", scheduler, f"the address of a running Dask "
                            f"scheduler, e.g. tcp://host:8786 ({exc})") from None
        with client:
            yield client
        return
    env = dict(WORKER_ENV)
    root = str(Path(__file__).resolve().parents[2])  # workers import this golfpin
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH"))
                                        if p)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            _sigint_flag() as stop:
        # a signal while the cluster starts is recorded, not raised inside Dask's start
        # (a half-built cluster that Dask's exit handler trips over); the driver acts
        # on it once the start returns
        try:
            cluster = LocalCluster(n_workers=workers or cpu_count(), threads_per_worker=1,
                                   processes=True, dashboard_address=":0", env=env,
                                   # each worker ignores SIGINT (dask_setup)
                                   preload=[__name__],
                                   # a design's own error reaches the driver with its
                                   # task; Dask's logs (a heartbeat lost as the cluster
                                   # closes after a Ctrl-C) would print tracebacks
                                   silence_logs=logging.CRITICAL)
        except Exception:
            if not stop.is_set():
                raise
            cluster = None  # the start failed after the stop (a worker it reached too)
        if stop.is_set():
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close()
            _record_stop(stop.signum)
            raise KeyboardInterrupt
    client = None
    try:
        client = Client(cluster)
        yield client
    finally:
        # a signal while the client and the cluster close is recorded, not raised: an
        # interrupted close leaves the cluster's processes to Dask's exit handler
        with _sigint_flag() as stop:
            if client is not None:
                client.close()
            cluster.close()
        _record_stop(stop.signum)


def dask_setup(worker) -> None:
    """The preload of every local worker (:func:`connect`): SIGINT ignored in its
    process. A terminal's Ctrl-C reaches the whole process group, and only the driver,
    which records what finished and stops the rest, is to act on it. SIGTERM keeps its
    action (the worker ends, and the driver records its design as interrupted)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _record_stop(signum: int | None) -> None:
    """Record a signal that a flag of the driver caught (None: none) in the command
    line's stop request too, so that the command's report names it."""
    request = active()
    if request is not None and signum is not None:
        request.request(signum)


def plan(sweep, out: Path, retry_failed: bool = False, start: str = HEURISTIC):
    """Split the designs into those to run and the outcomes already on disk.

    A design finished from another start than ``start`` (:func:`start_of` this run's
    guess: another ``--guess``, or one where the earlier run had none, or none where
    it had one) runs again: a nonconvex optimum may depend on where its solve began,
    and one table should not mix starts. Records from before starts were recorded
    count as from the heuristic guess when their solver says so, else as another
    start.

    Returns
    -------
    todo : list of Design
    done : dict
        Design index -> recorded outcome (ok, or failed and not retried).
    """
    todo, done = [], {}
    for d in sweep.designs:
        rec = table.read_record(out, d)
        if rec is not None and _start(out, d, rec) == start and (
                rec.get("status") == "ok" or
                (rec.get("status") == "failed" and not retry_failed)):
            done[d.index] = rec
        else:
            todo.append(d)
    return todo, done


def restarted(sweep, out: Path, start: str = HEURISTIC) -> list[int]:
    """The designs under ``out`` that finished (ok or failed) from another start than
    ``start``, so that :func:`plan` runs them again (their indices)."""
    again = []
    for d in sweep.designs:
        rec = table.read_record(out, d)
        if rec is not None and rec.get("status") in ("ok", "failed") and \
                _start(out, d, rec) != start:
            again.append(d.index)
    return again


def _start(out: Path, design, rec: dict) -> str:
    """The start a recorded outcome was solved from (:func:`plan`); for a record from
    before starts were recorded, what its result says it started from."""
    if "start" in rec:
        return str(rec["start"])
    try:
        saved = json.loads((table.design_dir(out, design) / "result.json").read_text())
        used = str(saved["solver"]["guess"])
    except (OSError, ValueError, KeyError, TypeError):
        used = "heuristic guess"  # failed before a result existed, or older still
    return HEURISTIC if used.startswith("heuristic guess") else "unrecorded"


#: The start recorded for designs of a continued sweep (followed by ``:`` and the
#: sweep's own start when it has a ``guess``).
CONTINUATION = "continuation"


def start_key(guess: dict | None, continuation: bool) -> str:
    """What a run's designs are recorded as starting from (:func:`plan` compares it)."""
    if not continuation:
        return start_of(guess)
    return CONTINUATION if guess is None else f"{CONTINUATION}:{start_of(guess)}"


def run_sweep(sweep, out: str | Path, client=None, *, retry_failed: bool = False,
              log=print, task=solve_design, figures: bool = True,
              guess: dict | None = None, continuation: bool = False) -> SweepRun:
    """Run every unfinished design of ``sweep`` on ``client``'s cluster.

    Parameters
    ----------
    sweep : golfpin.sweep.Sweep
    out : path
        The sweep's directory (``designs/``, ``summary.csv``, ``figures/``).
    client : distributed.Client, optional
        Needed only when some design is to run.
    retry_failed : bool
        Run again the designs recorded as failed (finished ones are always skipped).
    log : callable
        Receives each progress line (``None``: quiet).
    task : callable
        The function run on the workers (default :func:`solve_design`).
    figures : bool
        Draw a figure per varied field at the end (``out/figures``).
    guess : dict, optional
        The saved result every design starts from (:class:`DesignTask`), or with
        ``continuation`` the first design only.
    continuation : bool
        Start each design from its neighbour's optimum (module docstring).

    Returns
    -------
    SweepRun
    """
    out = Path(out)
    log = log or (lambda _line: None)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.json").write_text(json.dumps(
        {"kind": sweep.kind, "fields": list(sweep.fields), "base": sweep.base,
         "designs": [{"index": d.index, "name": d.name, "overrides": d.overrides}
                     for d in sweep.designs]}, indent=1, default=str))
    start_key_ = start_key(guess, continuation)
    again = len(restarted(sweep, out, start_key_))
    if again:
        log(f"sweep: {again} designs finished before from another start: run again from "
            + ("the heuristic guess" if guess is None else f"the result in {guess['source']}"))
    todo, outcomes = plan(sweep, out, retry_failed, start_key_)
    run = SweepRun(skipped=len(outcomes))
    if outcomes:
        n_failed = sum(o.get("status") != "ok" for o in outcomes.values())
        failed = f" ({n_failed} failed: --retry-failed runs those again)" if n_failed else ""
        log(f"sweep: {len(outcomes)} of {len(sweep.designs)} designs finished before, "
            f"skipped{failed}")
    running: dict = {}
    last_write = [-float("inf")]

    def write_table(force: bool = True) -> list[Path]:
        """Rewrite the table (at most every TABLE_INTERVAL s unless ``force``: a
        large sweep would spend its time rewriting it)."""
        if not force and time.perf_counter() - last_write[0] < TABLE_INTERVAL:
            return []
        rows = [table.row(d, sweep.fields, outcomes.get(d.index)) for d in sweep.designs]
        for fut_design in running.values():
            if fut_design.index not in outcomes:
                rows[fut_design.index]["status"] = "running"
        run.rows = rows
        last_write[0] = time.perf_counter()
        return table.write_summary(out, sweep.fields, rows)

    start = time.perf_counter()
    flag = None
    try:
        write_table()
        if todo:
            parents = None
            if continuation:
                from golfpin.sweep.continuation import continuation_tree
                from golfpin.sweep.spec import table_value

                parents = (continuation_tree(sweep.designs, sweep.fields,
                                             [table_value(sweep.base, f) for f in sweep.fields]),
                           {d.index: d for d in sweep.designs})
            with _sigint_flag() as flag:
                _loop(client, todo, running, outcomes, out, run, log, task, start,
                      write_table, guess, flag, start_key_, parents)
    except KeyboardInterrupt:
        run.interrupted = True
        run.stopped_by = _stop_signal(flag)
        what = signal_name(run.stopped_by)
        for d in running.values():
            outcomes[d.index] = {"status": "interrupted",
                                 "reason": f"{what}: stopped before it finished"}
        write_table()
        log(f"sweep: interrupted ({what}); {len(running)} designs stopped, "
            f"{len(todo) - run.ran - len(running)} not started; the table is written, "
            "and the same command runs what is left")
        if running:
            with contextlib.suppress(Exception):
                client.cancel(list(running), force=True)
        running.clear()
    run.wall_time = time.perf_counter() - start
    run.files = write_table()
    run.ok = sum(r["status"] == "ok" for r in run.rows)
    run.failed = sum(r["status"] == "failed" for r in run.rows)
    if figures and not run.interrupted:
        from golfpin.viz.sweep import field_figures

        run.files += field_figures(run.rows, sweep.fields, out / "figures")
    return run


def _stop_signal(flag) -> int | None:
    """The signal that stopped the run: the one ``flag`` (:func:`_sigint_flag`)
    recorded, else the one the command line's stop request recorded (a signal
    outside the flag's block), else None."""
    if flag is not None and flag.signum is not None:
        return flag.signum
    request = active()
    return request.received if request is not None else None


@contextlib.contextmanager
def _sigint_flag():
    """A :class:`threading.Event` that SIGINT and SIGTERM set while the block runs (in
    the main thread; elsewhere signals do not arrive and the event stays clear); its
    ``signum`` is the last signal that set it. A signal the process ignores
    (``SIG_IGN``, e.g. SIGINT of a background job) stays ignored."""
    stop = threading.Event()
    stop.signum = None
    installed = {}

    def handler(signum, frame):
        stop.signum = signum
        stop.set()

    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous = signal.getsignal(sig)
            if previous is not signal.SIG_IGN:
                signal.signal(sig, handler)
                installed[sig] = previous
    try:
        yield stop
    finally:
        for sig, previous in installed.items():
            signal.signal(sig, previous if previous is not None else signal.SIG_DFL)


def _loop(client, todo, running, outcomes, out, run, log, task, start, write_table,
          guess=None, stop=None, start_key=HEURISTIC, parents=None):
    stop = stop or threading.Event()
    queue = deque(todo)
    total = len(todo)
    tree, designs = parents if parents is not None else (None, {})

    def start_for(d):
        """``(ready, guess, continued_from)`` of design ``d``: with ``parents``, the
        optimum of its nearest ancestor that finished ok (not ready while an ancestor
        is still to finish); otherwise the sweep's own start."""
        if tree is None:
            return True, guess, None
        p = tree.get(d.index)
        while p is not None:
            if p not in outcomes:
                return False, None, None
            if outcomes[p].get("status") == "ok":
                from golfpin.result import ResultError
                from golfpin.sweep.worker import saved_guess

                try:
                    return True, saved_guess(table.design_dir(out, designs[p])), p
                except ResultError:
                    pass  # its result is unreadable: continue further up
            p = tree.get(p)
        return True, guess, None

    def fill():
        window = max(1, sum(client.nthreads().values()))
        for d in list(queue):
            if len(running) >= window:
                break
            ready, g, parent = start_for(d)
            if not ready:
                continue
            queue.remove(d)
            continued[d.index] = parent
            t = DesignTask(index=d.index, name=d.name, key=d.key, tables=d.tables,
                           guess=g, fallback=guess, continued=parent is not None)
            # a fresh key per submission: the scheduler would hand back an earlier
            # run's outcome (another sweep's on a shared cluster) for a reused key
            fut = client.submit(task, t, key=f"golfpin-design-{d.index}-{d.key[:12]}-"
                                             f"{uuid.uuid4().hex[:12]}")
            running[fut] = d

    def finished():
        """The first finished future (scanning in submission order); once Ctrl-C set
        ``stop`` and no finished one is left, raises KeyboardInterrupt."""
        while True:
            for fut in running:
                if fut.done():
                    return fut
            if stop.is_set():
                raise KeyboardInterrupt
            time.sleep(POLL_INTERVAL)

    continued: dict = {}
    fill()
    write_table()  # the designs in flight show as running
    while running:
        fut = finished()
        d = running[fut]
        try:
            outcome = fut.result()
        except Exception as exc:  # noqa: BLE001 - the worker died or the task was lost
            # after a stop the signal may have reached the worker too (SIGTERM to the
            # process group): not finished, so the same command runs it again
            outcome = {"status": "interrupted" if stop.is_set() else "failed", "solver": {},
                       "metrics": {}, "files": {}, "reason": _lost(exc)}
        # the run's start (start_of its guess) on every record, a lost worker's too
        # (plan() reads it back)
        outcome["start"] = start_key
        if tree is not None:  # the design it started from, unless it fell back
            outcome["continued_from"] = (None if outcome.get("fell_back")
                                         else continued.get(d.index))
        outcomes[d.index] = table.write_outcome(out, d, outcome)
        del running[fut]
        run.ran += 1
        write_table(force=False)
        log(_progress_line(d, outcomes[d.index], run, outcomes, total, start))
        if not stop.is_set():  # after Ctrl-C start nothing new; record what finished
            fill()
    if stop.is_set():  # Ctrl-C while the last designs were recorded
        raise KeyboardInterrupt


def _lost(exc: BaseException) -> str:
    from distributed import KilledWorker

    text = str(exc).split(". ")[0][:300]
    if isinstance(exc, KilledWorker):
        return f"its worker died while solving it ({text})"
    hint = ""
    if "serializ" in text:
        hint = (f" (the scheduler and every worker need golfpin {__version__}, the "
                "driver's, installed)")
    return f"{type(exc).__name__} on the cluster: {text}{hint}"


def _progress_line(d, outcome, run, outcomes, total, start) -> str:
    elapsed = time.perf_counter() - start
    rate = 60.0 * run.ran / elapsed if elapsed > 0 else 0.0
    left = total - run.ran
    eta = "" if left == 0 or rate == 0 else f", about {_duration(60.0 * left / rate)} left"
    n_failed = sum(o.get("status") != "ok" for o in outcomes.values())
    m = outcome.get("metrics") or {}
    if outcome.get("status") == "ok":
        what = (f"carry {_num(m.get('carry'), 1)} m, head "
                f"{_num(m.get('clubhead_speed'), 2)} m/s, {_num(outcome.get('wall_time'), 1)} s")
    else:
        what = f"{outcome.get('status', 'failed').upper()}: {outcome.get('reason')}"
    return (f"[{run.ran:{len(str(total))}d}/{total}] design {d.index} {d.describe()}: {what}"
            f" | {len(outcomes) - n_failed} ok, {n_failed} failed, {rate:.1f} designs/min"
            f"{eta}")


def _num(v, digits: int) -> str:
    return f"{v:.{digits}f}" if isinstance(v, (int, float)) else "?"


def _duration(seconds: float) -> str:
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"
