"""``golfpin fit``: the club (and golfer) fields that give the longest carry, optimised
with the swing in one NLP.

``--free NAME[=LO:HI]`` makes a numeric ``[club]`` or ``[golfer]`` field a decision
variable (repeatable), bounded by ``LO:HI`` or, without them, by the field's allowed
range (the rules of golf's 48 in for the club's length). The start is the field's
value in ``--config`` (or the default). The fit solves to the paper's tolerances
(:mod:`golfpin.fit`), then writes an ordinary result directory: ``golfpin plot``,
``replay`` and ``compare`` read it, ``result.json`` ``specs.fit`` records the fitted
values, their bounds and each round, its URDF is the fitted club's (also written as
``DIR/fitted.urdf``) and its ``sensitivities`` are the fitted optimum's (a fitted
interior field's carry derivative is zero; one on a bound is named in the summary).

The result pair and ``fitted.urdf`` are saved as one unit; if that fails (a full
disk), they are saved in a new temporary directory, which the error names.

Exit status: 0 when the fit converged and the result is saved; 1 when a solve failed
or the run was interrupted (before the fit converges nothing is saved; a Ctrl-C or
SIGTERM after it is reported once the result is saved), or the result could not be
saved in ``--out``; 2 for bad input (nothing is written); 130 for Ctrl-C before the
first NLP starts (nothing is written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from golfpin.commands._common import check_result_dir, load_config, output_lock, path_arg

EXAMPLES = """examples:
  golfpin fit --free club.loft=6:16 --out runs/fit-loft
  golfpin fit --free club.loft=6:16 --free club.head_mass=0.18:0.24 --out runs/fit2
  golfpin fit --config my.toml --free club.length --out runs/fit-length   # up to 48 in
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("--free", action="append", metavar="NAME[=LO:HI]", required=True,
                        help="a [club] or [golfer] field to fit (repeatable), e.g. "
                             "club.loft=6:16 (deg); without bounds, its allowed range")
    parser.add_argument("--config", type=path_arg,
                        help="TOML file: [golfer], [club] (the fit's start) and [swing]")
    parser.add_argument("--out", type=path_arg, default=Path("runs/fit"),
                        help="output directory (default runs/fit); it must not hold a "
                             "result already, unless --force")
    parser.add_argument("--force", action="store_true",
                        help="replace a result already in --out")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.add_argument("--no-sensitivities", dest="sensitivities", action="store_false",
                        help="skip the fitted optimum's design sensitivities")


def run(args: argparse.Namespace) -> int:
    from golfpin.anthropometry import GolferSpec
    from golfpin.club import ClubSpec
    from golfpin.errors import SpecError
    from golfpin.fit import parse_free
    from golfpin.ocp.ipopt import check_ipopt
    from golfpin.swing import SwingConfig, SwingProblem

    data = load_config(args.config) if args.config else {}
    config = SwingConfig.from_dict(data.get("swing", {}))
    if config.activation == "eq1":
        raise SpecError("swing.activation", "eq1", "collocation (a fit optimises the "
                        "torques as free profiles)")
    golfer = GolferSpec.from_dict(data.get("golfer", {}))
    club = ClubSpec.from_dict(data.get("club", {}))
    bounds = parse_free(args.free, golfer, club)
    check_ipopt(config.ipopt, "swing.ipopt")
    from golfpin.model import load_model
    from golfpin.urdf import build_urdf

    SwingProblem(load_model(text=build_urdf(golfer, club)), config)  # the start is valid
    check_result_dir(args.out, args.force)
    with output_lock(args.out, "golfpin fit"):
        check_result_dir(args.out, args.force, files=("fitted.urdf",))
        from golfpin.ocp.interrupt import StopRequest, active

        stop = active()
        if stop is None:
            with StopRequest() as own:
                return _fit_and_save(args, golfer, club, config, bounds, own)
        return _fit_and_save(args, golfer, club, config, bounds, stop)


def _fit_and_save(args, golfer, club, config, bounds, stop) -> int:
    from golfpin.commands._common import describe_result, result_in
    from golfpin.commands.optimize import add_sensitivities, report_late_stop, save_or_rescue
    from golfpin.fit import fit, on_bound
    from golfpin.report import build_result, summary_table

    replaced = describe_result(args.out) if result_in(args.out) else None  # --force

    if not args.quiet:
        free = ", ".join(f"{n} in [{lo:g}, {hi:g}]" for n, (lo, hi) in bounds.items())
        print(f"golfpin fit: {free}; solving (Ctrl-C stops; nothing is saved before the "
              "fit converges)", flush=True)
    try:
        outcome = fit(golfer, club, config, bounds, verbose=not args.quiet,
                      log=lambda line: print(f"golfpin fit: {line}", flush=True))
    except RuntimeError as exc:
        print(f"golfpin fit: FAILED: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # a signal during a round (fit.fit stops the fit)
        if not stop.armed:
            raise  # before the first NLP started: nothing was solved (exit 130)
        print(f"golfpin fit: interrupted ({stop.what}); nothing saved", file=sys.stderr)
        return 1
    stop.arm()
    # a stop that cut the final solve short (its NLP or its refinement) leaves no fit;
    # one that came after the final NLP returned leaves a converged one, saved below
    if outcome.solution.refinement == "interrupted":
        print(f"golfpin fit: interrupted ({stop.what}); nothing saved", file=sys.stderr)
        return 1
    # from here on the fit has converged: a signal is recorded, the result saved, and
    # the stop reported after the save, as optimize does
    result = build_result(outcome.problem, outcome.solution, outcome.timings)
    result.specs["fit"] = outcome.record()
    add_sensitivities(result, outcome.problem, outcome.solution, args, stop,
                      command="golfpin fit")
    # the fitted URDF in the same unit as the pair; a failed save goes elsewhere
    saved_in, code = save_or_rescue(result, args.out, replaced, command="golfpin fit",
                                    files={"fitted.urdf": outcome.problem.gm.urdf_text})
    print(summary_table(result))
    lines = ["fitted design:"]
    for name, (lo, hi) in bounds.items():
        v = outcome.values[name]
        side = on_bound(v, lo, hi)  # to the fit's own tolerance of the bounds' width
        at = "" if side is None else f" (on its {side} bound)"
        grad = result.sensitivities.get(name, {}).get("carry")
        g = "" if grad is None else f", d carry/d field {grad:+.3g} m per unit"
        lines.append(f"  {name}: {outcome.start[name]:g} -> {v:.6g}{at}{g}")
    print("\n".join(lines))
    if saved_in is None:
        return 1
    print(f"wrote {saved_in / 'result.npz'}, {saved_in / 'result.json'} and "
          f"{saved_in / 'fitted.urdf'} ({outcome.timings['fit_total']:.1f} s)")
    if result.failure:
        print(f"golfpin fit: FAILED: {result.failure} (saved in {saved_in}, marked failed)",
              file=sys.stderr)
        return 1
    if stop.requested:
        report_late_stop(stop, saved_in, outcome.solution.status, command="golfpin fit")
        return 1
    return code
