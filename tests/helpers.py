"""Shared helpers for the tests (no fixtures with hidden state)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from golfpin.model import GolferModel


def clamped_shaft(gm: GolferModel):
    """The shaft alone, clamped at the grip: the golfer joints locked at zero.

    Returns the reduced model, its data, and the stiffness of its joints (N m/rad).
    """
    m = gm.model
    locked = [m.getJointId(n) for n in gm.golfer_joints]
    red = pin.buildReducedModel(m, locked, np.zeros(m.nq))
    k = np.array([gm.stiffness[m.joints[m.getJointId(red.names[j])].idx_v]
                  for j in range(1, red.njoints)])
    return red, red.createData(), k


def mass_matrix(model, data, q) -> np.ndarray:
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


def assert_assembled_derivatives_equal_casadis(tr, seed: int = 1) -> None:
    """The transcription ``tr``'s assembled Lagrangian Hessian and constraint Jacobian
    equal CasADi's AD of its whole NLP at a random point and multipliers."""
    import casadi as ca

    rng = np.random.default_rng(seed)
    z = rng.uniform(0.1, 0.4, tr.layout.size)
    lam = rng.normal(size=tr.lbg.size)
    ref_h = ca.nlpsol("s", "ipopt", tr.nlp, {"print_time": False}).get_function("nlp_hess_l")
    a = np.asarray(ca.densify(ref_h(z, [], 0.7, lam)))
    b = np.asarray(ca.densify(tr.hessian(z, [], 0.7, lam)))
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(a))))
    ref_j = ca.Function("r", [tr.nlp["x"]], [ca.jacobian(tr.nlp["g"], tr.nlp["x"])])
    a = np.asarray(ca.densify(ref_j(z)))
    b = np.asarray(ca.densify(tr.jacobian(z, [])[1]))
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-13 * max(1.0, np.max(np.abs(a))))
