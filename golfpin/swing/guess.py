"""A first guess for the swing problem, from its bounds and the address posture.

The guess is kinematic, as first guesses for direct collocation usually are: the
golfer's joints move from the start of the downswing to the address posture (where
the golfer set the club behind the ball) at constant angular acceleration, the
shaft straight, each activation rising at its RTD limit; the implicit dynamics
take the accelerations of that motion. The NLP then makes it dynamic.

A forward simulation under full activations is the obvious alternative and a worse
one: it rolls the forearm more than 130 deg past square, and where the forearm's
range admits that, Ipopt finds a poor local optimum (19 m/s against 43 m/s on the
first mesh). From the kinematic guess the forearm's ranges of motion give one
optimum.
"""

from __future__ import annotations

import math

import numpy as np

from golfpin.ball.flight import STATE_NAMES as FLIGHT_STATES
from golfpin.ball.flight import simulate
from golfpin.ball.launch import RPM
from golfpin.ocp import Problem

#: Duration of the guessed downswing (s), clipped to the problem's bounds: skilled
#: golfers take 0.2 to 0.3 s; the paper's optimum takes 0.243 s (est.).
GUESS_DURATION = 0.25


def address_angles(gm) -> np.ndarray:
    """The golfer joints' angles at address (rad, chain order): each joint's
    ``<golfpin:start address>`` (0 where the URDF gives none)."""
    return np.array([gm.starts[name].address if name in gm.starts else 0.0
                     for name in gm.golfer_joints])


def heuristic_guess(problem, rate_factors=None, n: int = 41) -> dict:
    """The kinematic first guess (module docstring) and the flight of a typical driver
    launch (70 m/s, 12 deg, 2500 rpm) from where the ball then sits.

    Parameters
    ----------
    problem : golfpin.swing.SwingProblem
    rate_factors : sequence of floats, optional
        Scale the activation ramps, one factor per actuated joint (default 1):
        perturbed starts for the robustness check.
    n : int
        Samples of the swing and of the flight.

    Returns
    -------
    dict
        ``{"swing": (t, states, controls), "flight": (t, states)}`` with times (s) and
        ``{variable name: samples}`` dictionaries.
    """
    cfg, sv, gm = problem.config, problem.vars, problem.gm
    gens = problem.dyn.generators
    bounds, rtd = np.asarray(gens.bounds), np.asarray(gens.rtd)
    if rate_factors is not None:
        rtd = rtd * np.asarray(rate_factors, dtype=float)
    lo, hi = (np.array(x) for x in zip(*(problem.activation_range(n) for n in gens.names),
                                       strict=True))
    start_hi = np.array([problem.start_activation(n)[1] for n in gens.names])

    tf = float(np.clip(GUESS_DURATION, *cfg.downswing_time))
    t = np.linspace(0.0, tf, n)
    s = t / tf
    q0, v0 = problem.initial_state()
    Q, V, A = np.tile(q0, (n, 1)), np.zeros((n, gm.nq)), np.zeros((n, gm.nq))
    gidx = gm.golfer_v_idx
    # q(t) = q0 + v0 t + c (t / tf)^2 reaches the address angles at tf
    c = address_angles(gm) - q0[gidx] - v0[gidx] * tf
    Q[:, gidx] = q0[gidx] + np.outer(t, v0[gidx]) + np.outer(s**2, c)
    V[:, gidx] = v0[gidx] + np.outer(2 * s / tf, c)
    A[:, gidx] = 2 * c / tf**2
    T = np.clip(start_hi * bounds + np.outer(t, rtd), lo * bounds, hi * bounds)
    dT = np.where(T < hi * bounds - 1e-9, rtd, 0.0)
    states = {}
    for group, values in ((sv.q, Q), (sv.v, V), (sv.T, T)):
        states.update({name: values[:, k] for k, name in enumerate(group.names)})
    controls = {name: dT[:, k] for k, name in enumerate(sv.dT.names)}
    if sv.a is not None:
        controls.update({name: A[:, k] for k, name in enumerate(sv.a.names)})

    centre = np.asarray(problem.dyn.clubhead(q=Q[-1], v=V[-1])["face_pos"]).ravel()
    v_ball, angle = 70.0, math.radians(12.0)
    launch = np.concatenate([centre, [v_ball * math.cos(angle), 0.0, v_ball * math.sin(angle)],
                             [0.0, -2500 * RPM, 0.0]])  # backspin is about -y
    fl = simulate(launch, problem.flight_params)
    ft = np.linspace(0.0, fl.flight_time, n)
    flight = {name: np.interp(ft, fl.t, fl.states[:, k]) for k, name in enumerate(FLIGHT_STATES)}
    return {"swing": (t, states, controls), "flight": (tf + ft, flight)}


def apply_guess(ocp: Problem, guess: dict) -> None:
    """Set the phases' initial guesses from :func:`heuristic_guess` or
    :func:`result_guess`."""
    t, states, controls = guess["swing"]
    ocp.phase("swing").guess(time=t, states=states, controls=controls)
    ft, flight = guess["flight"]
    ocp.phase("flight").guess(time=ft, states=flight)


def result_meshes(result) -> dict | None:
    """The meshes a saved result's optimum lives on (``solver.meshes``), by phase, or
    None for a result that does not record them."""
    from golfpin.ocp.mesh import Mesh

    saved = (result.solver or {}).get("meshes")
    if not isinstance(saved, dict):
        return None
    try:
        return {name: Mesh(tuple(m["breakpoints"]), tuple(m["degrees"]))
                for name, m in saved.items()}
    except (KeyError, TypeError, ValueError):
        return None


def result_guess(problem, result) -> dict:
    """The initial guess from a saved result: another design's optimum (a neighbour in
    a sweep or a fit) or an earlier run of the same one. Returns what
    :func:`heuristic_guess` returns, for :func:`apply_guess`.

    The swing's states come from the result's dense grid (angles, rates, activations,
    its end included), its controls from the collocation grid (activation rates and,
    when the result has them and the problem is implicit, the accelerations; else
    the accelerations are the rates' differences on the dense grid); the flight from
    the result's ball arrays. Times are the result's own (the new problem's bounds
    clip them). The joints must be the problem's, by name and order, and so must the
    actuated ones (the activations' columns).

    Raises
    ------
    golfpin.result.ResultError
        When the result's joints are not the problem's.
    """
    from golfpin.result import ResultError

    sv, fv = problem.vars, problem.flight_vars
    joints = list(problem.joint_names)
    if list(result.joint_names) != joints:
        raise ResultError(f"the result's joints {list(result.joint_names)} are not this "
                          f"model's {joints}: its optimum cannot be this model's guess")
    actuated = list(problem.gm.actuated)
    if result.actuated and list(result.actuated) != actuated:
        raise ResultError(f"the result's actuated joints {list(result.actuated)} are not "
                          f"this model's {actuated}: its activations cannot be this "
                          "model's guess")
    result.check_arrays(problem.nq, {"v": problem.nq, "tau_pre": len(sv.T.names)})
    for name in ("u_colloc", "t_colloc"):
        if name not in result.arrays or not np.all(np.isfinite(result.arrays[name])):
            raise ResultError(f"result array '{name}' is missing or has non-finite values")
    t, q, v, T = (np.asarray(result.arrays[k], dtype=float) for k in ("t", "q", "v", "tau_pre"))
    states = {}
    for group, values in ((sv.q, q), (sv.v, v), (sv.T, T)):
        states.update({name: values[:, k] for k, name in enumerate(group.names)})
    u = np.asarray(result.arrays["u_colloc"], dtype=float)
    tu = np.asarray(result.arrays["t_colloc"], dtype=float)[: u.shape[0]]
    # the controls at the collocation points, on the dense grid for the guess
    nrate = len(sv.dT.names)
    controls = {name: np.interp(t, tu, u[:, k]) for k, name in enumerate(sv.dT.names)}
    if sv.a is not None:
        if u.shape[1] == nrate + len(sv.a.names):
            acc = np.column_stack([np.interp(t, tu, u[:, nrate + k])
                                   for k in range(len(sv.a.names))])
        else:  # an explicit-dynamics result: no accelerations stored
            acc = np.gradient(v, t, axis=0)
        controls.update({name: acc[:, k] for k, name in enumerate(sv.a.names)})
    tb = np.asarray(result.arrays["ball_t"], dtype=float) + t[-1]
    flight = {}
    for group, key in ((fv.r, "ball_pos"), (fv.vel, "ball_vel"), (fv.w, "ball_spin")):
        values = np.asarray(result.arrays[key], dtype=float)
        flight.update({name: values[:, k] for k, name in enumerate(group.names)})
    return {"swing": (t, states, controls), "flight": (tb, flight)}
