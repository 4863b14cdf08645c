"""``golfpin sweep``: many designs optimised on Dask, one result directory each.

``golfpin sweep SWEEP.toml --out DIR`` reads a base ``[golfer]``, ``[club]`` and
``[swing]`` and a ``[sweep]`` table (a grid of fields and values, or
``[[sweep.design]]`` tables; :mod:`golfpin.sweep.spec`), checks every design, then
optimises the unfinished ones on a LocalCluster (one single-threaded worker per
core, or ``--workers N``) or on an existing cluster (``--scheduler ADDRESS``).

Writes ``DIR/designs/<name>/`` per design (an ordinary result directory plus its
``design.json``), ``DIR/summary.csv`` (and ``summary.parquet`` if pyarrow imports),
``DIR/figures/<field>.png`` and ``DIR/sweep.json``. Exit status 0 when every design
solved; 1 when some design failed or the run was interrupted (Ctrl-C: the table is
written; the same command carries on); 2 for bad input, naming the field, with
nothing written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from golfpin.commands._common import path_arg

EXAMPLES = """examples:
  golfpin sweep sweep.toml --out runs/sweep --dry-run           # list the designs
  golfpin sweep sweep.toml --out runs/sweep --workers 2         # every core
  golfpin sweep big.toml --out runs/big --scheduler tcp://HOST:8786   # a Dask cluster
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("sweep", type=path_arg, metavar="SWEEP.toml",
                        help="base [golfer], [club], [swing] tables and a [sweep] table")
    parser.add_argument("--out", type=path_arg, default=Path("runs/sweep"),
                        help="output directory (default runs/sweep)")
    parser.add_argument("--dry-run", action="store_true",
                        help="list the designs (and which are finished) and exit")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="local worker processes, one thread each (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="use the Dask cluster of this scheduler (e.g. tcp://host:8786) "
                             "instead of a local one")
    parser.add_argument("--retry-failed", action="store_true",
                        help="run again the designs a previous run recorded as failed")
    parser.add_argument("--no-figures", action="store_true",
                        help="do not draw DIR/figures")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--guess", type=path_arg, metavar="DIR",
                        help="start from the saved result in DIR (e.g. the base design's "
                             "optimum) instead of the heuristic guess: the first design, or "
                             "with --no-continuation every design; designs of other joints "
                             "start from the heuristic guess")
    parser.add_argument("--no-continuation", action="store_true",
                        help="start every design independently (from the heuristic guess or "
                             "--guess) instead of from a neighbouring design's optimum")


def run(args: argparse.Namespace) -> int:
    from golfpin.errors import SpecError
    from golfpin.sweep import load_sweep
    from golfpin.sweep.driver import cpu_count

    if args.workers is not None and args.scheduler is not None:
        raise SpecError("--workers", args.workers,
                        "omitted with --scheduler (the cluster has its own workers)")
    if args.workers is not None and not 1 <= args.workers <= 4 * cpu_count():
        raise SpecError("--workers", args.workers,
                        f"an integer in [1, {4 * cpu_count()}] (4 per core at most)")
    sweep = load_sweep(args.sweep, None if args.quiet else _checking_progress())
    guess = None
    if args.guess is not None:
        from golfpin.commands._common import load_guess
        from golfpin.sweep.worker import saved_guess
        guess = saved_guess(args.guess, load_guess(args.guess))
    if args.out.exists() and not args.out.is_dir():
        raise SpecError("--out", str(args.out), "a directory")
    if args.dry_run:
        return _dry_run(args, sweep, guess)
    from golfpin.commands._common import check_output_dir, output_lock
    check_output_dir(args.out, "--out")  # before the cluster starts
    with output_lock(args.out, "golfpin sweep"):
        return _run(args, sweep, guess)


def _dry_run(args, sweep, guess) -> int:
    from golfpin.sweep.driver import plan, restarted, start_key

    start = start_key(guess, not args.no_continuation)
    todo, done = plan(sweep, args.out, args.retry_failed, start) \
        if args.out.is_dir() else (list(sweep.designs), {})
    again = set(restarted(sweep, args.out, start)) if args.out.is_dir() else set()
    print(f"{len(sweep.designs)} designs ({sweep.kind}) varying "
          f"{', '.join(sweep.fields) or 'nothing'}; {len(todo)} to run"
          + (f" ({len(again)} finished before from another start)" if again else "")
          + ":")
    for d in sweep.designs:
        state = done[d.index].get("status") if d.index in done else (
            "again" if d.index in again else "run")
        print(f"  {d.index:3d}  {state:6s}  {d.describe()}  -> designs/{d.name}")
    return 0


def _run(args, sweep, guess) -> int:
    from golfpin.sweep.driver import connect, cpu_count, plan, run_sweep, start_key

    continuation = not args.no_continuation
    start = start_key(guess, continuation)
    todo, _ = plan(sweep, args.out, args.retry_failed, start)
    log = None if args.quiet else _log
    if not todo:
        result = run_sweep(sweep, args.out, None, retry_failed=args.retry_failed, log=log,
                           figures=not args.no_figures, guess=guess, continuation=continuation)
    else:
        if log:
            where = args.scheduler or f"a local cluster of {args.workers or cpu_count()} " \
                                      "single-threaded workers"
            log(f"sweep: {len(todo)} of {len(sweep.designs)} designs to run on {where} "
                "(Ctrl-C stops, writing the table)")
        started = False
        try:
            with connect(args.workers, args.scheduler) as client:
                started = True
                result = run_sweep(sweep, args.out, client, retry_failed=args.retry_failed,
                                   log=log, figures=not args.no_figures, guess=guess,
                                   continuation=continuation)
        except KeyboardInterrupt:  # while the cluster starts or closes
            if not started:
                raise  # no design ran and nothing is written: the command line's exit 130
            from golfpin.ocp.interrupt import active

            stop = active()
            print(f"golfpin sweep: interrupted ({stop.what if stop else 'Ctrl-C'})",
                  file=sys.stderr)
            return 1
    table = args.out / "summary.csv"
    print(f"golfpin sweep: {result.ok} ok, {result.failed} failed of {len(sweep.designs)} "
          f"designs ({result.ran} run now, {result.skipped} finished before"
          + (f", {result.rate:.1f} designs/min" if result.ran else "") + f"); wrote {table}")
    for r in result.rows:
        if r["status"] == "failed":
            print(f"  design {r['design']} failed: {r['reason']}", file=sys.stderr)
    left = sum(r["status"] in ("interrupted", "pending") for r in result.rows)
    if left:
        print(f"golfpin sweep: {left} designs not finished (interrupted); the same command "
              "runs them", file=sys.stderr)
    return 0 if result.ok == len(sweep.designs) else 1


#: Seconds between the progress lines of the designs' check.
CHECK_REPORT_EVERY = 2.0


def _checking_progress():
    """A ``progress(done, total)`` for :func:`golfpin.sweep.load_sweep`: a line on
    stderr every :data:`CHECK_REPORT_EVERY` s while the designs are checked, and one
    at the end if there was one before (a small sweep prints nothing)."""
    import time

    last = time.monotonic()
    said = False

    def report(done: int, total: int) -> None:
        nonlocal last, said
        now = time.monotonic()
        if now - last >= CHECK_REPORT_EVERY or (said and done == total):
            print(f"golfpin sweep: checked {done} of {total} designs", file=sys.stderr,
                  flush=True)
            last, said = now, True

    return report


def _log(line: str) -> None:
    print(line, flush=True)
