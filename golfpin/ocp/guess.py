"""Initial guesses of the NLP: the primal point of a phase, and multipliers across meshes.

:func:`initial_guess` gives one phase's states, controls, times and parameters on a
mesh, from a previous solution, the phase's own :meth:`~golfpin.ocp.Phase.guess` or
defaults. :func:`multiplier_guess` carries the constraint and bound multipliers of a
solved NLP over to the NLP of a refined mesh, so that Ipopt can warm-start its dual
point as well (``warm_start_init_point``).

Multipliers of per-point constraints (defects, path constraints) and of bounds at
the nodes are densities times weights: the LGR costate is
``lambda(t_k) = Lambda_k / w_k`` (Garg et al. 2011), with ``w_k`` the LGR weight on
the interval's own ``[-1, 1]`` because the defect rows are written in the interval's
own time (``D X - (tf - t0) h/2 F``); a path or bound multiplier scales with its
point's quadrature weight (``h/2`` times that). They are therefore divided by the
point's weight on the old mesh, interpolated linearly in the time fraction, and
multiplied by the new weight. The multipliers of the fixed or bounded
first and last node, of times, parameters, durations and events are point values and
are copied.

References
----------
Garg, D., Patterson, M. A., Francolin, C., Darby, C. L., Huntington, G. T., Hager,
W. W., Rao, A. V. (2011). Direct trajectory optimization and costate estimation of
finite-horizon and infinite-horizon optimal control problems using a Radau
pseudospectral method. Computational Optimization and Applications 49, 335-358.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from golfpin.ocp import lgr
from golfpin.ocp.mesh import Mesh
from golfpin.ocp.problem import Phase, ProblemError

if TYPE_CHECKING:
    from golfpin.ocp.solution import PhaseSolution
    from golfpin.ocp.transcription import Transcription

__all__ = ["initial_guess", "multiplier_guess"]



def _centre(box: tuple[float, float], fallback: float) -> float:
    lo, hi = box
    if np.isfinite(lo) and np.isfinite(hi):
        return 0.5 * (lo + hi)
    if np.isfinite(lo):
        return max(lo, fallback)
    if np.isfinite(hi):
        return min(hi, fallback)
    return fallback


def _samples(phase: Phase, kind: str, spec, time, t: np.ndarray, names: list[str]) -> dict:
    """Named guess columns at times ``t`` from a dict, an array or a callable."""
    if spec is None:
        return {}
    if callable(spec):
        vals = [spec(ti) for ti in t]
        if isinstance(vals[0], dict):
            out = {n: np.array([v[n] for v in vals], dtype=float) for n in vals[0]}
        else:
            arr = np.array([np.ravel(v) for v in vals], dtype=float)
            out = {n: arr[:, i] for i, n in enumerate(names)}
    else:
        if time is None:
            raise ProblemError(f"phase {phase.name!r}: a sampled {kind} guess needs time=")
        tg = np.asarray(time, dtype=float)
        if isinstance(spec, dict):
            cols = spec
        else:
            arr = np.asarray(spec, dtype=float).reshape(len(tg), -1)
            if arr.shape[1] != len(names):
                raise ProblemError(f"phase {phase.name!r}: {kind} guess has {arr.shape[1]} "
                                   f"columns, expected {len(names)} ({', '.join(names)})")
            cols = {n: arr[:, i] for i, n in enumerate(names)}
        out = {n: np.interp(t, tg, np.asarray(v, dtype=float)) for n, v in cols.items()}
    for n in out:
        if n not in names:
            phase.index(kind, n)  # raises, naming the unknown variable
    return out


def initial_guess(phase: Phase, mesh: Mesh, warm: PhaseSolution | None = None) -> dict:
    """Initial guess of one phase on ``mesh``: ``t0, tf, x (N+1, nx), u (N, nu), p``.

    Order of precedence: a previous solution ``warm`` (interpolated at the same
    fractions of its duration), then :meth:`Phase.guess`, then defaults (linear
    from the initial to the final box centre, controls and parameters at their box
    centre or 0). Everything is clipped into its bounds.
    """
    data = phase.guess_data or {}
    tg = data.get("time")
    if warm is not None:
        t0, tf = warm.t0, warm.tf
    elif tg is not None:
        t0, tf = float(np.ravel(tg)[0]), float(np.ravel(tg)[-1])
    else:
        t0 = phase.t0_guess if phase.t0_guess is not None else _centre(phase.t0, 0.0)
        dur = phase.duration
        d = _centre(dur, 1.0) if np.isfinite(dur[1]) else max(dur[0], 1.0)
        tf = phase.tf_guess if phase.tf_guess is not None else _centre(phase.tf, t0 + d)
    t0 = float(np.clip(t0, *phase.t0))
    tf = float(np.clip(tf, *phase.tf))
    s = mesh.nodes()
    t = t0 + (tf - t0) * s
    x = np.empty((s.size, len(phase.states)))
    for i, v in enumerate(phase.states):
        c = _centre((v.lower, v.upper), 0.0)
        a = v.guess if v.guess is not None else _centre(v.initial, c)
        b = v.guess if v.guess is not None else _centre(v.final, c)
        x[:, i] = a + (b - a) * s
    u = np.empty((s.size - 1, len(phase.controls)))
    for i, v in enumerate(phase.controls):
        u[:, i] = v.guess if v.guess is not None else _centre((v.lower, v.upper), 0.0)
    p = np.array([v.guess if v.guess is not None else _centre((v.lower, v.upper), 0.0)
                  for v in phase.parameters], dtype=float)
    if warm is not None:  # every state and control interpolated at once
        tw = warm.t0 + (warm.tf - warm.t0) * s
        xw = warm.state_at(tw) if warm.state_names else None
        uw = warm.control_at(tw[:-1]) if warm.control_names else None
        for i, n in enumerate(phase.state_names):
            if n in warm.state_names:
                x[:, i] = xw[:, warm.state_names.index(n)]
        for i, n in enumerate(phase.control_names):
            if n in warm.control_names:
                u[:, i] = uw[:, warm.control_names.index(n)]
        for i, n in enumerate(phase.parameter_names):
            if n in warm.parameters:
                p[i] = warm.parameters[n]
    else:
        for n, col in _samples(phase, "state", data.get("states"), tg, t,
                               phase.state_names).items():
            x[:, phase.state_names.index(n)] = col
        for n, col in _samples(phase, "control", data.get("controls"), tg, t[:-1],
                               phase.control_names).items():
            u[:, phase.control_names.index(n)] = col
        for n, val in data.get("parameters", {}).items():
            p[phase.index("parameter", n)] = val
    for i, v in enumerate(phase.states):
        x[:, i] = np.clip(x[:, i], v.lower, v.upper)
        x[0, i] = np.clip(x[0, i], *v.initial)
        x[-1, i] = np.clip(x[-1, i], *v.final)
    for i, v in enumerate(phase.controls):
        u[:, i] = np.clip(u[:, i], v.lower, v.upper)
    for i, v in enumerate(phase.parameters):
        p[i] = np.clip(p[i], v.lower, v.upper)
    return {"t0": t0, "tf": tf, "x": x, "u": u, "p": p}


def _local_weights(mesh: Mesh) -> np.ndarray:
    """Each point's LGR weight on its own interval's ``[-1, 1]`` (the quadrature weight
    without the interval's length)."""
    return np.concatenate([lgr.lgr_weights(n) for n in mesh.degrees])


def _per_point(lam: np.ndarray, old: Mesh, new: Mesh, width: int,
               local: bool = False) -> np.ndarray:
    """Per-collocation-point multipliers (``width`` per point) moved to ``new``.

    A multiplier is a density times its point's weight: the quadrature weight for
    a constraint or bound that holds at a point (path constraints, control bounds),
    the LGR weight on the interval (``local``) for the defects, whose rows are in the
    interval's own time ``tau`` (``D X - (tf - t0) h/2 F``), so that their
    multipliers are the costate times the local weight (Garg et al. 2011).
    """
    weights = _local_weights if local else Mesh.quadrature_weights
    va, vb = weights(old), weights(new)
    sa, sb = old.nodes()[:-1], new.nodes()[:-1]
    dens = lam.reshape(old.points, width) / va[:, None]
    return np.column_stack([np.interp(sb, sa, dens[:, i]) for i in range(width)]
                           ).reshape(new.points, width) * vb[:, None]


def _per_node(lam: np.ndarray, old: Mesh, new: Mesh, width: int) -> np.ndarray:
    """Per-node bound multipliers (``N + 1`` nodes): interior nodes as densities, ends
    copied."""
    a = lam.reshape(old.points + 1, width)
    out = np.empty((new.points + 1, width))
    if new.points > 1 and old.points > 1:
        out[1:-1] = _per_point(a[:-1], old, new, width)[1:]
    out[0], out[-1] = a[0], a[-1]
    return out


def multiplier_guess(old: Transcription, lam_z: np.ndarray, lam_g: np.ndarray,
                     new: Transcription) -> tuple[np.ndarray, np.ndarray]:
    """Bound and constraint multipliers of ``old``'s solution, moved onto ``new``.

    Parameters
    ----------
    old, new : Transcription
        The solved NLP and the NLP of the refined mesh (same problem).
    lam_z, lam_g : ndarray
        Multipliers of ``old``'s (scaled) variable bounds and constraints.

    Returns
    -------
    lam_z, lam_g : ndarray
        Sized for ``new`` (see the module docstring for the rule).
    """
    lz = np.zeros(new.layout.size)
    for name, b in new.layout.phases.items():
        a = old.layout[name]
        lz[b.x] = _per_node(lam_z[a.x], a.mesh, b.mesh, b.nx).ravel()
        if b.nu:
            lz[b.u] = _per_point(lam_z[a.u], a.mesh, b.mesh, b.nu).ravel()
        lz[b.t0], lz[b.tf] = lam_z[a.t0], lam_z[a.tf]
        lz[b.p] = lam_z[a.p]
        # the final time's copies (Problem.time_blocks): theirs where both meshes have
        # as many, else tf's
        was, now = old.layout.tf_copies.get(name), new.layout.tf_copies.get(name)
        if now is not None:
            lz[now] = lam_z[was] if was is not None and was.size == now.size else lam_z[a.tf]
    lg = np.zeros(new.lbg.size)
    for block, sb in new.blocks.items():
        sa = old.blocks.get(block)
        if sa is None:
            continue
        phase, _, kind = block.partition(".")
        per_point = phase in new.layout.phases and (kind == "defects" or kind.startswith("path."))
        if per_point:
            ma, mb = old.layout[phase].mesh, new.layout[phase].mesh
            width = (sa.stop - sa.start) // ma.points
            lam = lam_g[sa]
            if kind == "defects":  # moved in the differential form's terms
                lam = old.to_differential(phase, lam.reshape(ma.points, width))
            lam = _per_point(lam, ma, mb, width, local=kind == "defects")
            if kind == "defects":
                lam = new.from_differential(phase, lam)
            lg[sb] = lam.ravel()
        elif sa.stop - sa.start == sb.stop - sb.start:
            lg[sb] = lam_g[sa]
    return lz, lg
