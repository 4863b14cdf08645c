"""The paper's swing problem stated in :mod:`golfpin.ocp` terms.

Two phases, linked as GPOPS-II links phases:

``swing``
    states ``q_<joint>``, ``v_<joint>`` for every joint of the golfer and shaft and
    the activation torques ``T_<joint>`` (N m) of the actuated joints; controls their rates
    ``dT_<joint>`` (N m/s), bounded by the rate-of-torque-development limits of
    Table 2 (and, with the implicit dynamics, the joint accelerations ``a_<joint>``).
    The net golfer torque is the Hill-scaled activation (paper Eq. 7); the shaft
    joints carry their springs and dampers. The initial state is the golfer's own
    (``<golfpin:start>``), or what ``[swing.joints]`` sets.
``flight``
    the ball's position, velocity and spin (:data:`golfpin.ball.flight.STATE_NAMES`)
    from impact until it comes back to its launch height.

The link is the impact: the ball, placed where its surface touches the face centre
at the end of the swing (inside the paper's window), takes the velocity and spin
that the impulse-momentum model gives for the head's state. Objective
``J = 1 / X^2`` with ``X`` the downrange carry.

Every vector of a phase is addressed through the handles of :class:`SwingVariables`
and :class:`FlightVariables`, never by position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from golfpin.ball.coefficients import law_by_name
from golfpin.ball.contact_laws import tangential_by_name
from golfpin.ball.flight import STATE_NAMES as FLIGHT_STATES
from golfpin.ball.flight import FlightParams, flight_function
from golfpin.ball.impact import (
    ConstantRestitution,
    ImpactModel,
    impact,
)
from golfpin.ball.launch import RPM
from golfpin.ball.params import Ball
from golfpin.club import FACE_TO_HEAD
from golfpin.dynamics import SwingDynamics, swing_dynamics
from golfpin.errors import SpecError
from golfpin.model import START_RATE_LIMIT, GolferModel
from golfpin.ocp import LGR, Group, Phase, Problem
from golfpin.swing.config import SwingConfig
from golfpin.swing.guess import address_angles

#: The passive moment (N m) at which a passive joint's end range has its hard safety
#: bound (a joint with a generator uses its generator's bound; est.: Table 2's distal
#: bound).
PASSIVE_SAFETY_MOMENT = 90.0


@dataclass(frozen=True)
class SwingVariables:
    """Handles of the swing phase's variables.

    ``q``, ``v``: joint angles (rad) and rates (rad/s), every joint in model order;
    ``T``: the golfer's activation torques (N m); controls ``dT`` (N m/s) and, with
    the implicit dynamics, ``a`` (rad/s^2; ``None`` otherwise).
    """

    q: Group
    v: Group
    T: Group
    dT: Group
    a: Group | None


@dataclass(frozen=True)
class FlightVariables:
    """Handles of the flight phase's states: position ``r`` (m), velocity ``vel``
    (m/s), spin ``w`` (rad/s), and the single ``x`` (downrange), ``z`` (height) and
    ``vz`` (vertical velocity) that the events read."""

    r: Group
    vel: Group
    w: Group
    x: object
    z: object
    vz: object


def _assemble(n: int, parts) -> ca.SX:
    """A column of ``n`` entries from ``(group, expression)`` pairs placed by the
    groups' indices (every entry must be covered once)."""
    out: list = [None] * n
    for group, expr in parts:
        for k, i in enumerate(group.indices):
            out[i] = expr[k]
    if any(e is None for e in out):
        raise ValueError("a phase vector entry is not covered")
    return ca.vertcat(*out)


class SwingProblem:
    """The paper's swing problem over one golfer model.

    Parameters
    ----------
    gm : GolferModel
        The golfer (default URDF if built with :func:`golfpin.model.load_model`).
    config : SwingConfig, optional
    design : golfpin.design.Design, optional
        Design fields as static parameters of the swing phase (``design_<field>``, the
        offset ``p - p0`` from the design's values, in the field's unit, bounded by its
        ``lower``/``upper``): the model's numbers follow them (:mod:`golfpin.design`).
    """

    def __init__(self, gm: GolferModel, config: SwingConfig | None = None, design=None):
        self.gm = gm
        self.config = config or SwingConfig()
        self.design = design
        if design is not None and self.config.activation == "eq1":
            raise SpecError("swing.activation", "eq1", "collocation with design fields (the "
                            "Eq. 1 baseline holds its own timings as parameters)")
        if design is None:
            self.dyn = swing_dynamics(gm, two_way=self.config.generators == "two-way",
                                      passive=self.config.joint_limits == "passive")
        else:
            self.dyn = SwingDynamics(gm, two_way=self.config.generators == "two-way",
                                     passive=self.config.joint_limits == "passive",
                                     design=design)
        self.joint_names = [gm.model.names[j] for j in range(1, gm.model.njoints)]
        self.ball = Ball()
        tangential = tangential_by_name(self.config.tangential)
        self.impact_model = ImpactModel(ball=self.ball,
                                        restitution=ConstantRestitution(self.config.restitution),
                                        tangential=tangential)
        self.flight_params = FlightParams(ball=self.ball, law=law_by_name(self.config.law))
        self._check_initial_state()
        self._declared, self.vars = self._swing_phase()
        _, self.flight_vars = self._flight_phase()

    @property
    def nq(self) -> int:
        return self.gm.nq

    def angle_bounds(self, joint: str) -> tuple[float, float]:
        """The bounds (rad) the swing phase puts on joint ``joint``'s angle: the URDF's
        limits (moved out to the passive moment's safety range where the joint has
        one, :meth:`passive_range`), the shoulder's backswing bound, widened to the
        start where it sits on a limit."""
        var = self._declared.states[self._declared.index("state", f"q_{joint}")]
        return var.lower, var.upper

    def notices(self) -> list[str]:
        """Warnings about the model and configuration together, one line each: a
        URDF without passive end ranges (written before they existed) solved with
        ``joint_limits = "passive"`` has hard limits only, and with a free downswing
        the refinement may stall on the wrist's limit (docs/choices.md)."""
        out = []
        unstarted = [j for j in self.gm.unstarted if self.config.joint(j).start_angle is None]
        if unstarted:
            n = len(unstarted)
            out.append(f"the URDF gives no start posture (<golfpin:start>) for "
                       f"{', '.join(unstarted)}: {'it starts' if n == 1 else 'they start'}"
                       " at rest at 0 deg; add one, or set [swing.joints.<joint>] start_angle")
        if self.config.joint_limits == "passive" and not self.gm.end_range:
            out.append("the URDF has no <golfpin:end_range>, so every joint limit is "
                       "hard; with the free "
                       "downswing time its refinement may stall on the wrist's limit: "
                       "rebuild the URDF with `golfpin model` or set [swing] "
                       "downswing_time = [0.15, 0.30]")
        return out

    def passive_range(self, joint: str) -> tuple[float, float] | None:
        """Where the passive end-range moment of ``joint`` equals its generator's torque
        bound (rad; 90 N m for a passive joint, est.), or None if the joint has hard
        limits (``joint_limits = "hard"`` or no ``<golfpin:end_range>``): the swing's
        hard bounds on that joint."""
        if not self.dyn.passive:
            return None
        for name, _, er, lo, hi in self.gm.end_range_joints():
            if name == joint:
                gens = self.dyn.generators
                bound = gens.bounds[gens.names.index(joint)] if joint in gens.names \
                    else PASSIVE_SAFETY_MOMENT
                reach = er.width * math.log(max(bound / er.moment, 1.0))
                return lo - reach, hi + reach
        return None

    def angle_limits(self, joint: str) -> tuple[float, float]:
        """The bounds (rad) the task puts on ``joint``'s angle before the start is
        admitted: the passive end range's safety bounds, else the URDF's limits, within
        ``[swing.joints.<joint>] range`` where it is given (a task can narrow the golfer's
        range of motion, never widen it)."""
        safety = self.passive_range(joint)
        if safety is not None:
            lo, hi = safety
        else:
            m, i = self.gm.model, self.gm.model.joints[self.gm.model.getJointId(joint)].idx_v
            lo, hi = float(m.lowerPositionLimit[i]), float(m.upperPositionLimit[i])
        task = self.config.joint(joint).range
        if task is not None:
            t_lo, t_hi = math.radians(task[0]), math.radians(task[1])
            if t_lo >= hi or t_hi <= lo:
                raise SpecError(f"swing.joints.{joint}.range", list(task),
                                f"a range overlapping the joint's own [{math.degrees(lo):.4g}, "
                                f"{math.degrees(hi):.4g}] deg")
            lo, hi = max(lo, t_lo), min(hi, t_hi)
        return lo, hi

    def start(self, joint: str) -> tuple[float, float]:
        """Angle (rad) and rate (rad/s) of golfer joint ``joint`` at the start of the
        downswing: ``[swing.joints.<joint>]``'s, else the URDF's ``<golfpin:start>``."""
        task, own = self.config.joint(joint), self.gm.starts.get(joint)
        angle = math.radians(task.start_angle) if task.start_angle is not None else (
            own.angle if own is not None else 0.0)
        rate = task.start_rate if task.start_rate is not None else (
            own.rate if own is not None else 0.0)
        return angle, rate

    def start_activation(self, joint: str) -> tuple[float, float]:
        """Bounds on ``joint``'s initial activation, fractions of its torque bound."""
        own = self.config.joint(joint).start_activation
        return own if own is not None else self.config.initial_activation

    def activation_range(self, joint: str) -> tuple[float, float]:
        """Bounds on ``joint``'s activation over the swing, fractions of its bound:
        ``[swing] activation_range``; a joint whose own generator is two-way (the
        two-DoF shoulder's plane) pulls either way, so (-hi, hi)."""
        lo, hi = self.config.activation_range
        gens = self.dyn.generators
        if gens.generators[gens.names.index(joint)].two_way and lo >= 0:
            return -hi, hi
        return lo, hi

    def _check_initial_state(self):
        known = list(self.gm.golfer_joints)
        for name, _ in self.config.joints:
            if name not in known:
                raise SpecError(f"swing.joints.{name}", "not a golfer joint of this URDF",
                                f"one of its golfer joints ({', '.join(known)})")
        tol = 1e-9  # rad: the URDF prints its limits to 12 digits
        for name in known:
            angle, _ = self.start(name)
            lo, hi = self.angle_limits(name)
            task = self.config.joint(name)
            where = ("within the task's range" if task.range is not None
                     else "within the passive end range's safety bounds"
                     if self.passive_range(name) else "within the URDF's range of motion")
            if not lo - tol <= angle <= hi + tol:
                field = (f"swing.joints.{name}.start_angle" if task.start_angle is not None
                         else f"the start of joint '{name}' (<golfpin:start angle>)")
                raise SpecError(field, round(math.degrees(angle), 6),
                                f"{where} [{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg")
        for name in known:
            task = self.config.joint(name)
            if name not in self.gm.actuated:
                for what in ("start_activation", "rtd"):
                    if getattr(task, what) is not None:
                        raise SpecError(f"swing.joints.{name}.{what}", getattr(task, what),
                                        "left out: the joint has no torque generator "
                                        "(a passive joint of this URDF)")
        for name in self.gm.actuated:
            fa, fb = self.start_activation(name)
            lo, hi = self.activation_range(name)
            if not lo <= fa <= fb <= hi:
                raise SpecError(f"swing.joints.{name}.start_activation", [fa, fb],
                                f"inside the joint's activation range [{lo:g}, {hi:g}]")
        # From rest at address the club has no swing to guess, and the impact's speeds
        # and directions (square roots, atan2) have no derivative at zero velocity.
        if all(abs(self.start(name)[0] - address) <= tol and self.start(name)[1] == 0.0
               for name, address in zip(known, address_angles(self.gm), strict=True)):
            raise SpecError("the start of the downswing", "the address posture, at rest",
                            "away from the address in at least one golfer joint (set "
                            "<golfpin:start angle> or [swing.joints.<joint>] start_angle)")

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (rad) and rates (rad/s) at the start of the downswing (shaft at
        rest), in model order."""
        q, v = np.zeros(self.nq), np.zeros(self.nq)
        for name, i in zip(self.gm.golfer_joints, self.gm.golfer_v_idx, strict=True):
            q[i], v[i] = self.start(name)
        return q, v

    # ---------------------------------------------------------------- launch
    def launch(self, q, v):
        """Ball centre at impact (m) and the :class:`~golfpin.ball.impact.ImpactResult`
        for the joint angles ``q`` and rates ``v`` at impact (numpy or CasADi).

        The head is free during the half-millisecond contact (the shaft cannot carry
        load that fast): its CoM velocity, angular velocity, orientation, mass and
        inertia come from the URDF; the contact is the face centre; the ball's
        centre sits one radius out along the face normal.
        """
        symbolic = isinstance(q, ca.MX | ca.SX)
        extra = {} if self.design is None else {"design": np.zeros(self.design.size)}
        out = self.dyn.clubhead(q=q, v=v, **extra)
        if not symbolic:
            out = {k: np.asarray(val, dtype=float).squeeze() for k, val in out.items()}
        return self._launch(out, symbolic)

    def _launch(self, out: dict, symbolic: bool, numbers=None):
        """:meth:`launch` from the outputs of ``dyn.clubhead`` (``numbers``: the
        design's expressions of the head's mass, inertia and face offset)."""
        R = ca.mtimes(out["face_R"], ca.DM(FACE_TO_HEAD)) if symbolic \
            else out["face_R"] @ FACE_TO_HEAD
        mass, inertia, offset = self.gm.head_mass, self.gm.head_inertia, self.gm.face_from_com
        if numbers is not None:
            mass = numbers.value(("head_mass",), mass)
            inertia = numbers.value(("head_inertia",), inertia)
            offset = numbers.value(("face_from_com",), offset)
        if isinstance(inertia, ca.SX):
            F = ca.DM(FACE_TO_HEAD)
            inertia, r_contact = ca.mtimes([F, inertia, F]), ca.mtimes(F, offset)
        else:
            inertia = FACE_TO_HEAD @ inertia @ FACE_TO_HEAD
            r_contact = ca.mtimes(ca.DM(FACE_TO_HEAD), offset) if isinstance(offset, ca.SX) \
                else FACE_TO_HEAD @ offset
        res = impact(out["head_com_vel"], out["head_omega"], R, mass, inertia,
                     r_contact, np.array([1.0, 0.0, 0.0]), self.impact_model)
        centre = out["face_pos"] + self.ball.radius * out["face_normal"]
        return centre, res

    def launch_function(self) -> ca.Function:
        """``launch(q, v) -> (centre, v_ball, w_ball, sidespin, sole_z)`` for the joint
        state at impact (SX, so the NLP can be expanded); ``sole_z`` is the height of
        the club's sole (m)."""
        q, v = ca.SX.sym("q", self.nq), ca.SX.sym("v", self.nq)
        if self.design is None:
            out = self.dyn.clubhead(q=q, v=v)  # one kinematics pass
            centre, res = self._launch(out, symbolic=True)
            inputs, names = [q, v], ["q", "v"]
        else:  # ``launch(q, v, design)``
            d = ca.SX.sym("design", self.design.size)
            out = self.dyn.clubhead(q=q, v=v, design=d)
            centre, res = self._launch(out, symbolic=True,
                                       numbers=self.design.expressions(d))
            inputs, names = [q, v, d], ["q", "v", "design"]
        return ca.Function("launch", inputs, [centre, res.v_ball, res.w_ball, res.sidespin,
                                              out["sole_pos"][2]],
                           names, ["centre", "v_ball", "w_ball", "sidespin", "sole_z"])

    # ---------------------------------------------------------------- phases
    def _swing_phase(self) -> tuple[Phase, SwingVariables]:
        cfg, gm, m = self.config, self.gm, self.gm.model
        swing = Phase("swing", LGR(cfg.swing_intervals, cfg.swing_degree))
        q0, v0 = self.initial_state()
        golfer = set(gm.golfer_v_idx.tolist())
        q, v = [], []
        for i, name in enumerate(self.joint_names):
            lo, hi = self.angle_limits(name) if i in golfer else (
                float(m.lowerPositionLimit[i]), float(m.upperPositionLimit[i]))
            # a start on a limit (the paper's wrist) is inside it despite the URDF's rounding
            lo, hi = min(lo, float(q0[i])), max(hi, float(q0[i]))
            q.append(swing.state(f"q_{name}", lo, hi, initial=float(q0[i]),
                                 scale=1.0 if i in golfer else 0.05))
        for i, name in enumerate(self.joint_names):
            vmax = START_RATE_LIMIT if i in golfer else 50.0
            v.append(swing.state(f"v_{name}", -vmax, vmax, initial=float(v0[i]),
                                 scale=20.0 if i in golfer else 2.0))
        gens = self.dyn.generators
        T = []
        for name, bound in zip(gens.names, gens.bounds, strict=True):
            (lo, hi), (fa, fb) = self.activation_range(name), self.start_activation(name)
            T.append(swing.state(f"T_{name}", lo * bound, hi * bound,
                                 initial=(fa * bound, fb * bound), scale=bound))
        dT = []
        for name, rtd in zip(gens.names, gens.rtd, strict=True):
            limit = rtd if cfg.joint(name).rtd is not False else 10 * rtd
            dT.append(swing.control(f"dT_{name}", -limit, limit, scale=limit))
        a = None
        if cfg.implicit:
            a = swing.group([swing.control(f"a_{name}", -1e5, 1e5,
                                           scale=500.0 if i in golfer else 2000.0)
                             for i, name in enumerate(self.joint_names)])
        d = self.design
        if d is not None:  # the design's offsets from its values, in the fields' units
            for name, p0, lo, hi, step in zip(d.names, d.values, d.lower, d.upper, d.steps(),
                                              strict=True):
                swing.parameter(f"design_{name}", lo - p0, hi - p0, scale=step, guess=0.0)
        return swing, SwingVariables(swing.group(q), swing.group(v), swing.group(T),
                                     swing.group(dT), a)

    def _flight_phase(self) -> tuple[Phase, FlightVariables]:
        cfg = self.config
        flight = Phase("flight", LGR(cfg.flight_intervals, cfg.flight_degree))
        scales = (100.0, 10.0, 10.0, 50.0, 10.0, 20.0, 100.0, 100.0, 300.0)
        bounds = ((-50, 500), (-200, 200), (-1, 100), (-10, 150), (-80, 80), (-80, 80),
                  (-2000, 2000), (-2000, 2000), (-2000, 2000))
        h = {name: flight.state(name, lo, hi, scale=sc)
             for name, sc, (lo, hi) in zip(FLIGHT_STATES, scales, bounds, strict=True)}
        fv = FlightVariables(flight.group([h["x"], h["y"], h["z"]]),
                             flight.group([h["vx"], h["vy"], h["vz"]]),
                             flight.group([h["wx"], h["wy"], h["wz"]]), h["x"], h["z"], h["vz"])
        return flight, fv

    # ---------------------------------------------------------------- the OCP
    def build(self) -> Problem:
        """The two-phase :class:`~golfpin.ocp.Problem`."""
        cfg = self.config
        swing, sv = self._swing_phase()
        swing.time(initial=0.0, final=cfg.downswing_time, duration=cfg.downswing_time)
        if cfg.implicit:
            explicit = self.swing_ode()
            swing.dynamics(self.implicit_ode(),
                           estimate=lambda x, u, p, t: explicit(x, sv.dT.of(u), p, t))
            residual = self.dynamics_residual()
            if self.design is None:
                swing.path(lambda x, u, p, t: residual(x, u), 0.0, 0.0,
                           name="inverse dynamics", scale=50.0)
            else:
                swing.path(lambda x, u, p, t: residual(x, u, p), 0.0, 0.0,
                           name="inverse dynamics", scale=50.0)
        else:
            swing.dynamics(self.swing_ode())

        flight, fv = self._flight_phase()
        flight.time(initial=cfg.downswing_time, final=(cfg.downswing_time[0],
                                                       cfg.downswing_time[1] + cfg.flight_time[1]),
                    duration=cfg.flight_time)
        fl = flight_function(self.flight_params)
        flight.dynamics(lambda x, u, p, t: fl(x))

        problem = Problem([swing, flight], objective_scale=1.0 / 200.0**2,
                          time_blocks=cfg.time_blocks)
        launch = self.launch_function()
        radius = self.ball.radius

        def at_impact(ep):
            extra = [] if self.design is None else [ep["swing"].p]
            return launch(ep["swing"].final(sv.q), ep["swing"].final(sv.v), *extra)

        def link(ep):
            centre, v_ball, w_ball = at_impact(ep)[:3]
            f0 = ep["flight"]
            return ca.vertcat(f0.initial(fv.r) - centre, f0.initial(fv.vel) - v_ball,
                              f0.initial(fv.w) - w_ball)

        problem.event(link, name="impact")
        problem.event(lambda ep: ep["flight"].t0 - ep["swing"].tf, name="impact time")

        def window(ep):
            out = at_impact(ep)
            centre = out[0]
            return ca.vertcat(centre[0], -centre[1], centre[2] - radius, out[4])

        problem.event(window, [cfg.ball_downrange[0], cfg.ball_perpendicular[0],
                               cfg.ball_height[0], 0.0],
                      [cfg.ball_downrange[1], cfg.ball_perpendicular[1], cfg.ball_height[1],
                       np.inf], name="ball window and sole above ground",
                      scale=[0.1, 0.1, 0.1, 0.1])
        side = cfg.max_sidespin * RPM
        problem.event(lambda ep: at_impact(ep)[3], -side, side, name="sidespin",
                      scale=side or 1.0)
        problem.event(lambda ep: ep["flight"].final(fv.z) - ep["flight"].initial(fv.z),
                      name="landing")
        # ... on the way down, not at the launch
        problem.event(lambda ep: ep["flight"].final(fv.vz), -np.inf, 0.0, name="descending",
                      scale=10.0)
        problem.minimize(lambda ep: 1.0 / (ep["flight"].final(fv.x)
                                           - ep["flight"].initial(fv.x)) ** 2)
        if cfg.activation == "eq1":  # the paper's Eq. 1: the same problem, timings only
            from golfpin.swing.eq1 import add_eq1
            add_eq1(self, problem, swing, sv)
        return problem

    # ---------------------------------------------------------------- dynamics
    def _symbols(self, explicit: bool):
        sv = self.vars
        nx = len(sv.q) + len(sv.v) + len(sv.T)
        nu = len(sv.dT) + (0 if explicit or sv.a is None else len(sv.a))
        npar = 0 if self.design is None else self.design.size
        return (ca.SX.sym("x", nx), ca.SX.sym("u", nu), ca.SX.sym("p", npar), ca.SX.sym("t"))

    def implicit_ode(self) -> ca.Function:
        """``(x, u, p, t) -> xdot``: ``q' = v``, ``v' = a``, ``T' = dT`` with ``a`` and
        ``dT`` controls (implicit form)."""
        sv = self.vars
        x, u, p, t = self._symbols(explicit=False)
        xdot = _assemble(x.numel(), [(sv.q, sv.v.of(x)), (sv.v, sv.a.of(u)),
                                     (sv.T, sv.dT.of(u))])
        return ca.Function("swing_ode_implicit", [x, u, p, t], [xdot],
                           ["x", "u", "p", "t"], ["xdot"])

    def dynamics_residual(self) -> ca.Function:
        """``(x, u) -> RNEA(q, v, a) - tau(q, v, T)`` (N m), zero on the dynamics."""
        sv = self.vars
        x, u, p, _ = self._symbols(explicit=False)
        q, v = sv.q.of(x), sv.v.of(x)
        extra = [] if self.design is None else [p]
        tau = self.dyn.joint_torques(q, v, sv.T.of(x), *extra)
        r = self.dyn.inverse_dynamics(q, v, sv.a.of(u), *extra) - tau
        names = ["x", "u"] + (["p"] if extra else [])
        return ca.Function("dynamics_residual", [x, u, *extra], [r], names, ["residual"])

    def swing_ode(self) -> ca.Function:
        """``(x, u, p, t) -> xdot`` of the swing phase with ``u = dT`` (explicit: the ABA
        of :attr:`golfpin.dynamics.SwingDynamics.state_derivative` in the defects)."""
        sv = self.vars
        x, u, p, t = self._symbols(explicit=True)
        extra = [] if self.design is None else [p]
        qdot, a, _ = self.dyn.state_derivative(sv.q.of(x), sv.v.of(x), sv.T.of(x), *extra)
        xdot = _assemble(x.numel(), [(sv.q, qdot), (sv.v, a), (sv.T, sv.dT.of(u))])
        return ca.Function("swing_ode", [x, u, p, t], [xdot], ["x", "u", "p", "t"], ["xdot"])
