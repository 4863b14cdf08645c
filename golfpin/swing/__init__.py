"""The golf swing optimal control problem: maximise the ball's carry.

The paper's problem (Brown, McNally & McPhee, sections 2.3 and 3) stated with
:mod:`golfpin.ocp` over the URDF model (:mod:`golfpin.model`), its CasADi dynamics
(:mod:`golfpin.dynamics`) and the ball physics (:mod:`golfpin.ball`).

Modules: :mod:`~golfpin.swing.config` (``SwingConfig``, every bound and setting),
:mod:`~golfpin.swing.problem` (the two-phase statement), :mod:`~golfpin.swing.guess`
(the first guess), :mod:`~golfpin.swing.checks` (numeric re-simulation) and
:mod:`~golfpin.swing.solve`.
"""

from golfpin.swing.checks import numeric_rhs, resimulate_swing
from golfpin.swing.config import SWING_IPOPT, SWING_REFINEMENT, SwingConfig
from golfpin.swing.guess import apply_guess, heuristic_guess, result_guess
from golfpin.swing.problem import FlightVariables, SwingProblem, SwingVariables
from golfpin.swing.solve import solve_swing

__all__ = ["SWING_IPOPT", "SWING_REFINEMENT", "FlightVariables", "SwingConfig", "SwingProblem",
           "SwingVariables", "apply_guess", "heuristic_guess", "result_guess", "numeric_rhs",
           "resimulate_swing", "solve_swing"]
