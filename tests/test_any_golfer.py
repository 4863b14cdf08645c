"""Any golfer the URDF declares: golfpin knows the golfer's joints by their tags, not
their names or number. Renamed joints give the same optimum; the two-DoF shoulder's
dynamics are Pinocchio's; a joint without a generator is passive and conserves energy;
bad declarations are refused naming the joint and tag."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from golfpin.anthropometry import GolferSpec
from golfpin.cli import main
from golfpin.model import DEFAULT_URDF, load_model
from golfpin.report import build_result
from golfpin.swing import SwingConfig, SwingProblem, solve_swing
from golfpin.swing.checks import numeric_rhs
from golfpin.urdf import build_urdf

FIVE_DOF = DEFAULT_URDF.parent / "golfer_5dof.urdf"
RENAMES = {"torso": "thorax_turn", "shoulder": "lead_shoulder", "forearm": "lead_forearm",
           "wrist": "lead_wrist"}
#: the first mesh only: the comparisons need one NLP, not the refined optimum
FIRST_MESH = {"refinement": {"max_iterations": 0}}


def _renamed(text: str) -> str:
    for old, new in RENAMES.items():
        text = text.replace(f'<joint name="{old}"', f'<joint name="{new}"')
    return text


def _passive_forearm(text: str) -> str:
    """The default golfer with the forearm's generator taken out: a passive joint."""
    block = re.search(r'<joint name="forearm".*?</joint>', text, flags=re.S).group(0)
    gen = re.search(r"\s*<golfpin:torque_generator[^>]*/>", block).group(0)
    return text.replace(block, block.replace(gen, ""))


@pytest.fixture(scope="module")
def five():
    return load_model(FIVE_DOF)


def _first_mesh(gm, **swing):
    problem = SwingProblem(gm, SwingConfig.from_dict({**FIRST_MESH, **swing}))
    solution, timings = solve_swing(problem, verbose=False)
    return problem, solution, build_result(problem, solution, timings)


def test_renamed_joints_give_the_same_optimum():
    """The URDF's joint names are the user's: all four renamed, the first-mesh optimum
    is the default's to 1e-9 m of carry, joint for joint."""
    ref_problem, ref, ref_result = _first_mesh(load_model())
    problem, sol, result = _first_mesh(load_model(text=_renamed(DEFAULT_URDF.read_text())))
    assert problem.gm.actuated == tuple(RENAMES.values())
    assert sol.success and ref.success
    assert abs(result.metrics["carry"] - ref_result.metrics["carry"]) <= 1e-9
    assert set(result.metrics["activation"]) == set(RENAMES.values())
    for old, new in RENAMES.items():
        assert result.metrics["activation"][new]["peak"] == pytest.approx(
            ref_result.metrics["activation"][old]["peak"], rel=1e-9, abs=1e-9)
    np.testing.assert_allclose(result.q, ref_result.q, rtol=0, atol=1e-9)


def test_the_two_dof_shoulder_urdf_is_what_the_model_command_writes(tmp_path, capsys):
    out = tmp_path / "g5.urdf"
    assert main(["model", "--shoulder", "two-dof", "--out", str(out)]) == 0
    assert out.read_text() == FIVE_DOF.read_text() == build_urdf(GolferSpec(shoulder="two-dof"))
    assert "torso, shoulder_plane, shoulder, forearm, wrist" in capsys.readouterr().out


def test_the_two_dof_shoulder_at_zero_tilt_is_the_one_dof_golfer(five):
    """The plane joint sits between the trunk and the arm with a massless link: at zero
    tilt every frame and the mass matrix of the other joints are the four-DoF golfer's."""
    four = load_model()
    i = five.golfer_joints.index("shoulder_plane")
    keep = [k for k in range(five.nq) if k != five.golfer_v_idx[i]]
    rng = np.random.default_rng(3)
    d4, d5 = four.model.createData(), five.model.createData()
    for _ in range(5):
        q4 = four.q_from_angles(rng.uniform(-1.5, 1.5, 4), shaft=rng.uniform(-0.1, 0.1, 2))
        q5 = np.insert(q4, five.golfer_v_idx[i], 0.0)
        pin.framesForwardKinematics(four.model, d4, q4)
        pin.framesForwardKinematics(five.model, d5, q5)
        for frame in ("grip", "face_centre", "head_com"):
            np.testing.assert_allclose(d5.oMf[five.frame_id(frame)].homogeneous,
                                       d4.oMf[four.frame_id(frame)].homogeneous, atol=1e-14)
        M5 = pin.crba(five.model, d5, q5)
        M4 = pin.crba(four.model, d4, q4)
        np.testing.assert_allclose(M5[np.ix_(keep, keep)], np.triu(M4) + np.triu(M4, 1).T,
                                   rtol=1e-12, atol=1e-14)


def test_five_dof_symbolic_dynamics_match_pinocchio(five):
    """The CasADi ABA of the five-DoF golfer against pinocchio.aba, and its net joint
    torques against the Hill law joint by joint (the plane's two-way)."""
    problem = SwingProblem(five, SwingConfig())
    dyn, model = problem.dyn, five.model
    data = model.createData()
    rng = np.random.default_rng(11)
    assert dyn.generators.names == five.actuated and len(five.actuated) == 5
    for _ in range(10):
        q = rng.uniform(-1.0, 1.0, five.nq)
        v = rng.uniform(-20.0, 20.0, five.nq)
        T = rng.uniform(-80.0, 80.0, 5)
        out = dyn.state_derivative.call({"q": q, "v": v, "T_pre": T})
        tau = np.asarray(out["tau"]).ravel()
        expect = -five.stiffness * q - five.damping * v
        act = five.actuated_v_idx
        expect[act] += dyn.generators.torques(T, v[act])
        for _, i, er, lo, hi in five.end_range_joints():
            expect[i] += er.torque(q[i], lo, hi)
        np.testing.assert_allclose(tau, expect, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(np.asarray(out["a"]).ravel(), pin.aba(model, data, q, v, tau),
                                   rtol=1e-9, atol=1e-8)


def test_the_shoulder_plane_pulls_either_way_as_a_two_way_generator(five):
    """The plane's generator is two-way: a pull against the plane's motion is
    eccentric (above the activation), with it concentric (below), in both directions;
    a one-sided generator's scaling follows the joint's speed alone."""
    gens = SwingProblem(five, SwingConfig()).dyn.generators
    plane, shoulder = gens["shoulder_plane"], gens["shoulder"]
    assert plane.two_way and not shoulder.two_way
    k = gens.names.index("shoulder_plane")
    T, w = np.zeros(5), np.zeros(5)
    for pull, speed in ((-50.0, 5.0), (50.0, -5.0)):  # against the motion
        T[k], w[k] = pull, speed
        assert abs(gens.torques(T, w)[k]) > 50.0
    for pull, speed in ((-50.0, -5.0), (50.0, 5.0)):  # with it
        T[k], w[k] = pull, speed
        assert abs(gens.torques(T, w)[k]) < 50.0
    # the same numbers through the problem's bounds: its activation may be negative
    lo, hi = SwingProblem(five, SwingConfig()).activation_range("shoulder_plane")
    assert (lo, hi) == (-1.0, 1.0)


def test_a_swing_with_a_passive_joint_conserves_energy():
    """The forearm without a generator, every activation zero, the shaft undamped and
    hard joint limits: gravity and the shaft's springs are the only forces, so kinetic
    plus potential energy stays constant along the integrated swing."""
    text = _passive_forearm(DEFAULT_URDF.read_text())
    text = re.sub(r'damping="[0-9.e-]+"', 'damping="0"', text)
    gm = load_model(text=text)
    assert gm.actuated == ("torso", "shoulder", "wrist") and "forearm" in gm.golfer_joints
    problem = SwingProblem(gm, SwingConfig(joint_limits="hard"))
    rhs = numeric_rhs(problem, lambda t: np.zeros(3))
    q0, v0 = problem.initial_state()
    v0[gm.golfer_v_idx] = [2.0, -3.0, 5.0, 1.0]  # set it moving, every golfer joint
    model, data = gm.model, gm.model.createData()

    def energy(y):
        q, v = y[:gm.nq], y[gm.nq:]
        spring = 0.5 * float(np.sum(gm.stiffness * q**2))
        return (pin.computeKineticEnergy(model, data, q, v)
                + pin.computePotentialEnergy(model, data, q) + spring)

    sol = solve_ivp(rhs, (0.0, 0.3), np.concatenate([q0, v0]), method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=np.linspace(0.0, 0.3, 31))
    assert sol.success
    e = np.array([energy(y) for y in sol.y.T])
    assert np.ptp(e) <= 1e-6 * abs(e[0])
    forearm = gm.golfer_v_idx[gm.golfer_joints.index("forearm")]
    assert np.ptp(sol.y[forearm]) > 0.1  # the passive joint moves


def test_a_golfer_with_a_passive_joint_solves_and_resimulates():
    """The forearm passive: the optimum has three activations, the forearm moves under
    the others' torques alone, and numeric Pinocchio re-simulates the collocated swing."""
    gm = load_model(text=_passive_forearm(DEFAULT_URDF.read_text()))
    problem, sol, result = _first_mesh(gm)
    assert sol.success
    assert result.actuated == ["torso", "shoulder", "wrist"]
    assert result.tau_pre.shape[1] == 3 and set(result.metrics["activation"]) == {
        "torso", "shoulder", "wrist"}
    assert result.checks["resimulation"]["impact_position_error_mm"] < 1.0
    forearm = result.joint_names.index("forearm")
    assert np.ptp(result.q[:, forearm]) > 0.1


def test_a_task_override_of_a_joint_this_urdf_lacks_is_refused(five, tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[swing.joints.elbow]\nstart_angle = 10\n")
    out = tmp_path / "run"
    assert main(["optimize", "--urdf", str(FIVE_DOF), "--config", str(cfg), "--out", str(out),
                 "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "swing.joints.elbow = 'not a golfer joint of this URDF'" in err
    assert "torso, shoulder_plane, shoulder, forearm, wrist" in err
    assert not out.exists()


def test_a_task_override_moves_the_start():
    """``[swing.joints.<joint>]`` replaces the URDF's start for that joint only."""
    problem = SwingProblem(load_model(), SwingConfig(joints={"shoulder": {
        "start_angle": -20.0, "start_rate": -1.0}}))
    q, v = problem.initial_state()
    gm = problem.gm
    k = gm.golfer_v_idx[gm.golfer_joints.index("shoulder")]
    assert q[k] == pytest.approx(np.radians(-20.0)) and v[k] == -1.0
    torso = gm.golfer_v_idx[0]
    assert q[torso] == pytest.approx(gm.starts["torso"].angle) and v[torso] == 0.0


@pytest.mark.slow
def test_the_five_dof_golfer_optimum_is_a_converged_resimulated_swing(five):
    """The whole refinement on the two-DoF shoulder: converged, the plane inside its
    range, re-simulated by numeric Pinocchio to 1 micrometre at impact."""
    problem = SwingProblem(five, SwingConfig())
    solution, timings = solve_swing(problem, verbose=False)
    result = build_result(problem, solution, timings)
    assert result.success, result.failure
    assert result.checks["resimulation"]["impact_position_error_mm"] < 1e-3
    assert result.solver["max_error"] <= problem.config.refinement.tolerance  # the paper's 1e-5
    i = result.joint_names.index("shoulder_plane")
    lo, hi = five.model.lowerPositionLimit[i], five.model.upperPositionLimit[i]
    assert lo - 1e-9 <= result.q[:, i].min() and result.q[:, i].max() <= hi + 1e-9
    # and the collocated flight agrees with an independent adaptive integration
    assert result.checks["carry_gap_m"] < 0.05


def test_a_urdf_written_before_the_start_element_keeps_its_specs_postures():
    """A URDF without ``<golfpin:start>`` takes the postures of its ``<golfpin:spec>``;
    a joint the spec's posture does not fit starts at rest at 0, and a notice says so."""
    text = re.sub(r"\s*<golfpin:start [^>]*/>", "", DEFAULT_URDF.read_text())
    gm, ref = load_model(text=text), load_model()
    assert gm.starts == ref.starts and gm.unstarted == ()
    assert SwingProblem(gm, SwingConfig()).notices() == []
    no_spec = re.sub(r"\s*<golfpin:spec>.*?</golfpin:spec>", "", text, flags=re.S)
    bare = load_model(text=no_spec)
    assert bare.unstarted == bare.golfer_joints
    notice = SwingProblem(bare, SwingConfig(joints={"torso": {"start_angle": -60}})).notices()
    assert len(notice) == 1 and "shoulder, forearm, wrist: they start at rest" in notice[0]


def test_a_start_at_rest_at_the_address_posture_is_refused_naming_the_fix(tmp_path, capsys):
    """From rest at address the club has no swing to guess and the impact's speeds
    have no derivative: refused in one line (exit 2, nothing written), whether every
    ``<golfpin:start>`` says so or the URDF has none and no spec; one joint moved
    off its address is a swing."""
    from golfpin.errors import SpecError

    text = re.sub(r'<golfpin:start angle="[^"]*" rate="[^"]*" address="([^"]*)"',
                  r'<golfpin:start angle="\1" rate="0" address="\1"', DEFAULT_URDF.read_text())
    no_spec = re.sub(r"\s*<golfpin:start [^>]*/>", "", re.sub(
        r"\s*<golfpin:spec>.*?</golfpin:spec>", "", DEFAULT_URDF.read_text(), flags=re.S))
    for urdf in (text, no_spec):
        gm = load_model(text=urdf)
        assert all(gm.starts.get(j) is None or gm.starts[j].angle == gm.starts[j].address
                   for j in gm.golfer_joints)
        with pytest.raises(SpecError, match="^the start of the downswing = 'the address "
                                            "posture, at rest' is not allowed"):
            SwingProblem(gm, SwingConfig())
    SwingProblem(load_model(text=text), SwingConfig(joints={"torso": {"start_angle": -10}}))
    path, out = tmp_path / "still.urdf", tmp_path / "run"
    path.write_text(text)
    assert main(["optimize", "--urdf", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the start of the downswing" in err
    assert not out.exists()


def test_task_settings_of_a_passive_joint_are_refused_and_a_task_range_only_narrows():
    from golfpin.errors import SpecError

    gm = load_model(text=_passive_forearm(DEFAULT_URDF.read_text()))
    for field in ({"start_activation": [0.5, 0.9]}, {"rtd": False}):
        with pytest.raises(SpecError, match=r"^swing\.joints\.forearm\.\w+ = .* the joint has "
                                            r"no torque generator"):
            SwingProblem(gm, SwingConfig(joints={"forearm": field}))
    wide = SwingProblem(load_model(), SwingConfig(joints={"shoulder": {"range": [-180, 180]}}))
    plain = SwingProblem(load_model(), SwingConfig())
    assert wide.angle_limits("shoulder") == plain.angle_limits("shoulder")
    narrow = SwingProblem(load_model(), SwingConfig(joints={"shoulder": {"range": [-35, 100]}}))
    assert narrow.angle_limits("shoulder") == pytest.approx(np.radians([-35.0, 100.0]))


def test_a_saved_guess_with_other_actuated_joints_is_refused():
    from golfpin.result import ResultError
    from golfpin.swing import result_guess

    problem, solution, result = _first_mesh(load_model())
    passive = SwingProblem(load_model(text=_passive_forearm(DEFAULT_URDF.read_text())),
                           SwingConfig())
    with pytest.raises(ResultError, match="actuated joints"):
        result_guess(passive, result)
