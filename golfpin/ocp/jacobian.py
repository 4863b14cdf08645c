"""The Jacobian of the NLP's constraints, assembled from per-point Jacobians.

CasADi's Jacobian of the MX NLP colours the constraint Jacobian and sweeps the whole
graph once per colour (measured on the swing: 13 ms a call at 583 points, three
times the Hessian assembled in :mod:`golfpin.ocp.hessian`). Yet every row of ``g`` is
one of:

- a phase's defects, ``(X D - (tf - t0) F M) / S_x``: the ``X D`` part is linear (a
  constant Jacobian), and point ``k``'s ``(tf - t0) f(y_k)`` enters the rows of its
  interval with the weights ``-M[k, j] / S_x`` (``M = diag(h/2)`` for differential
  defects, ``(diag(h/2) A)^T`` for integral ones);
- a path constraint ``g(y_k) / S_c`` at one point;
- a phase's duration, or a copy of its final time tied to ``tf``
  (:attr:`golfpin.ocp.Problem.time_blocks`; linear);
- an event, a function of the endpoint variables only.

So the Jacobian is a constant, plus the mapped per-point Jacobian of
``[(tf - t0) f; g]`` with respect to ``y_k = (x_k, u_k, p, t0, tf)`` (scaled; ``tf``
the copy point ``k`` reads),
scattered with those weights, plus the events' Jacobian (differentiated once a problem,
:mod:`golfpin.ocp.endpoints`). The per-point
Jacobian is built once per phase from the point function's SX source and compiled on
its own, like the per-point Hessian.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np
import scipy.sparse as sps

from golfpin.ocp.compiled import mapped
from golfpin.ocp.hessian import PointBlock, csc_sparsity, point_indices

__all__ = ["constraint_jacobian", "point_jacobian"]


def point_jacobian(b: PointBlock, fun: ca.Function | None = None) -> ca.Function:
    """``(y, s) -> d[(tf - t0) f; g]/dy`` at one point (``y`` scaled, ``s`` the
    point's fraction of the phase). Built on ``fun`` (default ``b.fun``); an SX
    ``fun`` gives an SX function that can be compiled. Mesh-independent."""
    fun = fun if fun is not None else b.fun
    sym = ca.SX if fun.is_a("SXFunction") else ca.MX
    ny = b.nx + b.nu + b.np + 2
    y, s = sym.sym("y", ny), sym.sym("s")
    w = ca.DM(b.shift) + ca.DM(b.scale) * y
    x, u = w[: b.nx], w[b.nx: b.nx + b.nu]
    p = w[b.nx + b.nu: b.nx + b.nu + b.np]
    t0, tf = w[ny - 2], w[ny - 1]
    f, g, _ = fun(x, u, p, t0 + (tf - t0) * s)
    jac = ca.jacobian(ca.vertcat((tf - t0) * f, g), y)
    return ca.Function(f"{fun.name()}_jacobian", [y, s], [jac], ["y", "s"], ["jacobian"])


def _weights(b: PointBlock) -> sps.csr_matrix:
    """``W[k, j]``: the weight of point ``k``'s ``(tf - t0) f`` in defect column ``j``
    (before the state scaling)."""
    if b.defect_map is None:
        return sps.diags(b.alpha, format="csr")
    sp = b.defect_map.sparsity()  # A[j, k]
    A = sps.csc_matrix((np.asarray(b.defect_map.nonzeros()), sp.row(), sp.colind()),
                       shape=(sp.size1(), sp.size2()))
    return (sps.diags(b.alpha) @ A).T.tocsr()


def constraint_jacobian(z: ca.MX, ng: int, blocks: Sequence[PointBlock],
                        point_jacobians: Sequence[ca.Function | None], linear: ca.MX,
                        events: tuple[np.ndarray, ca.MX] | None) -> ca.MX:
    """The ``ng x nz`` Jacobian of the constraints (module docstring).

    Parameters
    ----------
    z : casadi.MX
        The NLP variable.
    ng : int
        Number of constraints.
    blocks : sequence of PointBlock
        One per phase.
    point_jacobians : sequence of casadi.Function or None
        Per block a (compiled) :func:`point_jacobian`; built from the block's point
        function where None.
    linear : casadi.MX
        An ``ng``-vector, linear in ``z``, holding every row's linear part (the
        defects' ``X D / S_x``, the durations) and zero elsewhere.
    events : (ndarray, casadi.MX) or None
        The event rows in ``g`` and their (scaled) Jacobian by ``z``
        (:func:`golfpin.ocp.endpoints.on_mesh`); None without events.
    """
    nz = z.numel()
    rows, cols, weights, sources = [], [], [], []  # entry = weight * source value
    values, offset = [], 0
    for b, jfun in zip(blocks, point_jacobians, strict=True):
        jfun = jfun if jfun is not None else point_jacobian(b)
        idx = point_indices(b)
        Y = ca.reshape(z[idx.ravel().tolist()], idx.shape[1], b.n)
        V = mapped(jfun, b.n)(Y, ca.DM(b.fractions).T)
        values.append(ca.vec(V.nz[:]))
        sp = jfun.sparsity_out(0)
        r, c = (np.asarray(v) for v in sp.get_triplet())
        nnz = r.size
        pos = offset + np.arange(b.n * nnz).reshape(b.n, nnz)  # (point, entry)
        offset += b.n * nnz
        gcol = idx[:, c]  # (point, entry)
        # defects: entries of f (r < nx) spread over the interval's columns
        fe = np.flatnonzero(r < b.nx)
        W = _weights(b).tocoo()  # (k, j, w)
        k_of, j_of, w_of = W.row, W.col, W.data
        for e in fe:
            i = r[e]
            rows.append(b.defect_rows.start + i + b.nx * j_of)
            cols.append(gcol[k_of, e])
            weights.append(-w_of / b.state_scale[i])
            sources.append(pos[k_of, e])
        # path constraints: entries of g (r >= nx) at their own point
        start = 0
        for prow in b.path_rows:
            m = (prow.stop - prow.start) // b.n
            for e in np.flatnonzero((r >= b.nx + start) & (r < b.nx + start + m)):
                k = r[e] - b.nx
                rows.append(prow.start + (k - start) + m * np.arange(b.n))
                cols.append(gcol[:, e])
                weights.append(np.full(b.n, 1.0 / b.path_scale[k]))
                sources.append(pos[:, e])
            start += m
    # the events' Jacobian (endpoint variables only, differentiated once a problem)
    if events is not None:
        ev_rows, je = events
        er, ec = (np.asarray(v) for v in je.sparsity().get_triplet())
        rows.append(ev_rows[er])
        cols.append(ec)
        weights.append(np.ones(er.size))
        sources.append(offset + np.arange(er.size))
        values.append(ca.vec(je.nz[:]))
        offset += er.size
    # the constant part: the linear rows' Jacobian, evaluated once
    lin = ca.Function("linear_jacobian", [z], [ca.jacobian(linear, z)])(np.zeros(nz))
    lr, lc = (np.asarray(v) for v in lin.sparsity().get_triplet())
    lv = np.asarray(lin.nonzeros())
    r_all = np.concatenate(rows + [lr]).astype(np.int64)
    c_all = np.concatenate(cols + [lc]).astype(np.int64)
    pattern = sps.csc_matrix((np.ones(r_all.size), (r_all, c_all)), shape=(ng, nz))
    pattern.sum_duplicates()
    pattern.sort_indices()
    key = pattern.indices.astype(np.int64) + ng * np.repeat(
        np.arange(nz, dtype=np.int64), np.diff(pattern.indptr))
    slot = np.searchsorted(key, r_all + ng * c_all)
    n_var = sum(x.size for x in rows)
    gather = sps.csc_matrix((np.concatenate(weights), (slot[:n_var],
                                                        np.concatenate(sources))),
                            shape=(key.size, offset))
    const = np.zeros(key.size)
    np.add.at(const, slot[n_var:], lv)
    sp = csc_sparsity(pattern)
    gather.sort_indices()
    G = ca.DM(csc_sparsity(gather), gather.data.tolist())
    return ca.MX(sp, ca.DM(const.tolist()) + ca.mtimes(G, ca.vertcat(*values)))
