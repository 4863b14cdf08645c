"""The paper's figures: the plotted series are the result's numbers, signs are physical."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from golfpin.cli import main
from golfpin.result import SwingResult
from golfpin.viz import figures
from golfpin.viz.figures import line_by_label


def test_fig2_plots_the_torque_arrays(result):
    fig, data = figures.fig_torques(result)
    ax_pre, ax_net = fig.axes
    for ax, key in ((ax_pre, "tau_pre"), (ax_net, "tau_net")):
        assert "(N m)" in ax.get_ylabel() and "(s)" in ax.get_xlabel()
        for j, joint in enumerate(result.actuated):
            line = line_by_label(ax, joint)
            assert np.array_equal(line.get_xdata(), result.t)
            assert np.array_equal(line.get_ydata(), result.arrays[key][:, j])
    assert np.array_equal(data["tau_net"], result.tau_net)


def test_fig2_draws_the_passive_end_range_moments_in_their_joints_colour(result, gm):
    """Panel (b) draws each nonzero column of ``tau_passive`` dashed in its joint's
    colour (the demo swing's wrist travels past its URDF limits, so its moment there
    exceeds the end range's value at a limit); a result saved without the array
    draws what it always did."""
    passive = np.asarray(result.tau_passive)
    wrist = result.golfer_joints.index("wrist")
    assert np.abs(passive[:, wrist]).max() > gm.end_range["wrist"].moment
    fig, data = figures.fig_torques(result)
    ax_pre, ax_net = fig.axes
    drawn = [j for j, joint in enumerate(result.golfer_joints) if np.any(passive[:, j] != 0.0)]
    assert wrist in drawn
    for j in drawn:
        joint = result.golfer_joints[j]
        line = line_by_label(ax_net, f"{joint} passive end range")
        assert line.get_linestyle() == "--"
        assert line.get_color() == line_by_label(ax_net, joint).get_color()
        assert np.array_equal(line.get_ydata(), passive[:, j])
    labels = [ln.get_label() for ln in ax_net.get_lines()] + \
        [ln.get_label() for ln in ax_pre.get_lines()]
    assert sum("passive" in lab for lab in labels) == len(drawn)
    old = SwingResult(**{**result.__dict__,
                         "arrays": {k: v for k, v in result.arrays.items()
                                    if k != "tau_passive"}})
    fig_old, data_old = figures.fig_torques(old)
    assert data_old["tau_passive"] is None
    assert not any("passive" in ln.get_label() for ax in fig_old.axes for ln in ax.get_lines())


def _head_in_grip(gm, q):
    """Head CoM in the grip frame, written out with rotations (independent path)."""
    d = gm.model.createData()
    pin.framesForwardKinematics(gm.model, d, q)
    g, f = d.oMf[gm.frame_id("grip")], d.oMf[gm.frame_id("head_com")]
    return g.rotation.T @ (f.translation - g.translation)


def test_fig3_plots_the_deflection_of_the_result(result, gm):
    fig, data = figures.fig_shaft_deflection(result, gm)
    (ax,) = fig.axes
    assert "(cm)" in ax.get_ylabel() and "toe-down (+)" in ax.get_ylabel()
    assert np.array_equal(line_by_label(ax, "lead/lag").get_ydata(), data["lead_cm"])
    assert np.array_equal(line_by_label(ax, "toe-down/up").get_ydata(), data["toe_down_cm"])
    assert np.array_equal(line_by_label(ax, "lead/lag").get_xdata(), result.t)
    for i in (0, len(result.t) // 2, len(result.t) - 1):
        q = result.q[i]
        straight = q.copy()
        straight[gm.shaft_v_idx] = 0.0
        expect = 100 * (_head_in_grip(gm, q) - _head_in_grip(gm, straight))
        assert data["lead_cm"][i] == pytest.approx(expect[0], abs=1e-9)
        assert data["toe_down_cm"][i] == pytest.approx(-expect[1], abs=1e-9)
    assert np.all(data["displacement_m"][0] == 0.0)  # the demo starts with a straight shaft
    assert np.abs(data["lead_cm"]).max() > 0.5  # and the shaft does bend


@pytest.mark.parametrize("joint, axis, component, sign", [("shaft0_leadlag", (0, 1, 0), 0, 1),
                                                          ("shaft0_droop", (-1, 0, 0), 1, -1)])
def test_fig3_signs_a_positive_leadlag_bend_leads_a_positive_droop_bend_is_toe_up(
        gm, joint, axis, component, sign):
    """A small positive bend of the first shaft joint moves the head by theta (e x r):
    the lead/lag joint toward lead, the droop joint along the grip's +y, toward the
    toe side and up at address (toe-up)."""
    theta = 1e-5
    q0 = gm.q_from_angles(np.deg2rad([0.0, 0.0, 90.0, 30.0]))
    q1 = q0.copy()
    jid = gm.model.getJointId(joint)
    q1[gm.model.joints[jid].idx_q] = theta
    d = gm.head_deflection(np.vstack([q0, q1]))
    assert np.all(d[0] == 0.0)
    data = gm.model.createData()
    pin.framesForwardKinematics(gm.model, data, q0)
    grip = data.oMf[gm.frame_id("grip")]
    r = grip.actInv(data.oMf[gm.frame_id("head_com")]).translation \
        - grip.actInv(data.oMi[jid]).translation  # joint -> head, grip frame
    expect = theta * np.cross(axis, r) * np.array([1.0, -1.0, 1.0])  # toe-down is -y
    assert d[1] == pytest.approx(expect, rel=1e-3, abs=1e-12)
    assert sign * d[1][component] > 0
    assert abs(d[1][1 - component]) < 1e-3 * abs(d[1][component])


def test_fig4_plots_the_flight(result):
    fig, data = figures.fig_ball_flight(result)
    ax_side, ax_top = fig.axes
    p = result.ball_pos
    side, top = line_by_label(ax_side, "flight"), line_by_label(ax_top, "flight")
    assert np.array_equal(side.get_xdata(), p[:, 0]) and np.array_equal(side.get_ydata(), p[:, 2])
    assert np.array_equal(top.get_xdata(), p[:, 0])
    assert np.array_equal(top.get_ydata(), -(p[:, 1] - p[0, 1]))
    assert data["carry"] == pytest.approx(result.metrics["carry"], rel=1e-12)
    assert data["carry"] > 50 and data["apex"] == pytest.approx(p[:, 2].max())
    assert "(m)" in ax_side.get_xlabel() and "(m)" in ax_side.get_ylabel()


def _ryxz(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    ry = np.array([[ca, 0, sa], [0, 1, 0], [-sa, 0, ca]])
    rx = np.array([[1, 0, 0], [0, cb, -sb], [0, sb, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return ry @ rx @ rz


def test_fig5_grip_position_and_documented_euler_convention(result, gm):
    fig, data = figures.fig_grip(result, gm)
    ax_pos, ax_rot = fig.axes
    d = gm.model.createData()
    for i in (0, 40, len(result.t) - 1):
        pin.framesForwardKinematics(gm.model, d, result.q[i])
        M = d.oMf[gm.frame_id("grip")]
        x, y, z = M.translation
        assert data["position"][i] == pytest.approx([x, z, -y], abs=1e-12)  # paper X, Y, Z
        a, b, c = np.radians(data["euler_yxz_deg"][i])
        paper = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]) @ M.rotation
        assert _ryxz(a, b, c) == pytest.approx(paper, abs=1e-9)
    for k, label in enumerate(("X (downrange)", "Y (vertical)", "Z (-y)")):
        assert np.array_equal(line_by_label(ax_pos, label).get_ydata(), data["position"][:, k])
    for k, label in enumerate(("about Y", "about X'", "about Z''")):
        assert np.array_equal(line_by_label(ax_rot, label).get_ydata(),
                              data["euler_yxz_deg"][:, k])
    assert np.abs(np.diff(data["euler_yxz_deg"], axis=0)).max() < 30  # unwrapped, no jumps
    assert "(deg)" in ax_rot.get_ylabel() and "(m)" in ax_pos.get_ylabel()


def test_plot_command_writes_png_and_pdf(result_dir, tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["plot", str(result_dir), "--out", str(out)]) == 0
    for stem in figures.PAPER_NAMES.values():
        png, pdf = out / f"{stem}.png", out / f"{stem}.pdf"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert pdf.read_bytes()[:5] == b"%PDF-"
        from PIL import Image

        with Image.open(png) as im:
            pixels = np.asarray(im.convert("L"), dtype=float)
        assert pixels.std() > 5  # drawn, not blank
    assert "fig4_ball_flight" in capsys.readouterr().out


def test_plot_without_flight_draws_the_rest(result, gm, tmp_path):
    arrays = {k: v for k, v in result.arrays.items() if not k.startswith("ball_")}
    partial = SwingResult(arrays=arrays, urdf_text=result.urdf_text, actuated=result.actuated,
                          golfer_joints=result.golfer_joints)
    paths = figures.save_figures(partial, tmp_path, gm=gm, formats=("png",))
    assert sorted(p.stem for p in paths) == sorted(
        v for k, v in figures.PAPER_NAMES.items() if k != "flight")


def test_plot_command_names_each_figure_it_leaves_out(result, tmp_path, capsys):
    """A saved result without the flight arrays and with a misshapen ``tau_net``:
    ``golfpin plot`` writes the two figures it can, exits 0 and says on stderr, one
    line each, which figures it left out and which array stopped them."""
    arrays = {k: v for k, v in result.arrays.items() if not k.startswith("ball_")}
    arrays["tau_net"] = arrays["tau_net"][:, :3]
    partial = SwingResult(**{**result.__dict__, "arrays": arrays})
    saved = partial.save(tmp_path / "partial")
    out = tmp_path / "figs"
    assert main(["plot", str(saved), "--out", str(out), "--format", "png"]) == 0
    captured = capsys.readouterr()
    assert sorted(p.stem for p in out.iterdir()) == sorted(
        [figures.NAMES["shaft"], figures.NAMES["grip"]])
    lines = captured.err.strip().splitlines()
    assert not partial.sensitivities  # so fig6 is left out too, with its own line
    assert len(lines) == 3, captured.err
    assert figures.NAMES["torques"] in lines[0] and "'tau_net'" in lines[0]
    assert figures.NAMES["flight"] in lines[1] and "'ball_" in lines[1]
    assert figures.NAMES["sensitivities"] in lines[2] and "no design sensitivities" in lines[2]
    skipped = {}
    figures.all_figures(partial, skipped=skipped)
    assert sorted(skipped) == ["flight", "sensitivities", "torques"]


def _entry(carry):
    per_step = {"carry": carry, "clubhead_speed": 0.1, "ball_speed": 0.2,
                "launch_vertical": 0.0, "backspin_rpm": 1.0, "downswing_time": 0.0}
    return {"per_step": per_step, "step_label": "1 deg"}


def test_fig6_draws_the_usable_sensitivities_and_leaves_out_null_or_garbled_ones(result):
    """A saved record writes a non-finite number as null; an edited one may hold
    anything. The tornado draws the finite entries, largest carry change on top,
    and a record with none is a figure left out (ResultError), not a crash."""
    sens = {"club.loft": _entry(-0.5), "club.length": _entry(2.0),
            "club.lie": _entry(None), "club.head_mass": "steep",
            "golfer.height": {"per_step": None}}
    fig, data = figures.fig_sensitivities(SwingResult(**{**result.__dict__,
                                                         "sensitivities": sens}))
    assert data["fields"] == ["club.length +1 deg", "club.loft +1 deg"]
    assert list(data["carry"]) == [2.0, -0.5]
    from golfpin.sensitivity import table
    text = table(sens).splitlines()
    assert len(text) == 3 and text[1].startswith("club.length") and text[2].startswith("club.loft")
    for bad in ({"club.lie": _entry(None)}, {"club.loft": "steep"}):
        with pytest.raises(figures.ResultError, match="finite change per step"):
            figures.fig_sensitivities(SwingResult(**{**result.__dict__, "sensitivities": bad}))
        assert table(bad) == ""


def test_plot_checks_every_file_before_writing_one(result_dir, tmp_path, capsys):
    """A directory in the way of the third figure: refused in one line naming it,
    and the first two figures are not written either."""
    out = tmp_path / "figs"
    (out / f"{figures.NAMES['flight']}.png").mkdir(parents=True)
    assert main(["plot", str(result_dir), "--out", str(out), "--format", "png"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{figures.NAMES['flight']}.png" in err
    assert "it is a directory" in err
    assert sorted(p.name for p in out.iterdir()) == [f"{figures.NAMES['flight']}.png"]


def test_plot_errors_exit_2(result_dir, tmp_path, capsys):
    assert main(["plot", str(tmp_path / "nothing"), "--out", str(tmp_path / "f")]) == 2
    assert "missing" in capsys.readouterr().err
    other = tmp_path / "other.urdf"
    other.write_text(SwingResult.load(result_dir).urdf_text + "\n<!-- edited -->\n")
    assert main(["plot", str(result_dir), "--out", str(tmp_path / "f"),
                 "--urdf", str(other)]) == 2
    assert "another URDF" in capsys.readouterr().err
