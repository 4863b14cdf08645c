"""Measure fatrop against Ipopt on the swing's first mesh (issue 13's solver lever).

fatrop (shipped with CasADi) factorises the KKT system stage by stage with a Riccati
recursion, so it needs the NLP ordered as an optimal control problem: variables
``x_0, u_0, x_1, u_1, ..., x_N, u_N``; per stage first the gap-closing rows
``x_{k+1} - F(x_k, u_k) = 0`` and then the stage's own rows, which use only ``x_k, u_k``.
golfpin's LGR transcription (differential form, node-major, one free final time per
phase) is not in that form, so this script builds the same problem as a stage-ordered
*integral-form* LGR NLP on the same mesh:

- stage = one mesh interval of ``n`` points: state = the scaled state at its first point
  and the phase's ``t0, tf, p`` carried as constant states (and the phase's initial state,
  when an end event or the objective needs it: the flight's launch point); control = the
  state at the other ``n - 1`` points and the controls at the ``n`` points;
- gap: the next stage's first state = ``X_0 + (tf - t0) h/2 w^T F`` (the LGR quadrature,
  the last row of the integration matrix ``A = D[:, 1:]^-1``), the carried states copied;
  stage rows: ``X_j - X_0 - (tf - t0) h/2 (A F)_j = 0`` for the other points, the path
  constraints, the phase's duration on its first stage;
- a phase ends on a stage that holds its last node and whose control is the next phase's
  initial state, ``t0``, ``tf``, ``p``: the events linking two phases (the impact) are
  that stage's rows; the events on the last phase's end (landing, descending) and the
  objective are the last stage's.

The integral and differential forms of LGR are the same equations (one is an invertible
row combination of the other, per interval), so both NLPs have the same optimum; Ipopt is
run on the stage-ordered NLP as well, to check that and to compare the solvers on one
NLP. Everything is expanded to SX (uncompiled); the functions' cost is printed apart.

    python scripts/bench_fatrop.py                      # heuristic guess, both solvers
    python scripts/bench_fatrop.py --from-optimum       # fatrop started at Ipopt's optimum
    python scripts/bench_fatrop.py --convexify eigen-reflect --max-iter 300
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import casadi as ca
import numpy as np
from bench_swing import _option  # the scripts directory is on sys.path

from golfpin.model import load_model
from golfpin.ocp import lgr
from golfpin.ocp.guess import initial_guess
from golfpin.ocp.problem import Endpoints, PhaseEnd, _constraint_scale, _vector_bounds
from golfpin.ocp.transcription import Transcription
from golfpin.swing import SwingConfig, SwingProblem, apply_guess
from golfpin.swing.guess import heuristic_guess

KEYS = ("t0", "tf", "x0", "xf", "p")


class StageNLP:
    """The stage-ordered integral-form LGR NLP of a multi-phase problem on its meshes.

    Every variable of the stage vector ``y`` is a copy of one variable of golfpin's
    scaled NLP vector ``z`` (``src``), with its bounds and scaling, so guesses and
    solutions move between the two by indexing.
    """

    def __init__(self, problem, meshes=None):
        self.meshes = meshes = meshes or {ph.name: ph.method.mesh() for ph in problem.phases}
        if any(ph.integrals or ph.lagrange_terms for ph in problem.phases):
            raise NotImplementedError("integrals and Lagrange terms are not staged here")
        funcs = {ph.name: ph.point_function() for ph in problem.phases}
        self.tr = tr = Transcription(problem, meshes, functions=funcs, assembled_hessian=False)
        lay, names = tr.layout, [ph.name for ph in problem.phases]
        self.problem = problem

        # endpoint symbols, to find what each event (and the objective) uses
        sym = {ph.name: {"t0": ca.SX.sym("t0"), "tf": ca.SX.sym("tf"),
                         "x0": ca.SX.sym("x0", len(ph.states)),
                         "xf": ca.SX.sym("xf", len(ph.states)),
                         "p": ca.SX.sym("p", len(ph.parameters))} for ph in problem.phases}
        ep = Endpoints({ph.name: PhaseEnd(ph, *(sym[ph.name][k] for k in KEYS), ca.SX(0, 1))
                        for ph in problem.phases})
        items = []
        for name, fun, lo, hi, sc in problem.events:
            expr = ca.vec(fun(ep))
            lo_v, hi_v = _vector_bounds(name, (lo, hi), expr.numel())
            items.append((name, expr, lo_v / _constraint_scale(lo_v, hi_v, sc),
                          hi_v / _constraint_scale(lo_v, hi_v, sc),
                          _constraint_scale(lo_v, hi_v, sc)))
        if problem.mayer is not None:
            items.append((None, ca.vec(problem.mayer(ep)), None, None, None))
        carry_x0 = dict.fromkeys(names, False)
        self.placed: dict[int, list] = {}  # phase index (its end stage) or -1 (first stage)
        for item in items:
            used = [(i, k) for i, n in enumerate(names) for k in KEYS
                    if ca.depends_on(item[1], sym[n][k])]
            if all(i == 0 and k != "xf" for i, k in used):
                self.placed.setdefault(-1, []).append(item)
                continue
            at = max(i for i, k in used if k == "xf") if any(k == "xf" for _, k in used) \
                else max(i for i, _ in used) - 1
            for i, k in used:  # available at the end of phase `at`: its own quantities,
                ok = (i == at) or (i == at + 1 and k != "xf")  # the next phase's start
                if not ok:
                    raise NotImplementedError(f"event {item[0]!r} uses {k} of phase "
                                              f"{names[i]!r} at the end of {names[at]!r}")
                carry_x0[names[i]] |= i == at and k == "x0"
            self.placed.setdefault(at, []).append(item)
        self.carry_x0 = carry_x0

        # the stages: source indices into z of each stage's state and control
        src_x, src_u, info = [], [], []
        for i, ph in enumerate(problem.phases):
            s, mesh = lay[ph.name], meshes[ph.name]

            def node(j, s=s):
                return list(range(s.x.start + j * s.nx, s.x.start + (j + 1) * s.nx))

            def point_u(j, s=s):
                return list(range(s.u.start + j * s.nu, s.u.start + (j + 1) * s.nu))

            carry = [s.t0, s.tf, *range(s.p.start, s.p.stop)] + (
                node(0) if carry_x0[ph.name] else [])
            off = mesh.offsets
            for k, n in enumerate(mesh.degrees):
                src_x.append(node(off[k]) + carry)
                src_u.append([j for m in range(1, n) for j in node(off[k] + m)]
                             + [j for m in range(n) for j in point_u(off[k] + m)])
                info.append((i, k))
            src_x.append(node(mesh.points) + carry)
            nxt = lay[names[i + 1]] if i + 1 < len(names) else None
            src_u.append([] if nxt is None else [*range(nxt.x.start, nxt.x.start + nxt.nx),
                                                 nxt.t0, nxt.tf,
                                                 *range(nxt.p.start, nxt.p.stop)])
            info.append((i, None))
        self.N = N = len(src_x) - 1
        self.src = np.array([j for k in range(N + 1) for j in src_x[k] + src_u[k]], dtype=int)
        xs = [ca.SX.sym(f"x{k}", len(a)) for k, a in enumerate(src_x)]
        us = [ca.SX.sym(f"u{k}", len(a)) for k, a in enumerate(src_u)]

        def phys(idx, v):
            return ca.DM(tr.shift[idx]) + ca.DM(tr.scale[idx]) * v

        g, lbg, ubg, ngs, f = [], [], [], [], 0
        for k in range(N + 1):
            i, kk = info[k]
            ph = problem.phases[i]
            s, mesh = lay[ph.name], meshes[ph.name]
            nx = s.nx
            fun, paths = funcs[ph.name]
            xk = phys(src_x[k], xs[k])
            X0, t0, tf, p = xk[:nx], xk[nx], xk[nx + 1], xk[nx + 2: nx + 2 + s.np]
            rows, lo, hi, gap = [], [], [], None
            if kk is not None:  # an interval
                n, a = mesh.degrees[kk], mesh.offsets[kk]
                uk = phys(src_u[k], us[k])
                X = ca.horzcat(X0, ca.reshape(uk[: (n - 1) * nx], nx, n - 1))
                U = ca.reshape(uk[(n - 1) * nx:], s.nu, n)
                tc = t0 + (tf - t0) * ca.DM(mesh.nodes()[a: a + n]).T
                F, G, _ = fun.map(n)(X, U, p, tc)
                A = lgr.integration_matrix(n)
                half = (mesh.breakpoints[kk + 1] - mesh.breakpoints[kk]) / 2.0
                # the integrals of the scaled states over [start, point j]
                step = ca.mtimes(ca.diag(ca.DM(1.0 / tr.scale[s.x][:nx])),
                                 (tf - t0) * half * ca.mtimes(F, ca.DM(A.T)))
                z0 = xs[k][:nx]
                gap = ca.vertcat(z0 + step[:, n - 1], xs[k][nx:])
                if n > 1:
                    zi = ca.reshape(us[k][: (n - 1) * nx], nx, n - 1)
                    rows.append(ca.vec(zi - ca.repmat(z0, 1, n - 1) - step[:, : n - 1]))
                    lo.append(np.zeros(nx * (n - 1)))
                    hi.append(np.zeros(nx * (n - 1)))
                row = 0
                for c in paths:
                    m = c.lower.size
                    rows.append(ca.vec(G[row: row + m, :] / ca.repmat(ca.DM(c.scale), 1, n)))
                    lo.append(np.tile(c.lower / c.scale, n))
                    hi.append(np.tile(c.upper / c.scale, n))
                    row += m
                if kk == 0 and (np.isfinite(ph.duration[1]) or ph.duration[0] > 0 or (
                        ph.t0[0] != ph.t0[1] and ph.tf[0] != ph.tf[1])):
                    cs = _constraint_scale(np.array([ph.duration[0]]),
                                           np.array([ph.duration[1]]), None)
                    rows.append((tf - t0) / cs[0])
                    lo.append(np.array([ph.duration[0]]) / cs)
                    hi.append(np.array([ph.duration[1]]) / cs)
            here = (i if kk is None else None, -1 if k == 0 else None)
            frm, to = [], []
            if kk is None:  # a phase's last node: its end, and the next phase's start
                frm += [sym[ph.name][q] for q in ("t0", "tf", "p", "xf")]
                to += [t0, tf, p, X0]
                if carry_x0[ph.name]:
                    frm.append(sym[ph.name]["x0"])
                    to.append(xk[nx + 2 + s.np:])
                if src_u[k]:
                    q = lay[names[i + 1]]
                    uq = phys(src_u[k], us[k])
                    frm += [sym[names[i + 1]][v] for v in ("x0", "t0", "tf", "p")]
                    to += [uq[: q.nx], uq[q.nx], uq[q.nx + 1], uq[q.nx + 2:]]
                    gap = ca.vertcat(us[k], us[k][: q.nx] if carry_x0[names[i + 1]]
                                     else ca.SX(0, 1))
            elif k == 0:
                frm += [sym[ph.name][q] for q in ("t0", "tf", "p", "x0")]
                to += [t0, tf, p, X0]
            for at in here:
                for name, expr, elo, ehi, cs in ([] if at is None else self.placed.get(at, [])):
                    e = ca.substitute([expr], frm, to)[0]
                    if name is None:
                        f = f + e / problem.objective_scale
                    else:
                        rows.append(e / ca.DM(cs))
                        lo.append(elo)
                        hi.append(ehi)
            if gap is not None:
                g.append(xs[k + 1] - gap)
                lbg.append(np.zeros(xs[k + 1].numel()))
                ubg.append(np.zeros(xs[k + 1].numel()))
            r = ca.vertcat(*rows) if rows else ca.SX(0, 1)
            g.append(r)
            lbg.append(np.concatenate(lo) if lo else np.zeros(0))
            ubg.append(np.concatenate(hi) if hi else np.zeros(0))
            ngs.append(r.numel())
        y = ca.vertcat(*[ca.vertcat(xs[k], us[k]) for k in range(N + 1)])
        self.nlp = {"x": y, "f": f, "g": ca.vertcat(*g)}
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.lby, self.uby = tr.lbz[self.src], tr.ubz[self.src]
        self.nx, self.nu, self.ng = [len(a) for a in src_x], [len(a) for a in src_u], ngs

    def guess(self) -> np.ndarray:
        """The heuristic guess of every phase (golfpin's first-mesh start), as ``y``."""
        tr = self.tr
        w = tr.layout.pack({ph.name: initial_guess(ph, self.meshes[ph.name])
                            for ph in self.problem.phases})
        return np.clip(tr.to_z(w), tr.lbz, tr.ubz)[self.src]

    def carry(self, y) -> float:
        """The carry (m) of the swing problem at ``y``: flight x at the end minus start."""
        z = np.zeros(self.tr.layout.size)
        z[self.src] = np.asarray(y).ravel()
        x = self.tr.layout.states(self.tr.to_w(z), "flight")[:, 0]
        return float(x[-1] - x[0])


def run(st: StageNLP, solver: str, y0, opts: dict) -> dict:
    tic = time.perf_counter()
    S = ca.nlpsol("stage", solver, st.nlp, {"expand": True, "print_time": False, **opts})
    build = time.perf_counter() - tic
    r = S(x0=y0, lbx=st.lby, ubx=st.uby, lbg=st.lbg, ubg=st.ubg)
    wall = time.perf_counter() - tic - build
    stats = S.stats()
    y = np.asarray(r["x"]).ravel()
    out = {"solver": solver, "build_s": build, "solve_s": wall,
           "iterations": int(stats["iter_count"]), "success": bool(stats.get("success")),
           "status": str(stats["return_status"]),
           "objective": float(r["f"]), "carry_m": st.carry(y), "y": y}
    if solver == "fatrop":
        fs = stats["fatrop"]
        out["search_direction_s"] = float(fs["compute_sd_time"])
        out["functions_s"] = float(sum(fs[k] for k in fs if k.startswith("eval_")
                                       and k.endswith("_time")))
    else:
        out["functions_s"] = float(sum(v for k, v in stats.items()
                                       if k.startswith("t_wall_nlp_")))
        out["search_direction_s"] = wall - out["functions_s"]  # all of Ipopt's own work
    out["per_iteration_ms"] = 1e3 * out["search_direction_s"] / max(out["iterations"], 1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("bench-results/fatrop.json"))
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--from-optimum", action="store_true",
                    help="start fatrop at Ipopt's optimum of the stage-ordered NLP")
    ap.add_argument("--convexify", choices=("regularize", "eigen-reflect", "eigen-clip"),
                    help="CasADi's convexification of the Hessian for fatrop")
    ap.add_argument("--fatrop-option", action="append", default=[], type=_option,
                    metavar="NAME=VALUE", help="a fatrop option (repeatable)")
    ap.add_argument("--set-intervals", type=int, metavar="N",
                    help="swing intervals of the first mesh (default the swing's)")
    args = ap.parse_args()
    cfg = SwingConfig() if args.set_intervals is None else SwingConfig(
        swing_intervals=args.set_intervals)
    problem = SwingProblem(load_model(), cfg)
    ocp = problem.build()
    apply_guess(ocp, heuristic_guess(problem))
    tic = time.perf_counter()
    st = StageNLP(ocp)
    staged = time.perf_counter() - tic
    y0 = st.guess()
    print(f"stage-ordered NLP: {st.nlp['x'].numel()} variables, {st.nlp['g'].numel()} "
          f"constraints, {st.N + 1} stages (nx {min(st.nx)}..{max(st.nx)}, nu "
          f"{min(st.nu)}..{max(st.nu)}, ng {min(st.ng)}..{max(st.ng)}); built in "
          f"{staged:.2f} s", flush=True)
    ip = cfg.ipopt
    ipopt = run(st, "ipopt", y0, {"ipopt": {"tol": ip.tol, "max_iter": args.max_iter,
                                            "print_level": 0, **(ip.options or {})}})
    start = ipopt["y"] if args.from_optimum else y0
    fopts = {"tol": ip.tol, "max_iter": args.max_iter, "print_level": 0,
             **dict(args.fatrop_option)}
    fatrop = run(st, "fatrop", start, {
        "structure_detection": "manual", "N": st.N, "nx": st.nx, "nu": st.nu, "ng": st.ng,
        **({"convexify_strategy": args.convexify} if args.convexify else {}),
        "fatrop": fopts})
    print(f"{'solver':7s} {'start':>9s} {'iters':>5s} {'converged':>9s} {'carry m':>14s} "
          f"{'solve s':>8s} {'funcs s':>8s} {'LA ms/it':>8s}")
    for r, where in ((ipopt, "heuristic"), (fatrop, "optimum" if args.from_optimum
                                            else "heuristic")):
        print(f"{r['solver']:7s} {where:>9s} {r['iterations']:5d} {str(r['success']):>9s} "
              f"{r['carry_m']:14.9f} {r['solve_s']:8.2f} {r['functions_s']:8.2f} "
              f"{r['per_iteration_ms']:8.1f}")
    print("LA ms/it: Ipopt's own time (mostly MUMPS) per iteration; fatrop's search "
          "direction time per iteration")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    record = {"machine": {"cpu": platform.processor(), "python": platform.python_version(),
                          "casadi": ca.__version__},
              "stages": {"N": st.N, "nx": st.nx, "nu": st.nu, "ng": st.ng},
              "fatrop_options": fopts, "convexify": args.convexify,
              "from_optimum": args.from_optimum,
              "runs": [{k: v for k, v in r.items() if k != "y"} for r in (ipopt, fatrop)]}
    args.out.write_text(json.dumps(record, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
