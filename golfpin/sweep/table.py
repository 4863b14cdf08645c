"""The sweep's files: each design's record and the summary table.

``DIR/designs/<name>/`` is an ordinary result directory (``result.npz``,
``result.json``; ``golfpin plot`` and ``golfpin replay`` read it) plus
``design.json``, the design's record: its fields, its key and its outcome (status,
reason, solver status, headline metrics, wall time). A rerun reads the records to
skip what is finished. ``DIR/summary.csv`` (and ``DIR/summary.parquet`` when pyarrow
imports) has one row per design, in design order, with the columns of
:func:`columns`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
from pathlib import Path

from golfpin import __version__
from golfpin.sweep.worker import METRICS

RECORD = "design.json"
#: Columns after the varied fields (units: m/s, deg, rpm, m, s; wall and CPU time of
#: the design on its worker, s).
OUTCOME_COLUMNS = ("status", "solver_status", "mesh_converged", "max_error", "iterations",
                   *METRICS, "wall_time", "cpu_time", "reason", "worker", "result_dir",
                   "continued_from")


def columns(fields) -> list[str]:
    """``design``, the varied fields (dotted names), then :data:`OUTCOME_COLUMNS`."""
    return ["design", *fields, *OUTCOME_COLUMNS]


def design_dir(out: Path, design) -> Path:
    return Path(out) / "designs" / design.name


def read_record(out: Path, design) -> dict | None:
    """The outcome recorded for ``design`` under ``out``, or None (none, another
    design's, or unreadable: the design runs again)."""
    path = design_dir(out, design) / RECORD
    try:
        rec = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if rec.get("key") != design.key or not isinstance(rec.get("outcome"), dict):
        return None
    return rec["outcome"]


def write_outcome(out: Path, design, outcome: dict) -> dict:
    """Write a design's result files (if any) and its record; return the outcome
    without the file bytes. The result files go in as one unit
    (:func:`golfpin.io.commit_files`) and the record after them
    (:func:`golfpin.io.atomic_write`), so a killed driver never leaves half a file or
    a record of a result that is not there. Result files that cannot be written (a
    full disk) make the design failed, with the reason naming its directory, and no
    result is kept; a record that cannot be written makes it failed too, with the
    record's path, and the design runs again next time."""
    from golfpin.io import CommittedError, atomic_write, commit_files

    d = design_dir(out, design)
    files = outcome.get("files") or {}
    kept = {k: v for k, v in outcome.items() if k != "files"}
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # nothing of it can be written: failed, and it runs again
        return {**kept, "status": "failed", "has_result": False,
                "reason": f"its directory could not be created: {d} ({exc.strerror or exc})"}
    if files:  # result.npz before result.json
        try:
            commit_files(d, files)
        except CommittedError:
            pass  # in the journal, complete: the next read of the result installs it
        except OSError as exc:
            files = {}
            earlier = kept.get("reason")
            kept["status"] = "failed"
            kept["reason"] = (f"its result could not be written in {d} "
                              f"({exc.strerror or exc})" + (f"; {earlier}" if earlier else ""))
    if not files:  # no result this time: drop an earlier attempt's, not this outcome's
        for name in ("result.json", "result.npz"):
            with contextlib.suppress(OSError):  # has_result says there is none
                (d / name).unlink(missing_ok=True)
    kept["has_result"] = bool(files)
    rec = {"index": design.index, "key": design.key, "overrides": design.overrides,
           "tables": design.tables, "outcome": kept, "golfpin_version": __version__}
    try:
        atomic_write(d / RECORD, json.dumps(rec, indent=1, sort_keys=True, default=str))
    except OSError as exc:  # the path is the record's (atomic_write names it)
        with contextlib.suppress(OSError):  # an earlier attempt's record is not this one
            (d / RECORD).unlink(missing_ok=True)
        kept["status"] = "failed"
        kept["reason"] = (f"its record could not be written: {exc.filename or d / RECORD} "
                          f"({exc.strerror or exc})")
    return kept


def row(design, fields, outcome: dict | None) -> dict:
    """One summary row: the design's value of every varied field (its own, or the
    base's where a ``[[sweep.design]]`` table leaves it out) and its outcome
    (``status`` ``"pending"`` when it has none yet)."""
    outcome = outcome or {"status": "pending"}
    solver, metrics = outcome.get("solver") or {}, outcome.get("metrics") or {}
    r = {"design": design.index, **{f: design.value(f) for f in fields},
         "status": outcome.get("status"), "solver_status": solver.get("status"),
         "mesh_converged": solver.get("mesh_converged"), "max_error": solver.get("max_error"),
         "iterations": solver.get("iterations"),
         **{m: metrics.get(m) for m in METRICS},
         "wall_time": outcome.get("wall_time"), "cpu_time": outcome.get("cpu_time"),
         "reason": outcome.get("reason", ""),
         "worker": outcome.get("worker"),
         "result_dir": f"designs/{design.name}" if outcome.get("has_result") else None,
         # the design whose optimum it started from (a continued sweep; empty otherwise)
         "continued_from": outcome.get("continued_from")}
    return r


def write_summary(out: Path, fields, rows: list[dict]) -> list[Path]:
    """Write ``summary.csv`` (and ``summary.parquet`` when pyarrow imports), each to a
    temporary name first (:func:`golfpin.io.atomic_write`: a failed write leaves the
    old table and names the file); return the paths written. List values (a varied
    ``swing.initial_angles``, say) are JSON text; missing values are empty."""
    from golfpin.io import atomic_write

    out = Path(out)
    cols = columns(fields)
    rows = sorted(rows, key=lambda r: r["design"])
    written = []
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow({c: _cell(r.get(c)) for c in cols})
    atomic_write(out / "summary.csv", text.getvalue())
    written.append(out / "summary.csv")
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return written
    data = {c: [_parquet_cell(r.get(c)) for r in rows] for c in cols}
    sink = pa.BufferOutputStream()  # the bytes in memory, then the file in one write
    pq.write_table(pa.table(data), sink)
    atomic_write(out / "summary.parquet", sink.getvalue().to_pybytes())
    written.append(out / "summary.parquet")
    return written


def read_summary(path: str | Path) -> list[dict]:
    """The rows of a ``summary.csv``, numbers as floats, booleans as bools, empty
    cells as None (for tests and scripts)."""
    out = []
    with Path(path).open(newline="") as fh:
        for r in csv.DictReader(fh):
            out.append({k: _parse(v) for k, v in r.items()})
    return out


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, (list, tuple, dict)):
        return json.dumps(v)
    if isinstance(v, float):
        return repr(v)  # every digit: the table equals the result files
    return v


def _parquet_cell(v):
    return json.dumps(v) if isinstance(v, (list, tuple, dict)) else v


def _parse(text: str):
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text
