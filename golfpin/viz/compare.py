"""Several saved swings side by side: a table of headline metrics and a figure.

The paper's purpose is the comparison of its collocation optimum with the
single-activation swing of its Eq. 1 (its Fig. 2 overlays both); this module
puts any number of :class:`~golfpin.result.SwingResult` objects side by side.
Like :mod:`golfpin.viz.figures` it reads only results and their models, never the
solver; every function returns the exact numbers it shows.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from matplotlib.figure import Figure

from golfpin.model import GolferModel
from golfpin.result import ResultError, SwingResult
from golfpin.viz.figures import torque_joints

#: Headline metrics of the table: key -> (label, unit).
HEADLINE = {
    "carry": ("carry", "m"),
    "clubhead_speed": ("clubhead speed", "m/s"),
    "ball_speed": ("ball speed", "m/s"),
    "smash_factor": ("smash factor", ""),
    "downswing_time": ("downswing time", "s"),
    "launch_vertical": ("launch, vertical", "deg"),
    "launch_horizontal": ("launch, horizontal", "deg"),
    "backspin_rpm": ("backspin", "rpm"),
    "sidespin_rpm": ("sidespin", "rpm"),
    "attack_angle": ("attack angle", "deg"),
    "impact_height": ("ball height (bottom)", "m"),
    "impact_downrange": ("ball downrange", "m"),
    "apex": ("apex", "m"),
    "shaft.lead_mm.at_impact": ("shaft lead at impact", "mm"),
    "shaft.droop_mm.at_impact": ("shaft toe-down at impact", "mm"),
}


def metric(result: SwingResult, key: str):
    """The metric ``key`` of ``result``, a dotted path into nested metrics
    (``"shaft.lead_mm.at_impact"``), or None if the result has none."""
    node = result.metrics
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node

STYLES = ("-", "--", ":", "-.")
def _colour(joint: str, colours: dict) -> str:
    """One colour per joint name, the same in every result of a comparison."""
    return colours.setdefault(joint, f"C{len(colours) % 10}")


def method_of(result: SwingResult) -> str:
    """``"eq1"`` or ``"collocation"``, from the swing configuration it was solved with
    (``"?"`` if the result does not say)."""
    return str(result.specs.get("swing", {}).get("activation", "collocation")
               if "swing" in result.specs else "?")


def headline_table(results, labels, markdown: bool = False) -> tuple[list[tuple], str]:
    """The headline metrics of ``results`` in columns headed ``labels``.

    Returns
    -------
    rows : list of tuple
        ``(key, label, unit, values)`` with one value (float or None) per result.
    text : str
        The table as text; for two results a last column gives the second minus
        the first. With ``markdown`` a Markdown table, with a last row of the bounds
        each optimum rests on (``metrics.active_bounds``).
    """
    rows = []
    for key, (label, unit) in HEADLINE.items():
        values = [metric(r, key) for r in results]
        if all(v is None for v in values):
            continue
        rows.append((key, label, unit, [None if v is None else float(v) for v in values]))
    if markdown:
        return rows, _markdown(rows, results, labels)
    width = max(16, *(len(lab) for lab in labels))
    head = f"{'':26s}" + "".join(f"{lab:>{width + 1}s}" for lab in labels)
    two = len(results) == 2
    lines = [head + (f"{'difference':>{width + 1}s}" if two else "")]
    for _, label, unit, values in rows:
        name = label + (f" ({unit})" if unit else "")
        cells = "".join(f"{'':>{width + 1}s}" if v is None else f"{v:{width + 1}.4g}"
                        for v in values)
        if two and None not in values:
            cells += f"{values[1] - values[0]:+{width + 1}.4g}"
        lines.append(f"{name:26s}{cells}")
    lines.append(f"{'method':26s}" + "".join(f"{method_of(r):>{width + 1}s}" for r in results))
    lines.append(f"{'solver status':26s}" + "".join(
        f"{str(r.solver.get('status', '?'))[:width]:>{width + 1}s}" for r in results))
    return rows, "\n".join(lines)


def _cell(text) -> str:
    """``text`` as one Markdown table cell: a pipe would split it, a backslash escape
    the pipe's escape, a line break end the row."""
    text = " ".join(str(text).split())  # line breaks (and runs of blanks) as one space
    return text.replace("\\", "\\\\").replace("|", "\\|")


def _markdown(rows, results, labels) -> str:
    lines = ["| | " + " | ".join(map(_cell, labels)) + " |",
             "|---" * (len(labels) + 1) + "|"]
    for _, label, unit, values in rows:
        cells = ["" if v is None else f"{v:.4g}" for v in values]
        lines.append(f"| {_cell(label)}{f' ({unit})' if unit else ''} | "
                     + " | ".join(cells) + " |")
    lines.append("| on its bounds | " + " | ".join(
        _cell("; ".join(r.metrics.get("active_bounds", []))) for r in results) + " |")
    lines.append("| solver status | " + " | ".join(
        _cell(r.solver.get("status", "?")) for r in results) + " |")
    return "\n".join(lines)


def clubhead_speed(gm: GolferModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Speed (m/s) of the clubhead's centre of mass at each sample of ``q``, ``v``
    (numeric Pinocchio, world frame): the velocity the impact model uses, so its last
    value is the result's ``clubhead_speed`` metric."""
    model, data = gm.model, gm.model.createData()
    fid = gm.frame_id("head_com")
    out = np.empty(len(q))
    for i, (qi, vi) in enumerate(zip(np.atleast_2d(q), np.atleast_2d(v), strict=True)):
        pin.forwardKinematics(model, data, qi, vi)
        out[i] = np.linalg.norm(pin.getFrameVelocity(model, data, fid,
                                                     pin.LOCAL_WORLD_ALIGNED).linear)
    return out


def fig_compare(results, labels, models) -> tuple[Figure, dict]:
    """(a) activation torques, (b) Hill-scaled torques, per joint, and (c) clubhead
    speed, every result on the same axes (the paper's Fig. 2 overlays both methods).

    Joints by colour, results by line style; lines are labelled ``"<label> <joint>"``
    and, in (c), ``"<label>"``.

    Returns
    -------
    fig : Figure
    data : dict
        ``{label: {"t", "tau_pre", "tau_net", "speed"}}`` (s, N m, m/s): the arrays
        plotted.
    """
    if len(labels) != len(results) or len(models) != len(results):
        raise ValueError("one label and one model per result")
    fig = Figure(figsize=(15.0, 4.6), layout="constrained")
    axes = fig.subplots(1, 3)
    data, colours = {}, {}
    for k, (res, label, gm) in enumerate(zip(results, labels, models, strict=True)):
        for name in ("t", "q", "v", "tau_pre", "tau_net"):
            if name not in res.arrays:
                raise ResultError(f"result '{label}' has no array '{name}'")
        t = np.asarray(res.t, float)
        pre, net = np.asarray(res.tau_pre, float), np.asarray(res.tau_net, float)
        joints, _ = torque_joints(res)
        speed = clubhead_speed(gm, res.q, res.v)
        style = STYLES[k % len(STYLES)]
        for ax, arr in ((axes[0], pre), (axes[1], net)):
            for j, joint in enumerate(joints):
                ax.plot(t, arr[:, j], style, color=_colour(joint, colours),
                        label=f"{label} {joint}")
        axes[2].plot(t, speed, style, color="k", label=label)
        data[label] = {"t": t, "tau_pre": pre, "tau_net": net, "speed": speed}
    titles = ("(a) activation torque $T_{pre}$ (N m)", "(b) Hill-scaled torque (N m)",
              "(c) clubhead speed (m/s)")
    for ax, title in zip(axes, titles, strict=True):
        ax.set_title(title)
        ax.set_xlabel("time from start of downswing (s)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize="x-small")
    return fig, data
