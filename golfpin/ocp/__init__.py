"""Generic optimal control by Legendre-Gauss-Radau collocation (no golf in here).

State a :class:`Problem` of :class:`Phase` objects, pick the method per phase
(:class:`LGR`), solve with :func:`solve` (one CasADi NLP, exact Hessian,
Ipopt, ph mesh refinement) and read the :class:`Solution`.

Example: the brachistochrone (minimum time, tf = 1.8016 s)::

    import casadi as ca
    from golfpin.ocp import LGR, Ipopt, Phase, Problem, Refinement

    ph = Phase("slide", LGR(intervals=10, degree=4))      # per-interval degrees allowed
    ph.state("x", 0, 10, initial=0.0, final=10.0)         # bounds, initial/final value
    ph.state("y", 0, 10, initial=10.0, final=5.0)
    ph.state("v", 0, 100, initial=0.0, scale=10.0)        # user scale (else from bounds)
    ph.control("theta", 0.01, 3.13)
    ph.time(initial=0.0, final=(0.5, 10.0))               # free final time in bounds
    ph.dynamics(lambda x, u, p, t: ca.vertcat(            # or a casadi.Function(x,u,p,t)
        x[2] * ca.sin(u[0]), -x[2] * ca.cos(u[0]), 9.80665 * ca.cos(u[0])))
    prob = Problem([ph], mayer=lambda ep: ep["slide"].tf)
    sol = solve(prob, ipopt=Ipopt(tol=1e-8), refinement=Refinement(tolerance=1e-5))
    sol.success, sol.status, sol.objective                # True, 'Solve_Succeeded', 1.8016
    sol.time, sol.states["v"], sol.controls["theta"]      # on the collocation grid
    sol.value("theta", 0.9)                               # Lagrange interpolation
    sol.mesh_history[-1].max_error, sol.resimulate().max_error

Several phases: ``Problem([a, b])``, ``prob.link("a", "b", g, lower, upper)`` with
``g(xf_a, x0_b, p_a, p_b)``, ``prob.event(fun(ep), lower, upper)`` on endpoints
(``ep["b"].final("x")``, ``ep["a"].tf``, ``ep["b"].parameter("alpha")``), integrals
with ``phase.lagrange(f)`` (objective) or ``phase.integral(name, f)`` (for events).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # for type checkers and documentation tools; at run time, __getattr__
    from golfpin.ocp.compiled import Compiler
    from golfpin.ocp.ipopt import Ipopt, Progress
    from golfpin.ocp.mesh import LGR, Mesh, MeshIteration, Refinement
    from golfpin.ocp.problem import (
        Endpoints,
        Group,
        Phase,
        PhaseEnd,
        Problem,
        ProblemError,
        Var,
    )
    from golfpin.ocp.solution import PhaseSolution, Resimulation, Solution
    from golfpin.ocp.solver import solve
    from golfpin.ocp.transcription import DEFECT_FORMS, Layout, NLPResult, Transcription

#: exported name -> the module that defines it. They are imported on first use
#: (PEP 562): importing one light module of the package, such as
#: :mod:`golfpin.ocp.interrupt` at the command line's start, does not pay for
#: CasADi, SciPy and the solver.
_EXPORTS = {
    "Compiler": "compiled",
    "Ipopt": "ipopt", "Progress": "ipopt",
    "LGR": "mesh", "Mesh": "mesh", "MeshIteration": "mesh", "Refinement": "mesh",
    "Endpoints": "problem", "Group": "problem", "Phase": "problem", "PhaseEnd": "problem",
    "Problem": "problem", "ProblemError": "problem", "Var": "problem",
    "PhaseSolution": "solution", "Resimulation": "solution", "Solution": "solution",
    "solve": "solver",
    "DEFECT_FORMS": "transcription", "Layout": "transcription", "NLPResult": "transcription",
    "Transcription": "transcription",
}


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = [
    "Group",
    "Var",
    "LGR",
    "Compiler",
    "Endpoints",
    "Ipopt",
    "Layout",
    "Mesh",
    "MeshIteration",
    "NLPResult",
    "Phase",
    "PhaseEnd",
    "PhaseSolution",
    "Problem",
    "ProblemError",
    "Progress",
    "Refinement",
    "Resimulation",
    "Solution",
    "Transcription",
    "DEFECT_FORMS",
    "solve",
]
