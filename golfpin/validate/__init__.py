"""``golfpin validate``: the model against published measurements of real golfers.

:func:`run_validation` solves the base design and the trend studies' designs as one
continued sweep (:mod:`golfpin.sweep`, every core, each design from its neighbour's
optimum so the trends follow one family of optima), scores every measured quantity
of :mod:`golfpin.validate.data` (:mod:`golfpin.validate.studies`) and writes the
scorecard (``scorecard.json``, ``scorecard.csv``) and one figure per study
(``figures/<study>.png``) into the output directory, the sweep itself under
``sweep/`` (ordinary result directories).
"""

from __future__ import annotations

import copy
import csv
import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from golfpin.validate.data import load_measurements
from golfpin.validate.studies import (
    STUDIES,
    TRENDS,
    Entry,
    score_flight,
    score_head_mass,
    score_length,
    score_shaft,
    score_stiffness,
    score_timing,
    trend_designs,
    trend_points,
)

__all__ = ["STUDIES", "Scorecard", "run_validation"]

#: scorecard CSV columns
COLUMNS = ("study", "quantity", "model", "low", "high", "unit", "passed", "source",
           "verified", "note")


@dataclass
class Scorecard:
    """What :func:`run_validation` found: the entries, and the sweep behind them."""

    entries: list[Entry] = field(default_factory=list)
    studies: tuple = ()
    quick: bool = False
    failed_designs: list = field(default_factory=list)
    wall_time: float = 0.0
    files: list = field(default_factory=list)

    @property
    def passed(self) -> int:
        return sum(e.passed for e in self.entries)

    def summary(self) -> dict[str, tuple[int, int]]:
        """study -> (entries passed, entries)."""
        out: dict[str, tuple[int, int]] = {}
        for e in self.entries:
            ok, n = out.get(e.study, (0, 0))
            out[e.study] = (ok + e.passed, n + 1)
        return out

    def to_dict(self) -> dict:
        from golfpin import __version__

        return {"studies": list(self.studies), "quick": self.quick,
                "passed": self.passed, "entries": [e.to_dict() for e in self.entries],
                "summary": {k: {"passed": a, "of": b} for k, (a, b) in self.summary().items()},
                "failed_designs": self.failed_designs, "wall_time": self.wall_time,
                "golfpin_version": __version__}

    def csv_text(self) -> str:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for e in self.entries:
            w.writerow(e.to_dict())
        return buf.getvalue()

    def table(self) -> str:
        """The scorecard as text: one line an entry (of the flight rows, the drivers'
        and the misses), a summary line per study."""
        rows = [f"{'study':10s} {'quantity':28s} {'model':>10s} {'measured':>19s}  verdict"]
        for e in self.entries:
            if e.study == "flight" and e.passed and "driver" not in e.quantity:
                continue  # the other passing flight rows: in the files and the summary
            model = "?" if e.model is None else f"{e.model:.4g}"
            meas = f"{e.low:.4g} .. {e.high:.4g}" if e.low != e.high else f"{e.low:.4g}"
            rows.append(f"{e.study:10s} {e.quantity:28s} {model:>10s} {meas:>19s}  "
                        f"{'pass' if e.passed else 'FAIL'} {e.unit}")
        rows.append("")
        for study, (ok, n) in self.summary().items():
            rows.append(f"{study}: {ok} of {n} pass")
        return "\n".join(rows)


def _base_tables(tables: dict, quick: bool) -> dict:
    base = copy.deepcopy({k: v for k, v in tables.items() if k in ("golfer", "club", "swing")})
    if quick:  # the first mesh alone
        base.setdefault("swing", {}).setdefault("refinement", {})["max_iterations"] = 0
    return base


def run_validation(tables: dict, out: str | Path, *, studies=STUDIES, quick: bool = False,
                   data=None, workers: int | None = None, scheduler: str | None = None,
                   log=print) -> Scorecard:
    """Run ``studies`` on the design of ``tables`` (the ``golfer``, ``club`` and
    ``swing`` tables of a config; ``{}`` for the default) and write the scorecard.

    ``quick`` solves each design on its first mesh only; ``data`` replaces golfpin's
    measurement file; ``workers`` / ``scheduler`` choose the Dask cluster as
    ``golfpin sweep`` does. Raises :class:`~golfpin.errors.SpecError` for bad input
    before anything runs, and :class:`~golfpin.ocp.interrupt.Interrupted` when Ctrl-C
    or SIGTERM stops the sweep (its finished designs are kept; no scorecard).
    """
    from golfpin.sweep import sweep_from_dict
    from golfpin.sweep.spec import table_value
    from golfpin.swing import SwingConfig

    tic = time.perf_counter()
    log = log or (lambda _line: None)
    measurements = load_measurements(data)
    out = Path(out)
    base = _base_tables(tables, quick)
    card = Scorecard(studies=tuple(studies), quick=quick)
    swings = [s for s in studies if s != "flight"]
    if swings:
        sweep = sweep_from_dict({**base, "sweep": {"design": trend_designs(
            swings, lambda f: table_value(base, f))}})
        rows = _run_sweep(sweep, out / "sweep", workers, scheduler, log)
        card.failed_designs = [{"design": r["design"], "reason": r.get("reason")}
                               for r in rows if r.get("status") != "ok"]
        base_row = rows[0]
        for study in swings:
            card.entries += _score_swing(study, rows, base_row, out, measurements)
    if "flight" in studies:
        from golfpin.ball.coefficients import law_by_name

        card.entries += score_flight(law_by_name(SwingConfig.from_dict(
            base.get("swing", {})).law))
    card.wall_time = time.perf_counter() - tic
    card.files = _write(card, out, rows if swings else [])
    return card


def _run_sweep(sweep, out: Path, workers, scheduler, log) -> list[dict]:
    """The sweep's rows; :class:`~golfpin.ocp.interrupt.Interrupted` (exit 1, naming
    the signal) when a signal stopped it: the designs it finished are saved, and the
    scorecard is not written from a part of them."""
    from golfpin.ocp.interrupt import Interrupted, active
    from golfpin.sweep.driver import connect, run_sweep

    kept = (f"no scorecard is written; the designs solved so far are saved in {out} "
            "(the same command solves the rest)")
    started = False
    try:
        with connect(workers, scheduler) as client:
            started = True
            run = run_sweep(sweep, out, client, log=log, figures=False, continuation=True)
    except KeyboardInterrupt as exc:
        if not started or isinstance(exc, Interrupted):
            raise  # the cluster's start: no design ran (exit 130)
        # a further signal while the sweep stops: its designs are kept all the same
        request = active()
        raise Interrupted(kept, request.received if request is not None else None) from None
    if run.interrupted:
        raise Interrupted(kept, run.stopped_by)
    return run.rows


def _score_swing(study, rows, base_row, out: Path, meas) -> list[Entry]:
    if study in TRENDS:
        field_, _ = TRENDS[study]
        points = trend_points(rows, field_, base_row["design"])
        return {"head-mass": score_head_mass, "length": score_length,
                "stiffness": score_stiffness}[study](points, meas)
    result = _base_result(rows, out)
    if result is None:
        return []
    if study == "shaft":
        from golfpin.model import load_model

        d = 1e3 * load_model(text=result.urdf_text).head_deflection(result.q)
        return score_shaft(result.metrics, result.t - result.t[0], d[:, 1], meas)
    return score_timing(result.metrics, actuated_joints(result), meas)


def actuated_joints(result) -> list[str]:
    """The result's joints with a generator, in chain order."""
    return list(result.actuated)


def _base_result(rows: list[dict], out: Path):
    """The base design's result (the sweep's first design), or None if it failed."""
    from golfpin.result import SwingResult

    if not rows or rows[0].get("status") != "ok":
        return None
    return SwingResult.load(out / "sweep" / rows[0]["result_dir"])


def _write(card: Scorecard, out: Path, rows: list[dict]) -> list[Path]:
    from golfpin.io import atomic_write
    from golfpin.viz.validation import study_figures

    out.mkdir(parents=True, exist_ok=True)
    files = [atomic_write(out / "scorecard.json", json.dumps(card.to_dict(), indent=1)),
             atomic_write(out / "scorecard.csv", card.csv_text())]
    files += study_figures(card, rows, _base_result(rows, out), out / "figures")
    return files
