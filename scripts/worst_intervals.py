"""Where the mesh error of a swing solve sits: the worst intervals, their times, and
the states whose re-integration departs most from the collocated polynomials there
(the per-state terms of the estimate in :mod:`golfpin.ocp.mesh`), with the joint
angles and activations at each interval's start. Prints a table and writes JSON.

    python scripts/worst_intervals.py --set "downswing_time = [0.05, 1.0]" --refinements 2
"""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path

import numpy as np

from golfpin.model import load_model
from golfpin.ocp import lgr
from golfpin.ocp.solver import _compile
from golfpin.swing import SwingConfig, SwingProblem, solve_swing


def interval_errors(ps, function, k: int) -> np.ndarray:
    """Per-state relative error of interval ``k`` of solved phase ``ps`` (the terms
    whose maximum :func:`golfpin.ocp.mesh.estimate_errors` reports)."""
    mesh, off, dt = ps.mesh, ps.mesh.offsets, ps.tf - ps.t0
    n, a, b = mesh.degrees[k], mesh.breakpoints[k], mesh.breakpoints[k + 1]
    tau = lgr.support_points(n + 1)
    states = ps.state_matrix[off[k]:off[k] + n + 1]
    X = lgr.interpolation_matrix(lgr.support_points(n), tau) @ states
    U = lgr.interpolation_matrix(lgr.lgr_points(n), tau[:-1]) @ ps.control_matrix[off[k]:off[k] + n]
    t = ps.t0 + dt * (a + (b - a) * (tau[:-1] + 1.0) / 2.0)
    out = function.map(t.size)(X[:-1].T, U.T, ps.parameter_vector, t[None, :])
    F = np.asarray(out[0] if isinstance(out, (list, tuple)) else out).T
    Xt = X[0] + dt * (b - a) / 2.0 * (lgr.integration_matrix(n + 1) @ F)
    return np.max(np.abs(Xt - X[1:]), axis=0) / (1.0 + np.max(np.abs(X), axis=0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a SwingConfig field (TOML value syntax, repeatable)")
    ap.add_argument("--refinements", type=int, default=2, help="mesh refinements (2)")
    ap.add_argument("--worst", type=int, default=4, help="intervals to show (4)")
    ap.add_argument("--out", type=Path, default=Path("bench-results/worst_intervals.json"))
    args = ap.parse_args()
    base = SwingConfig().to_dict()
    fields = tomllib.loads("\n".join(args.set)) if args.set else {}
    fields.setdefault("refinement", {})["max_iterations"] = args.refinements
    cfg = SwingConfig.from_dict({**base, **fields})
    problem = SwingProblem(load_model(), cfg)
    sol, _ = solve_swing(problem, verbose=False)
    ps = sol.phases["swing"]
    _, estimators, *_ = _compile(problem.build(), None, None)
    errors = np.array(sol.mesh_history[-1].errors["swing"])
    rows = []
    print(f"{sol.message}; downswing {ps.tf:.4f} s, {ps.mesh.points} points")
    for k in np.argsort(errors)[::-1][:args.worst]:
        per_state = interval_errors(ps, estimators["swing"], int(k))
        top = np.argsort(per_state)[::-1][:3]
        x0 = ps.state_matrix[ps.mesh.offsets[k]]
        start = {n: float(v) for n, v in zip(ps.state_names, x0, strict=True)
                 if n.startswith(("q_", "T_"))}
        row = {"t0": ps.mesh.breakpoints[k] * ps.tf, "t1": ps.mesh.breakpoints[k + 1] * ps.tf,
               "points": ps.mesh.degrees[k], "error": float(errors[k]),
               "states": {ps.state_names[i]: float(per_state[i]) for i in top},
               "start": start}
        rows.append(row)
        worst = ", ".join(f"{n} {e:.1e}" for n, e in row["states"].items())
        angles = ", ".join(f"{n} {np.degrees(v):.1f} deg" for n, v in start.items()
                           if n.startswith("q_") and "shaft" not in n)
        print(f"t {row['t0']:.4f} to {row['t1']:.4f} s ({row['points']} points): error "
              f"{row['error']:.1e} in {worst}; at its start {angles}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"message": sol.message, "intervals": rows}, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
