"""de Leva scaling against the paper's Table 1 and against scaling laws."""

import math

import pytest

from golfpin.anthropometry import GolferSpec
from golfpin.errors import SpecError

# Paper Table 1 (1.74 m, 73.0 kg): length, mass, CoM, Ixx, Iyy, Izz. The paper's
# inertia columns are (transverse, longitudinal, sagittal) for the trunk pieces and
# (longitudinal, transverse, sagittal) for the limb pieces (checked by computing
# both); it prints masses to 3 significant figures and lengths and moments to
# 0.001 (its trailing zeros, e.g. 0.00100 for the hand's 0.0005..0.0013, are padding).
TABLE1 = {
    "upper_trunk": (0.171, 11.7, 0.0510, 0.0700, 0.147, 0.174),
    "mid_trunk": (0.215, 11.9, 0.0970, 0.0810, 0.121, 0.129),
    "lower_trunk": (0.146, 8.15, 0.0890, 0.0530, 0.0600, 0.0650),
    "upper_arm": (0.282, 1.98, 0.163, 0.00400, 0.0110, 0.0130),
    "forearm": (0.269, 1.18, 0.123, 0.00100, 0.00600, 0.00700),
    "hand": (0.0860, 0.450, 0.0680, 0.00100, 0.00100, 0.00100),
}


def _paper_columns(seg):
    if seg.name.endswith("trunk"):
        return seg.i_transverse, seg.i_longitudinal, seg.i_sagittal
    return seg.i_longitudinal, seg.i_transverse, seg.i_sagittal


def _printed_as(ours, printed, unit):
    """True when ``printed`` is ``ours`` rounded to ``unit`` (ties either way)."""
    return abs(ours - printed) <= 0.5 * unit * (1 + 1e-9)


#: The hand's mass is printed as 0.450 but is 0.61 % of 73 kg = 0.4453 kg: the
#: paper rounded it to 0.01 kg and padded, so its unit is 0.01.
MASS_UNIT = {"hand": 0.01}


@pytest.mark.parametrize("name", list(TABLE1))
def test_table1_lengths_masses_com_at_174(name):
    seg = GolferSpec(height=1.74, mass=73.0, sex="male").segment(name)
    length, mass, com, *_ = TABLE1[name]
    assert _printed_as(seg.length, length, 0.001)
    unit = MASS_UNIT.get(name, 10 ** (math.floor(math.log10(mass)) - 2))  # 3 sig. figures
    assert _printed_as(seg.mass, mass, unit)
    assert _printed_as(seg.com, com, 0.001)


@pytest.mark.parametrize("name", list(TABLE1))
def test_table1_moments(name):
    """The printed moments are de Leva's at his reference stature, 1.741 m.

    At 1.74 m they are 0.11 % smaller ((1.74/1.741)^2), which moves two of them
    (mid trunk sagittal 0.12847, lower trunk transverse 0.05249) just across a
    rounding edge of the printed 0.129 and 0.053; at 1.741 m all match, and at
    1.74 m each is exactly the reference moment times (1.74/1.741)^2.
    """
    ref = GolferSpec(height=1.741, mass=73.0, sex="male").segment(name)
    ours = GolferSpec(height=1.74, mass=73.0, sex="male").segment(name)
    _, _, _, *inertia = TABLE1[name]
    for value, paper in zip(_paper_columns(ref), inertia, strict=True):
        assert _printed_as(value, paper, 0.001)
    for value, reference in zip(_paper_columns(ours), _paper_columns(ref), strict=True):
        assert value == pytest.approx(reference * (1.74 / 1.741) ** 2, rel=1e-12)


def test_scaling_laws():
    """Mass scales with body mass, lengths with height, moments with m L^2."""
    a = GolferSpec(height=1.60, mass=60.0).segment("forearm")
    b = GolferSpec(height=1.92, mass=90.0).segment("forearm")
    assert b.mass / a.mass == pytest.approx(1.5)
    assert b.length / a.length == pytest.approx(1.2)
    assert b.i_sagittal / a.i_sagittal == pytest.approx(1.5 * 1.2**2)


def test_segment_masses_sum_to_the_de_leva_fraction():
    g = GolferSpec(mass=80.0, sex="female")
    total = sum(s.mass for s in g.segments().values())
    frac = (15.45 + 14.65 + 12.47 + 2.55 + 1.38 + 0.56) / 100
    assert total == pytest.approx(frac * 80.0)


@pytest.mark.parametrize("field,value,word", [
    ("height", 0.0, "golfer.height"), ("height", -1.7, "golfer.height"),
    ("mass", 0.0, "golfer.mass"), ("mass", math.nan, "golfer.mass"),
    ("sex", "other", "golfer.sex"), ("swing_plane", 120.0, "golfer.swing_plane"),
])
def test_bad_input_names_the_field_and_range(field, value, word):
    with pytest.raises(SpecError) as err:
        GolferSpec(**{field: value})
    assert word in str(err.value)
    assert "must be" in str(err.value)


def test_unknown_field_is_refused():
    with pytest.raises(SpecError, match="golfer.heigth"):
        GolferSpec.from_dict({"heigth": 1.8})


def test_a_range_of_motion_table_survives_replace():
    """The spec keeps a table in its own normalised form, which it takes back (as
    dataclasses.replace and the design's rebuild at a moved field give it)."""
    import dataclasses

    g = GolferSpec(range_of_motion={"wrist": (-40, 40)})
    assert g.joint_limits()["wrist"] == (-40.0, 40.0)
    assert dataclasses.replace(g) == g
    moved = dataclasses.replace(g, height=1.80)
    assert moved.range_of_motion == g.range_of_motion and moved.height == 1.80


def test_a_shoulder_plane_start_needs_the_two_dof_shoulder():
    with pytest.raises(SpecError) as err:
        GolferSpec(start={"shoulder_plane": {"angle": 10}})
    message = str(err.value)
    assert message.startswith("golfer.start.shoulder_plane = ") and "\n" not in message
    assert "exists only with golfer.shoulder = 'two-dof'" in message
    two = GolferSpec(shoulder="two-dof", start={"shoulder_plane": {"angle": 10}})
    assert two.start_posture()["shoulder_plane"] == (10.0, 0.0)
    # a two-dof start taken to one dof keeps the plane's posture: refused the same way
    import dataclasses

    with pytest.raises(SpecError, match="golfer.start.shoulder_plane"):
        dataclasses.replace(two, shoulder="one-dof")
    # the stored form of a one-dof table (the joint at rest) reads back
    one = GolferSpec(start={"wrist": {"angle": -30}})
    assert GolferSpec.from_dict(one.to_dict()) == one


def test_the_paper_start_hint_is_given_only_for_the_paper_start():
    def refusal(**kwargs):
        with pytest.raises(SpecError) as err:
            GolferSpec(**kwargs)
        message = str(err.value)
        assert "is not allowed: must be within" in message and "\n" not in message
        return message

    hint = "range_of_motion = 'paper'"
    # the 'top' start's torso -87 is outside the estimated set's -30
    assert hint not in refusal(range_of_motion="estimated")
    # no range_of_motion admits a plane of 30 deg: its range is the two-dof shoulder's
    plane = refusal(shoulder="two-dof", start={"shoulder_plane": {"angle": 30}})
    assert hint not in plane and "the two-dof shoulder's [-25, 25] deg" in plane
    # the paper's shoulder -70 is outside the literature set's -39.3
    assert hint in refusal(start="paper")
