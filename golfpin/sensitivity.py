"""Design sensitivities of a swing optimum: how carry, speeds, launch, spin and the
downswing time move with every design field, from the optimum alone.

The optimum ``z*`` with multipliers ``lambda*`` solves the KKT conditions of the NLP
``min f(z, p)`` s.t. ``g(z, p)`` in its bounds, ``z`` in its bounds, where ``p`` are
the design fields (:mod:`golfpin.design`: the model's numbers as expressions of
``p``, exact to first order). On the optimum's active set (the bounds and
constraints its multipliers hold, Ipopt's strictly complementary solution) the
implicit function theorem gives

    [ H_FF  J_AF' ] [dz_F]      [ H_Fp ]
    [ J_AF  0     ] [dlam] = -  [ J_Ap ] dp,

``H`` the Hessian of the Lagrangian, ``J`` the constraint Jacobian, ``F`` the free
variables and ``A`` the active rows (the classical parametric sensitivity of Fiacco
1976; Ipopt's sIPOPT solves the same system). Any output ``o(z, p)`` then moves by
``do/dp = grad_z o dz/dp + d o/d p``. For the objective the envelope theorem gives the
same number without the system, ``dJ*/dp = d L / d p`` at ``(z*, lambda*)``; both are
reported for carry and agree to the solver's tolerance.

The system is the NLP's own at its last mesh, built once more with the design
fields as fixed static parameters of the swing phase and evaluated once, without
compiling (CasADi's virtual machine), and factorised once for all fields
(``scipy.sparse.linalg.splu``). A bound of the task (the tee height, the ball
window) is a parameter too: its row's right-hand side.

Within a field's typical step (:data:`golfpin.design.STEPS`) the linear prediction
is checked against the active set: an inactive bound or constraint it would cross,
or an active one whose multiplier would change sign, is named
(``active_set_change``): the true trend bends there, and a one-sided number would
mislead.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from golfpin.ball.launch import RPM, direction_angles, spin_components
from golfpin.design import build_design

#: The outputs and their units (derivatives are these per SI unit of the field).
OUTPUTS = {"carry": "m", "clubhead_speed": "m/s", "ball_speed": "m/s",
           "launch_vertical": "deg", "backspin_rpm": "rpm", "downswing_time": "s"}

#: Bounds of the task as parameters: ``field -> (row of the ball-window event, side,
#: step, label)``; the event's rows are downrange, distance from the golfer, height of
#: the ball's bottom and the sole's height.
BOUND_FIELDS = {
    "swing.ball_height.upper": (2, "upper", 0.01, "1 cm"),
    "swing.ball_downrange.upper": (0, "upper", 0.01, "1 cm"),
    "swing.ball_downrange.lower": (0, "lower", 0.01, "1 cm"),
    "swing.ball_perpendicular.upper": (1, "upper", 0.01, "1 cm"),
    "swing.ball_perpendicular.lower": (1, "lower", 0.01, "1 cm"),
}
WINDOW = "event.ball window and sole above ground"

#: Active-set thresholds (scaled NLP): a bound or row is active where its multiplier
#: exceeds ``MULTIPLIER_TOL`` and it lies within ``BOUND_TOL`` of its bound.
MULTIPLIER_TOL = 1e-7
BOUND_TOL = 1e-6
#: Proximal weight on the scaled variables' change in the KKT system: the optimum
#: is flat in some directions (singular arcs of the rate-limited activations; the
#: carry's flat top over launch angle), where the exact system is singular; this
#: picks the nearest optimum. Measured on the default optimum: the system's carry
#: agrees with the envelope theorem's to 0.4-4 % for weights 1e-2 to 3e-5, and
#: departs from it below 1e-6.
REGULARISATION = 1e-4


@dataclass
class _Kkt:
    """The factorised system on the optimum's active set."""

    free: np.ndarray  # free variables
    rows: np.ndarray  # active constraint rows
    lu: object
    H: sps.csc_matrix
    J: sps.csr_matrix
    degenerate: list
    keys: np.ndarray  # per variable, its name without the node


def design_sensitivities(problem, solution, golfer, club, fields=None,
                         bounds: bool = True) -> tuple[dict, dict]:
    """The sensitivities of ``solution`` (an optimum of ``problem``, a
    :class:`~golfpin.swing.SwingProblem` on the model that ``golfer`` and ``club``
    build) to ``fields`` (default every field of :data:`golfpin.design.FIELDS`) and,
    with ``bounds``, to the task's bounds (:data:`BOUND_FIELDS`).

    Returns
    -------
    sensitivities : dict
        ``field -> {output: d output / d field (SI), ..., "unit", "step",
        "step_label", "per_step": {output: change over the step}, "active_set_change":
        None or what changes within the step}``; the carry's envelope-theorem value
        is ``carry_envelope``.
    about : dict
        ``wall_time`` (s), ``method``, the largest ``kkt_residual`` of the solves and
        the ``degenerate`` bounds (at their bound with no multiplier).
    """
    from golfpin.design import FIELDS
    from golfpin.ocp.transcription import Transcription
    from golfpin.swing import SwingProblem

    tic = time.perf_counter()
    names = tuple(sorted(FIELDS) if fields is None else fields)
    design = build_design(golfer, club, names, gm=problem.gm)
    aug = SwingProblem(problem.gm, problem.config, design=design)
    ocp = aug.build()
    meshes = {n: ps.mesh for n, ps in solution.phases.items()}
    tr = Transcription(ocp, meshes, ipopt=problem.config.ipopt,
                       defects=problem.config.defect_form, assembled_hessian=True,
                       assembled_jacobian=True)
    mult = solution.multipliers
    z, lam_z = _on_layout(tr, solution, mult["layout"], mult["lam_z"], design.size)
    lam_g = np.asarray(mult["lam_g"], float)
    g, jac = tr.jacobian(z, [])
    g = np.asarray(g).ravel()
    J = _csr(jac)
    H = _csr(tr.hessian(z, [], 1.0, lam_g))
    H = (H + sps.triu(H, 1).T).tocsc()
    grad = np.asarray(ca.Function("grad_f", [tr.nlp["x"]],
                                  [ca.gradient(tr.nlp["f"], tr.nlp["x"])])(z)).ravel()
    dual = grad + J.T @ lam_g
    p_idx = _design_indices(tr, design.size)
    kkt = _factorise(H, J, z, lam_z, g, lam_g, tr, p_idx)

    outs = _outputs(aug, tr)
    o_val, o_jac = outs(z)
    o_val = np.asarray(o_val).ravel()
    o_grad = _csr(o_jac).toarray()  # outputs x z
    scale = tr.scale
    dF_dX = -2.0 / (o_val[0] ** 3 * ocp.objective_scale)
    steps = design.steps()
    nf = kkt.free.size
    # every right-hand side at once: the fields' columns, then the task's active bounds
    cols = [-np.concatenate([H[kkt.free, j].toarray().ravel(), J[kkt.rows, j].toarray().ravel()])
            for j in p_idx]
    window, bound_rows = tr.blocks[WINDOW], {}
    if bounds:
        cs = np.abs(1.0 / _row_scale(tr, window))
        for name, (row, side, _, _) in BOUND_FIELDS.items():
            r = window.start + row
            at = np.flatnonzero(kkt.rows == r)
            holds = (side == "upper" and lam_g[r] > 0) or (side == "lower" and lam_g[r] < 0)
            if at.size and holds and tr.lbg[r] < tr.ubg[r]:
                rhs = np.zeros(nf + kkt.rows.size)
                rhs[nf + at[0]] = 1.0 / cs[row]  # the row moves by 1 m of the bound
                bound_rows[name] = (r, cs[row], len(cols))
                cols.append(rhs)
    sol, residual = _solve(kkt, np.column_stack(cols))
    out = {}
    for k, name in enumerate(names):
        j = p_idx[k]
        full = np.zeros(z.size)
        full[kkt.free] = sol[:nf, k]
        full[j] = 1.0
        d = (o_grad @ full) / scale[j]
        out[name] = _entry(d, float(dual[j] / scale[j] / dF_dX), FIELDS[name].unit, steps[k],
                           FIELDS[name].label)
        out[name]["active_set_change"] = _changes(kkt, tr, z, g, lam_z, lam_g, full,
                                                  sol[nf:, k], steps[k] / scale[j], H, J,
                                                  p_idx)
    for name, (_row, _side, step, label) in BOUND_FIELDS.items() if bounds else ():
        if name not in bound_rows:  # the bound holds nothing: no change
            out[name] = _entry(np.zeros(len(OUTPUTS)), 0.0, "m", step, label)
            out[name]["active_set_change"] = None
            continue
        r, c, k = bound_rows[name]
        full = np.zeros(z.size)
        full[kkt.free] = sol[:nf, k]
        out[name] = _entry(o_grad @ full, float(-lam_g[r] / c / dF_dX), "m", step, label)
        out[name]["active_set_change"] = _changes(kkt, tr, z, g, lam_z, lam_g, full,
                                                  sol[nf:, k], step, H, J, p_idx)
    about = {"wall_time": time.perf_counter() - tic,
             "method": "carry by the envelope theorem; every output by the KKT system of "
                       "the last mesh's NLP on its active set (implicit function theorem), "
                       f"with a proximal weight {REGULARISATION:g} on the scaled variables",
             "kkt_residual": residual, "degenerate": kkt.degenerate[:10],
             "outputs": dict(OUTPUTS)}
    return out, about


def _entry(d, carry: float, unit: str, step: float, label: str) -> dict:
    """One field's entry: the carry by the envelope theorem (``carry_kkt``: the KKT
    system's, a check), the other outputs by the KKT system."""
    e = {name: float(v) for name, v in zip(OUTPUTS, d, strict=True)}
    e["carry_kkt"], e["carry"] = e["carry"], float(carry)
    e["unit"], e["step"], e["step_label"] = unit, float(step), label
    e["per_step"] = {name: e[name] * step for name in OUTPUTS}
    return e


def _csr(m) -> sps.csr_matrix:
    m = ca.DM(m)
    sp = m.sparsity()
    rows, cols = sp.get_triplet()
    return sps.csr_matrix((np.asarray(m.nonzeros()), (rows, cols)), shape=m.shape)


def _row_scale(tr, rows: slice) -> np.ndarray:
    """The NLP's scale of ``rows`` (``g_nlp = g / cs``): recovered from its bounds,
    which are scaled alike, where they are finite (1 otherwise)."""
    from golfpin.ocp.problem import _constraint_scale

    for name, _fun, lo, hi, sc in tr.problem.events:
        if f"event.{name}" == WINDOW:
            n = rows.stop - rows.start
            lo_v = np.broadcast_to(np.asarray(lo, float), (n,))
            hi_v = np.broadcast_to(np.asarray(hi, float), (n,))
            cs = np.broadcast_to(np.asarray(_constraint_scale(lo_v, hi_v, sc), float), (n,))
            return 1.0 / cs
    raise KeyError(WINDOW)


def _on_layout(tr, solution, layout, lam, n_design: int) -> tuple[np.ndarray, np.ndarray]:
    """The optimum and its bound multipliers on ``tr``'s layout (the swing phase with
    the design's parameters after its own, held at 0)."""
    w = np.zeros(tr.layout.size)
    lz = np.zeros(tr.layout.size)
    lam = np.asarray(lam, float)
    for name, s_new in tr.layout.phases.items():
        s_old = layout[name]
        ps = solution.phases[name]
        for part in ("x", "u"):
            w[getattr(s_new, part)] = (ps.state_matrix if part == "x" else ps.control_matrix
                                       ).ravel()
            lz[getattr(s_new, part)] = lam[getattr(s_old, part)]
        w[s_new.t0], w[s_new.tf] = ps.t0, ps.tf
        lz[s_new.t0], lz[s_new.tf] = lam[s_old.t0], lam[s_old.tf]
        old_p = np.arange(s_old.p.start, s_old.p.stop)
        new_p = np.arange(s_new.p.start, s_new.p.stop)
        w[new_p[:old_p.size]] = ps.parameter_vector
        lz[new_p[:old_p.size]] = lam[old_p]
        if name in tr.layout.tf_copies:
            w[tr.layout.tf_copies[name]] = ps.tf
            lz[tr.layout.tf_copies[name]] = lam[layout.tf_copies[name]]
    return tr.to_z(w), lz


def _design_indices(tr, n: int) -> np.ndarray:
    s = tr.layout["swing"]
    return np.arange(s.p.stop - n, s.p.stop)


def _factorise(H, J, z, lam_z, g, lam_g, tr, p_idx) -> _Kkt:
    lbz, ubz, lbg, ubg = tr.lbz, tr.ubz, tr.lbg, tr.ubg
    span_z = np.maximum(1.0, np.abs(z))
    at_lo = (z - lbz) <= BOUND_TOL * span_z
    at_hi = (ubz - z) <= BOUND_TOL * span_z
    held = (lbz == ubz) | (at_lo & (lam_z < -MULTIPLIER_TOL)) | (at_hi & (lam_z > MULTIPLIER_TOL))
    held[p_idx] = True
    degenerate = [f"variable {_variable_name(tr, i)}" for i in
                  np.flatnonzero((at_lo | at_hi) & ~held)]
    free = np.flatnonzero(~held)
    span_g = np.maximum(1.0, np.abs(g))
    g_lo = (g - lbg) <= BOUND_TOL * span_g
    g_hi = (ubg - g) <= BOUND_TOL * span_g
    rows_mask = (lbg == ubg) | (g_lo & (lam_g < -MULTIPLIER_TOL)) | (
        g_hi & (lam_g > MULTIPLIER_TOL))
    degenerate += [f"constraint {_row_name(tr, r)}" for r in
                   np.flatnonzero((g_lo | g_hi) & ~rows_mask)]
    rows = np.flatnonzero(rows_mask)
    Hff = H[free][:, free] + REGULARISATION * sps.identity(free.size)
    Jaf = J[rows][:, free]
    reg = sps.identity(rows.size) * 1e-12  # least-norm multipliers of dependent rows
    K = sps.bmat([[Hff, Jaf.T], [Jaf, -reg]], format="csc")
    return _Kkt(free, rows, spla.splu(K), H, J, degenerate, _variable_keys(tr))


def _solve(kkt: _Kkt, rhs: np.ndarray) -> tuple[np.ndarray, float]:
    """The system's solutions for the columns of ``rhs``, refined once against the
    factorised matrix's round-off, and the largest relative residual."""
    nf = kkt.free.size
    Hff = kkt.H[kkt.free][:, kkt.free] + REGULARISATION * sps.identity(nf)
    Jaf = kkt.J[kkt.rows][:, kkt.free]

    def residual(x):
        return rhs - np.vstack([Hff @ x[:nf] + Jaf.T @ x[nf:], Jaf @ x[:nf]])

    sol = kkt.lu.solve(rhs)
    sol = sol + kkt.lu.solve(residual(sol))
    res = np.max(np.abs(residual(sol)), initial=0.0) / max(1.0, np.max(np.abs(rhs)))
    return sol, float(res)


def _changes(kkt, tr, z, g, lam_z, lam_g, dz, dlam, step: float, H, J, p_idx) -> str | None:
    """What the linear prediction over ``step`` (scaled) would change in the active
    set that the trend would show, or None: a constraint (an event or a path row)
    that becomes active or lets go, a variable whose bound becomes active where it
    held none, or whose every held bound lets go. The ends of a bound arc moving by a
    node or two are the mesh's, not the trend's, and are not reported."""
    what = []
    held = np.ones(z.size, bool)
    held[kkt.free] = False
    held[p_idx] = False
    span = tr.lbz < tr.ubz
    zn = z + dz * step
    crossed = ~held & span & ((zn < tr.lbz - 1e-9) | (zn > tr.ubz + 1e-9))
    crossed[p_idx] = False
    keys = kkt.keys
    holds = set(keys[held & span])
    new = sorted(set(keys[crossed]) - holds)
    what += [f"{k} reaches a bound" for k in new[:3]]
    gn = g + (J @ dz) * step
    row_active = np.zeros(g.size, bool)
    row_active[kkt.rows] = True
    crossed_g = ~row_active & ((gn < tr.lbg - 1e-9) | (gn > tr.ubg + 1e-9))
    what += [f"the constraint {_row_name(tr, r)} becomes active"
             for r in np.flatnonzero(crossed_g)[:3]]
    lam_new = lam_g.copy()
    lam_new[kkt.rows] += dlam * step
    ineq = kkt.rows[tr.lbg[kkt.rows] < tr.ubg[kkt.rows]]
    flipped = ineq[np.sign(lam_new[ineq]) != np.sign(lam_g[ineq])]
    what += [f"the constraint {_row_name(tr, r)} lets go" for r in flipped[:3]]
    bounds = np.flatnonzero(held & span)
    if bounds.size:  # the held bounds' multipliers, from the Lagrangian's stationarity
        dlam_full = np.zeros(g.size)
        dlam_full[kkt.rows] = dlam
        mu_new = lam_z[bounds] - (H[bounds] @ dz + J[:, bounds].T @ dlam_full) * step
        kept = set(keys[bounds[np.sign(mu_new) == np.sign(lam_z[bounds])]])
        gone = sorted(set(keys[bounds]) - kept)
        what += [f"{k} leaves its bound" for k in gone[:3]]
    return "; ".join(what) or None


def _variable_keys(tr) -> np.ndarray:
    """Per entry of ``z`` its variable without the node (``swing state T_wrist``)."""
    keys = np.empty(tr.layout.size, dtype=object)
    for name, s in tr.layout.phases.items():
        ph = next(p for p in tr.problem.phases if p.name == name)
        keys[s.x] = np.tile([f"{name} state {v.name}" for v in ph.states], s.mesh.points + 1)
        if s.nu:
            keys[s.u] = np.tile([f"{name} control {v.name}" for v in ph.controls],
                                s.mesh.points)
        keys[s.t0], keys[s.tf] = f"{name} initial time", f"{name} final time"
        keys[s.p] = [f"{name} parameter {v.name}" for v in ph.parameters]
        for i in tr.layout.tf_copies.get(name, []):
            keys[i] = f"{name} final time"
    return keys


def _variable_name(tr, i: int) -> str:
    for name, s in tr.layout.phases.items():
        ph = next(p for p in tr.problem.phases if p.name == name)
        if s.x.start <= i < s.x.stop:
            k = i - s.x.start
            return f"{name} state {ph.states[k % s.nx].name} at node {k // s.nx}"
        if s.u.start <= i < s.u.stop:
            k = i - s.u.start
            return f"{name} control {ph.controls[k % s.nu].name} at point {k // s.nu}"
        if i in (s.t0, s.tf):
            return f"{name} {'initial' if i == s.t0 else 'final'} time"
        if s.p.start <= i < s.p.stop:
            return f"{name} parameter {ph.parameters[i - s.p.start].name}"
    return f"variable {i}"


def _row_name(tr, r: int) -> str:
    for name, sl in tr.blocks.items():
        if sl.start <= r < sl.stop:
            return f"{name}[{r - sl.start}]"
    return f"row {r}"


def _outputs(aug, tr) -> ca.Function:
    """``z -> (outputs, d outputs / d z)`` of :data:`OUTPUTS` on ``tr``'s layout."""
    zs = tr.nlp["x"]
    w = tr.shift + tr.scale * zs
    lay = tr.layout
    sv, fv = aug.vars, aug.flight_vars
    s, f = lay["swing"], lay["flight"]
    Xs = lay.x(w, "swing")
    xf = Xs[:, s.mesh.points]
    q, v = sv.q.of(xf), sv.v.of(xf)
    d = lay.p(w, "swing")[-aug.design.size:]
    out = aug.dyn.clubhead(q=q, v=v, design=d)
    _, vb, wb, _, _ = aug.launch_function()(q, v, d)
    Xf = lay.x(w, "flight")
    carry = fv.x.of(Xf[:, f.mesh.points]) - fv.x.of(Xf[:, 0])
    head = out["head_com_vel"]
    vertical, _ = direction_angles(vb)
    backspin, _, _ = spin_components(vb, wb)
    o = ca.vertcat(carry, ca.norm_2(head), ca.norm_2(vb), vertical * 180.0 / math.pi,
                   backspin / RPM, w[s.tf] - w[s.t0])
    return ca.Function("outputs", [zs], [o, ca.jacobian(o, zs)])


def for_result(problem, solution, result, log=print) -> None:
    """Add the design sensitivities of ``solution`` to ``result`` (``sensitivities``,
    ``solver["sensitivities"]``) when its URDF carries the specs that build it; else
    say why not (``log``). Nothing is added to a failed solve."""
    from golfpin.errors import GolfpinError
    from golfpin.urdf import specs_from_urdf

    if not solution.success or solution.multipliers is None:
        return
    if problem.config.activation == "eq1":
        log("no design sensitivities: they are those of the collocation NLP, whose "
            "torques are free profiles; Eq. 1's are not")
        return
    try:
        specs = specs_from_urdf(problem.gm.urdf_text)
    except GolfpinError:
        specs = None
    if specs is None:
        log("no design sensitivities: the URDF carries no <golfpin:spec> to rebuild it from")
        return
    stale = problem.gm.stale_spec()
    if stale:
        log("no design sensitivities: the URDF was edited after it was built "
            f"({'; '.join(stale[:3])}), so its specs no longer build it")
        return
    try:
        sens, about = design_sensitivities(problem, solution, *specs)
    except (GolfpinError, RuntimeError) as exc:  # a singular system, a changed structure
        log(f"no design sensitivities: {exc}")
        return
    result.sensitivities = sens
    result.solver["sensitivities"] = about


_PER_STEP = ("carry", "clubhead_speed", "ball_speed", "launch_vertical", "backspin_rpm",
             "downswing_time")


def ranked(sens: dict) -> list[tuple[str, dict]]:
    """The entries of ``sens`` with a finite number per step for every output, the
    fields that move carry most first. A saved record writes a non-finite number as
    null, and an edited one may hold anything: such entries are left out."""
    def usable(e) -> bool:
        d = e.get("per_step") if isinstance(e, dict) else None
        return (isinstance(d, dict) and isinstance(e.get("step_label"), str)
                and all(isinstance(d.get(k), (int, float)) and math.isfinite(d[k])
                        for k in _PER_STEP))
    good = [(name, e) for name, e in sens.items() if usable(e)]
    return sorted(good, key=lambda kv: -abs(kv[1]["per_step"]["carry"]))


def table(sens: dict, rows: int = 8) -> str:
    """The fields that move carry most over their typical steps, as text."""
    ranked_ = ranked(sens)
    if not ranked_:
        return ""
    head = (f"{'design sensitivity, per step':34s} {'carry m':>8s} {'head m/s':>9s} "
            f"{'ball m/s':>9s} {'launch deg':>10s} {'spin rpm':>9s} {'time ms':>8s}")
    lines = [head]
    for name, e in ranked_[:rows]:
        d = e["per_step"]
        note = "  (active set changes)" if e.get("active_set_change") else ""
        lines.append(f"{name + ' +' + e['step_label']:34s} {d['carry']:+8.2f} "
                     f"{d['clubhead_speed']:+9.3f} {d['ball_speed']:+9.3f} "
                     f"{d['launch_vertical']:+10.2f} {d['backspin_rpm']:+9.0f} "
                     f"{1000 * d['downswing_time']:+8.2f}{note}")
    return "\n".join(lines)
