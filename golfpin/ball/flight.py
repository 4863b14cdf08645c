"""Ball flight: gravity, drag, lift along w x v, spin decay and wind.

State ``x = [p (3), v (3), w (3)]`` in the world frame (m, m/s, rad/s)::

    dp/dt = v
    dv/dt = -g e_z - k C_D |v_r| v_r + k C_L |v_r| (w x v_r) / |w|,   k = rho A / (2 m)
    dw/dt = -R w |v_r| / r      (or -lam(|v_r|) w for a law with spin_decay_rate)

with ``v_r = v - wind``, ``A = pi r^2``, ``S = r |w| / |v_r|``, ``Re = |v_r| 2 r / nu``
and ``(C_D, C_L, R)`` from a coefficient law (:mod:`golfpin.ball.coefficients`,
:mod:`golfpin.ball.aero`); a law with a ``spin_decay_rate(speed, radius)`` method
sets the decay rate ``lam`` (1/s) itself.
The lift is ``1/2 rho A C_L |v_r|^2`` along ``w_hat x v_r_hat``, so backspin lifts
and sidespin curves the ball (see :mod:`golfpin.ball.launch` for the signs).

One right-hand side, :func:`flight_rhs`, serves numpy (:func:`simulate`, an
adaptive DOP853 integration with landing and apex events) and CasADi
(:func:`flight_function` for a collocation phase, :func:`carry_function` for a
differentiable carry by fixed-step RK4 and a Newton root on the flight time).

Smoothness: ``|v_r|`` and ``|w|`` are taken as ``sqrt(a.a + eps^2)`` with
``FlightParams.speed_eps = 1e-6 m/s`` and ``spin_eps = 1e-3 rad/s`` (0.01 rpm), so
the right-hand side is smooth everywhere, including at zero spin. The relative
change of ``|w|`` is ``eps^2 / (2 |w|^2)``, 9e-12 at 2250 rpm; the force changes
by a few times that (under 1e-10 above 1000 rpm).

Carry is the downrange (``x``) distance from the launch point to where the ball
comes back down to its launch height.

Use as a collocation phase (as :mod:`golfpin.swing` does): states ``x(t)`` (9), dynamics
``flight_function(params)``, free final time ``T`` (bounds about 1 to 15 s), initial
state linked to the impact (``p0`` = ball centre at impact, ``v0, w0`` from
:func:`golfpin.ball.impact.impact`), terminal constraints ``z(T) = z(0)`` and
``v_z(T) <= 0``; the carry is ``x(T) - x(0)`` and ``J = 1 / carry^2`` as in the paper.
The builders below are cached per (frozen, hashable) ``FlightParams``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np

from golfpin.ball._xp import namespace, smooth_norm
from golfpin.ball.aero import ReSpinLaw
from golfpin.ball.launch import YARD, Launch
from golfpin.ball.params import Air, Ball, check_real
from golfpin.errors import SpecError

STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")


@dataclass(frozen=True)
class FlightParams:
    """Everything the flight needs besides the state.

    Parameters
    ----------
    ball : Ball
        Mass and radius.
    air : Air
        Density, viscosity, gravity and wind.
    law : coefficient law
        Any hashable object (a frozen dataclass) with ``coefficients(S, Re) ->
        (C_D, C_L)`` and ``spin_decay`` (and optionally ``spin_decay_rate``); default
        :class:`~golfpin.ball.aero.ReSpinLaw` (``re-spin``).
    speed_eps, spin_eps : float
        Smoothing of ``|v_r|`` (m/s) and ``|w|`` (rad/s), > 0.
    """

    ball: Ball = field(default_factory=Ball)
    air: Air = field(default_factory=Air)
    law: object = field(default_factory=ReSpinLaw)
    speed_eps: float = 1e-6
    spin_eps: float = 1e-3

    def __post_init__(self):
        if not isinstance(self.ball, Ball):
            raise SpecError("flight.ball", self.ball, "a golfpin.ball.Ball")
        if not isinstance(self.air, Air):
            raise SpecError("flight.air", self.air, "a golfpin.ball.Air")
        if not (callable(getattr(self.law, "coefficients", None))
                and hasattr(self.law, "spin_decay")):
            raise SpecError("flight.law", self.law,
                            "a coefficient law with coefficients(S, Re) and spin_decay")
        object.__setattr__(self, "speed_eps",
                           check_real("flight.speed_eps", self.speed_eps, 0, 1, unit="m/s"))
        object.__setattr__(self, "spin_eps",
                           check_real("flight.spin_eps", self.spin_eps, 0, 1, unit="rad/s"))


def flight_rhs(state, params: FlightParams):
    """Time derivative of the flight state (numpy or CasADi).

    Parameters
    ----------
    state : vector (9)
        ``[p, v, w]``: position (m), velocity (m/s), spin (rad/s), world frame.
    params : FlightParams
        Ball, air and coefficient law.

    Returns
    -------
    vector (9)
        ``[dp/dt, dv/dt, dw/dt]``, same kind (numpy or CasADi) as ``state``.
    """
    xp = namespace(state)
    x = xp.asvec(state, 9)
    ball, air = params.ball, params.air
    v, w = x[3:6], x[6:9]
    vr = v - xp.asvec(air.wind, 3)
    speed = smooth_norm(xp, vr, params.speed_eps)
    spin = smooth_norm(xp, w, params.spin_eps)
    S = ball.radius * spin / speed
    Re = speed * ball.diameter / air.nu
    cd, cl = params.law.coefficients(S, Re)
    k = air.rho * ball.area / (2.0 * ball.mass)
    lift_dir = xp.cross(w, vr) / spin  # = |v_r| (w_hat x v_r_hat)
    acc = -k * cd * speed * vr + k * cl * speed * lift_dir
    acc = acc - air.g * xp.asvec([0.0, 0.0, 1.0], 3)
    rate = getattr(params.law, "spin_decay_rate", None)
    if rate is None:  # Smits & Smith's form, R |v_r| / r
        wdot = -(params.law.spin_decay * speed / ball.radius) * w
    else:  # the law's own decay rate (1/s) as a function of |v_r| and the radius
        wdot = -rate(speed, ball.radius) * w
    return xp.concat([v, acc, wdot])


@lru_cache(maxsize=32)
def flight_function(params: FlightParams | None = None, name: str = "ball_flight"):
    """A named CasADi Function ``name(x[9]) -> xdot[9]`` of :func:`flight_rhs` (SX)."""
    params = params if params is not None else FlightParams()
    x = ca.SX.sym("x", 9)
    return ca.Function(name, [x], [flight_rhs(x, params)], ["x"], ["xdot"])


@dataclass(frozen=True, eq=False)
class FlightResult:
    """Landing, apex and trajectory of one flight (SI units, radians).

    Attributes
    ----------
    carry : float
        Downrange (x) distance from launch to where the ball returns to the launch
        height, m.
    lateral : float
        Landing offset from the target line, m, positive right (``-y``).
    distance : float
        Horizontal distance launch to landing, ``hypot(dx, dy)``, m.
    apex : float
        Highest point above the launch height, m.
    apex_time, flight_time : float
        s.
    landing_angle : float
        Descent angle below the horizontal at landing, rad.
    landing_speed : float
        m/s.
    t : ndarray (n,)
        Sample times, s, from 0 to ``flight_time``.
    states : ndarray (n, 9)
        State at ``t``.
    """

    carry: float
    lateral: float
    distance: float
    apex: float
    apex_time: float
    flight_time: float
    landing_angle: float
    landing_speed: float
    t: np.ndarray
    states: np.ndarray

    def summary(self) -> dict:
        """Metrics in report units (m, yd, deg, s)."""
        yd = YARD
        return {
            "carry_m": self.carry,
            "carry_yd": self.carry / yd,
            "lateral_m": self.lateral,
            "distance_m": self.distance,
            "apex_m": self.apex,
            "landing_angle_deg": math.degrees(self.landing_angle),
            "landing_speed_mps": self.landing_speed,
            "flight_time_s": self.flight_time,
        }


def _as_state(launch) -> np.ndarray:
    if isinstance(launch, Launch):
        return launch.state()
    x0 = np.asarray(launch, dtype=float).reshape(-1)
    if x0.shape != (9,) or not np.all(np.isfinite(x0)):
        raise SpecError("flight.state", launch, "9 finite numbers [p, v, w]")
    if x0[5] <= 0.0:
        raise SpecError("flight.state.vz", x0[5], "> 0 m/s (the ball must rise)")
    return x0


def _described(x0: np.ndarray) -> str:
    """A launch state in a launch monitor's words."""
    v, w = x0[3:6], x0[6:9]
    speed = float(np.linalg.norm(v))
    angle = math.degrees(math.atan2(v[2], math.hypot(v[0], v[1])))
    return (f"{speed:.4g} m/s at {angle:.4g} deg, spin {np.linalg.norm(w) * 60 / (2 * math.pi):.5g}"
            " rpm")


def _no_landing(sol, z0: float, max_time: float, params: FlightParams) -> str:
    """Why a flight did not land: where the ball is at the end, its spin ratio and
    the law's coefficients there (a law's fit outside the spin ratios it was measured
    at can hold a ball up, as Lyu's C_L = 1.99 S - 3.25 S^2, negative above S = 0.61,
    does under heavy topspin)."""
    x = sol.y[:, -1]
    vr = x[3:6] - np.asarray(params.air.wind, dtype=float)
    speed = float(np.linalg.norm(vr))
    S = params.ball.radius * float(np.linalg.norm(x[6:9])) / max(speed, 1e-9)
    cd, cl = params.law.coefficients(S, speed * params.ball.diameter / params.air.nu)
    where = (f"after {sol.t[-1]:.3g} s it is {x[2] - z0:.0f} m up at {speed:.0f} m/s, spin "
             f"ratio {S:.2f}, C_D {float(cd):.2f}, C_L {float(cl):.2f}")
    if sol.status < 0:  # the integrator gave up (a state no longer finite, ...)
        why = f"the integration stopped: {sol.message}"
    elif max_time >= 30.0:  # a drive lands in under 10 s
        why = "its coefficients are beyond what the law was fitted to"
    else:
        why = "a longer max_time would let it land"
    return f"a launch whose ball lands within {max_time:g} s ({where}: {why})"


def simulate(launch, params: FlightParams | None = None, *, rtol: float = 1e-11,
             atol: float = 1e-11, max_time: float = 60.0, samples: int = 201) -> FlightResult:
    """Integrate a flight to landing (numpy, scipy DOP853 with events).

    Parameters
    ----------
    launch : Launch or array_like (9)
        Launch conditions or the initial state ``[p, v, w]``.
    params : FlightParams, optional
        Ball, air and law (defaults: :class:`FlightParams`).
    rtol, atol : float
        Integrator tolerances.
    max_time : float
        Give up after this many seconds of flight, s.
    samples : int
        Number of trajectory samples returned (evenly spaced in time).

    Returns
    -------
    FlightResult

    Raises
    ------
    SpecError
        For a bad launch, or a ball that does not land within ``max_time``.
    """
    params = params if params is not None else FlightParams()
    x0 = _as_state(launch)
    z0 = x0[2]

    def rhs(_t, x):
        return flight_rhs(x, params)

    def landing(_t, x):
        return x[2] - z0

    landing.terminal = True
    landing.direction = -1.0

    def apex(_t, x):
        return x[5]

    apex.direction = -1.0

    from scipy.integrate import solve_ivp  # here: 0.5 s of import that `golfpin --help`
    # and the other commands need not pay

    sol = solve_ivp(rhs, (0.0, max_time), x0, method="DOP853", rtol=rtol, atol=atol,
                    events=(landing, apex), dense_output=True)
    if sol.status != 1 or len(sol.t_events[0]) == 0:
        raise SpecError("launch", _described(x0), _no_landing(sol, z0, max_time, params))
    T = float(sol.t_events[0][0])
    xT = sol.y_events[0][0]
    if len(sol.t_events[1]):
        ta, xa = float(sol.t_events[1][0]), sol.y_events[1][0]
    else:  # falls from the start (cannot happen for vz > 0, kept for safety)
        ta, xa = 0.0, x0
    t = np.linspace(0.0, T, samples)
    states = sol.sol(t).T
    states[-1] = xT
    dx, dy = xT[0] - x0[0], xT[1] - x0[1]
    vh = math.hypot(xT[3], xT[4])
    return FlightResult(
        carry=float(dx), lateral=float(-dy), distance=math.hypot(dx, dy),
        apex=float(xa[2] - z0), apex_time=ta, flight_time=T,
        landing_angle=math.atan2(-xT[5], vh), landing_speed=float(np.linalg.norm(xT[3:6])),
        t=t, states=states)


@lru_cache(maxsize=32)
def rk4_function(params: FlightParams | None = None, n_steps: int = 400,
                 name: str = "ball_flight_rk4"):
    """CasADi Function ``name(x0[9], T) -> xT[9]``: ``n_steps`` RK4 steps over [0, T]."""
    params = params if params is not None else FlightParams()
    n_steps = int(check_real("flight.n_steps", n_steps, 1, 100000, lo_open=False))
    f = flight_function(params)
    x0 = ca.SX.sym("x0", 9)
    T = ca.SX.sym("T")
    h = T / n_steps
    x = x0
    for _ in range(n_steps):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return ca.Function(name, [x0, T], [x], ["x0", "T"], ["xT"])


@lru_cache(maxsize=32)
def carry_function(params: FlightParams | None = None, n_steps: int = 400,
                   name: str = "ball_carry"):
    """A differentiable carry: CasADi Function of the launch state.

    ``name(x0[9], T_guess) -> (carry, lateral, flight_time, apex, landing_angle, xT[9])``.
    The flight is ``n_steps`` RK4 steps over ``[0, T]``; ``T`` solves
    ``z(T) = z(0)`` by Newton's method from ``T_guess`` (CasADi ``rootfinder``), and
    the apex time solves ``v_z = 0`` from ``T_guess / 2``. Gradients follow from the
    implicit function theorem, so they are exact for the discretised flight.

    ``T_guess`` must be past the apex and near the landing (within about a
    quarter of the flight time); :func:`simulate` gives one, and 6 s suits any
    driver launch. With 400 steps the carry agrees with :func:`simulate` to
    about 1e-9 m (Smits & Smith) and 2e-8 m (Lyu, whose blended drag varies
    faster) for drives; the error falls as ``n_steps^-4`` (scripts/bench_flight.py).

    For an optimiser prefer a collocation phase on :func:`flight_function`
    (as :mod:`golfpin.swing` does); this function is the cross-check and a cheap carry for studies.
    """
    params = params if params is not None else FlightParams()
    step = rk4_function(params, n_steps)
    x0 = ca.MX.sym("x0", 9)
    tg = ca.MX.sym("T_guess")
    T = ca.MX.sym("T")
    opts = {"abstol": 1e-13, "max_iter": 50}
    land = ca.Function("landing_residual", [T, x0], [step(x0, T)[2] - x0[2]])
    top = ca.Function("apex_residual", [T, x0], [step(x0, T)[5]])
    T_land = ca.rootfinder("landing_time", "newton", land, opts)(tg, x0)
    T_top = ca.rootfinder("apex_time", "newton", top, opts)(0.5 * tg, x0)
    xT = step(x0, T_land)
    z_top = step(x0, T_top)[2]
    carry = xT[0] - x0[0]
    lateral = -(xT[1] - x0[1])
    landing_angle = ca.atan2(-xT[5], ca.sqrt(xT[3] ** 2 + xT[4] ** 2))
    return ca.Function(
        name, [x0, tg], [carry, lateral, T_land, z_top - x0[2], landing_angle, xT],
        ["x0", "T_guess"], ["carry", "lateral", "flight_time", "apex", "landing_angle", "xT"])
