"""The Hessian of the NLP's Lagrangian, assembled from per-point Hessians.

CasADi builds the Hessian of an MX NLP by propagating sparsity patterns and seeds
through the whole graph; for the collocation NLP that costs time roughly quadratic
in the number of points (measured: 0.8 s at 140 points, 6 s at 500, per mesh) and
adds seed overhead to every evaluation. Yet the NLP is a sum of per-point terms:
with ``y_k = (x_k, u_k, p, t0, tf)`` (scaled) the nonlinear part of the Lagrangian
of a phase is

.. math:: \\sum_k \\phi(y_k; s_k, \\alpha_k, v_k, \\mu_k), \\quad
   \\phi = -(t_f - t_0)\\alpha_k \\lambda^{d\\,T}_k S_x^{-1} f(y_k)
           + \\lambda^{p\\,T}_k S_c^{-1} g(y_k)
           + (t_f - t_0) v_k \\omega^T q(y_k),

(defect multipliers ``lambda^d``, path multipliers ``lambda^p``, the objective's
weight ``omega`` on the Lagrange integrand), and the defects' ``X D`` part is
linear. So the Hessian is the sum of the mapped per-point Hessian of ``phi`` (a
small function, built once per phase from the point function's SX source and
compiled on its own, so the point function's library needs no second derivatives,
:mod:`golfpin.ocp.compiled`) scattered into place, plus the Hessian of the endpoint part
(events and Mayer term), which touches only the endpoint variables and is
differentiated once a problem (:mod:`golfpin.ocp.endpoints`).

Named integrals read by endpoint functions couple all points (their Hessian is
dense), so a problem with named integrals keeps CasADi's own Hessian.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import scipy.sparse as sps

from golfpin.ocp.compiled import mapped

__all__ = ["PointBlock", "lagrangian_hessian", "point_hessian"]


def csc_sparsity(m: sps.spmatrix) -> ca.Sparsity:
    """CasADi's sparsity of a scipy CSC matrix with sorted indices, from one list
    (``Sparsity.compressed``: 40 % faster than from two, 11 against 18 ms at 210 000
    nonzeros)."""
    return ca.Sparsity.compressed([m.shape[0], m.shape[1]] + m.indptr.tolist()
                                  + m.indices.tolist())


@dataclass
class PointBlock:
    """What :func:`lagrangian_hessian` needs of one phase.

    Attributes
    ----------
    fun : casadi.Function
        The point function ``(x, u, p, t) -> (xdot, path, integrand)``.
    nx, nu, np, n : int
        Sizes; ``n`` collocation points.
    x_index, u_index : ndarray, shape (n, nx), (n, nu)
        Indices in ``z`` of each point's states and controls.
    p_index : ndarray
        Indices of the parameters.
    t0_index : int
    tf_index : ndarray, shape (n,)
        Index of the final time each point reads (``tf`` or its block's copy,
        :attr:`golfpin.ocp.Problem.time_blocks`).
    scale, shift : ndarray
        ``w = shift + scale * z`` for ``(x, u, p, t0, tf)`` of one point.
    fractions, alpha, weights : ndarray, shape (n,)
        ``s_k``, ``h_k / 2`` and the quadrature weights ``v_k``.
    state_scale : ndarray, shape (nx,)
        Defect scaling.
    path_scale : ndarray, shape (ng,)
        Path constraint scaling (the same at every point).
    defect_rows : slice
        The defects in ``g`` (``nx x n``, column ``k`` = point ``k``).
    path_rows : list of slice
        Each path constraint's block in ``g`` (``m x n``), in point-function order.
    lagrange : bool
        The phase has Lagrange terms (its last integrand is in the objective).
    defect_map : casadi.DM or None
        For integral-form defects, the ``n x n`` block-diagonal integration matrix
        ``A`` that maps their multipliers to the per-point ones of ``phi``
        (``lambda^d = lambda^int A``); None for differential defects.
    """

    fun: ca.Function
    nx: int
    nu: int
    np: int
    n: int
    x_index: np.ndarray
    u_index: np.ndarray
    p_index: np.ndarray
    t0_index: int
    tf_index: np.ndarray
    scale: np.ndarray
    shift: np.ndarray
    fractions: np.ndarray
    alpha: np.ndarray
    weights: np.ndarray
    state_scale: np.ndarray
    path_scale: np.ndarray
    defect_rows: slice
    path_rows: list
    lagrange: bool
    defect_map: ca.DM | None = None


def point_indices(b: PointBlock) -> np.ndarray:
    """``(n, ny)``: per point the indices in ``z`` of its ``y = (x, u, p, t0, tf)``."""
    return np.column_stack([b.x_index, b.u_index, np.tile(b.p_index, (b.n, 1)),
                            np.full((b.n, 1), b.t0_index),
                            np.broadcast_to(b.tf_index, (b.n,))[:, None]])


def point_hessian(b: PointBlock, fun: ca.Function | None = None) -> ca.Function:
    """``(y, c, mu) -> Hessian of phi w.r.t. y`` at one point (module docstring).

    ``c = (s, alpha, v)``; ``mu`` stacks the point's defect and path multipliers and
    the objective's weight. Built on ``fun`` (default ``b.fun``); an SX ``fun`` gives
    an SX function that can be compiled. It depends on the problem's scaling, not on
    the mesh.
    """
    fun = fun if fun is not None else b.fun
    sym = ca.SX if fun.is_a("SXFunction") else ca.MX
    ny = b.nx + b.nu + b.np + 2
    ng, nq = fun.numel_out(1), fun.numel_out(2)
    y = sym.sym("y", ny)
    c = sym.sym("c", 3)  # s, alpha, v
    mu = sym.sym("mu", b.nx + ng + 1)  # defect, path multipliers, objective weight
    w = ca.DM(b.shift) + ca.DM(b.scale) * y
    x, u = w[: b.nx], w[b.nx: b.nx + b.nu]
    p = w[b.nx + b.nu: b.nx + b.nu + b.np]
    t0, tf = w[ny - 2], w[ny - 1]
    dt = tf - t0
    f, g, q = fun(x, u, p, t0 + dt * c[0])
    phi = -dt * c[1] * ca.dot(mu[: b.nx] / ca.DM(b.state_scale), f)
    if ng:
        phi += ca.dot(mu[b.nx: b.nx + ng] / ca.DM(b.path_scale), g)
    if b.lagrange:
        phi += dt * c[2] * mu[-1] * q[nq - 1]
    hess = ca.hessian(phi, y)[0]
    return ca.Function(f"{fun.name()}_hessian", [y, c, mu], [hess], ["y", "c", "mu"],
                       ["hessian"])


def _scatter(b: PointBlock, sp: ca.Sparsity):
    """Rows, columns (upper triangle) in ``z`` and positions in the mapped output."""
    rows, cols = (np.asarray(v) for v in sp.get_triplet())
    idx = point_indices(b)
    gr, gc = idx[:, rows], idx[:, cols]  # (n, nnz) global row and column
    pos = np.arange(b.n * rows.size).reshape(b.n, rows.size)
    keep = gr <= gc
    return gr[keep], gc[keep], pos[keep]


def lagrangian_hessian(z: ca.MX, blocks: Sequence[PointBlock], endpoint_hessian: ca.MX,
                       lam_f: ca.MX, lam_g: ca.MX, objective_scale: float,
                       point_hessians: Sequence[ca.Function | None] | None = None
                       ) -> ca.Function:
    """``nlp_hess_l(x, p, lam_f, lam_g) -> upper triangle of the Lagrangian's Hessian``.

    Parameters
    ----------
    z : casadi.MX
        The NLP variable.
    blocks : sequence of PointBlock
        One per phase.
    endpoint_hessian : casadi.MX
        The ``nz x nz`` Hessian of ``lam_f * mayer / objective_scale + lam_events'
        events(z)`` (:func:`golfpin.ocp.endpoints.on_mesh`).
    lam_f, lam_g : casadi.MX
        The symbols for the objective and constraint multipliers.
    objective_scale : float
        The NLP minimises ``objective / objective_scale``.
    point_hessians : sequence of casadi.Function or None, optional
        Per block, a (compiled) :func:`point_hessian`; built from the block's
        point function where None.

    Returns
    -------
    casadi.Function
        With Ipopt's ``hess_lag`` signature (for the ``nlpsol`` option).
    """
    nz = z.numel()
    rows, cols, values = [], [], []
    offset = 0
    given = list(point_hessians) if point_hessians is not None else [None] * len(blocks)
    for b, hfun in zip(blocks, given, strict=True):
        hfun = hfun if hfun is not None else point_hessian(b)
        idx = point_indices(b)
        Y = ca.reshape(z[idx.ravel().tolist()], idx.shape[1], b.n)
        C = ca.DM(np.vstack([b.fractions, b.alpha, b.weights]))
        lam_d = ca.reshape(lam_g[b.defect_rows], b.nx, b.n)
        if b.defect_map is not None:
            lam_d = ca.mtimes(lam_d, b.defect_map)
        paths = [ca.reshape(lam_g[r], (r.stop - r.start) // b.n, b.n) for r in b.path_rows]
        M = ca.vertcat(lam_d, *paths, ca.repmat(lam_f / objective_scale, 1, b.n))
        H = mapped(hfun, b.n)(Y, C, M)
        sp = hfun.sparsity_out(0)
        r, c, pos = _scatter(b, sp)
        rows.append(r)
        cols.append(c)
        values.append(H.nz[:])
        values_pos = pos + offset
        offset += b.n * sp.nnz()
        values[-1] = (values[-1], values_pos)
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    vals = ca.vertcat(*[v for v, _ in values])
    pos = np.concatenate([p for _, p in values])
    # pattern of the summed blocks, and which entry each block nonzero adds to
    pattern = sps.csc_matrix((np.ones(r.size), (r, c)), shape=(nz, nz))
    pattern.sum_duplicates()
    pattern.sort_indices()
    key = pattern.indices.astype(np.int64) + nz * np.repeat(
        np.arange(nz, dtype=np.int64), np.diff(pattern.indptr))
    slot = np.searchsorted(key, r.astype(np.int64) + nz * c.astype(np.int64))
    gather = sps.csc_matrix((np.ones(r.size), (slot, pos)), shape=(key.size, offset))
    sp = csc_sparsity(pattern)
    G = ca.DM(csc_sparsity(gather), gather.data.tolist())
    points = ca.MX(sp, ca.mtimes(G, vals))
    ends = ca.triu(endpoint_hessian)
    p = ca.MX.sym("p", 0)
    return ca.Function("nlp_hess_l", [z, p, lam_f, lam_g], [ca.triu(points + ends)],
                       ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
