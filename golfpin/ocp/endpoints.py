"""Derivatives of the endpoint part of the NLP (events, Mayer term), built once a problem.

The events and the Mayer term read only a phase's endpoint quantities (its times,
states at both ends, parameters, controls at both ends); on a mesh these are a
linear function ``e = c + E z`` of the NLP variable (slices of the scaled variables
and the extrapolation of the last interval's controls). So with

.. math:: L_e(e) = \\omega\\, \\mathrm{mayer}(e) + \\lambda^T \\mathrm{events}(e)

the endpoint part of the Lagrangian's Hessian is :math:`E^T \\nabla^2 L_e\\, E` and the
events' Jacobian :math:`J_e E`. ``nabla^2 L_e`` and ``J_e`` depend on the problem, not
on the mesh: they are differentiated once, on symbols of the endpoint quantities,
and kept on the problem (:func:`endpoint_derivatives`), where differentiating the
events anew on every mesh cost 0.09 s a mesh on the swing (its impact and launch
events), whatever the mesh's size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca

from golfpin.ocp.problem import Endpoints, PhaseEnd, Problem, ProblemError

__all__ = ["EndpointDerivatives", "endpoint_derivatives", "endpoint_vector", "on_mesh"]

_FIELDS = ("t0", "tf", "x0", "xf", "p", "u0", "uf")


@dataclass
class EndpointDerivatives:
    """``hessian(e, omega, lam)`` and ``jacobian(e)`` of one problem.

    ``e`` stacks per phase ``t0, tf, x0, xf, p, u0, uf`` (unscaled); ``omega`` weighs
    the Mayer term and ``lam`` the events' rows (unscaled: the NLP's multipliers
    divided by the events' scales); ``hessian`` gives the full Hessian of ``L_e``,
    ``jacobian`` the Jacobian of the events stacked in declaration order. ``key`` is
    what they were built from (the phases' sizes, the event and Mayer functions).
    """

    hessian: ca.Function
    jacobian: ca.Function
    key: tuple


def _sizes(problem: Problem) -> tuple:
    return tuple((ph.name, len(ph.states), len(ph.controls), len(ph.parameters))
                 for ph in problem.phases)


def endpoint_vector(ends: dict[str, PhaseEnd]) -> ca.MX:
    """The endpoint quantities of ``ends`` (one :class:`PhaseEnd` per phase, in the
    problem's order) stacked as :class:`EndpointDerivatives` expects."""
    return ca.vertcat(*[ca.vec(getattr(end, f)) for end in ends.values() for f in _FIELDS])


def endpoint_derivatives(problem: Problem) -> EndpointDerivatives:
    """The problem's :class:`EndpointDerivatives`, built on its first call and kept on
    the problem (rebuilt when its phases' sizes, events or Mayer term change).

    Raises
    ------
    ProblemError
        When a phase has named integrals (they couple every point: the endpoint part
        is then not a function of the endpoint quantities alone).
    """
    key = (_sizes(problem), tuple(e[1] for e in problem.events), problem.mayer)
    cached = problem.__dict__.get("_endpoint_derivatives")
    if cached is not None and len(cached.key) == len(key) and all(
            a is b if callable(b) else a == b for a, b in zip(cached.key, key, strict=True)):
        return cached
    if any(ph.integrals for ph in problem.phases):
        raise ProblemError("endpoint derivatives: named integrals couple every point")
    ends, parts = {}, []
    for ph in problem.phases:
        nx, nu, npar = len(ph.states), len(ph.controls), len(ph.parameters)
        s = {f: ca.MX.sym(f"{ph.name}.{f}", n) for f, n in zip(
            _FIELDS, (1, 1, nx, nx, npar, nu, nu), strict=True)}
        ends[ph.name] = PhaseEnd(ph, s["t0"], s["tf"], s["x0"], s["xf"], s["p"],
                                 ca.MX(0, 1), s["u0"], s["uf"])
        parts += [s[f] for f in _FIELDS]
    e = ca.vertcat(*parts)
    ep = Endpoints(ends)
    events = [ca.vec(fun(ep)) for _, fun, *_ in problem.events]
    ev = ca.vertcat(*events) if events else ca.MX(0, 1)
    omega, lam = ca.MX.sym("omega"), ca.MX.sym("lam", ev.numel())
    lag = omega * ca.vec(problem.mayer(ep)) if problem.mayer is not None else ca.MX(0)
    if ev.numel():
        lag = lag + ca.dot(lam, ev)
    out = EndpointDerivatives(
        ca.Function("endpoint_hessian", [e, omega, lam], [ca.hessian(lag, e)[0]],
                    ["e", "omega", "lam"], ["hessian"]),
        ca.Function("endpoint_jacobian", [e], [ca.jacobian(ev, e)], ["e"], ["jacobian"]),
        key)
    problem.__dict__["_endpoint_derivatives"] = out
    return out


def on_mesh(derivs: EndpointDerivatives, e: ca.MX, z: ca.MX, omega: ca.MX, lam: ca.MX,
            event_scale: Sequence[float] | ca.DM) -> tuple[ca.MX, ca.MX]:
    """``(E^T H E, diag(1/scale) J E)`` on a mesh: the endpoint Hessian (full) and the
    scaled events' Jacobian by ``z``, for the endpoint vector ``e`` (linear in ``z``),
    the Mayer weight ``omega`` and the NLP's event multipliers ``lam``."""
    inv = 1.0 / ca.DM(event_scale)
    E = ca.Function("endpoint_map", [z], [ca.jacobian(e, z)])(ca.DM.zeros(z.numel()))
    hess, jac = derivs.hessian(e, omega, lam * inv), derivs.jacobian(e)
    return ca.mtimes(E.T, ca.mtimes(hess, E)), ca.mtimes(ca.diag(inv), ca.mtimes(jac, E))
