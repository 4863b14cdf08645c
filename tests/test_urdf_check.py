"""Bad URDF values are refused before any solve, naming the link, joint or tag;
nothing is written. Each edit is one a user could make to models/golfer.urdf."""

import re

import pytest

from golfpin.cli import main
from golfpin.errors import SpecError
from golfpin.model import DEFAULT_URDF, load_model

BASE = DEFAULT_URDF.read_text()
HEAD_INERTIA = ('ixx="0.0002843" ixy="7.33e-05" ixz="-5.302e-05" iyy="0.0005679" '
                'iyz="5e-08" izz="0.0004085"')


def _edit(old: str, new: str) -> str:
    assert old in BASE
    return BASE.replace(old, new, 1)


CASES = {
    # the parser drops a NaN mass: the head would be solved massless
    "nan mass": (_edit('<mass value="0.204"/>', '<mass value="nan"/>'),
                 "urdf link 'head_com' <mass> value"),
    "negative head mass": (_edit('<mass value="0.204"/>', '<mass value="-0.204"/>'),
                           "urdf link 'head_com' <mass> value = -0.204"),
    "zero head mass": (_edit('<mass value="0.204"/>', '<mass value="0"/>'),
                       "urdf link 'head_com' <mass> value = 0.0"),
    "zero inertia": (_edit(HEAD_INERTIA, 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'),
                     "urdf link 'head_com' <inertia>.*positive-definite"),
    "triangle inequality": (_edit(HEAD_INERTIA, 'ixx="1e-4" iyy="1e-4" izz="1e-3"'),
                            "urdf link 'head_com' <inertia>.*triangle inequality"),
    "negative damping": (_edit('damping="0.323676873634"', 'damping="-0.3"'),
                         "urdf joint 'shaft0_leadlag' <dynamics> damping = -0.3"),
    "negative stiffness": (_edit('stiffness="53.9461456056"', 'stiffness="-54"'),
                           "urdf joint 'shaft0_leadlag' <golfpin:spring> stiffness"),
    "prismatic wrist": (_edit('<joint name="wrist" type="revolute">',
                              '<joint name="wrist" type="prismatic">'),
                        "urdf joint 'wrist' type = 'prismatic'"),
    "nan origin": (_edit('<origin xyz="0 0 0.281538196439" rpy="0 0 0"/>',
                         '<origin xyz="0 nan 0.281538196439" rpy="0 0 0"/>'),
                   "urdf joint 'forearm' <origin xyz>"),
    "infinite limit": (_edit('upper="0.628318530718"', 'upper="inf"'),
                       "urdf joint 'wrist' <limit> upper"),
    "zero axis": (_edit('<axis xyz="0 0 -1"/>', '<axis xyz="0 0 0"/>'),
                  "urdf joint 'forearm' <axis xyz>"),
    "missing mesh": (_edit('<geometry><sphere radius="0.045"/></geometry>',
                           '<geometry><mesh filename="meshes/hand.stl"/></geometry>'),
                     "urdf link 'hand' <visual> <mesh filename> = 'meshes/hand.stl'"),
    "generator on a fixed joint": (
        _edit('rpy="-0.959931088597 0 1.57079632679"/>\n  </joint>',
              'rpy="-0.959931088597 0 1.57079632679"/>\n    <golfpin:torque_generator '
              'max_torque="9" max_velocity="60" gamma="3" rtd="1800"/>\n  </joint>'),
        "urdf joint 'grip_fixed' <golfpin:torque_generator> = 'on a fixed joint'"),
    "no actuated joint": (re.sub(r'\s*<golfpin:torque_generator[^>]*/>', '', BASE),
                          "urdf golfer joints = 'torso, shoulder, forearm, wrist'.*at least "
                          "one joint with a <golfpin:torque_generator>"),
    "start outside the limits": (_edit('<golfpin:start angle="-35"', '<golfpin:start angle="-80"'),
                                 "urdf joint 'wrist' <golfpin:start> angle = -80.0.*within the "
                                 "joint's limits \\[-35, 36\\] deg"),
    "start rate outside the swing's rate bound": (
        _edit('<golfpin:start angle="-35" rate="0"', '<golfpin:start angle="-35" rate="1e6"'),
        "urdf joint 'wrist' <golfpin:start> rate = 1000000.0 is not allowed: must be within "
        "\\[-100, 100\\] rad/s"),
    "start not a number": (_edit('<golfpin:start angle="-35"', '<golfpin:start angle="x"'),
                           "urdf joint 'wrist' <golfpin:start> angle = 'x'"),
    "start on the shaft": (_edit('<golfpin:spring stiffness="53.9461456056"/>',
                                 '<golfpin:spring stiffness="53.9461456056"/>'
                                 '<golfpin:start angle="1"/>'),
                           "urdf joint 'shaft0_leadlag' <golfpin:start> = 'on a shaft joint"),
    "misspelt start attribute": (_edit('<golfpin:start angle="-35"',
                                       '<golfpin:start angel="-35"'),
                                 "urdf joint 'wrist' <golfpin:start> angel = '-35'.*angle, "
                                 "rate, address"),
    "unknown golfpin tag": (_edit('<golfpin:start angle="-35"', '<golfpin:strat angle="-35"'),
                            "urdf joint 'wrist' <golfpin:strat> = 'an unknown golfpin tag'"),
    "two_way not a boolean": (_edit('gamma="3" rtd="4000"/>',
                                    'gamma="3" rtd="4000" two_way="yes"/>'),
                              "urdf joint 'torso' <golfpin:torque_generator> two_way = 'yes'"),
    "chain not reaching the face": (
        _edit('<parent link="hand"/>\n    <child link="grip"/>',
              '<parent link="trunk"/>\n    <child link="grip"/>'),
        "urdf joint 'shoulder' = 'off the chain'.*only the chain to 'face_centre' may move"),
    "bad torque generator": (_edit('max_torque="90" max_velocity="60" gamma="3" rtd="1800"',
                                   'max_torque="90" max_velocity="0" gamma="3" rtd="1800"'),
                             "urdf joint 'forearm' <golfpin:torque_generator> max_velocity"),
    "negative end-range moment": (_edit('<golfpin:end_range moment="0.9"',
                                        '<golfpin:end_range moment="-0.9"'),
                                  "urdf joint 'wrist' <golfpin:end_range> moment = -0.9"),
    "zero end-range width": (_edit('width="0.13962634016"', 'width="0"'),
                             "urdf joint 'wrist' <golfpin:end_range> width = 0.0"),
    "generator on the shaft": (_edit('<golfpin:spring stiffness="53.9461456056"/>',
                                     '<golfpin:spring stiffness="53.9461456056"/><golfpin:'
                                     'torque_generator max_torque="90" max_velocity="60" '
                                     'gamma="3" rtd="1800"/>'),
                               "urdf joint 'shaft0_leadlag' <golfpin:torque_generator> = "
                               "'on a shaft joint"),
    "two generators": (_edit('gamma="3" rtd="4000"/>', 'gamma="3" rtd="4000"/><golfpin:'
                             'torque_generator max_torque="5" max_velocity="30" gamma="3" '
                             'rtd="4000"/>'),
                       "urdf joint 'torso' <golfpin:torque_generator> = 'given twice'"),
    "spring on the torso": (_edit('gamma="3" rtd="4000"/>', 'gamma="3" rtd="4000"/>'
                                  '<golfpin:spring stiffness="50"/>'),
                            "urdf joint 'torso' <golfpin:torque_generator> = 'on a shaft "
                            "joint \\(it has a <golfpin:spring>\\)'"),
    "continuous shaft joint": (_edit('<joint name="shaft0_leadlag" type="revolute">',
                                     '<joint name="shaft0_leadlag" type="continuous">'),
                               "urdf joint 'shaft0_leadlag' type = 'continuous'.*two "
                               "coordinates"),
    "broken spec": (_edit('<golfpin:spec>{"club": {', '<golfpin:spec>{"club": {broken'),
                    "urdf <golfpin:spec>"),
    "end range on the shaft": (_edit('<golfpin:spring stiffness="53.9461456056"/>',
                                     '<golfpin:spring stiffness="53.9461456056"/>'
                                     '<golfpin:end_range moment="1" width="0.1"/>'),
                               "urdf joint 'shaft0_leadlag' <golfpin:end_range>"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_urdf_is_refused_by_optimize_naming_the_tag(case, tmp_path, capsys):
    text, message = CASES[case]
    urdf = tmp_path / "golfer.urdf"
    urdf.write_text(text)
    out = tmp_path / "run"
    assert main(["optimize", "--urdf", str(urdf), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("golfpin optimize: error: urdf ")
    assert re.search(message, err), err
    assert not out.exists()


def test_a_mesh_next_to_the_urdf_is_found(tmp_path):
    """Relative mesh names are taken from the URDF's directory, as URDF tools do."""
    text, _ = CASES["missing mesh"]
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "hand.stl").write_bytes(b"solid hand\nendsolid hand\n")
    urdf = tmp_path / "golfer.urdf"
    urdf.write_text(text)
    assert load_model(urdf).nq == load_model().nq


def test_the_default_urdf_passes():
    gm = load_model()
    assert gm.head_mass > 0 and len(gm.shaft_joints) == 2


def test_a_result_urdf_is_checked_when_it_is_replayed():
    with pytest.raises(SpecError, match="urdf link 'head_com' <mass>"):
        load_model(text=CASES["zero head mass"][0])
