"""The paper's figures (Brown, McNally & McPhee, Figs. 2-5) from a saved swing.

Each ``fig*`` function takes a :class:`~golfpin.result.SwingResult` (and, where the
kinematics need it, the :class:`~golfpin.model.GolferModel` it was solved on) and
returns ``(figure, data)``: a matplotlib Figure (Agg canvas, no pyplot state) and
a dict of the exact arrays plotted, so tests and reports can compare numbers.
Nothing here imports the solver: only the result and the model.

Axes follow the paper: X downrange, Y vertical, Z = -y of the world (to the right
of the target line for a right-handed golfer, who stands at y > 0 facing -y).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy.spatial.transform import Rotation

from golfpin.errors import SpecError
from golfpin.model import GolferModel, load_model
from golfpin.result import ResultError, SwingResult

#: World (x, y, z) -> paper (X, Y, Z) = (x, z, -y); a proper rotation (det +1).
WORLD_TO_PAPER = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
FORMATS = ("png", "pdf")
#: Figure name -> file stem: the paper's figures.
PAPER_NAMES = {"torques": "fig2_torques", "shaft": "fig3_shaft_deflection",
               "flight": "fig4_ball_flight", "grip": "fig5_grip_kinematics"}
#: With the tornado figure of the design sensitivities, drawn when the result has them.
NAMES = {**PAPER_NAMES, "sensitivities": "fig6_design_sensitivities"}


def _figure(ncols: int, width: float = 11.0, height: float = 4.2) -> tuple[Figure, list]:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]
    return fig, axes


def _need(result: SwingResult, *names: str) -> None:
    for name in names:
        if name not in result.arrays:
            raise ResultError(f"the result has no '{name}' array, needed for this figure")


def torque_joints(result: SwingResult) -> tuple[list, list]:
    """The actuated joints (columns of ``tau_pre``, ``tau_net``) and the golfer joints
    (columns of ``tau_passive``) of a result, checked against its arrays."""
    actuated, golfer = list(result.actuated), list(result.golfer_joints)
    n = np.shape(result.arrays.get("tau_pre", np.zeros((0, len(actuated)))))[-1]
    if not actuated or len(actuated) != n:
        raise ResultError(f"the result names {len(actuated)} actuated joints for its "
                          f"{n} torque columns")
    return actuated, golfer


def line_by_label(ax, label: str):
    """The Line2D of ``ax`` with this label (KeyError if none): for tests and reports."""
    for line in ax.get_lines():
        if line.get_label() == label:
            return line
    raise KeyError(label)


# --------------------------------------------------------------------- Fig. 2
def fig_torques(result: SwingResult) -> tuple[Figure, dict]:
    """Fig. 2: (a) activation torque T_pre and (b) velocity-scaled torque, per joint;
    in (b) dashed, the passive end-range moment of each golfer joint that has one
    (``tau_passive``; in the joint's colour when it is actuated).

    Returns
    -------
    fig : Figure
        Two axes; one line per actuated joint, labelled with the joint name (the
        passive moments ``"<joint> passive end range"``).
    data : dict
        ``t`` (s), ``tau_pre``, ``tau_net`` (N m, a column per actuated joint),
        ``tau_passive`` (N m, a column per golfer joint, or None), ``joints`` (the
        actuated), ``golfer_joints``.
    """
    _need(result, "t", "tau_pre", "tau_net")
    t = np.asarray(result.t, float)
    pre, net = np.asarray(result.tau_pre, float), np.asarray(result.tau_net, float)
    passive = result.arrays.get("tau_passive")
    passive = None if passive is None else np.asarray(passive, float)
    joints, golfer = torque_joints(result)
    for name, arr, cols in (("tau_pre", pre, joints), ("tau_net", net, joints),
                            ("tau_passive", passive, golfer)):
        if arr is not None and arr.shape != (t.size, len(cols)):
            raise ResultError(f"result array '{name}' has shape {arr.shape}, "
                              f"expected ({t.size}, {len(cols)})")
    fig, (ax_a, ax_b) = _figure(2)
    for ax, arr, title in ((ax_a, pre, "(a) Activation torque $T_{pre}$"),
                           (ax_b, net, "(b) Velocity-scaled input torque")):
        colours = {}
        for j, joint in enumerate(joints):
            (line,) = ax.plot(t, arr[:, j], label=joint)
            colours[joint] = line.get_color()
        if ax is ax_b and passive is not None:
            for j, joint in enumerate(golfer):
                if np.any(passive[:, j] != 0.0):
                    ax.plot(t, passive[:, j], ls="--", color=colours.get(joint),
                            label=f"{joint} passive end range")
        ax.set_xlabel("time from start of downswing (s)")
        ax.set_ylabel("torque (N m)")
        ax.set_title(title)
        ax.axhline(0.0, color="0.6", lw=0.6, label="_zero")
        ax.legend(loc="best", fontsize="small")
        ax.grid(alpha=0.3)
    return fig, {"t": t, "tau_pre": pre, "tau_net": net, "tau_passive": passive,
                 "joints": tuple(joints), "golfer_joints": tuple(golfer)}


# --------------------------------------------------------------------- Fig. 3
def fig_shaft_deflection(result: SwingResult, gm: GolferModel) -> tuple[Figure, dict]:
    """Fig. 3: the head relative to the grip: the shaft's bending, in cm.

    The head's centre of mass off the straight-shaft line through the grip
    (:meth:`golfpin.model.GolferModel.head_deflection`, the definition of
    ``metrics.shaft``), lead (+) / lag (-) and toe-down (+) / toe-up (-) as
    shaft-capture systems report them.

    Returns
    -------
    fig : Figure
        One axes, lines labelled ``"lead/lag"`` and ``"toe-down/up"``.
    data : dict
        ``t`` (s), ``lead_cm`` (lead +), ``toe_down_cm`` (toe-down +),
        ``displacement_m`` (``(n, 3)``: lead, toe-down, along the shaft).
    """
    _need(result, "t", "q")
    t = np.asarray(result.t, float)
    d = gm.head_deflection(result.q)
    lead, toe_down = 100.0 * d[:, 0], 100.0 * d[:, 1]
    fig, (ax,) = _figure(1, width=6.5)
    ax.plot(t, lead, label="lead/lag")
    ax.plot(t, toe_down, label="toe-down/up")
    ax.axhline(0.0, color="0.6", lw=0.6, label="_zero")
    ax.set_xlabel("time from start of downswing (s)")
    ax.set_ylabel("head off the straight shaft (cm)\n"
                  "lead (+) / lag (−);  toe-down (+) / toe-up (−)")
    ax.set_title("Displacement of the clubhead relative to the grip")
    ax.legend(loc="best", fontsize="small")
    ax.grid(alpha=0.3)
    return fig, {"t": t, "lead_cm": lead, "toe_down_cm": toe_down, "displacement_m": d}


# --------------------------------------------------------------------- Fig. 4
def fig_ball_flight(result: SwingResult) -> tuple[Figure, dict]:
    """Fig. 4: the ball's flight, (a) side view and (b) top view, in m.

    Side view: downrange X (world x, from the centre of stance) against height Y
    (world z). Top view: downrange X against the lateral offset from the target
    line through the tee, positive to the right of the target (paper Z = -y,
    minus its value at the tee).

    Returns
    -------
    data : dict
        ``downrange``, ``height``, ``lateral`` (m), ``carry`` (m, landing minus
        tee downrange), ``apex`` (m).
    """
    _need(result, "ball_pos")
    p = np.asarray(result.ball_pos, float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise ResultError(f"result array 'ball_pos' has shape {p.shape}, expected (m >= 2, 3)")
    x, h, lat = p[:, 0], p[:, 2], -(p[:, 1] - p[0, 1])
    fig, (ax_s, ax_t) = _figure(2)
    ax_s.plot(x, h, label="flight")
    ax_s.set_xlabel("downrange X (m)")
    ax_s.set_ylabel("height Y (m)")
    ax_s.set_title("(a) Side view")
    ax_t.plot(x, lat, label="flight")
    ax_t.axhline(0.0, color="0.6", lw=0.6, label="_target line")
    ax_t.set_xlabel("downrange X (m)")
    ax_t.set_ylabel("lateral Z, right of target (+) (m)")
    ax_t.set_title("(b) Top view")
    carry = float(x[-1] - x[0])
    ax_s.annotate(f"carry {carry:.1f} m", (x[-1], h[-1]), textcoords="offset points",
                  xytext=(-60, 12), fontsize="small")
    for ax in (ax_s, ax_t):
        ax.grid(alpha=0.3)
    return fig, {"downrange": x, "height": h, "lateral": lat, "carry": carry,
                 "apex": float(h.max())}


# --------------------------------------------------------------------- Fig. 5
def grip_kinematics(gm: GolferModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grip position (m) and orientation (Euler Y-X-Z, deg) in the paper's axes.

    Position: the grip frame's origin in (X, Y, Z) = (x, z, -y) of the world.

    Orientation: ``R = WORLD_TO_PAPER @ R_grip``, where the columns of ``R_grip``
    are the grip frame's axes (x square-face direction, y toward the toe, z along
    the shaft toward the head) in world coordinates, so ``R`` holds them in paper
    coordinates. ``R = R_Y(a) R_X(b) R_Z(c)``: intrinsic rotations, first ``a``
    about the paper's vertical Y, then ``b`` about the once-rotated X', then ``c``
    about the twice-rotated Z'' (scipy ``as_euler("YXZ")``, upper case =
    intrinsic). All three unwrapped over time (no 360 deg jumps).

    Returns
    -------
    position : np.ndarray
        ``(n, 3)``, m.
    euler_yxz : np.ndarray
        ``(n, 3)`` = (a, b, c), deg.
    """
    q = np.atleast_2d(np.asarray(q, float))
    model, data = gm.model, gm.model.createData()
    g = gm.frame_id("grip")
    pos, rot = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        pos[i] = WORLD_TO_PAPER @ data.oMf[g].translation
        rot[i] = WORLD_TO_PAPER @ data.oMf[g].rotation
    euler = Rotation.from_matrix(rot).as_euler("YXZ")
    return pos, np.degrees(np.unwrap(euler, axis=0))


def fig_grip(result: SwingResult, gm: GolferModel) -> tuple[Figure, dict]:
    """Fig. 5: (a) grip position and (b) grip orientation (Euler Y-X-Z) against time.

    See :func:`grip_kinematics` for the axes and the exact Euler convention.

    Returns
    -------
    data : dict
        ``t`` (s), ``position`` (m, ``(n, 3)``: X, Y, Z), ``euler_yxz_deg``
        (deg, ``(n, 3)``: about Y, X', Z'').
    """
    _need(result, "t", "q")
    t = np.asarray(result.t, float)
    pos, eul = grip_kinematics(gm, result.q)
    fig, (ax_p, ax_o) = _figure(2)
    for k, name in enumerate(("X (downrange)", "Y (vertical)", "Z (-y)")):
        ax_p.plot(t, pos[:, k], label=name)
    for k, name in enumerate(("about Y", "about X'", "about Z''")):
        ax_o.plot(t, eul[:, k], label=name)
    ax_p.set_ylabel("grip position (m)")
    ax_p.set_title("(a) Grip position")
    ax_o.set_ylabel("grip orientation (deg)")
    ax_o.set_title("(b) Grip orientation (Euler Y-X-Z, intrinsic)")
    for ax in (ax_p, ax_o):
        ax.set_xlabel("time from start of downswing (s)")
        ax.legend(loc="best", fontsize="small")
        ax.grid(alpha=0.3)
    return fig, {"t": t, "position": pos, "euler_yxz_deg": eul}


# ------------------------------------------------------------------- all four
# ------------------------------------------------------- design sensitivities
def fig_sensitivities(result: SwingResult, rows: int = 12) -> tuple[Figure, dict]:
    """A tornado figure of the design sensitivities (``result.sensitivities``): the
    carry change over each field's typical step, the fields that move carry most on
    top; (b) the clubhead speed's. A hatched bar marks a field whose step changes the
    optimum's active set (the linear prediction bends within it).

    Returns
    -------
    fig : Figure
    data : dict
        ``fields`` (labels, top first), ``carry`` (m per step), ``clubhead_speed``
        (m/s per step), ``active_set_change`` (bool per field).
    """
    from golfpin.sensitivity import ranked as ranked_sensitivities

    if not result.sensitivities:
        raise ResultError("the result has no design sensitivities (golfpin optimize "
                          "computes them unless --no-sensitivities)")
    ranked = ranked_sensitivities(result.sensitivities)[:rows]
    if not ranked:
        raise ResultError("none of the result's design sensitivities has a finite "
                          "change per step")
    labels = [f"{name} +{e['step_label']}" for name, e in ranked]
    carry = np.array([e["per_step"]["carry"] for _, e in ranked])
    speed = np.array([e["per_step"]["clubhead_speed"] for _, e in ranked])
    changes = [bool(e.get("active_set_change")) for _, e in ranked]
    fig, (ax_c, ax_s) = _figure(2, width=12.0, height=0.45 * len(ranked) + 1.6)
    y = np.arange(len(ranked))[::-1]
    for ax, values, title, unit in ((ax_c, carry, "(a) carry", "m"),
                                    (ax_s, speed, "(b) clubhead speed", "m/s")):
        bars = ax.barh(y, values, color=["C3" if v < 0 else "C0" for v in values])
        for bar, changed in zip(bars, changes, strict=True):
            if changed:
                bar.set_hatch("//")
        ax.axvline(0.0, color="0.3", lw=0.8)
        ax.set_yticks(y, labels if ax is ax_c else [""] * len(y), fontsize="small")
        ax.set_xlabel(f"change over the step ({unit})")
        ax.set_title(title)
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Design sensitivities of the optimum (hatched: the active set changes "
                 "within the step)", fontsize="small")
    return fig, {"fields": labels, "carry": carry, "clubhead_speed": speed,
                 "active_set_change": changes}


def all_figures(result: SwingResult, gm: GolferModel | None = None,
                skipped: dict | None = None) -> dict:
    """Every figure the result has data for: ``name -> (figure, data)``.

    A figure whose arrays are missing from the result or do not fit it is left out
    (a result of a failed solve may lack the flight); its name and the reason go
    into ``skipped`` (``name -> message``) when a dict is given, so that a caller
    can tell the user. A result with none of them raises ResultError.
    """
    gm = gm or load_model(text=result.urdf_text)
    makers = {"torques": lambda: fig_torques(result),
              "shaft": lambda: fig_shaft_deflection(result, gm),
              "flight": lambda: fig_ball_flight(result),
              "grip": lambda: fig_grip(result, gm),
              "sensitivities": lambda: fig_sensitivities(result)}
    out, errors = {}, {}
    for name, make in makers.items():
        try:
            out[name] = make()
        except ResultError as exc:
            errors[name] = str(exc)
    if not out:
        raise ResultError("no figure can be drawn: " + "; ".join(
            f"{NAMES[name]}: {why}" for name, why in errors.items()))
    if skipped is not None:
        skipped.update(errors)
    return out


def save_figures(result: SwingResult, out_dir: str | Path, gm: GolferModel | None = None,
                 formats: tuple = FORMATS, dpi: int = 150) -> list[Path]:
    """Write every figure as ``out_dir/fig*_*.{png,pdf}``; returns the paths written."""
    bad = [f for f in formats if f not in ("png", "pdf", "svg")]
    if bad:
        raise SpecError("figure format", bad[0], "png, pdf or svg")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise SpecError("--out", str(out), "a directory")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, (fig, _data) in all_figures(result, gm).items():
        for fmt in formats:
            path = out / f"{NAMES[name]}.{fmt}"
            fig.savefig(path, dpi=dpi)
            paths.append(path)
    return paths
