"""Club fitting: design fields as decision variables of the swing's NLP.

``fit`` solves the swing problem with the free fields as static parameters of the
swing phase, bounded (:class:`golfpin.design.Design`): the golfer's torques and the
club are optimised together, to the paper's tolerances. The model's numbers are
linear in the fields around the design they were built at (exact there, first order
away), so the design is rebuilt at the fitted values and the problem re-solved from
its own optimum, on its last mesh, until the fields stop moving: the fitted optimum
is then a stationary point of the exact model's problem, fields and swing together.
A last solve of the ordinary problem at the fitted design (nothing free) gives the
result the other commands read.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time

import numpy as np

from golfpin.design import FIELDS, build_design, field, value, with_values
from golfpin.errors import SpecError

#: The fit stops when no field moves by more than this fraction of its range (the
#: carry is stationary there: its error is second order in the move).
TOLERANCE = 1e-4
#: At most this many re-linearised solves after the first.
MAX_ROUNDS = 12


def parse_free(items, golfer, club) -> dict[str, tuple[float, float]]:
    """``--free NAME[=LO:HI]`` arguments as ``{name: (lo, hi)}``: the bounds given, or
    without ``=`` the field's allowed range (the rules of golf's 48 in for the club's
    length; an open lower end moved just inside it).

    Raises
    ------
    SpecError
        An unknown or non-numeric field, a field given twice, bounds that are not
        numbers (or empty after ``=``), reversed or outside the field's allowed range,
        or a start value (the spec's) outside the bounds.
    """
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        name, eq, rng = str(item).partition("=")
        name = name.strip()
        f = field(name, "--free")
        if name in out:
            raise SpecError(f"--free {name}", item, "each field once")
        if eq:  # NAME= with nothing after it (an unset $RANGE) is bad bounds, not none
            parts = rng.split(":")
            try:
                lo, hi = (float(x) for x in parts) if len(parts) == 2 else (math.nan, math.nan)
            except ValueError:
                lo = hi = math.nan
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise SpecError(f"--free {name}", rng,
                                f"LO:HI, two numbers ({f.unit or 'no unit'})")
        else:
            lo, hi = f.lower, f.upper
            if f.lower_open:  # the open end is not an allowed value: start just inside it
                lo = f.lower + 1e-9 * max(1.0, abs(f.upper))
        if not lo < hi:
            raise SpecError(f"--free {name}", rng or f"{lo}:{hi}", "LO:HI with LO < HI")
        if lo < f.lower or hi > f.upper or (f.lower_open and lo <= f.lower):
            raise SpecError(f"--free {name}", rng, f"bounds within the field's allowed range "
                            f"{'(' if f.lower_open else '['}{f.lower:g}, {f.upper:g}] "
                            f"{f.unit}".rstrip())
        start = value(golfer, club, name)
        if not lo <= start <= hi:
            raise SpecError(name, start, f"within the --free bounds [{lo:g}, {hi:g}] (the "
                            "start of the fit: set it in [golfer]/[club])")
        out[name] = (lo, hi)
    if not out:
        raise SpecError("--free", "none", "at least one field to fit")
    return out


def on_bound(v: float, lo: float, hi: float) -> str | None:
    """``"lower"`` or ``"upper"`` where a fitted value ``v`` lies on that bound of
    ``[lo, hi]``, else None: within :data:`TOLERANCE` of the bounds' width, the fit's
    own resolution (it stops once no field moves by more than that)."""
    tol = TOLERANCE * (hi - lo)
    if v <= lo + tol:
        return "lower"
    if v >= hi - tol:
        return "upper"
    return None


@dataclasses.dataclass
class Fit:
    """The outcome of :func:`fit`: the fitted specs, the solution of the swing problem
    on the exact model at the fitted design, and what each round did."""

    golfer: object
    club: object
    bounds: dict
    start: dict
    values: dict
    rounds: list
    problem: object
    solution: object
    timings: dict

    def record(self) -> dict:
        """For ``result.json`` ``specs.fit``."""
        return {"free": {n: {"lower": lo, "upper": hi, "start": self.start[n],
                             "fitted": self.values[n], "unit": FIELDS[n].unit}
                         for n, (lo, hi) in self.bounds.items()},
                "rounds": self.rounds, "timings": self.timings}


def _zero_design(solution):
    """``solution`` with the swing's design offsets set to 0: the warm start of the
    problem rebuilt at the fitted values (whose offsets count from there)."""
    phases = dict(solution.phases)
    sw = copy.copy(phases["swing"])
    sw.parameters = {k: (0.0 if k.startswith("design_") else v)
                     for k, v in sw.parameters.items()}
    phases["swing"] = sw
    return dataclasses.replace(solution, phases=phases)


def fit(golfer, club, config, bounds: dict, *, verbose: bool = True, log=print) -> Fit:
    """Fit the fields of ``bounds`` (``{name: (lo, hi)}``) with the swing.

    Returns the :class:`Fit`; its ``solution`` is of the ordinary problem (nothing
    free) on the fitted design's model, so that it reads like any optimum.
    """
    from golfpin.model import load_model
    from golfpin.swing import SwingProblem, solve_swing
    from golfpin.urdf import build_urdf

    tic = time.perf_counter()
    names = tuple(bounds)
    lo = np.array([bounds[n][0] for n in names])
    hi = np.array([bounds[n][1] for n in names])
    start = {n: value(golfer, club, n) for n in names}
    rounds = []
    sol, problem = None, None
    radius = hi - lo  # the trust region: halved when a round reverses the last one's move
    last_move = np.zeros(len(names))
    for k in range(MAX_ROUNDS + 1):
        gm = load_model(text=build_urdf(golfer, club))
        here = np.array([value(golfer, club, n) for n in names])
        design = build_design(golfer, club, names, lower=np.maximum(lo, here - radius),
                              upper=np.minimum(hi, here + radius), gm=gm, second_order=True)
        problem = SwingProblem(gm, config, design=design)
        t0 = time.perf_counter()
        if sol is None:
            sol, _ = solve_swing(problem, verbose=verbose)
        else:
            meshes = {n: ps.mesh for n, ps in sol.phases.items()}
            sol, _ = solve_swing(problem, verbose=verbose, warm_start=_zero_design(sol),
                                 meshes=meshes)
        if sol.interrupted:
            # Ctrl-C or SIGTERM during the round: the fit stops (nothing is kept before
            # it converges); the caller reports a stop, not a failed NLP
            raise KeyboardInterrupt(sol.message)
        if not sol.success:
            raise RuntimeError(f"the fit's NLP failed in round {k}: {sol.status} "
                               f"{sol.message}")
        delta = np.array([sol["swing"].parameters[f"design_{n}"] for n in names])
        p = np.clip(design.values + delta, lo, hi)
        move = p - design.values
        moved = float(np.max(np.abs(move) / (hi - lo)))
        reversed_ = move * last_move < 0
        radius = np.where(reversed_, np.abs(move) / 2.0, radius)
        last_move = move
        carry = sol.objective ** -0.5
        rounds.append({"round": k, "carry": carry, "iterations": sol.iterations,
                       "seconds": time.perf_counter() - t0,
                       "values": {n: float(v) for n, v in zip(names, p, strict=True)},
                       "moved": moved})
        if verbose:
            log(f"fit round {k}: carry {carry:.3f} m, " + ", ".join(
                f"{n} {v:.6g}" for n, v in zip(names, p, strict=True))
                + f" (moved {moved:.1e} of the range)")
        golfer, club = with_values(golfer, club, dict(zip(names, p.tolist(), strict=True)))
        if moved <= TOLERANCE:
            break
    # the exact model at the fitted design, nothing free, from the fit's own optimum
    gm = load_model(text=build_urdf(golfer, club))
    final = SwingProblem(gm, config)
    t0 = time.perf_counter()
    meshes = {n: ps.mesh for n, ps in sol.phases.items()}
    plain = dataclasses.replace(sol, phases={
        n: _without_design(ps, final) for n, ps in sol.phases.items()})
    solution, timings = solve_swing(final, verbose=verbose, warm_start=plain, meshes=meshes)
    rounds.append({"round": "final", "carry": solution.objective ** -0.5 if solution.success
                   else None, "iterations": solution.iterations,
                   "seconds": time.perf_counter() - t0})
    values = {n: value(golfer, club, n) for n in names}
    timings = {**timings, "fit_total": time.perf_counter() - tic}
    return Fit(golfer, club, dict(bounds), start, values, rounds, final, solution, timings)


def _without_design(ps, problem):
    """A phase solution for the ordinary problem's warm start (the design offsets
    dropped from its parameters)."""
    out = copy.copy(ps)
    out.parameters = {k: v for k, v in ps.parameters.items() if not k.startswith("design_")}
    return out
