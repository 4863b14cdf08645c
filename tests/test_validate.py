"""``golfpin validate``: its comparisons on synthetic sweeps with known trends, the
shaft-bending metric against numeric Pinocchio, the measurement table, bad input."""

from __future__ import annotations

import csv
import math

import numpy as np
import pinocchio as pin
import pytest

from golfpin.cli import main
from golfpin.model import load_model
from golfpin.validate.data import COLUMNS, default_path, load_measurements
from golfpin.validate.studies import (
    INCH,
    TRENDS,
    score_head_mass,
    score_length,
    score_shaft,
    score_stiffness,
    score_timing,
    trend_designs,
    trend_points,
)

MEAS = load_measurements()


def _rows(field: str, values, base_value, speed, ball=None, carry=None):
    """Summary rows of a sweep of ``field``: the base first, then ``values``, with
    the given functions of the field for the metrics."""
    rows = []
    for k, v in enumerate([base_value, *values]):
        rows.append({"design": k, "status": "ok", field: v, "club.other": 1.0,
                     "clubhead_speed": speed(v), "ball_speed": (ball or speed)(v),
                     "carry": (carry or speed)(v)})
    return rows


def test_a_known_power_law_in_head_mass_gives_its_exponent():
    field, values = TRENDS["head-mass"]
    rows = _rows(field, values, 0.204, lambda m: 44.0 * (m / 0.204) ** -0.2,
                 ball=lambda m: 64.0 * (m / 0.204) ** 0.01, carry=lambda m: 210.0)
    e = {x.quantity: x for x in score_head_mass(trend_points(rows, field, 0), MEAS)}
    assert e["head_speed_exponent"].model == pytest.approx(-0.2, abs=1e-12)
    assert e["head_speed_exponent"].passed  # inside the measured -0.23 to -0.16
    assert e["ball_speed_change_pct"].model == pytest.approx(
        100 * ((0.200 / 0.174) ** 0.01 - 1), rel=1e-3)  # interpolated between designs
    assert e["carry_change_pct"].model == pytest.approx(0.0, abs=1e-12)
    steep = _rows(field, values, 0.204, lambda m: 44.0 * (m / 0.204) ** -0.35)
    (x, *_) = score_head_mass(trend_points(steep, field, 0), MEAS)
    assert x.model == pytest.approx(-0.35, abs=1e-12) and not x.passed


def test_a_known_slope_in_length_and_a_known_change_in_stiffness():
    field, values = TRENDS["length"]
    rows = _rows(field, values, 45 * INCH, lambda L: 43.0 + 0.3 * (L / INCH - 45),
                 ball=lambda L: 64.0 + 0.45 * (L / INCH - 45))
    e = {x.quantity: x for x in score_length(trend_points(rows, field, 0), MEAS)}
    assert e["head_speed_per_inch"].model == pytest.approx(0.3, rel=1e-9)
    assert e["ball_speed_per_inch"].model == pytest.approx(0.45, rel=1e-9)
    field, values = TRENDS["stiffness"]
    rows = _rows(field, values, 1.5, lambda s: 43.0 * (1 + 0.004 * (s - 1.0)))
    e = {x.quantity: x for x in score_stiffness(trend_points(rows, field, 0), MEAS)}
    assert e["head_speed_change_pct"].model == pytest.approx(100 * 0.004 * 1.25, rel=1e-9)


def test_a_trend_reads_only_the_designs_that_vary_its_field_and_only_ok_ones():
    rows = _rows("club.head_mass", [0.19, 0.2], 0.204, lambda m: 1.0)
    rows.append({**rows[1], "design": 3, "club.other": 2.0})  # varies another field too
    rows[2]["status"] = "failed"
    assert [p[1]["design"] for p in trend_points(rows, "club.head_mass", 0)] == [1, 0]
    assert trend_designs(["head-mass"], lambda f: 0.200) == [
        {}, {"club.head_mass": 0.174}, {"club.head_mass": 0.190}]  # the base's own left out


def test_the_timing_study_reads_the_order_of_the_onsets_along_the_chain():
    act = {"torso": {"onset_s": 0.01}, "shoulder": {"onset_s": 0.05},
           "forearm": {"onset_s": None}, "wrist": {"onset_s": 0.12}}
    e = {x.quantity: x for x in score_timing(
        {"activation": act, "downswing_time": 0.25}, list(act), MEAS)}
    assert e["proximal_to_distal"].model == 1.0 and e["downswing_time_s"].passed
    act["torso"]["onset_s"] = 0.2
    (_, order) = score_timing({"activation": act, "downswing_time": 0.4}, list(act), MEAS)
    assert order.model == 0.0 and not order.passed


def _head_in_grip(gm, q):
    """The head's centre of mass in the grip frame, by numeric Pinocchio."""
    data = gm.model.createData()
    pin.forwardKinematics(gm.model, data, q)
    pin.updateFramePlacements(gm.model, data)
    grip, head = data.oMf[gm.frame_id("grip")], data.oMf[gm.frame_id("head_com")]
    return grip.rotation.T @ (head.translation - grip.translation)


def test_head_deflection_is_the_head_off_the_straight_shaft_in_the_grip_frame():
    gm = load_model()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = pin.randomConfiguration(gm.model)
        q[gm.shaft_v_idx] = rng.uniform(-0.2, 0.2, len(gm.shaft_v_idx))
        straight = q.copy()
        straight[gm.shaft_v_idx] = 0.0
        d = _head_in_grip(gm, q) - _head_in_grip(gm, straight)
        lead, toe_down, along = gm.head_deflection(q)[0]
        assert (lead, -toe_down, along) == pytest.approx(tuple(d), abs=1e-12)


def test_the_heads_own_weight_at_address_bends_the_shaft_toe_down():
    """A drooping head is toe-down: the club held at address, the shaft in static
    equilibrium under gravity (K theta = -g(q)), sags toward the ground by the head's
    weight over the shaft's stiffness."""
    from golfpin.swing.guess import address_angles

    gm = load_model()
    q = gm.q_from_angles(address_angles(gm))
    data = gm.model.createData()
    for _ in range(30):  # fixed point: the deflection barely changes the load
        g = pin.computeGeneralizedGravity(gm.model, data, q)
        q[gm.shaft_v_idx] = -g[gm.shaft_v_idx] / gm.stiffness[gm.shaft_v_idx]
    lead, toe_down, _ = 1e3 * gm.head_deflection(q)[0]
    assert toe_down > 5.0 and abs(lead) < 0.1 * toe_down


def test_score_shaft_reads_metrics_shaft_in_its_conventions():
    shaft = {"lead_mm": {"at_impact": 35.0, "min": -60.0, "min_s": 0.05, "max": 36.0,
                         "max_s": 0.25},
             "droop_mm": {"at_impact": 70.0, "min": -40.0, "min_s": 0.08, "max": 71.0,
                          "max_s": 0.25}}
    t = np.linspace(0.0, 0.25, 101)
    droop = np.where(t < 0.15, -40.0 * np.sin(np.pi * t / 0.15), 70.0 * (t - 0.15) / 0.1)
    metrics = {"shaft": shaft, "downswing_time": 0.25}
    e = {x.quantity: x for x in score_shaft(metrics, t, droop, MEAS)}
    assert e["lag_max_mm"].model == 60.0 and all(x.passed for x in e.values())
    late = np.where(t < 0.125, 20.0, -40.0)  # toe-down early, toe-up late: not the pattern
    e = {x.quantity: x for x in score_shaft(metrics, t, late, MEAS)}
    assert e["toe_up_early"].model == 0.0


def test_the_shipped_measurements_name_a_source_for_every_quantity():
    for (study, quantity), m in MEAS.items():
        assert m.source and m.low <= m.high and not math.isnan(m.low), (study, quantity)
    assert {s for s, _ in MEAS} == {"head-mass", "length", "stiffness", "shaft", "timing"}


@pytest.mark.parametrize("args, needle", [
    (["--study", "wind"], "--study = 'wind' is not allowed: must be one of head-mass"),
    (["--workers", "0"], "--workers = 0"),
])
def test_bad_flags_exit_2_in_one_line_writing_nothing(tmp_path, capsys, args, needle):
    out = tmp_path / "v"
    assert main(["validate", "--quick", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert not out.exists()


def test_an_out_that_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("keep")
    assert main(["validate", "--quick", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "it is a file" in err
    assert f.read_text() == "keep"


def test_a_data_file_with_a_missing_column_exits_2_naming_it(tmp_path, capsys):
    text = default_path().read_text()
    bad = tmp_path / "m.csv"
    bad.write_text(text.replace(",verified,", ",checked,", 1))
    out = tmp_path / "v"
    assert main(["validate", "--quick", "--data", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and "no column 'verified'" in err
    assert not out.exists() and "verified" in COLUMNS


def test_a_bad_number_is_named_by_its_line_in_the_file_comments_counted(tmp_path):
    """The shipped table has comment lines above its header; a bad number in a data
    row is reported at that row's line in the file, as an editor shows it."""
    from golfpin.errors import SpecError

    lines = default_path().read_text().splitlines()
    data = [n for n, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")]
    assert data[0] > 0  # the header is below comment lines
    n = data[3]  # the third data row below the header
    cells = next(csv.reader([lines[n]]))
    cells[COLUMNS.index("low")] = "abc"
    lines[n] = ",".join(f'"{c}"' if "," in c else c for c in cells)
    bad = tmp_path / "m.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpecError, match=f"m.csv line {n + 1} low/high"):
        load_measurements(bad)
