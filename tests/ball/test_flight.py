"""Ball flight: vacuum range, mirror symmetry, curve direction, monotone carry,
numpy = CasADi, CasADi gradients = finite differences, smoothing claims."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from golfpin.ball.coefficients import ConstantCoefficients, Lyu2018, SmitsSmith1994
from golfpin.ball.flight import (
    FlightParams,
    carry_function,
    flight_function,
    flight_rhs,
    simulate,
)
from golfpin.ball.launch import DEG, RPM, Launch, launch_vectors, paper_frame, spin_components
from golfpin.ball.params import Air
from golfpin.errors import SpecError

LAW_PARAMS = {
    "smits-smith": FlightParams(law=SmitsSmith1994()),
    "lyu": FlightParams(law=Lyu2018()),
}
PAPER = Launch.from_monitor(68.6, 9.42, 2250, -300, 3.13)  # Section 3.2


def random_launches(rng, n):
    return [Launch.from_monitor(rng.uniform(55, 80), rng.uniform(6, 16), rng.uniform(1800, 3600),
                                rng.uniform(-800, 800), rng.uniform(-5, 5),
                                position=rng.uniform(-1, 1, size=3)) for _ in range(n)]


@pytest.mark.parametrize("vacuum", [FlightParams(law=ConstantCoefficients(0.0, 0.0)),
                                    FlightParams(air=Air(rho=0.0))], ids=["cd=cl=0", "rho=0"])
def test_vacuum_gives_the_textbook_range(vacuum):
    g = vacuum.air.g
    for speed, theta_deg in ((30.0, 45.0), (68.6, 9.42), (50.0, 70.0)):
        th = theta_deg * DEG
        res = simulate(Launch(speed, th, backspin=250.0, position=(0.0, 0.0, 0.1)), vacuum)
        assert abs(res.carry - speed**2 * math.sin(2 * th) / g) < 1e-6
        assert abs(res.apex - (speed * math.sin(th)) ** 2 / (2 * g)) < 1e-6
        assert abs(res.flight_time - 2 * speed * math.sin(th) / g) < 1e-9
        assert abs(res.landing_angle - th) < 1e-9
        assert abs(res.lateral) < 1e-9


def test_vacuum_casadi_carry_is_exact_too():
    # RK4 integrates a quadratic trajectory exactly: the CasADi carry equals the formula.
    cf = carry_function(FlightParams(law=ConstantCoefficients(0.0, 0.0)), n_steps=4)
    launch = Launch(40.0, 30 * DEG, backspin=300.0)
    out = cf(launch.state(), 3.0)
    assert abs(float(out[0]) - 40.0**2 * math.sin(60 * DEG) / 9.81) < 1e-9
    assert abs(float(out[3]) - (40.0 * 0.5) ** 2 / (2 * 9.81)) < 1e-9


@pytest.mark.parametrize("name", sorted(LAW_PARAMS))
def test_mirrored_sidespin_mirrors_the_flight(name):
    params = LAW_PARAMS[name]
    for side, direction in ((600.0, 0.0), (-300.0, 1.0), (900.0, -2.0)):
        a = simulate(Launch.from_monitor(70.0, 11.0, 2500, side, direction), params)
        b = simulate(Launch.from_monitor(70.0, 11.0, 2500, -side, -direction), params)
        assert abs(a.lateral + b.lateral) < 1e-9
        assert abs(a.carry - b.carry) < 1e-9
        assert abs(a.apex - b.apex) < 1e-9
        assert abs(a.lateral) > 0.5  # there is something to mirror


@pytest.mark.parametrize("name", sorted(LAW_PARAMS))
def test_draw_curves_left_fade_right(name):
    params = LAW_PARAMS[name]
    # The paper's shot: pushed 3.13 deg right with 300 rpm of draw spin.
    v0, _ = PAPER.vectors()
    assert v0[1] < 0  # starts right of the target line = toward -y (away from the golfer)
    X, Y, Z = paper_frame(v0)  # the paper's frame: a push right is +Z
    assert Z > 0 and abs(math.degrees(math.atan2(Z, X)) - 3.13) < 1e-12 and Y > 0
    res = simulate(PAPER, params)
    start_line = res.carry * math.tan(PAPER.horizontal)  # where it would land, no curve
    assert res.lateral < start_line - 1.0  # finishes left of its start line
    right_of_start_line = -res.states[:, 1] - res.states[:, 0] * math.tan(PAPER.horizontal)
    assert np.all(right_of_start_line[1:] < 0)  # left of the start line all the way
    straight = simulate(Launch.from_monitor(68.6, 9.42, 2250, -300, 0.0), params)
    assert straight.lateral < -1.0 and straight.states[-1, 1] > 0  # left = toward +y
    fade = simulate(Launch.from_monitor(68.6, 9.42, 2250, +300, 0.0), params)
    assert fade.lateral > 1.0


@pytest.mark.parametrize("name", sorted(LAW_PARAMS))
def test_carry_rises_with_ball_speed(name):
    carries = [simulate(Launch.from_monitor(v, 10.9, 2686), LAW_PARAMS[name]).carry
               for v in np.linspace(40.0, 85.0, 10)]
    assert np.all(np.diff(carries) > 0)


def test_landing_and_apex_events_are_where_they_claim():
    res = simulate(PAPER)
    assert abs(res.states[-1, 2] - PAPER.position[2]) < 1e-9
    assert res.states[-1, 5] < 0
    assert res.apex >= np.max(res.states[:, 2]) - PAPER.position[2] - 1e-12
    assert 0 < res.apex_time < res.flight_time


@pytest.mark.parametrize("name", sorted(LAW_PARAMS))
def test_numpy_and_casadi_agree(name):
    params = LAW_PARAMS[name]
    rng = np.random.default_rng(5)
    f = flight_function(params)
    for _ in range(20):  # the right-hand side, at random states
        x = np.concatenate([rng.normal(size=3), rng.normal(scale=40, size=3),
                            rng.normal(scale=300, size=3)])
        np.testing.assert_allclose(np.asarray(f(x)).ravel(), flight_rhs(x, params),
                                   rtol=1e-12, atol=1e-12)
    cf = carry_function(params)  # the carry, at random launches
    for launch in random_launches(rng, 6):
        ref = simulate(launch, params)
        out = cf(launch.state(), 6.0)
        assert abs(float(out[0]) - ref.carry) < 1e-8 * ref.carry
        assert abs(float(out[1]) - ref.lateral) < 1e-8 * ref.carry
        assert abs(float(out[2]) - ref.flight_time) < 1e-8 * ref.flight_time
        assert abs(float(out[3]) - ref.apex) < 1e-8 * ref.apex
        assert abs(float(out[4]) - ref.landing_angle) < 1e-8


def test_casadi_carry_gradient_matches_finite_differences():
    params = LAW_PARAMS["smits-smith"]
    cf = carry_function(params)
    p = ca.MX.sym("p", 5)  # speed m/s, vertical rad, horizontal rad, backspin, sidespin rad/s
    v, w = launch_vectors(p[0], p[1], p[2], p[3], p[4])
    out = cf(ca.vertcat(0, 0, 0, v, w), 6.0)
    grad = ca.Function("grad", [p], [ca.jacobian(ca.vertcat(out[0], out[1]), p)])
    p0 = np.array([68.6, 9.42 * DEG, 3.13 * DEG, 2250 * RPM, -300 * RPM])
    G = np.asarray(grad(p0))
    steps = np.array([1e-3, 1e-5, 1e-5, 1e-2, 1e-2])
    for i, h in enumerate(steps):
        def metrics(q):
            r = simulate(Launch(q[0], q[1], q[2], q[3], q[4]), params)
            return np.array([r.carry, r.lateral])

        e = np.zeros(5)
        e[i] = h
        fd = (metrics(p0 + e) - metrics(p0 - e)) / (2 * h)
        for j in range(2):  # carry, lateral
            assert abs(G[j, i] - fd[j]) <= 1e-7 * abs(fd[j]) + 1e-9 * np.abs(G[j]).max()
    # and the known physics of the gradient: faster and more to the right -> further right
    assert G[0, 0] > 0 and G[1, 2] > 0 and G[1, 4] > 0


def test_smoothed_laws_stay_close_to_the_published_ones():
    ss = SmitsSmith1994()
    for S in (0.05, 0.1, 0.2, 0.3):
        cl = ss.coefficients(S, 1e5)[1]
        assert abs(cl / (0.54 * S**0.4) - 1) < 0.003  # docstring: 0.3 % at S = 0.05
    S = ca.SX.sym("S")
    dcl = ca.Function("dcl", [S], [ca.gradient(ss.coefficients(S, 1e5)[1], S)])
    assert np.isfinite(float(dcl(0.0))) and float(dcl(0.0)) > 0  # C1 through S = 0
    table = SmitsSmith1994.table_fit()
    for S, cl in ((0.04, 0.10), (0.10, 0.16), (0.20, 0.23), (0.40, 0.33)):
        assert abs(table.coefficients(S, 1e5)[1] - cl) < 0.004
    lyu = Lyu2018()
    Re = ca.SX.sym("Re")
    dcd = ca.Function("dcd", [Re], [ca.gradient(lyu.coefficients(0.1, Re)[0], Re)])
    for R in (lyu.re_switch - 3 * lyu.width, lyu.re_switch + 3 * lyu.width, 60e3, 150e3):
        low = 1.29e-10 * R * R - 2.59e-5 * R + 1.50
        high = 1.91e-11 * R * R - 5.40e-6 * R + 0.56
        published = low if R < lyu.re_switch else high
        assert abs(lyu.coefficients(0.1, R)[0] - published) < 4e-5  # docstring bound
    slopes = [float(dcd(r)) for r in np.linspace(85e3, 100e3, 301)]
    assert np.all(np.isfinite(slopes)) and np.max(np.abs(np.diff(slopes))) < 1e-6


def test_wind_pushes_the_ball():
    calm = simulate(PAPER)
    head = simulate(PAPER, FlightParams(air=Air(wind=(-5.0, 0.0, 0.0))))
    tail = simulate(PAPER, FlightParams(air=Air(wind=(5.0, 0.0, 0.0))))
    right = simulate(PAPER, FlightParams(air=Air(wind=(0.0, -5.0, 0.0))))
    assert head.carry < calm.carry < tail.carry
    assert right.lateral > calm.lateral + 1.0


def test_spin_decomposition_round_trips():
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = rng.uniform([40, 0.05, -0.2, 100, -300], [80, 0.5, 0.2, 400, 300])
        v, w = launch_vectors(*q)
        back, side, rifle = spin_components(v, w)
        np.testing.assert_allclose([np.linalg.norm(v), back, side, rifle],
                                   [q[0], q[3], q[4], 0.0], atol=1e-12)


def test_bad_launch_names_the_field_and_range():
    for kwargs, field in (({"ball_speed": -1.0}, "ball_speed"), ({"launch": float("nan")},
                          "launch"), ({"launch": 95.0}, "launch"),
                          ({"direction": float("inf")}, "direction")):
        args = {"ball_speed": 70.0, "launch": 10.0, "backspin_rpm": 2500.0} | kwargs
        with pytest.raises(SpecError, match=rf"^{field} = .* must be .*\d"):
            Launch.from_monitor(args["ball_speed"], args["launch"], args["backspin_rpm"],
                                direction_deg=args.get("direction", 0.0))
    with pytest.raises(SpecError, match=r"air\.rho"):
        Air(rho=-1.0)
    with pytest.raises(SpecError, match=r"flight\.law"):
        FlightParams(law="smits-smith")


def test_rhs_is_smooth_at_zero_spin_and_matches_the_force_law():
    params = FlightParams(law=SmitsSmith1994())
    x = ca.SX.sym("x", 9)
    jac = ca.Function("rhs_jacobian", [x], [ca.jacobian(flight_rhs(x, params), x)])
    assert np.all(np.isfinite(np.asarray(jac([0, 0, 0, 60.0, 0, 10.0, 0, 0, 0]))))
    # a horizontal ball with pure backspin: drag back, lift up, as the formula says
    v, w = 60.0, 250.0
    xdot = flight_rhs(np.array([0, 0, 0, v, 0, 0, 0, -w, 0]), params)
    ball, air = params.ball, params.air
    # |w| and |v| smoothed as documented: sqrt(a.a + eps^2)
    ws, vs = math.hypot(w, params.spin_eps), math.hypot(v, params.speed_eps)
    S, Re = ball.radius * ws / vs, vs * ball.diameter / air.nu
    cd, cl = params.law.coefficients(S, Re)
    k = 0.5 * air.rho * ball.area / ball.mass
    expected = [-k * cd * vs * v, 0.0, k * cl * vs * v * w / ws - air.g]
    np.testing.assert_allclose(xdot[3:6], expected, rtol=1e-13)
    # and the smoothing changes the published force law by under 1e-10 here
    S0 = ball.radius * w / v
    cd0, cl0 = params.law.coefficients(S0, v * ball.diameter / air.nu)
    np.testing.assert_allclose(xdot[3:6], [-k * cd0 * v * v, 0.0, k * cl0 * v * v - air.g],
                               rtol=1e-10)
    np.testing.assert_allclose(xdot[6:9], [0, 2e-5 * v / ball.radius * w, 0], rtol=1e-9)


def test_a_ball_still_up_at_max_time_is_refused_saying_where_it_is():
    """The paper's drive flies about 6 s; given 1 s it is refused naming the launch,
    with the ball's height and speed at 1 s as the full flight has them."""
    full = simulate(PAPER)
    with pytest.raises(SpecError, match=r"^launch = '68.6 m/s at 9.42 deg, spin ") as info:
        simulate(PAPER, max_time=1.0)
    msg = str(info.value)
    assert "lands within 1 s (after 1 s it is " in msg and "a longer max_time" in msg
    height = float(msg.split("it is ")[1].split(" m up")[0])
    speed = float(msg.split("m up at ")[1].split(" m/s")[0])
    x1 = np.array([np.interp(1.0, full.t, full.states[:, k]) for k in range(9)])
    # printed to the metre: within half a metre (and the interpolation's 1e-3 m)
    assert abs(height - (x1[2] - PAPER.state()[2])) <= 0.501
    assert abs(speed - float(np.linalg.norm(x1[3:6]))) <= 0.501
