"""``golfpin plot``: the paper's figures (Figs. 2-5) from a saved swing.

Writes ``fig2_torques``, ``fig3_shaft_deflection``, ``fig4_ball_flight`` and
``fig5_grip_kinematics`` as PNG and PDF into ``--out``. Reads the saved result
only. Exit 2 on a missing or corrupt result, or a result from another URDF
(``--urdf``). A figure whose arrays the result lacks (or holds misshapen) is
left out with one line on stderr that names it and the array; the others are
written. A failed result is drawn with a red "FAILED: reason" title and a
faint "FAILED" across every figure, and a warning on the terminal.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from golfpin.commands._common import path_arg

EXAMPLES = """examples:
  golfpin plot runs/default --out runs/default/figures         # Figs. 2-6, PNG and PDF
  golfpin plot runs/fit --out figs --format png --dpi 200
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.epilog = EXAMPLES
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.add_argument("result", type=path_arg, metavar="DIR",
                        help="result directory (result.npz + result.json)")
    parser.add_argument("--out", type=path_arg, default=Path("figures"), metavar="FIGDIR",
                        help="directory for the figures (default ./figures)")
    parser.add_argument("--urdf", type=path_arg,
                        help="refuse the result unless it was solved on this URDF")
    parser.add_argument("--format", nargs="+", default=["png", "pdf"],
                        choices=["png", "pdf", "svg"], help="file formats (default png pdf)")
    parser.add_argument("--dpi", type=int, default=150, help="PNG resolution (default 150)")


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from golfpin.commands._common import check_output_dir, output_lock, warn_if_failed
    from golfpin.errors import SpecError
    from golfpin.io import atomic_write
    from golfpin.viz.failed import mark_figure
    from golfpin.viz.figures import NAMES, all_figures
    from golfpin.viz.meshcat_replay import load_replay

    args.format = list(dict.fromkeys(args.format))  # png png is one png
    if not 10 <= args.dpi <= 2000:
        raise SpecError("--dpi", args.dpi, "an integer in [10, 2000]")
    check_output_dir(args.out, "--out")
    result, gm = load_replay(args.result, args.urdf)
    warn_if_failed(result, args.result, "plot")
    skipped: dict = {}
    figures = all_figures(result, gm, skipped=skipped)
    for name in figures:  # every file, before the first is written (an existing
        # figure, read-only or not, is replaced as atomic_write does)
        for fmt in args.format:
            target = args.out / f"{NAMES[name]}.{fmt}"
            if target.is_dir():
                raise SpecError("--out", str(target), "a file name (it is a directory)")
    paths = []
    with output_lock(args.out, "golfpin plot"):
        for name, why in skipped.items():  # once the run is not refused
            print(f"golfpin plot: {NAMES[name]} left out: {why}", file=sys.stderr)
        for name, (fig, _data) in figures.items():
            if result.failure:
                mark_figure(fig, result.failure)
            for fmt in args.format:
                path = args.out / f"{NAMES[name]}.{fmt}"
                atomic_write(path, lambda fh, fig=fig, fmt=fmt: fig.savefig(fh, format=fmt,
                                                                          dpi=args.dpi))
                paths.append(path)
    stems = sorted({p.stem for p in paths})
    failed = " (FAILED result: marked in red on every figure)" if result.failure else ""
    print(f"wrote {len(paths)} files to {args.out}: {', '.join(stems)} "
          f"({'/'.join(args.format)}){failed}")
    return 0
