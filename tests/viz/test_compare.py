"""``golfpin compare`` on two saved swings: the table's numbers and the figure's lines."""

from __future__ import annotations

import numpy as np
import pytest

from golfpin.cli import main
from golfpin.result import SwingResult
from golfpin.viz.compare import HEADLINE, clubhead_speed, fig_compare, headline_table, metric
from golfpin.viz.figures import line_by_label
from tests.viz.demo import make_demo_result


@pytest.fixture(scope="module")
def two(tmp_path_factory, gm, result_dir):
    other = tmp_path_factory.mktemp("demo_short")
    make_demo_result(gm, duration=0.22).save(other)
    return [result_dir, other], [SwingResult.load(result_dir), SwingResult.load(other)]


def test_compare_prints_the_metrics_of_each_result_and_writes_the_figure(two, tmp_path,
                                                                         capsys):
    dirs, results = two
    png = tmp_path / "cmp.png"
    assert main(["compare", str(dirs[0]), str(dirs[1]), "--labels", "long", "short",
                 "--out", str(png)]) == 0
    out = capsys.readouterr().out
    assert png.is_file() and png.stat().st_size > 10_000
    rows = {line[:26].strip(): line[26:].split() for line in out.splitlines()[1:]}
    shown = 0
    for key, (label, unit) in HEADLINE.items():
        name = label + (f" ({unit})" if unit else "")
        a, b = (r.metrics.get(key) for r in results)
        if a is None or b is None:
            continue
        cells = [float(c) for c in rows[name]]
        assert cells[0] == pytest.approx(a, rel=5e-4)
        assert cells[1] == pytest.approx(b, rel=5e-4)
        assert cells[2] == pytest.approx(b - a, rel=5e-4, abs=1e-12)
        shown += 1
    assert shown >= 6  # carry, speeds, smash, launch, ... of the demo results


def test_compare_refuses_wrong_labels(two, capsys):
    dirs, _ = two
    assert main(["compare", str(dirs[0]), str(dirs[1]), "--labels", "one"]) == 2
    assert "--labels" in capsys.readouterr().err


def test_compare_checks_out_before_it_reads_or_prints(two, tmp_path, capsys):
    """``--out`` names its format by its suffix and must be writable: refused in one
    line before the table is printed, nothing written; a PDF is a PDF."""
    dirs, _ = two
    a_file = tmp_path / "a_file"
    a_file.write_text("keep")
    for out, why in ((tmp_path / "cmp.txt", "ending in .png, .pdf, .svg"),
                     (tmp_path / "figdir", "ending in .png, .pdf, .svg"),
                     (a_file / "c.png", f"{a_file} is a file")):
        assert main(["compare", str(dirs[0]), str(dirs[1]), "--out", str(out)]) == 2
        captured = capsys.readouterr()
        assert captured.out == "" and captured.err.count("\n") == 1, captured
        assert "--out" in captured.err and why in captured.err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
    pdf = tmp_path / "cmp.pdf"
    assert main(["compare", str(dirs[0]), str(dirs[1]), "--out", str(pdf)]) == 0
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_default_labels_alike_ask_for_labels(two, tmp_path, capsys):
    dirs, _ = two
    twin = tmp_path / dirs[0].name
    SwingResult.load(dirs[1]).save(twin)
    assert main(["compare", str(dirs[0]), str(twin), "--out", str(tmp_path / "c.png")]) == 2
    assert "give --labels" in capsys.readouterr().err


def test_compare_figure_plots_the_results_arrays(two, gm):
    _, results = two
    fig, data = fig_compare(results, ["long", "short"], [gm, gm])
    ax_pre, ax_net, ax_speed = fig.axes[:3]
    for label, res in zip(("long", "short"), results, strict=True):
        for j, joint in enumerate(res.actuated):
            line = line_by_label(ax_pre, f"{label} {joint}")
            np.testing.assert_array_equal(line.get_xdata(), res.t)
            np.testing.assert_array_equal(line.get_ydata(), res.tau_pre[:, j])
            np.testing.assert_array_equal(line_by_label(ax_net, f"{label} {joint}").get_ydata(),
                                          res.tau_net[:, j])
        speed = line_by_label(ax_speed, label).get_ydata()
        np.testing.assert_array_equal(speed, data[label]["speed"])
        # the speed curve ends at the head speed the impact model saw
        assert speed[-1] == pytest.approx(res.metrics["clubhead_speed"], rel=1e-9)


def test_clubhead_speed_is_the_rate_of_the_head_com_position(gm, result):
    """Against a central difference of the head CoM's position along the motion."""
    import pinocchio as pin

    model, data = gm.model, gm.model.createData()
    fid = gm.frame_id("head_com")
    k = len(result.t) // 2
    q, v, h = result.q[k], result.v[k], 1e-6

    def position(qq):
        pin.framesForwardKinematics(model, data, qq)
        return data.oMf[fid].translation.copy()

    fd = (position(pin.integrate(model, q, v * h)) - position(pin.integrate(model, q, -v * h)))
    expected = np.linalg.norm(fd / (2 * h))
    assert clubhead_speed(gm, q[None], v[None])[0] == pytest.approx(expected, rel=1e-6)


def test_headline_table_rows_hold_the_metrics(two):
    _, results = two
    rows, _ = headline_table(results, ["a", "b"])
    for key, _, _, values in rows:
        assert values == [metric(r, key) for r in results]
        if "." not in key:
            assert values == [r.metrics.get(key) for r in results]
    _, md = headline_table(results, ["a", "b"], markdown=True)
    lines = md.splitlines()
    assert lines[0] == "| | a | b |" and len(lines) == len(rows) + 4
    assert all(line.count("|") == 4 for line in lines)


def test_markdown_table_keeps_its_columns_when_a_label_holds_a_pipe(two):
    """A label such as 'driver|stiff' is one cell: its pipe is escaped, so every row
    has the columns of the header (one per result, one for the row's name)."""
    _, results = two
    _, md = headline_table(results, ["driver|stiff", "b"], markdown=True)
    lines = md.splitlines()
    assert lines[0] == "| | driver\\|stiff | b |"
    assert all(line.replace("\\|", "").count("|") == 4 for line in lines)


@pytest.mark.parametrize("label, cell", [("a\nb", "a b"), ("a\\|b", "a\\\\\\|b")])
def test_markdown_labels_with_a_line_break_or_an_escaped_pipe_stay_one_cell(two, label, cell):
    """A line break would end the row; a backslash before a pipe would escape the
    pipe's own escape (GFM reads \\\\ as a backslash, then the pipe splits)."""
    _, results = two
    _, md = headline_table(results, [label, "b"], markdown=True)
    header = md.splitlines()[0]
    assert header == f"| | {cell} | b |"

