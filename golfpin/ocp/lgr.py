"""Legendre-Gauss-Radau (LGR) points, quadrature weights and differentiation matrices.

Pure numpy. On the reference interval ``tau in [-1, 1]`` the ``n`` (flipped-free,
"left") LGR points are the roots of

.. math:: P_{n-1}(\\tau) + P_n(\\tau) = 0,

where :math:`P_k` is the Legendre polynomial of degree ``k``. The root set always
contains ``tau = -1`` and never ``+1``. The quadrature

.. math:: \\int_{-1}^{1} g(\\tau)\\,d\\tau \\approx \\sum_i w_i\\, g(\\tau_i), \\qquad
          w_1 = \\frac{2}{n^2},\\quad
          w_i = \\frac{1 - \\tau_i}{n^2 P_{n-1}(\\tau_i)^2}\\ (i > 1)

is exact for polynomials of degree ``2 n - 2`` (Abramowitz & Stegun 25.4.31).

In LGR collocation (Garg et al. 2010, GPOPS-II) the state is a polynomial of degree
``n`` interpolating ``n + 1`` *support points*: the ``n`` LGR points and the
non-collocated end ``tau = +1``. The differentiation matrix ``D`` (``n x (n + 1)``)
maps values at the support points to derivatives at the ``n`` collocation points,
exactly for polynomials of degree ``<= n``.

References
----------
Garg, D., Patterson, M., Hager, W. W., Rao, A. V., Benson, D. A., Huntington, G. T.
(2010). A unified framework for the numerical solution of optimal control problems
using pseudospectral methods. Automatica 46(11), 1843-1851.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as npleg

__all__ = [
    "barycentric_weights",
    "differentiation_matrix",
    "integration_matrix",
    "interpolation_matrix",
    "lgr_nodes",
    "lgr_points",
    "lgr_weights",
    "support_points",
]


def _legendre(k: int, x: np.ndarray) -> np.ndarray:
    """Legendre polynomial ``P_k`` at ``x``."""
    c = np.zeros(k + 1)
    c[k] = 1.0
    return npleg.legval(x, c)


@lru_cache(maxsize=64)
def _lgr_cached(n: int) -> tuple[np.ndarray, np.ndarray]:
    if n == 1:
        return np.array([-1.0]), np.array([2.0])
    c = np.zeros(n + 1)
    c[n - 1] = 1.0
    c[n] = 1.0
    roots = np.sort(np.real(npleg.legroots(c)))
    roots[0] = -1.0
    # Newton polish of the interior roots on q(x) = P_{n-1}(x) + P_n(x).
    dc = npleg.legder(c)
    for _ in range(3):
        x = roots[1:]
        roots[1:] = x - npleg.legval(x, c) / npleg.legval(x, dc)
    w = np.empty(n)
    w[0] = 2.0 / n**2
    x = roots[1:]
    w[1:] = (1.0 - x) / (n**2 * _legendre(n - 1, x) ** 2)
    roots.setflags(write=False)
    w.setflags(write=False)
    return roots, w


def lgr_nodes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """LGR points and weights on ``[-1, 1)``.

    Parameters
    ----------
    n : int
        Number of points (>= 1).

    Returns
    -------
    tau : ndarray, shape (n,)
        Roots of ``P_{n-1} + P_n`` in increasing order; ``tau[0] == -1``.
    w : ndarray, shape (n,)
        Quadrature weights; they sum to 2.
    """
    if int(n) != n or n < 1:
        raise ValueError(f"number of LGR points n = {n!r} must be an integer >= 1")
    tau, w = _lgr_cached(int(n))
    return tau.copy(), w.copy()


def lgr_points(n: int) -> np.ndarray:
    """The ``n`` LGR points on ``[-1, 1)`` (see :func:`lgr_nodes`)."""
    return lgr_nodes(n)[0]


def lgr_weights(n: int) -> np.ndarray:
    """The ``n`` LGR quadrature weights (see :func:`lgr_nodes`)."""
    return lgr_nodes(n)[1]


def support_points(n: int) -> np.ndarray:
    """The ``n`` LGR points followed by ``+1``: the state's ``n + 1`` support points."""
    return np.append(lgr_points(n), 1.0)


def barycentric_weights(x: np.ndarray) -> np.ndarray:
    """Barycentric weights ``b_j = 1 / prod_{k != j} (x_j - x_k)`` of distinct points."""
    x = np.asarray(x, dtype=float)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    return 1.0 / np.prod(diff, axis=1)


def interpolation_matrix(support: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Matrix ``L`` with ``L[i, j] = l_j(points[i])`` for the Lagrange basis on ``support``.

    ``L @ values_at_support`` evaluates the interpolating polynomial at ``points``
    (barycentric formula, exact at points that coincide with support points).
    """
    s = np.asarray(support, dtype=float)
    p = np.atleast_1d(np.asarray(points, dtype=float))
    b = barycentric_weights(s)
    diff = p[:, None] - s[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    k = b[None, :] / diff
    L = k / k.sum(axis=1, keepdims=True)
    rows = np.any(exact, axis=1)
    L[rows] = exact[rows].astype(float)
    return L


@lru_cache(maxsize=64)
def _diff_cached(n: int) -> np.ndarray:
    s = support_points(n)
    b = barycentric_weights(s)
    diff = s[:, None] - s[None, :]
    np.fill_diagonal(diff, 1.0)
    full = (b[None, :] / b[:, None]) / diff
    np.fill_diagonal(full, 0.0)
    np.fill_diagonal(full, -full.sum(axis=1))
    D = full[:n, :]
    D.setflags(write=False)
    return D


def differentiation_matrix(n: int) -> np.ndarray:
    """LGR differentiation matrix, shape ``(n, n + 1)``.

    ``D[i, j] = l_j'(tau_i)`` where ``l_j`` is the Lagrange basis polynomial of the
    support points ``(tau_1, ..., tau_n, +1)`` and ``tau_i`` the ``n`` LGR points.
    Rows sum to zero; exact for polynomials of degree ``<= n``.
    """
    lgr_nodes(n)  # validates n
    return _diff_cached(int(n)).copy()


@lru_cache(maxsize=64)
def _integration_cached(n: int) -> np.ndarray:
    tau = lgr_points(n)
    ends = support_points(n)[1:]
    gx, gw = npleg.leggauss(n + 1)
    A = np.empty((n, n))
    for i, b in enumerate(ends):
        q = -1.0 + (b + 1.0) * (gx + 1.0) / 2.0
        A[i] = (b + 1.0) / 2.0 * gw @ interpolation_matrix(tau, q)
    A.setflags(write=False)
    return A


def integration_matrix(n: int) -> np.ndarray:
    """LGR integration matrix, shape ``(n, n)``.

    ``A[i, j] = integral_{-1}^{s_{i+1}} m_j(tau) dtau`` where ``m_j`` is the Lagrange
    basis of the ``n`` LGR points and ``s_{i+1}`` runs over the support points after
    the first (``tau_2, ..., tau_n, +1``). Given derivative values ``f`` at the LGR
    points, ``x(-1) + A @ f`` is the integrated polynomial at those points (used by
    the mesh error estimate and the integral-form defects). Computed with
    Gauss-Legendre quadrature, exact; once per ``n`` (a copy is returned).
    """
    lgr_nodes(n)  # validates n
    return _integration_cached(int(n)).copy()
