"""The URDF: reproducible, readable by a second library, self-contained, and with the
joint conventions that golfpin.model documents."""

import math

import numpy as np
import pinocchio as pin
import pytest

from golfpin.anthropometry import GolferSpec
from golfpin.cli import main
from golfpin.club import ClubSpec
from golfpin.errors import SpecError
from golfpin.model import DEFAULT_URDF, load_model
from golfpin.urdf import build_urdf, specs_from_urdf


def test_default_urdf_regenerates_byte_for_byte():
    assert build_urdf(GolferSpec(), ClubSpec()) == DEFAULT_URDF.read_text()


def test_second_urdf_library_agrees_on_masses_and_joints(tmp_path):
    yourdfpy = pytest.importorskip("yourdfpy")
    gm = load_model()
    robot = yourdfpy.URDF.load(str(DEFAULT_URDF), build_scene_graph=False, load_meshes=False)
    movable = [j for j in robot.robot.joints if j.type in ("revolute", "continuous", "prismatic")]
    assert len(movable) == gm.model.njoints - 1 == gm.model.nv
    total = sum(link.inertial.mass for link in robot.robot.links if link.inertial is not None)
    assert total == pytest.approx(sum(i.mass for i in gm.model.inertias), rel=1e-12)
    k = {j.name: float(j.dynamics.damping) for j in movable if j.dynamics is not None}
    for name in gm.shaft_joints:
        jid = gm.model.getJointId(name)
        assert k[name] == pytest.approx(gm.damping[gm.model.joints[jid].idx_v], rel=1e-12)


def test_spring_and_damping_are_read_from_the_urdf_itself():
    """Editing the URDF text alone changes the model."""
    club = ClubSpec()
    text = build_urdf(club=club)
    gm = load_model(text=text)
    np.testing.assert_allclose(gm.stiffness[gm.shaft_v_idx], np.repeat(club.joint_stiffness(), 2),
                               rtol=1e-11)
    np.testing.assert_allclose(gm.damping[gm.shaft_v_idx], np.repeat(club.joint_damping(), 2),
                               rtol=1e-11)
    assert np.all(gm.stiffness[gm.golfer_v_idx] == 0)
    k0 = gm.stiffness[gm.shaft_v_idx[0]]
    edited = text.replace(f'stiffness="{k0:.12g}"', f'stiffness="{2 * k0:.12g}"', 1)
    assert load_model(text=edited).stiffness[gm.shaft_v_idx[0]] == pytest.approx(2 * k0)


def test_specs_round_trip_through_the_urdf():
    g, c = GolferSpec(height=1.83, mass=81.0, sex="female"), ClubSpec(segments=3, loft=12.0)
    assert specs_from_urdf(build_urdf(g, c)) == (g, c)


def _pose(gm, angles_deg):
    m, d = gm.model, gm.model.createData()
    pin.framesForwardKinematics(m, d, gm.q_from_angles(np.radians(angles_deg)))
    return d.oMf[gm.frame_id("face_centre")], d.oMf[gm.frame_id("grip")]


def test_address_posture_soles_a_square_club():
    gm = load_model()
    face, grip = _pose(gm, (0, 0, 90, GolferSpec().address_wrist))
    m, d = gm.model, gm.model.createData()
    pin.framesForwardKinematics(m, d, gm.q_from_angles(np.radians([0, 0, 90, 30])))
    sole = d.oMf[gm.frame_id("sole")].translation
    assert sole[2] == pytest.approx(0.0, abs=1e-9)  # hip placed to sole the club
    # the sole lies a face height below the face centre, on the head
    assert np.linalg.norm(face.translation - sole) == pytest.approx(ClubSpec().face_height,
                                                                    abs=1e-12)
    assert -2.0 < face.translation[1] < -0.8  # inside the ball window, in front of the golfer
    normal = face.rotation[:, 0]
    shaft = grip.rotation[:, 2]
    # the head's geometry: the face normal leans back from the shaft's perpendicular by
    # the loft, within the plane of the lie: cos(angle to the shaft) = -sin(loft) sin(lie)
    club = ClubSpec()
    assert normal @ shaft == pytest.approx(
        -math.sin(math.radians(club.loft)) * math.sin(math.radians(club.lie)), abs=1e-12)
    # and at address it faces the target: the address wrist (30 deg, est.) leaves the
    # shaft 45 deg up against the 58 deg lie, so it is 2 deg closed, not exactly square
    assert abs(math.degrees(math.atan2(-normal[1], normal[0]))) < 3.0
    assert normal[2] > 0  # lofted upward


def test_paper_start_is_a_late_backswing():
    """(0, -70, 0, -35) deg: lead arm back and up in the plane, club cocked up and behind."""
    gm = load_model()
    face, grip = _pose(gm, (0, -70, 0, -35))
    shaft = grip.rotation[:, 2]
    assert grip.translation[0] < 0  # hands behind the stance, away from the target
    assert face.translation[2] > grip.translation[2] + 0.5  # club up
    assert shaft[2] > 0.8 and shaft[0] < 0  # shaft pointing up, behind the hands
    # the club is perpendicular to the forearm (club-forearm angle 0 in the paper)
    m, d = gm.model, gm.model.createData()
    q = gm.q_from_angles(np.radians([0, -70, 0, -35]))
    pin.framesForwardKinematics(m, d, q)
    arm = d.oMf[m.getFrameId("lower_arm")].rotation[:, 2]
    assert abs(arm @ shaft) < 1e-12


def test_positive_torso_opens_toward_the_target():
    gm = load_model()
    a, _ = _pose(gm, (0, 0, 90, 30))
    b, _ = _pose(gm, (20, 0, 90, 30))
    assert b.translation[0] > a.translation[0]


def test_a_renamed_joint_is_the_same_joint():
    """golfpin knows a golfer joint by its tags, not its name: the wrist renamed keeps
    its generator, end range and start, and the mass matrix is unchanged."""
    text = DEFAULT_URDF.read_text().replace('name="wrist"', 'name="hinge"')
    gm, ref = load_model(text=text), load_model()
    assert gm.golfer_joints == ("torso", "shoulder", "forearm", "hinge")
    assert gm.actuated == gm.golfer_joints and gm.generators["hinge"] == ref.generators["wrist"]
    assert gm.end_range["hinge"] == ref.end_range["wrist"]
    assert gm.starts["hinge"] == ref.starts["wrist"]
    q = ref.q_from_angles(np.radians([-40, 10, 30, -20]), shaft=[0.01, -0.02])
    np.testing.assert_array_equal(pin.crba(gm.model, gm.model.createData(), q),
                                  pin.crba(ref.model, ref.model.createData(), q))


def test_cli_model_writes_a_loadable_urdf(tmp_path, capsys):
    out = tmp_path / "my.urdf"
    assert main(["model", "--height", "1.80", "--mass", "80", "--sex", "female",
                 "--segments", "4", "--out", str(out)]) == 0
    gm = load_model(out)
    assert gm.model.nq == 4 + 2 * 4
    g, c = specs_from_urdf(out.read_text())
    assert (g.height, g.mass, g.sex, c.segments) == (1.80, 80.0, "female", 4)


def test_cli_model_from_toml(tmp_path):
    cfg = tmp_path / "golfer.toml"
    cfg.write_text('[golfer]\nheight = 1.65\nsex = "female"\n[club]\nsegments = 2\nloft = 11.0\n')
    out = tmp_path / "g.urdf"
    assert main(["model", "--config", str(cfg), "--mass", "58", "--out", str(out)]) == 0
    g, c = specs_from_urdf(out.read_text())
    assert (g.height, g.mass, g.sex, c.segments, c.loft) == (1.65, 58.0, "female", 2, 11.0)


@pytest.mark.parametrize("args,word", [
    (["--mass", "-5"], "golfer.mass"), (["--mass", "0"], "golfer.mass"),
    (["--height", "0"], "golfer.height"), (["--sex", "x"], "golfer.sex"),
    (["--segments", "0"], "club.segments"),
])
def test_cli_model_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, word):
    out = tmp_path / "bad.urdf"
    assert main(["model", *args, "--out", str(out)]) == 2
    assert word in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


def _cited_limits(kind: str) -> dict:
    import csv
    from importlib.resources import files

    text = files("golfpin").joinpath("data/range_of_motion.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    out: dict = {}
    for row in rows:
        if row["kind"] == kind and row["bound"] in ("lower", "upper"):
            out.setdefault(row["joint"], {})[row["bound"]] = float(row["model_deg"])
    return {j: (b["lower"], b["upper"]) for j, b in out.items()}


def test_urdf_joint_limits_are_the_cited_ranges_of_motion():
    """The default URDF's golfer joint limits are the digitised, cited values (the
    'default' rows of golfpin/data/range_of_motion.csv), and the 'anatomical' set is
    the recommended rows."""
    from golfpin.anthropometry import RANGES_OF_MOTION

    gm = load_model()
    m = gm.model
    cited = _cited_limits("default")
    assert set(cited) == set(gm.golfer_joints)
    for k, name in enumerate(gm.golfer_joints):
        i = gm.golfer_v_idx[k]
        got = np.degrees([m.lowerPositionLimit[i], m.upperPositionLimit[i]])
        np.testing.assert_allclose(got, cited[name], atol=1e-9, err_msg=name)
    assert _cited_limits("recommended") == RANGES_OF_MOTION["anatomical"]
    assert cited == RANGES_OF_MOTION["literature"]
    assert _cited_limits("paper") == RANGES_OF_MOTION["paper"]


def test_range_of_motion_edits_reach_the_urdf_and_bad_ones_are_refused():
    g = GolferSpec(range_of_motion={"wrist": (-40.0, 30.0)})
    m = load_model(text=build_urdf(g, ClubSpec())).model
    i = m.joints[m.getJointId("wrist")].idx_v
    np.testing.assert_allclose(np.degrees([m.lowerPositionLimit[i], m.upperPositionLimit[i]]),
                               [-40.0, 30.0], atol=1e-9)
    assert GolferSpec.from_dict(g.to_dict()) == g
    for bad, field in (({"elbow": (0, 1)}, "golfer.range_of_motion.elbow"),
                       ({"wrist": (30, -40)}, "golfer.range_of_motion.wrist"),
                       ("generous", "golfer.range_of_motion")):
        with pytest.raises(SpecError, match=rf"^{field}"):
            GolferSpec(range_of_motion=bad)


def test_torque_generators_reach_the_urdf_and_bad_ones_are_refused():
    """A named set or a table of generators is written as <golfpin:torque_generator>
    and read back by the model; the measured set is the cited isometric torques of
    both arms (forearm 16.2 + 13.1 N m, wrist 2 x 9.5 N m) at Table 2's T_m / RTD."""
    from golfpin.anthropometry import TORQUE_GENERATORS

    measured = TORQUE_GENERATORS["measured"]
    assert measured["forearm"][0] == pytest.approx(16.2 + 13.1)
    assert measured["wrist"][0] == pytest.approx(2 * 9.5)
    for j in ("forearm", "wrist"):
        paper = TORQUE_GENERATORS["paper"][j]
        assert measured[j][0] / measured[j][3] == pytest.approx(paper[0] / paper[3], rel=1e-3)
    g = GolferSpec(torque_generators={"wrist": {"max_torque": 25.0, "rtd": 500.0}})
    gm = load_model(text=build_urdf(g, ClubSpec()))
    assert gm.generators["wrist"].max_torque == 25.0 and gm.generators["wrist"].rtd == 500.0
    assert gm.generators["wrist"].max_velocity == 60.0  # the paper's where not given
    assert gm.generators["torso"].max_torque == 200.0
    m = gm.model
    assert m.effortLimit[m.joints[m.getJointId("wrist")].idx_v] == 25.0
    assert GolferSpec.from_dict(g.to_dict()) == g
    gm = load_model(text=build_urdf(GolferSpec(torque_generators="measured"), ClubSpec()))
    assert gm.generators["forearm"].max_torque == pytest.approx(29.3)
    for bad, field in (({"elbow": {"max_torque": 1}}, "golfer.torque_generators.elbow"),
                       ({"wrist": {"max_torque": -1}}, "golfer.torque_generators.wrist.max_torque"),
                       ({"wrist": {"strength": 1}}, "golfer.torque_generators.wrist.strength"),
                       ("strong", "golfer.torque_generators")):
        with pytest.raises(SpecError, match=rf"^{field}"):
            GolferSpec(torque_generators=bad)


def test_range_of_motion_table_passes_the_config_type_check():
    """A [golfer.range_of_motion] table in a TOML file reaches GolferSpec (the type
    check of config tables lets a field that also takes a table through)."""
    from golfpin.commands._common import check_types

    data = {"range_of_motion": {"wrist": [-40.0, 30.0]}}
    check_types("golfer", data, GolferSpec)
    assert GolferSpec.from_dict(data).joint_limits()["wrist"] == (-40.0, 30.0)
    with pytest.raises(SpecError, match=r"^golfer\.height"):
        check_types("golfer", {"height": {"a": 1}}, GolferSpec)


def test_end_range_moments_are_the_cited_values_and_edits_are_seen():
    """The default URDF holds the wrist's passive end-range moment of END_RANGE
    (Delp et al. 1996; Crisco et al. 2011), and no other joint has one; a user's edit
    of it reaches the model and is named by stale_spec, and removing it leaves the
    wrist with hard limits."""
    from golfpin.model import DEFAULT_URDF, load_model
    from golfpin.urdf import END_RANGE

    gm = load_model()
    assert set(gm.end_range) == {"wrist"} == set(END_RANGE)
    assert gm.end_range["wrist"].moment == 0.9
    assert gm.end_range["wrist"].width == pytest.approx(math.radians(8.0), rel=1e-11)
    assert gm.stale_spec() == []
    text = DEFAULT_URDF.read_text()
    edited = load_model(text=text.replace('<golfpin:end_range moment="0.9"',
                                          '<golfpin:end_range moment="2.5"'))
    assert edited.end_range["wrist"].moment == 2.5
    assert edited.stale_spec() == ["joint 'wrist' end-range moment"]
    line = next(ln for ln in text.splitlines() if "golfpin:end_range" in ln)
    hard = load_model(text=text.replace(line + "\n", ""))
    assert hard.end_range == {} and hard.stale_spec() == ["joint 'wrist' end-range moment"]


def test_end_range_values_are_the_digitised_ones():
    """END_RANGE is the 'default' rows of golfpin/data/passive_end_range.csv, and those
    follow from its 'datum' rows by the arithmetic the CSV states: the moment is
    Delp's full-deviation moment, the width the geometric mean of 2 N m over
    Crisco's two end-range stiffnesses (rounded to a degree)."""
    import csv
    from importlib.resources import files

    from golfpin.urdf import END_RANGE

    text = files("golfpin").joinpath("data/passive_end_range.csv").read_text()
    rows = list(csv.DictReader(ln for ln in text.splitlines() if not ln.startswith("#")))
    data = {(r["kind"], r["quantity"]): float(r["value"]) for r in rows}
    moment = data[("default", "moment at the limit")]
    width = data[("default", "e-fold width")]
    assert END_RANGE == {"wrist": (moment, width)}
    assert moment == data[("datum", "passive moment at full ulnar deviation")]
    stiff = [data[("datum", q)] for q in ("end-range stiffness at 2 N m (stiffest direction)",
                                          "end-range stiffness at 2 N m (softest direction)")]
    widths = [2.0 / k for k in stiff]
    assert widths == pytest.approx([data[("derived", "e-fold width at the stiffest direction")],
                                    data[("derived", "e-fold width at the softest direction")]],
                                   abs=0.05)
    assert round(math.sqrt(widths[0] * widths[1])) == width


@pytest.mark.parametrize("old, new, named", [
    ('<axis xyz="0 0 1"/>', '<axis xyz="0 0.3 1"/>', "joint 'torso' type or axis"),
    # a joint about a general axis already (the forearm's -z is not +x, +y or +z)
    ('<axis xyz="0 0 -1"/>', '<axis xyz="0 0.3 -1"/>', "joint 'forearm' type or axis"),
    ('<origin xyz="0.0423 0.0029 0.001" rpy="0 0 0"/>',
     '<origin xyz="0.0423 0.0029 0.001" rpy="0 0 0.2"/>', "frame 'face_centre' placement"),
    ('<origin xyz="0.037193715025 0.0029 0.0305622369545" rpy="0 0 0"/>',
     '<origin xyz="0.087193715025 0.0029 0.0305622369545" rpy="0 0 0"/>',
     "frame 'sole' placement"),
])
def test_stale_spec_sees_a_tilted_axis_and_a_moved_or_turned_frame(old, new, named):
    """A joint axis tilted off its spec's, or a fixed frame moved or turned (the face
    frame's yaw is the loft a launch reads), is a URDF its spec no longer builds; each
    edit is named alone."""
    from golfpin.model import DEFAULT_URDF, load_model

    text = DEFAULT_URDF.read_text()
    assert text.count(old) >= 1
    edited = text.replace(old, new, 1)
    assert load_model(text=edited).stale_spec() == [named]
