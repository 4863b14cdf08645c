"""The parametric swing of the paper's Eq. 1 beside the collocation optimum."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from golfpin.errors import SpecError
from golfpin.model import load_model
from golfpin.report import build_result
from golfpin.result import SwingResult
from golfpin.swing import SwingConfig, SwingProblem, solve_swing
from golfpin.swing.eq1 import Eq1Profile, closed_form, count_best, profiles, rate_limits
from golfpin.swing.eq1_solve import (
    ROM_SCALE,
    angle_excess,
    carry_of,
    screen,
    solve_eq1,
    timing_samples,
    widened_angle_bounds,
)

W = 0.002  # s, softplus width


@pytest.mark.parametrize("t_act,t_deact", [(0.05, 0.05), (0.03, 0.08)])
def test_eq1_matches_its_closed_form_away_from_the_knees(t_act, t_deact):
    pr = Eq1Profile(T_m=160.0, t_act=t_act, t_deact=t_deact, width=W)
    t_on, t_off = 0.03, 0.20
    # at least 10 widths from t_on and t_off: softplus(s) - max(s, 0) < w exp(-10)
    t = np.array([0.0, 0.01, 0.05, 0.08, 0.12, 0.17, 0.18, 0.221, 0.26, 0.3])
    bound = 160.0 * W * math.exp(-10) * (1 / t_act + 1 / t_deact)
    np.testing.assert_allclose(pr.value(t, t_on, t_off),
                               closed_form(t, t_on, t_off, 160.0, t_act, t_deact),
                               rtol=0, atol=bound)
    # the closed form itself, by hand: 80 ms after onset, before the offset
    assert closed_form(0.11, t_on, t_off, 160.0, t_act, t_deact) == pytest.approx(
        160.0 * (1 - math.exp(-0.08 / t_act)))
    # at the knee the softplus is w ln 2 (offset far away: its term is exp(-0) = 1)
    assert pr.value(t_on, t_on, 10.0) == pytest.approx(
        160.0 * (1 - math.exp(-W * math.log(2) / t_act)), rel=1e-9)


def test_eq1_rate_is_its_derivative_and_never_steeper_than_tm_over_t_act():
    pr = Eq1Profile(T_m=200.0, t_act=0.05, t_deact=0.07, width=W)
    t = np.linspace(-0.05, 0.4, 9001)
    T = pr.value(t, 0.02, 0.15)
    dT = pr.rate(t, 0.02, 0.15)
    np.testing.assert_allclose(dT[1:-1], (T[2:] - T[:-2]) / (t[2] - t[0]), atol=2e-3 * 4000)
    assert dT.max() <= 200.0 / 0.05
    assert dT.min() >= -200.0 / 0.07
    assert T.min() >= 0.0 and T.max() <= 200.0  # t_deact >= t_act: never negative


def test_eq1_casadi_and_numpy_forms_agree():
    pr = Eq1Profile(T_m=90.0, t_act=0.05, t_deact=0.05, width=W)
    t, a, b = ca.SX.sym("t"), ca.SX.sym("a"), ca.SX.sym("b")
    f = ca.Function("f", [t, a, b], [pr.value(t, a, b, exp=ca.exp, log1p=ca.log1p),
                                     pr.rate(t, a, b, exp=ca.exp, log1p=ca.log1p)])
    for tt in (-0.01, 0.0, 0.041, 0.2, 0.29):
        v, r = f(tt, 0.04, 0.18)
        assert float(v) == pytest.approx(pr.value(tt, 0.04, 0.18), rel=1e-12, abs=1e-12)
        assert float(r) == pytest.approx(pr.rate(tt, 0.04, 0.18), rel=1e-12, abs=1e-12)


def test_config_refuses_bad_eq1_settings():
    with pytest.raises(SpecError, match="swing.activation"):
        SwingConfig(activation="spline")
    with pytest.raises(SpecError, match="eq1_time_constants"):
        SwingConfig(eq1_time_constants=(0.08, 0.05))  # t_deact < t_act
    with pytest.raises(SpecError, match="eq1_smoothing"):
        SwingConfig(eq1_smoothing=0.0)


@pytest.fixture(scope="module")
def gm():
    return load_model()


def test_rtd_limits_raise_the_time_constants_to_tm_over_rtd(gm):
    fast = {"activation": "eq1", "eq1_time_constants": (0.02, 0.05)}
    with_rtd = SwingProblem(gm, SwingConfig(**fast))
    bounds, rtd = with_rtd.dyn.generators.bounds, with_rtd.dyn.generators.rtd
    np.testing.assert_allclose(rate_limits(with_rtd), rtd)
    for pr, b, r in zip(profiles(with_rtd), bounds, rtd, strict=True):
        assert pr.t_act == pytest.approx(max(0.02, b / r))  # 50 ms: Table 2's RTD = 20 T_m
        assert pr.T_m / pr.t_act <= r * (1 + 1e-12)
    without = SwingProblem(gm, SwingConfig(**fast, joints=NO_RTD))
    assert [pr.t_act for pr in profiles(without)] == [0.02] * 4  # T_m/(10 RTD) = 5 ms
    # with the default 50 ms constants the RTD limits change nothing in Eq. 1
    default = SwingProblem(gm, SwingConfig(activation="eq1"))
    assert profiles(default) == profiles(SwingProblem(gm, SwingConfig(
        activation="eq1", joints=NO_RTD)))


NO_RTD = {j: {"rtd": False} for j in ("torso", "shoulder", "forearm", "wrist")}


def test_timing_samples_put_each_offset_between_its_onset_and_the_end_of_the_downswing():
    on, off = timing_samples(64, 0.30, seed=3)
    assert on.shape == off.shape == (64, 4)
    np.testing.assert_array_equal(on[0], [0.0, 0.0, 0.1, 0.1])  # proximal to distal
    np.testing.assert_array_equal(off[0], 0.35)  # ... switched on for the whole swing
    assert np.all((on >= -0.02) & (on <= 0.20))
    assert np.all((off >= on) & (off <= 0.35))
    assert np.any(off[1:] < 0.30)  # some generators switch off before impact
    again = timing_samples(64, 0.30, seed=3)
    np.testing.assert_array_equal(again[1], off)
    late_on, late_off = timing_samples(8, 0.30, seed=3, offsets=False)
    np.testing.assert_array_equal(late_off, 0.35)


def test_screen_counts_the_angles_leaving_their_bounds_before_impact(gm):
    """An Eq. 1 wrist switched on at the start and never off turns the wrist past its
    upper bound (36 deg, the cited range) before any impact time of the default
    window; the screen counts the largest excess up to the impact time it picks (hard
    limits: the default's passive end-range moment holds the wrist inside its safety
    bound)."""
    p = SwingProblem(gm, SwingConfig(activation="eq1", joint_limits="hard"))
    on, off = np.array([0.0, 0.0, 0.1, 0.0]), np.full(4, 0.35)
    shot = screen(p, on, off)
    sol, tf, nq = shot["sol"], shot["tf"], p.nq
    lo, hi = p.angle_bounds("wrist")
    wrist = p.joint_names.index("wrist")
    t = np.linspace(0.0, tf, 2001)  # 0.1 ms apart, against the screen's 1 ms grid
    Q = sol.sol(t)[:nq].T
    assert Q[:, wrist].max() > hi and shot["rom"] > 0
    fine = np.sum(np.max(angle_excess(p, Q), axis=0)) / ROM_SCALE
    # the screen samples 1 ms apart: it may miss a peak by the angle's travel in 0.5 ms
    speed = np.max(np.abs(sol.sol(t)[nq:].T), axis=0)
    slack = np.sum(speed * 0.5e-3) / ROM_SCALE
    assert fine - slack <= shot["rom"] <= fine + 1e-12
    assert shot["violation"] == pytest.approx(shot["impact"] + shot["rom"])


def test_widened_angle_bounds_hold_only_within_the_block(gm):
    p = SwingProblem(gm, SwingConfig(activation="eq1", swing_intervals=4))
    ocp = p.build()
    swing = ocp.phase("swing")
    before = [swing.states[swing.index("state", f"q_{j}")] for j in p.joint_names]
    with widened_angle_bounds(ocp, p, 0.5):
        for j, var in zip(p.joint_names, before, strict=True):
            now = swing.states[swing.index("state", f"q_{j}")]
            widen = 0.5 if j in p.gm.golfer_joints else 0.0  # the shaft's are kept
            assert now.lower == pytest.approx(var.lower - widen)
            assert now.upper == pytest.approx(var.upper + widen)
    assert [swing.states[swing.index("state", f"q_{j}")] for j in p.joint_names] == before


def test_count_best():
    assert count_best([200.0, None, 199.99, 180.0]) == (200.0, 2)
    assert math.isnan(count_best([None, None])[0])


# the downswing window of golfpin's first problem (0.15 to 0.30 s), for both methods alike; the
# free window (0.05 to 1 s) has its own slow test below
COARSE = {"swing_intervals": 8, "refinement": {"max_iterations": 0},
          "downswing_time": (0.15, 0.30)}


@pytest.fixture(scope="module")
def solved(gm):
    """Coarse Eq. 1 (the best of 4 shot timings solved) and collocation on the same mesh,
    with the same bounds and RTD limits."""
    p_eq1 = SwingProblem(gm, SwingConfig.from_dict({**COARSE, "activation": "eq1"}))
    s_eq1, _ = solve_eq1(p_eq1, starts=1, screened=4, verbose=False)
    p_col = SwingProblem(gm, SwingConfig.from_dict(COARSE))
    s_col, _ = solve_swing(p_col, verbose=False)
    s_warm, _ = solve_swing(p_col, verbose=False, warm_start=s_eq1)
    return p_eq1, s_eq1, p_col, s_col, s_warm


def test_eq1_solution_follows_eq1_with_its_optimal_timings(solved):
    p_eq1, s_eq1 = solved[:2]
    assert s_eq1.success
    sw, sv = s_eq1["swing"], p_eq1.vars
    T = sv.T.columns(sw.state_matrix)
    for k, (name, pr) in enumerate(zip(p_eq1.gm.actuated, profiles(p_eq1), strict=True)):
        a, b = sw.parameters[f"t_on_{name}"], sw.parameters[f"t_off_{name}"]
        np.testing.assert_allclose(T[:, k], pr.value(sw.time, a, b), atol=1e-6 * pr.T_m)
        assert b >= a - 1e-9


def test_eq1_carry_is_not_above_collocation_under_the_same_constraints(solved):
    p_eq1, s_eq1, p_col, s_col, s_warm = solved
    c_eq1 = carry_of(p_eq1, s_eq1)
    # the Eq. 1 optimum is a point of the collocation NLP (same mesh and bounds) as
    # long as its rates keep within the RTD bounds at the nodes
    sv = p_eq1.vars
    dT = sv.dT.columns(s_eq1["swing"].control_matrix)
    over = np.max(np.abs(dT) / rate_limits(p_eq1), axis=0)
    assert np.all(over <= 1.05), over
    assert s_warm.success and s_col.success
    best_col = max(carry_of(p_col, s_col), carry_of(p_col, s_warm))
    assert c_eq1 <= best_col + 1e-6
    # from the Eq. 1 optimum, collocation can only go up
    assert carry_of(p_col, s_warm) >= c_eq1 - 1e-6


def test_eq1_result_is_an_ordinary_swing_result(solved, tmp_path):
    p_eq1, s_eq1 = solved[:2]
    res = build_result(p_eq1, s_eq1)
    res.save(tmp_path)
    back = SwingResult.load(tmp_path)
    eq1 = back.metrics["eq1"]
    assert set(eq1["timings"]) == set(p_eq1.gm.actuated)
    assert eq1["multistart"]["starts"] == 1 and eq1["multistart"]["reach_best"] == 1
    assert back.specs["swing"]["activation"] == "eq1"
    assert back.metrics["carry"] == pytest.approx(carry_of(p_eq1, s_eq1))
    # the activation the result plots is Eq. 1 at the optimal timings, to the
    # interpolation error between the nodes of this coarse mesh (about 1 % of T_m
    # next to a knee on 8 intervals)
    t = back.t
    for k, (name, pr) in enumerate(zip(p_eq1.gm.actuated, profiles(p_eq1), strict=True)):
        tim = eq1["timings"][name]
        np.testing.assert_allclose(back.tau_pre[:, k], pr.value(t, tim["t_on"], tim["t_off"]),
                                   atol=0.02 * pr.T_m)


# the search mesh of the multistart, and no refinement: the multistart alone
SEARCH = {"swing_intervals": 8, "refinement": {"max_iterations": 0}}


def _multistart_against_collocation(gm, swing: dict):
    p_eq1 = SwingProblem(gm, SwingConfig.from_dict({**SEARCH, **swing, "activation": "eq1"}))
    s_eq1, _ = solve_eq1(p_eq1, verbose=False)
    p_col = SwingProblem(gm, SwingConfig.from_dict({**SEARCH, **swing}))
    s_col, _ = solve_swing(p_col, verbose=False)
    s_warm, _ = solve_swing(p_col, verbose=False, warm_start=s_eq1)
    c_eq1 = carry_of(p_eq1, s_eq1)
    assert s_col.success and s_warm.success
    # collocation's feasible set on the same mesh holds every Eq. 1 profile
    assert c_eq1 <= max(carry_of(p_col, s_col), carry_of(p_col, s_warm)) + 1e-6
    assert carry_of(p_col, s_warm) >= c_eq1 - 1e-6
    return s_eq1.eq1_multistart


@pytest.mark.slow
def test_eq1_multistart_on_the_default_problem_reaches_its_best_from_several_starts(gm):
    """The default problem (cited ranges of motion, the wrist squeezed between its
    bounds, the top-of-backswing start): Eq. 1's timings have several local optima,
    so the multistart's best must come from more than one start (not a lucky one),
    and the warm-started collocation from it does no worse. Measured: 2 of 8 starts
    reach the best (239.2 m on the search mesh), 4 of 8 another optimum (230.9 m),
    1 a third (225.2 m), 1 none."""
    ms = _multistart_against_collocation(gm, {})
    assert ms["reach_best"] >= 2, ms
    assert ms["reach_best"] >= ms["reach_best_first_solve"]


@pytest.mark.slow
def test_eq1_multistart_with_a_free_downswing_time(gm):
    """The downswing time free in 0.05 to 1 s. Measured: 4 of
    8 starts reach the best, the optimum of the default window (its impact at 0.21 s
    is inside both)."""
    ms = _multistart_against_collocation(gm, {"downswing_time": (0.05, 1.0)})
    assert ms["search_intervals"] == 8  # meshed for the starts' swings, not for 1 s
    assert ms["reach_best"] >= 2, ms


def test_an_eq1_optimum_has_no_design_sensitivities_and_says_why():
    """The sensitivities are those of the collocation NLP, whose torques are free
    profiles; an Eq. 1 result stores none and the note says why, instead of an
    empty table under an announcement."""
    from types import SimpleNamespace

    from golfpin.sensitivity import for_result

    notes = []
    result = SimpleNamespace(sensitivities={}, solver={})
    problem = SimpleNamespace(config=SimpleNamespace(activation="eq1"))
    for_result(problem, SimpleNamespace(success=True, multipliers=np.zeros(3)), result,
               log=notes.append)
    assert result.sensitivities == {} and "sensitivities" not in result.solver
    assert len(notes) == 1 and "Eq. 1" in notes[0]
