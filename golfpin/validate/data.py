"""The measurements ``golfpin validate`` scores the model against.

``golfpin/data/validation_measurements.csv`` (or a file of the same columns given with
``--data``): one row per measured quantity, its range and its source. Comment lines
start with ``#``; the first other line is the header.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from golfpin.errors import SpecError, path_kind

#: The columns a measurement file must have.
COLUMNS = ("study", "quantity", "low", "high", "unit", "source", "verified", "note")
#: How a number may have been read (the file's header explains each).
VERIFIED = ("abstract", "text", "table", "secondary", "vendor", "derived", "est.")


@dataclass(frozen=True)
class Measurement:
    """One measured quantity: its range ``[low, high]`` in ``unit``, and its source."""

    study: str
    quantity: str
    low: float
    high: float
    unit: str
    source: str
    verified: str
    note: str

    def holds(self, value: float | None) -> bool:
        """True if ``value`` lies in the measured range."""
        return value is not None and math.isfinite(value) and self.low <= value <= self.high


def default_path() -> Path:
    """The measurement file shipped with golfpin."""
    return Path(str(resources.files("golfpin").joinpath("data", "validation_measurements.csv")))


def load_measurements(path: str | Path | None = None, option: str = "--data"
                      ) -> dict[tuple[str, str], Measurement]:
    """``(study, quantity) -> Measurement`` from ``path`` (default: golfpin's own file).

    Raises
    ------
    SpecError
        A missing or unreadable file, a missing column, a number that is not one, a
        range whose low end is above its high end, an unknown ``verified`` kind or a
        quantity given twice; the message names the file, the row's line and the column.
    """
    p = Path(path) if path is not None else default_path()
    kind = path_kind(p)
    if kind is not None:
        raise SpecError(option, str(p), f"a CSV file (it is {kind})")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(option, str(p), f"a readable UTF-8 CSV file ({exc})") from None
    # Comment and blank lines are dropped; a message names the row's line in the file.
    kept = [(n, ln) for n, ln in enumerate(text.splitlines(), start=1)
            if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(ln for _, ln in kept)
    header = reader.fieldnames or []
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise SpecError(option, str(p), f"a measurement table with the columns "
                        f"{', '.join(COLUMNS)} (it has no column '{missing[0]}')")
    out: dict[tuple[str, str], Measurement] = {}
    for row in reader:
        where = f"{p} line {kept[reader.line_num - 1][0]}"
        try:
            low, high = float(row["low"]), float(row["high"])
        except (TypeError, ValueError):
            raise SpecError(f"{where} low/high", (row["low"], row["high"]), "numbers") from None
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise SpecError(f"{where} low/high", (low, high), "finite numbers with low <= high")
        if row["verified"] not in VERIFIED:
            raise SpecError(f"{where} verified", row["verified"], " or ".join(VERIFIED))
        key = (row["study"], row["quantity"])
        if key in out:
            raise SpecError(f"{where} quantity", f"{key[0]}.{key[1]}", "given once")
        out[key] = Measurement(row["study"], row["quantity"], low, high, row["unit"] or "",
                               row["source"], row["verified"], row["note"] or "")
    return out
