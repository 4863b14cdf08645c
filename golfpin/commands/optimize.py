"""``golfpin optimize``: the paper's swing, solved for maximum carry.

Prints Ipopt's progress and a line per mesh iteration, then a summary beside the
paper's numbers, and writes ``DIR/result.npz`` and ``DIR/result.json`` as one unit.

Before anything is solved, every input is checked: the TOML file, the URDF (masses,
inertias, joints, meshes: :mod:`golfpin.urdf_check`) and the output directory (it
must be writable and, unless ``--force``, hold no result: a result is never
replaced silently). From the moment the first NLP starts, Ctrl-C or SIGTERM is a
request to stop (:mod:`golfpin.ocp.interrupt`): during Ipopt it stops Ipopt and the
last iterate is saved marked ``interrupted``; once Ipopt has returned, what it
returned is saved with its true status; before that they stop at once, writing
nothing.

After a converged solve, the derivatives of carry, clubhead and ball speed, launch,
backspin and downswing time with respect to every numeric ``[golfer]`` and ``[club]``
field and the ball window's bounds are computed from the optimum
(:mod:`golfpin.sensitivity`), saved as ``result.json`` ``sensitivities`` and printed
for the fields that move carry most over a typical step.

Exit status: 0 when the NLP converged and the mesh met its tolerance or stopped at
the user's own ``[swing.refinement] max_iterations`` (its mesh error is reported);
1 when Ipopt failed, the mesh did not converge, or the run was interrupted (what the
solver had is saved with its true status); 2 for bad input (nothing is written); 130
for Ctrl-C before the first NLP starts (nothing is written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from golfpin.commands._common import (
    check_result_dir,
    describe_result,
    load_config,
    load_guess,
    output_lock,
    path_arg,
    result_in,
)

EXAMPLES = """examples:
  golfpin optimize --out runs/default                          # the default golfer
  golfpin optimize --config configs/paper.toml --out runs/paper   # the paper's problem
  golfpin optimize --urdf models/golfer_5dof.urdf --guess runs/default --out runs/5dof
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--urdf", type=path_arg, help="golfer URDF (default models/golfer.urdf)")
    parser.add_argument("--config", type=path_arg,
                        help="TOML file: a [swing] table, and optionally [golfer] and [club] "
                             "tables that build the URDF instead of --urdf")
    parser.add_argument("--out", type=path_arg, default=Path("runs/default"),
                        help="output directory (default runs/default); it must not hold a "
                             "result already, unless --force")
    parser.add_argument("--force", action="store_true",
                        help="replace a result already in --out (other files there are kept)")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.add_argument("--activation", choices=("collocation", "eq1"),
                        help="overrides [swing] activation: free profiles or the paper's Eq. 1")
    parser.add_argument("--guess", type=path_arg, metavar="DIR",
                        help="start from the saved result in DIR (a neighbouring design's "
                             "optimum, or an earlier run) instead of the heuristic guess; "
                             "its joints must be this model's")
    parser.add_argument("--no-sensitivities", dest="sensitivities", action="store_false",
                        help="skip the design sensitivities of the optimum (how carry, speeds, "
                             "launch, spin and time move with every [golfer] and [club] "
                             "field; about half a solve's time)")


def run(args: argparse.Namespace) -> int:
    from golfpin.anthropometry import GolferSpec
    from golfpin.club import ClubSpec
    from golfpin.errors import SpecError
    from golfpin.model import load_model
    from golfpin.ocp.ipopt import check_ipopt
    from golfpin.swing import SwingConfig
    from golfpin.urdf import build_urdf

    data = load_config(args.config) if args.config else {}
    config = SwingConfig.from_dict({**data.get("swing", {}), **(
        {"activation": args.activation} if args.activation else {})})
    if "golfer" in data or "club" in data:
        if args.urdf is not None:
            raise SpecError("--urdf", str(args.urdf),
                            "omitted when the config has [golfer] or [club] tables")
        text = build_urdf(GolferSpec.from_dict(data.get("golfer", {})),
                          ClubSpec.from_dict(data.get("club", {})))
        gm = load_model(text=text)
    else:
        if args.urdf is not None and args.urdf.is_dir():
            raise SpecError("--urdf", str(args.urdf), "a URDF file (it is a directory)")
        gm = load_model(args.urdf)
    check_ipopt(config.ipopt, "swing.ipopt")
    check_result_dir(args.out, args.force)
    with output_lock(args.out, "golfpin optimize"):
        # again under the lock: another run may have saved a result here meanwhile
        check_result_dir(args.out, args.force)
        return _prepare_and_solve(args, gm, config)


def _prepare_and_solve(args, gm, config) -> int:
    from golfpin.errors import SpecError
    from golfpin.swing import SwingProblem

    replaced = describe_result(args.out) if result_in(args.out) else None
    problem = SwingProblem(gm, config)
    guess = meshes = None
    if args.guess is not None:
        from golfpin.swing import result_guess
        if config.activation == "eq1":
            raise SpecError("--guess", str(args.guess), "used with collocation only (Eq. 1 "
                            "screens its own starts)")
        from golfpin.result import ResultError
        try:
            guess = result_guess(problem, load_guess(args.guess))
        except ResultError as exc:
            raise SpecError("--guess", str(args.guess), f"a saved result of this model's "
                            f"joints with finite arrays ({exc})") from None
    for notice in problem.notices():
        print(f"golfpin optimize: warning: {notice}", file=sys.stderr, flush=True)
    if not args.quiet:
        source = gm.urdf_path or f"built from {args.config}"
        print(f"golfpin optimize: {gm.nq} DoF ({len(gm.shaft_joints)} shaft), URDF {source}; "
              "solving (Ctrl-C stops and saves what the solver has)", flush=True)
    from golfpin.ocp.interrupt import StopRequest, active

    announce = ("golfpin optimize: {signal}: stopping; what the solver has is reported and "
                "saved first")
    stop = active()
    if stop is None:  # run() called without the command line's request
        with StopRequest(announce) as own:
            return _solve_and_save(args, problem, own, replaced, guess, meshes)
    stop.announce = announce
    return _solve_and_save(args, problem, stop, replaced, guess, meshes)


def _solve_and_save(args, problem, stop, replaced: str | None, guess=None,
                    meshes=None) -> int:
    from golfpin.report import build_result, summary_table
    from golfpin.swing import solve_swing

    # ``stop`` is armed as the first NLP starts: a Ctrl-C before it stops the run at
    # once (nothing is written), one after it is recorded and never loses a result
    solution, timings = solve_swing(problem, verbose=not args.quiet, guess=guess,
                                    meshes=meshes)
    stop.arm()
    print("golfpin optimize: solve finished; re-simulating, computing the metrics and saving",
          flush=True)
    result = build_result(problem, solution, timings)
    add_sensitivities(result, problem, solution, args, stop)
    saved_in, code = save_or_rescue(result, args.out, replaced)
    print(summary_table(result))
    if result.sensitivities:
        from golfpin.sensitivity import table

        print(table(result.sensitivities))
    if saved_in is None:
        return 1
    print(f"wrote {saved_in / 'result.npz'} and {saved_in / 'result.json'}")
    if replaced is not None and code == 0:
        print(f"golfpin optimize: replaced (--force) the previous result in {args.out} "
              f"({replaced})", file=sys.stderr)
    config = problem.config
    if solution.status == "interrupted":
        print(f"golfpin optimize: {solution.message} (saved in {saved_in}, marked failed)",
              file=sys.stderr)
        return 1
    if not solution.success:
        print(f"golfpin optimize: FAILED: {solution.status}: {solution.message} (saved in "
              f"{saved_in}, marked failed)", file=sys.stderr)
        return 1
    if solution.refinement == "interrupted":
        print(f"golfpin optimize: {solution.message} (saved in {saved_in}, marked failed: "
              "the mesh did not converge)", file=sys.stderr)
        return 1
    if not solution.complete:
        print(f"golfpin optimize: FAILED: the NLP solved but the mesh did not reach the "
              f"tolerance {config.refinement.tolerance:g}: {solution.message}; raise "
              "[swing.refinement] max_iterations", file=sys.stderr)
        return 1
    if result.failure:  # the independent check: the optimum re-simulates
        print(f"golfpin optimize: FAILED: {result.failure} (saved in {saved_in}, marked "
              "failed)", file=sys.stderr)
        return 1
    if solution.refinement == "limit_requested":
        print(f"golfpin optimize: note: {solution.message} (the result is not marked "
              "failed)", file=sys.stderr)
    if stop.requested:
        report_late_stop(stop, saved_in, solution.status)
        return 1
    return code


def add_sensitivities(result, problem, solution, args, stop,
                      command: str = "golfpin optimize") -> None:
    """After the solve: mark ``result`` interrupted if a stop came once the solver
    returned (the re-simulation and metrics are done, the sensitivities skipped), else
    add the design sensitivities unless ``--no-sensitivities`` or a failed result."""
    if stop.requested:
        result.solver["interrupted"] = True
    elif getattr(args, "sensitivities", True) and result.failure is None:
        from golfpin.sensitivity import for_result

        if not args.quiet and problem.config.activation != "eq1":
            print(f"{command}: computing the design sensitivities (--no-sensitivities "
                  "skips them)", flush=True)
        for_result(problem, solution, result,
                   log=lambda line: print(f"{command}: note: {line}", file=sys.stderr))


def report_late_stop(stop, saved_in: Path, status: str,
                     command: str = "golfpin optimize") -> None:
    """The line for a stop that came after the solve: the result is saved whole."""
    print(f"{command}: interrupted ({stop.what}) after the solve; the result is saved in "
          f"{saved_in}, complete, with its own status ({status})", file=sys.stderr)


def save_or_rescue(result, out: Path, replaced: str | None, *, files=None,
                   command: str = "golfpin optimize") -> tuple[Path | None, int]:
    """Save ``result``, with ``files`` in the same unit (:meth:`SwingResult.save
    <golfpin.result.SwingResult.save>`), in ``out``, or else where
    :func:`_save_elsewhere` can. Returns the directory that holds it (None: none)
    and the exit status so far: 0 when saved in ``out``, else 1 (``command``'s error
    line is printed)."""
    from golfpin.io import CommittedError

    try:
        result.save(out, files)
    except CommittedError as exc:  # durable, in the journal: the next read retries the move
        print(f"{command}: error: the result is saved in {out}'s journal, but "
              f"{exc.strerror}", file=sys.stderr)
        return out, 1
    except OSError as exc:
        return _save_elsewhere(result, out, exc, replaced, files=files, command=command), 1
    return out, 0


def _save_elsewhere(result, out: Path, exc: OSError, replaced: str | None, *, files=None,
                    command: str = "golfpin optimize") -> Path | None:
    """The result could not be written to ``--out`` (checked before the solve, so the
    disk filled or the directory changed meanwhile; the journal leaves ``--out`` as it
    was: its previous result, if any, or nothing): save it, with ``files``, in a new
    temporary directory instead, so that the solve is not lost, and say where.
    Returns that directory, or None if it could not be written either."""
    import tempfile

    reason = exc.strerror or str(exc)
    kept = f"; {out} still holds the previous result ({replaced})" if replaced else ""
    try:
        rescue = Path(tempfile.mkdtemp(prefix="golfpin-unsaved-"))
        result.save(rescue, files)
    except OSError as exc2:
        print(f"{command}: error: could not save the result in {out} ({reason}) "
              f"nor in a temporary directory ({exc2.strerror or exc2}){kept}",
              file=sys.stderr)
        return None
    print(f"{command}: error: could not save the result in {out} ({reason}); "
          f"saved it in {rescue} instead{kept}", file=sys.stderr)
    return rescue
