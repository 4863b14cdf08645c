"""Design fields as parameters: the model's numbers follow them to first (and, for a
fit, second) order; the optimum's sensitivities agree with re-solved optima; a fit
reaches the best carry a sweep finds and stops where the carry's gradient is zero."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from golfpin.anthropometry import GolferSpec
from golfpin.cli import main
from golfpin.club import ClubSpec
from golfpin.design import FIELDS, build_design, model_numbers, typical_step, with_values
from golfpin.errors import SpecError
from golfpin.model import load_model
from golfpin.sensitivity import design_sensitivities
from golfpin.swing import SwingConfig, SwingProblem, solve_swing
from golfpin.urdf import build_urdf

FIRST_MESH = SwingConfig.from_dict({"refinement": {"max_iterations": 0}})
G, C = GolferSpec(), ClubSpec()


def _solve(golfer, club, config=FIRST_MESH, warm=None):
    problem = SwingProblem(load_model(text=build_urdf(golfer, club)), config)
    meshes = None if warm is None else {n: ps.mesh for n, ps in warm.phases.items()}
    solution, _ = solve_swing(problem, verbose=False, warm_start=warm, meshes=meshes)
    assert solution.success, solution.status
    return problem, solution


def _carry(solution) -> float:
    x = solution["flight"].states["x"]
    return float(x[-1] - x[0])


@pytest.fixture(scope="module")
def base():
    problem, solution = _solve(G, C)
    sens, about = design_sensitivities(problem, solution, G, C)
    return problem, solution, sens, about


@pytest.mark.parametrize("name", ["club.head_mass", "club.length", "club.loft",
                                  "club.modulus_scale", "golfer.height"])
def test_the_model_numbers_follow_a_field_to_second_order(name):
    """The expression ``theta0 + dtheta/dp h`` against the model rebuilt at ``p + h``:
    its error falls as h^2 (Taylor), a hundredfold for a tenfold smaller step, unless
    the numbers are linear in the field (the modulus scales the springs), where it is
    the URDF's 12-digit rounding at both steps."""
    import casadi as ca

    design = build_design(G, C, [name])
    delta = ca.SX.sym("d", 1)
    expr = design.expressions(delta)
    errors = []
    for frac in (0.5, 0.05):
        h = frac * typical_step(name, design.values[0])
        true = model_numbers(load_model(text=build_urdf(*with_values(
            G, C, {name: design.values[0] + h}))))
        err = 0.0
        for key in design.derivatives:
            e = ca.Function("e", [delta], [expr.get(key)])(h)
            err = max(err, float(np.max(np.abs(np.asarray(e).reshape(true[key].shape, order="F")
                                                - true[key]))))
        errors.append(err)
    assert errors[1] < errors[0] / 50 or errors[0] < 1e-7


def test_the_parametric_model_at_the_design_is_the_plain_model():
    design = build_design(G, C, sorted(FIELDS))
    gm = load_model()
    plain = SwingProblem(gm, SwingConfig())
    param = SwingProblem(gm, SwingConfig(), design=design)
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = rng.uniform(-1.0, 1.0, gm.nq)
        v = rng.uniform(-10.0, 10.0, gm.nq)
        T = rng.uniform(0.0, 80.0, 4)
        a = np.asarray(plain.dyn.state_derivative(q, v, T)[1]).ravel()
        b = np.asarray(param.dyn.state_derivative(q, v, T, np.zeros(design.size))[1]).ravel()
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-9)
        for out_a, out_b in zip(plain.launch_function()(q, v),
                                param.launch_function()(q, v, np.zeros(design.size)),
                                strict=True):
            np.testing.assert_allclose(np.asarray(out_b), np.asarray(out_a), rtol=1e-12,
                                       atol=1e-12)


def test_every_carry_sensitivity_matches_reoptimised_optima(base):
    """Central differences of re-solved first-mesh optima, each field moved by 1 % of
    its typical step from the optimum (warm, on its mesh; at 5 % the club's length
    already makes the shaft's droop reach its bound, a kink of the trend): the
    envelope theorem's carry gradient to 0.2 % (or 1 mm per typical step)."""
    problem, solution, sens, _ = base
    for name in sorted(FIELDS):
        p0 = dict(zip(("golfer", "club"), (G, C), strict=True))
        table, key = name.split(".")
        value = getattr(p0[table], key)
        h = 0.01 * typical_step(name, value)
        carries = []
        for sign in (1.0, -1.0):
            g, c = with_values(G, C, {name: value + sign * h})
            carries.append(_carry(_solve(g, c, warm=solution)[1]))
        fd = (carries[0] - carries[1]) / (2 * h)
        got = sens[name]["carry"]
        step = typical_step(name, value)
        assert abs(got - fd) * step <= max(2e-3 * abs(fd) * step, 1e-3), (name, got, fd)


def test_the_kkt_system_and_the_envelope_theorem_agree_on_carry(base):
    _, _, sens, about = base
    assert about["kkt_residual"] < 1e-6
    for name, e in sens.items():
        scale = max(abs(e["carry"]), 1.0 / e["step"] * 1e-3)  # 1 mm per step at least
        assert abs(e["carry_kkt"] - e["carry"]) <= 0.05 * scale, name


def test_the_tee_height_sensitivity_matches_reoptimised_optima(base):
    """The tee height (the ball window's upper bound on the ball's height) holds the
    default optimum: its multiplier is the carry's gradient."""
    problem, solution, sens, _ = base
    e = sens["swing.ball_height.upper"]
    assert e["carry"] > 0  # a higher tee lets the ascending head meet the ball later
    h = 0.002
    carries = []
    for sign in (1.0, -1.0):
        cfg = FIRST_MESH.replace(ball_height=(0.0, 0.10 + sign * h))
        carries.append(_carry(_solve(G, C, cfg, warm=solution)[1]))
    fd = (carries[0] - carries[1]) / (2 * h)
    assert e["carry"] == pytest.approx(fd, rel=5e-3)
    # a bound that holds nothing moves nothing
    assert sens["swing.ball_perpendicular.lower"]["carry"] == 0.0


def test_a_fit_reaches_the_best_carry_of_a_sweep_and_stops_where_its_gradient_is_zero():
    from golfpin.fit import fit
    from golfpin.sensitivity import design_sensitivities as sens_of

    lofts = np.arange(6.0, 12.5, 1.0)
    best = max(_carry(_solve(G, dataclasses.replace(C, loft=float(x)))[1]) for x in lofts)
    outcome = fit(G, C, FIRST_MESH, {"club.loft": (6.0, 16.0)}, verbose=False)
    carry = _carry(outcome.solution)
    assert carry >= best - 1e-6
    fitted = outcome.values["club.loft"]
    assert 6.0 < fitted < 16.0  # interior: its carry gradient is zero
    s, _ = sens_of(outcome.problem, outcome.solution, outcome.golfer, outcome.club,
                   fields=["club.loft"], bounds=False)
    assert abs(s["club.loft"]["carry"]) < 1e-3  # m per deg; 4.6 m per deg at 9.8 deg
    # the fitted URDF re-optimised with nothing free: the same optimum
    again = _carry(_solve(outcome.golfer, outcome.club)[1])
    assert again == pytest.approx(carry, abs=1e-3)


@pytest.mark.parametrize("free,message", [
    (["club.lofty=6:16"], "--free = 'club.lofty' is not allowed: must be a numeric field"),
    (["golfer.sex"], "--free = 'golfer.sex' is not allowed"),
    (["club.loft=16:6"], "--free club.loft = '16:6' is not allowed: must be LO:HI with LO < HI"),
    (["club.loft=6:x"], "--free club.loft = '6:x' is not allowed: must be LO:HI, two numbers"),
    (["club.loft="], "--free club.loft = '' is not allowed: must be LO:HI, two numbers"),
    (["club.loft=-5:16"], "--free club.loft = '-5:16' is not allowed: must be bounds within "
                          "the field's allowed range [0, 60] deg"),
    (["club.length=1.0:1.3"], "allowed range (0.5, 1.2192] m"),
    (["club.loft=12:16"], "club.loft = 9.8 is not allowed: must be within the --free bounds"),
    (["club.loft=6:16", "club.loft=7:8"], "--free club.loft = 'club.loft=7:8' is not "
                                          "allowed: must be each field once"),
])
def test_bad_free_fields_are_refused_naming_them(free, message, tmp_path, capsys):
    out = tmp_path / "fit"
    args = ["fit", "--out", str(out)]
    for f in free:
        args += ["--free", f]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_a_design_that_changes_the_model_structure_is_refused():
    with pytest.raises(SpecError, match="golfer.height") as err:
        build_design(G, C, ["golfer.height"], gm=load_model(text=build_urdf(
            GolferSpec(shoulder="two-dof"), C)))
    assert re.match(r"golfer\.height = [0-9.]+ is not allowed", str(err.value)), err.value


def test_the_design_rebuilds_a_golfer_with_a_range_of_motion_table():
    g = GolferSpec(range_of_motion={"wrist": (-40, 40)})
    moved, _ = with_values(g, C, {"golfer.height": 1.80})
    assert moved.range_of_motion == g.range_of_motion
    design = build_design(g, C, ["golfer.height", "club.loft"])
    plain = build_design(G, C, ["golfer.height", "club.loft"])
    assert set(design.derivatives) == set(plain.derivatives)
    for key, d in plain.derivatives.items():  # the joint limits move no model number
        np.testing.assert_allclose(design.derivatives[key], d, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name,end", [("club.length", "upper"), ("club.lie", "lower")])
def test_a_design_on_an_end_of_its_range_has_one_sided_derivatives(name, end):
    """The club's 48 in and the lie's 30 deg are allowed values at which a central
    difference would step outside the range. The derivatives there are the Taylor
    continuation of the central ones a little inside, ``d(edge) = d(in) + (edge -
    in) d2(in)``, to 1e-6 of the numbers (the URDF's rounding leaves about 1e-8; the
    uncorrected difference is 2e-4 for the length); the curvatures are the linear
    extrapolation of central ones at 1.5 and 3 curvature steps inside, to 1e-3 (the
    one-sided stencil's truncation is about 1e-4; unextrapolated, the curvatures 1.5
    steps inside differ by 1e-2 for the length)."""
    from golfpin.design import FD_CURVATURE, FD_FRACTION

    f, key = FIELDS[name], name.split(".")[1]
    edge = getattr(f, end)
    inward = -1.0 if end == "upper" else 1.0
    step = typical_step(name, edge)

    def at(x):
        return build_design(G, dataclasses.replace(C, **{key: x}), [name], second_order=True)

    d = at(edge)
    assert d.values[0] == edge
    shift = 2.0 * FD_FRACTION * step  # the central differences there stay inside
    near = at(edge + inward * shift)
    assert set(d.derivatives) == set(near.derivatives)
    for k, got in d.derivatives.items():
        scale = max(1.0, float(np.max(np.abs(d.numbers[k]))))
        taylor = near.derivatives[k] - inward * shift * near.curvatures.get(k, 0.0)
        assert np.all(np.isfinite(got))
        np.testing.assert_allclose(got, taylor, rtol=0, atol=1e-6 * scale, err_msg=str(k))
    h2 = FD_CURVATURE * step
    a, b = at(edge + inward * 1.5 * h2), at(edge + inward * 3.0 * h2)
    assert set(d.curvatures) == set(a.curvatures)
    for k, got in d.curvatures.items():
        extrapolated = 2.0 * a.curvatures[k] - b.curvatures.get(k, 0.0)
        scale = max(1.0, float(np.max(np.abs(extrapolated))))
        np.testing.assert_allclose(got, extrapolated, rtol=0, atol=1e-3 * scale,
                                   err_msg=str(k))


def test_a_grip_point_on_half_the_shaft_keeps_the_length_derivatives():
    """The grip point may be at most half the shaft, a bound the length moves: a grip
    point just inside it leaves the length's backward step outside it, so the length
    is differenced one-sided the other way. Every field builds (no sensitivity is
    dropped), and the length's derivatives agree, to the grip point's own effect
    (5e-4 of the numbers here), with central ones a few steps further inside."""
    from golfpin.design import FD_FRACTION

    edge = 0.5 * (0.6 - C.hosel_height)
    h = FD_FRACTION * typical_step("club.length", 0.6)
    at = dataclasses.replace(C, length=0.6, grip_point=edge - 1e-6)
    with pytest.raises(SpecError, match="club.grip_point"):  # the backward step's club
        dataclasses.replace(at, length=0.6 - h)
    assert build_design(G, at, sorted(FIELDS)).derivatives
    d = build_design(G, at, ["club.length"])
    ref = build_design(G, dataclasses.replace(at, grip_point=edge - 3 * h), ["club.length"])
    for k, v in d.derivatives.items():
        scale = max(1.0, float(np.max(np.abs(ref.derivatives[k]))))
        np.testing.assert_allclose(v, ref.derivatives[k], rtol=0, atol=1e-3 * scale,
                                   err_msg=str(k))


def test_a_grip_point_written_as_half_the_shaft_is_allowed():
    """0.5 x (0.6 - 0.043) is 0.2785 as written, 0.27849999999999997 in binary."""
    assert ClubSpec(length=0.6, grip_point=0.2785).grip_point == 0.2785


def test_an_undamped_shaft_has_the_damping_derivative_of_a_damped_one():
    """The damping ratio's typical step is 10 % of its value; at 0 (allowed: an
    undamped shaft) it is 10 % of the default instead of no step. The dampers are
    linear in the ratio, so the derivative at 0 is the default design's."""
    name = "club.damping_ratio"
    assert typical_step(name, 0.0) == pytest.approx(0.1 * C.damping_ratio) and C.damping_ratio > 0
    zero = build_design(G, dataclasses.replace(C, damping_ratio=0.0), [name])
    base = build_design(G, C, [name])
    assert zero.derivatives and set(zero.derivatives) == set(base.derivatives)
    for k, d in base.derivatives.items():
        assert np.all(np.isfinite(zero.derivatives[k]))
        np.testing.assert_allclose(zero.derivatives[k], d, rtol=1e-6,
                                   atol=1e-9 * max(1.0, float(np.max(np.abs(d)))))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["club.head_mass", "club.length", "club.loft",
                                  "club.modulus_scale"])
def test_sensitivities_at_the_papers_tolerances_match_reoptimised_optima(name):
    problem, solution = _solve(G, C, SwingConfig())
    sens, _ = design_sensitivities(problem, solution, G, C, fields=[name], bounds=False)
    table, key = name.split(".")
    value = getattr(C if table == "club" else G, key)
    h = 0.01 * typical_step(name, value)
    carries = [_carry(_solve(*with_values(G, C, {name: value + s * h}), SwingConfig(),
                             warm=solution)[1]) for s in (1.0, -1.0)]
    fd = (carries[0] - carries[1]) / (2 * h)
    step = typical_step(name, value)
    assert abs(sens[name]["carry"] - fd) * step <= max(2e-3 * abs(fd) * step, 1e-3)


def test_golfpin_fit_writes_a_result_the_other_commands_read(tmp_path, capsys):
    """The fitted result is an ordinary result directory: its URDF is the fitted
    club's, ``specs.fit`` records the fit, and plot draws its sensitivities."""
    from golfpin.result import SwingResult
    from golfpin.urdf import specs_from_urdf

    cfg = tmp_path / "first.toml"
    cfg.write_text("[swing.refinement]\nmax_iterations = 0\n")
    out = tmp_path / "fit"
    assert main(["fit", "--config", str(cfg), "--free", "club.loft=6:16", "--out", str(out),
                 "--quiet"]) == 0
    result = SwingResult.load(out)
    record = result.specs["fit"]["free"]["club.loft"]
    assert record["start"] == 9.8 and 6.0 < record["fitted"] < 16.0
    assert specs_from_urdf(result.urdf_text)[1].loft == pytest.approx(record["fitted"])
    assert (out / "fitted.urdf").read_text() == result.urdf_text
    assert abs(result.sensitivities["club.loft"]["carry"]) < 1e-3
    assert "club.loft: 9.8 -> " in capsys.readouterr().out
    assert main(["plot", str(out), "--out", str(tmp_path / "fig"), "--format", "png"]) == 0
    assert (tmp_path / "fig" / "fig6_design_sensitivities.png").is_file()
