"""Ctrl-C and SIGTERM at every stage of a command, and saves that fail.

A stop while the command line starts is one line (exit 130); the console script
ignores the signals once its command has returned; a stop during a fit is a stop,
after it a saved result; fit saves its URDF with the result pair as one unit; an
interrupted validate exits 1, and sweep and validate name the signal.
"""

from __future__ import annotations

import errno
import os
import re
import signal
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest

from golfpin.cli import main
from golfpin.result import SwingResult

ROOT = Path(__file__).resolve().parent.parent
QUICK = ("[swing]\nswing_intervals = 8\n[swing.refinement]\nmax_iterations = 0\n"
         "[swing.ipopt]\ntol = 1e-6\n")


def _env(**extra):
    return {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1", **extra}


def _run_python(code: str, *args, timeout=120):
    """``python -c code args`` with Ctrl-C at its default (a background job's children
    start with SIGINT ignored)."""
    return subprocess.run([sys.executable, "-c", code, *map(str, args)], env=_env(),
                          capture_output=True, text=True, timeout=timeout,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


# -- the command line's start ---------------------------------------------------------

def test_the_stop_request_imports_without_the_solver():
    """The command line installs its handlers from golfpin.ocp.interrupt before any
    work: that import loads neither SciPy nor CasADi nor NumPy, while every name of
    golfpin.ocp still imports from the package."""
    code = ("import sys, golfpin.ocp.interrupt\n"
            "print(sorted(m for m in ('scipy', 'casadi', 'numpy') if m in sys.modules))\n"
            "import golfpin.ocp as ocp\n"
            "for name in ocp.__all__:\n"
            "    exec(f'from golfpin.ocp import {name}')\n"
            "from golfpin.ocp import Problem, solve\n"
            "from golfpin.ocp.problem import Problem as P\n"
            "from golfpin.ocp.solver import solve as s\n"
            "print(Problem is P and solve is s, sorted(set(ocp.__all__) - set(dir(ocp))))\n")
    proc = _run_python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:2] == ["[]", "True []"]


_CTRL_C_IN_IMPORT = """
import os, signal, sys

class CtrlC:  # a Ctrl-C while the stop request's module is being imported
    def find_spec(self, name, path=None, target=None):
        if name == "golfpin.ocp.interrupt":
            os.kill(os.getpid(), signal.SIGINT)
        return None

sys.meta_path.insert(0, CtrlC())
sys.argv = ["golfpin", "model", "--out", sys.argv[1]]
from golfpin.cli import entry
entry()
"""


def test_a_ctrl_c_while_the_stop_request_is_imported_is_one_line(tmp_path):
    out = tmp_path / "g.urdf"
    proc = _run_python(_CTRL_C_IN_IMPORT, out)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == ("golfpin model: interrupted (Ctrl-C) before the command "
                           "started; nothing was written\n")
    assert not out.exists()


@pytest.mark.parametrize("as_import_error", [False, True])
def test_a_ctrl_c_while_the_parser_imports_the_commands_is_one_line(tmp_path, capsys,
                                                                   monkeypatch,
                                                                   as_import_error):
    """A Ctrl-C while the parser imports the commands is one line and exit 130, also
    where a C extension turns it into another error (NumPy's ImportError '... bad
    install', interrupted while it imports)."""
    import importlib

    real = importlib.import_module

    def import_module(name, *args):
        if name == "golfpin.commands.fit":  # building the parser: a Ctrl-C comes
            try:
                os.kill(os.getpid(), signal.SIGINT)
            except KeyboardInterrupt:
                if not as_import_error:
                    raise
                raise ImportError("Importing the numpy C-extensions failed") from None
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", import_module)
    outer = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert main(["optimize", "--out", str(tmp_path / "run")]) == 130
    finally:
        signal.signal(signal.SIGINT, outer)
    assert capsys.readouterr().err == ("golfpin optimize: interrupted (Ctrl-C) before the "
                                       "command started; nothing was written\n")
    assert not (tmp_path / "run").exists()


_PAUSE_IN_IMPORT = """
import sys, time

TARGET = sys.argv[2]


class Pause:  # the command pauses as it imports TARGET, for the test's real signal
    def find_spec(self, name, path=None, target=None):
        if name == TARGET:
            sys.stderr.write("paused\\n")
            sys.stderr.flush()
            time.sleep(30)
        return None

sys.meta_path.insert(0, Pause())
sys.argv = ["golfpin", "model", "--out", sys.argv[1]]
from golfpin.cli import entry
entry()
"""


@pytest.mark.parametrize("module", ["golfpin.ocp.interrupt", "golfpin.commands._common",
                                    "golfpin.model"])
def test_a_ctrl_c_at_any_stage_of_a_commands_start_is_one_line(tmp_path, module):
    """``golfpin model`` held at three stages of its start (installing its handlers,
    building its parser, loading the model) and sent a real SIGINT there: one line,
    exit 130, no file and no traceback. The pause, not a delay, makes the stage
    certain on a loaded machine."""
    out = tmp_path / "g.urdf"
    proc = subprocess.Popen([sys.executable, "-c", _PAUSE_IN_IMPORT, str(out), module],
                            env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.stderr.readline() == "paused\n"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, stderr)
    assert stderr.startswith("golfpin model: interrupted (Ctrl-C) ") and stderr.count("\n") == 1
    assert "Traceback" not in stderr and not out.exists() and stdout == ""


# -- the console script's end ---------------------------------------------------------

_AFTER_ENTRY = """
import atexit, os, signal, sys

def at_exit():  # registered first: runs after the command line's own exit handlers
    ignored = [signal.getsignal(s) is signal.SIG_IGN for s in (signal.SIGINT, signal.SIGTERM)]
    os.kill(os.getpid(), signal.SIGINT)  # a Ctrl-C while the interpreter ends
    os.kill(os.getpid(), signal.SIGTERM)
    print("ignored", ignored, flush=True)

atexit.register(at_exit)
sys.argv = ["golfpin", *sys.argv[1:]]
from golfpin.cli import entry
entry()
"""


@pytest.mark.parametrize("args,code", [(["model"], 0), (["flight", "--launch", "99"], 2)])
def test_the_console_script_ignores_stop_signals_once_its_command_returned(tmp_path, args,
                                                                           code):
    """Python's finalisation resets every Python-level handler to the default action,
    so a Ctrl-C late in the exit would kill the process (as if it had failed);
    ignored signals stay ignored to the end, and the exit status is the command's."""
    if args[0] == "model":
        args = [*args, "--out", str(tmp_path / "g.urdf")]
    proc = _run_python(_AFTER_ENTRY, *args)
    assert proc.returncode == code, proc.stderr
    assert "ignored [True, True]" in proc.stdout
    assert "Traceback" not in proc.stderr and "KeyboardInterrupt" not in proc.stderr


# -- fit ------------------------------------------------------------------------------

def _fit_args(tmp_path, out):
    cfg = tmp_path / "q.toml"
    cfg.write_text(QUICK)
    return ["fit", "--config", str(cfg), "--free", "club.loft=6:16", "--out", str(out)]


@contextmanager
def _sigterm_recorded():
    """A SIGTERM handler for the test process while the command's own is not installed
    (the command line replaces it with its stop request's)."""
    outer = signal.signal(signal.SIGTERM, lambda signum, frame: None)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, outer)


def test_a_sigterm_after_the_fit_converged_saves_it_and_says_so(tmp_path, capsys,
                                                              monkeypatch):
    """The signal comes while the fitted optimum's sensitivities are computed: they
    finish, the result and its URDF are saved, and the command says it was stopped
    after the solve (exit 1), as optimize does."""
    import golfpin.sensitivity as sensitivity

    real = sensitivity.for_result

    def for_result(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        return real(*args, **kwargs)

    monkeypatch.setattr(sensitivity, "for_result", for_result)
    out = tmp_path / "fit"
    with _sigterm_recorded():
        assert main(_fit_args(tmp_path, out)) == 1
    captured = capsys.readouterr()
    assert "golfpin fit: computing the design sensitivities (--no-sensitivities skips " \
           "them)" in captured.out
    assert f"golfpin fit: interrupted (SIGTERM) after the solve; the result is saved in " \
           f"{out}, complete, with its own status (Solve_Succeeded)" in captured.err
    saved = SwingResult.load(out)
    assert saved.failure is None and "club.loft" in saved.specs["fit"]["free"]
    assert (out / "fitted.urdf").read_text() == saved.urdf_text


def test_a_sigterm_just_after_the_final_nlp_returned_keeps_the_fit(tmp_path, capsys,
                                                                  monkeypatch):
    """The signal comes as the final solve returns, converged, before the command
    looks at it: the fit is complete, so it is saved and the stop reported after the
    solve (exit 1), not thrown away as 'nothing saved'."""
    import golfpin.swing as swing

    real = swing.solve_swing
    calls = []

    def solve_swing(problem, *args, **kwargs):
        out = real(problem, *args, **kwargs)
        calls.append(problem.design is None)
        if problem.design is None:  # the final solve: the fitted design, fixed
            os.kill(os.getpid(), signal.SIGTERM)
        return out

    monkeypatch.setattr(swing, "solve_swing", solve_swing)
    out = tmp_path / "fit"
    with _sigterm_recorded():
        assert main([*_fit_args(tmp_path, out), "--no-sensitivities"]) == 1
    assert calls and calls[-1] is True
    err = capsys.readouterr().err
    assert "nothing saved" not in err
    assert f"golfpin fit: interrupted (SIGTERM) after the solve; the result is saved in " \
           f"{out}" in err
    saved = SwingResult.load(out)
    assert saved.failure is None and (out / "fitted.urdf").read_text() == saved.urdf_text


@pytest.mark.parametrize("sig,name", [(signal.SIGINT, "Ctrl-C"), (signal.SIGTERM, "SIGTERM")])
def test_a_signal_during_a_fit_round_is_a_stop_not_a_failed_nlp(tmp_path, sig, name):
    """The signal reaches the first round's NLP (its first iteration line): the fit
    stops, nothing is saved, and the message names the signal (exit 1)."""
    out = tmp_path / "fit"
    proc = subprocess.Popen([sys.executable, "-m", "golfpin.cli", *_fit_args(tmp_path, out)],
                            env=_env(PYTHONUNBUFFERED="1"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        for line in proc.stdout:
            if re.search(r"\bmesh\s+0\s+iter\s+0\b", line):
                proc.send_signal(sig)
                break
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 1, stderr
    assert f"golfpin fit: interrupted ({name}); nothing saved" in stderr
    assert "FAILED" not in stderr and "last iterate is kept" not in stderr
    assert "Traceback" not in stderr
    assert not (out / "result.json").exists() and not (out / "fitted.urdf").exists()


def test_a_fit_whose_save_fails_is_saved_whole_elsewhere(tmp_path, capsys, monkeypatch):
    """The disk fills as the fit is saved, at its URDF: --out keeps nothing of it (no
    pair without its URDF), and the result, URDF included, goes to a new temporary
    directory that the error names (exit 1): the fit is not lost."""
    import golfpin.io as gio

    out = tmp_path / "fit"
    args = _fit_args(tmp_path, out)
    write = gio._write

    def full(path, content):
        if Path(path).is_relative_to(out) and "fitted.urdf" in Path(path).name:
            raise OSError(errno.ENOSPC, "No space left on device")
        return write(path, content)

    monkeypatch.setattr(gio, "_write", full)
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    assert main([*args, "--no-sensitivities"]) == 1
    captured = capsys.readouterr()
    assert f"golfpin fit: error: could not save the result in {out} (No space left on " \
           "device); saved it in " in captured.err
    rescue = Path(captured.err.split("saved it in ")[1].split(" instead")[0])
    assert rescue.parent == tmp_path and rescue.name.startswith("golfpin-unsaved-")
    assert f"wrote {rescue / 'result.npz'}" in captured.out
    saved = SwingResult.load(rescue)
    assert saved.failure is None and (rescue / "fitted.urdf").read_text() == saved.urdf_text
    assert not out.exists() or not any(out.iterdir())


# -- SwingResult.save with more files -------------------------------------------------

def _files(directory: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.fixture(scope="module")
def demo():
    from tests.viz.demo import make_demo_result

    return make_demo_result()


def test_a_result_saved_with_its_urdf_is_all_or_nothing(tmp_path, monkeypatch, demo):
    """A full disk as the URDF is written: the old result, URDF included, stays as it
    was, with no staging left; without the failure the three files are replaced."""
    import golfpin.io as gio

    d = tmp_path / "fit"
    demo.save(d, {"fitted.urdf": "<robot name='old'/>"})
    before = _files(d)
    new = SwingResult(**{**demo.__dict__, "metrics": {**demo.metrics, "carry": 1.0}})
    write = gio._write

    def full(path, content):
        if "fitted.urdf" in Path(path).name:
            raise OSError(errno.ENOSPC, "No space left on device")
        return write(path, content)

    monkeypatch.setattr(gio, "_write", full)
    with pytest.raises(OSError, match="No space left"):
        new.save(d, {"fitted.urdf": "<robot name='new'/>"})
    assert _files(d) == before
    monkeypatch.undo()
    new.save(d, {"fitted.urdf": "<robot name='new'/>"})
    assert (d / "fitted.urdf").read_text() == "<robot name='new'/>"
    assert SwingResult.load(d).metrics["carry"] == 1.0
    assert sorted(_files(d)) == sorted(before)


def test_a_urdf_that_cannot_be_replaced_leaves_the_old_result_whole(tmp_path, monkeypatch,
                                                                    demo):
    """The old URDF cannot be replaced (an immutable file: its move fails with EPERM,
    and so would every later attempt): nothing of the new result is in place, no
    journal is left for a read to trip on, and the error is an ordinary one (the
    caller saves the result elsewhere)."""
    from golfpin.io import CommittedError

    d = tmp_path / "fit"
    demo.save(d, {"fitted.urdf": "<robot name='old'/>"})
    before = _files(d)
    new = SwingResult(**{**demo.__dict__, "metrics": {**demo.metrics, "carry": 1.0}})
    replace = os.replace

    def immutable(src, dst, **kwargs):
        if Path(dst) == d / "fitted.urdf":
            raise PermissionError(errno.EPERM, "Operation not permitted", str(src), None,
                                  str(dst))
        return replace(src, dst, **kwargs)

    monkeypatch.setattr(os, "replace", immutable)
    with pytest.raises(OSError, match="Operation not permitted") as caught:
        new.save(d, {"fitted.urdf": "<robot name='new'/>"})
    assert not isinstance(caught.value, CommittedError)
    assert caught.value.filename == str(d / "fitted.urdf")
    assert _files(d) == before
    monkeypatch.undo()
    assert SwingResult.load(d).metrics["carry"] == demo.metrics["carry"]
    assert _files(d) == before


@pytest.mark.parametrize("name", ["result.json", "../x.urdf", ".hidden", "a/b"])
def test_a_file_that_is_not_a_plain_name_beside_the_pair_is_refused(tmp_path, demo, name):
    from golfpin.result import ResultError

    with pytest.raises(ResultError, match="cannot be saved with a result"):
        demo.save(tmp_path / "r", {name: "x"})
    assert not (tmp_path / "r").exists()


# -- sweep and validate ---------------------------------------------------------------

class _Never:
    """A future that never finishes."""

    def done(self):
        return False


class _SigtermClient:
    """A client whose one worker gets the design, as SIGTERM reaches the driver."""

    def nthreads(self):
        return {"w": 1}

    def submit(self, task, design, key):
        os.kill(os.getpid(), signal.SIGTERM)
        return _Never()

    def cancel(self, futures, force=False):
        pass


def test_a_sigterm_stops_the_sweep_naming_it(tmp_path):
    from golfpin.sweep import sweep_from_dict
    from golfpin.sweep.driver import run_sweep
    from golfpin.sweep.table import read_summary

    sweep = sweep_from_dict({"sweep": {"club.head_mass": [0.19, 0.2]}})
    lines = []
    with _sigterm_recorded():
        run = run_sweep(sweep, tmp_path, _SigtermClient(), log=lines.append, figures=False)
    assert run.interrupted and run.stopped_by == signal.SIGTERM
    assert any(line.startswith("sweep: interrupted (SIGTERM); 1 designs stopped")
               for line in lines), lines
    rows = read_summary(tmp_path / "summary.csv")
    assert [r["status"] for r in rows] == ["interrupted", "pending"]
    assert rows[0]["reason"].startswith("SIGTERM: ")


def test_an_interrupted_validate_exits_1_naming_the_signal(tmp_path, capsys, monkeypatch):
    """Its sweep stopped by SIGTERM after some designs were saved: exit 1 (some work is
    kept), the message names SIGTERM, and no scorecard is written from part of it."""
    import golfpin.sweep.driver as driver

    @contextmanager
    def connect(workers=None, scheduler=None):
        yield None

    def run_sweep(sweep, out, client, **kwargs):
        run = driver.SweepRun(ran=1, interrupted=True)
        run.stopped_by = signal.SIGTERM
        return run

    monkeypatch.setattr(driver, "connect", connect)
    monkeypatch.setattr(driver, "run_sweep", run_sweep)
    out = tmp_path / "v"
    assert main(["validate", "--quick", "--study", "head-mass", "--out", str(out),
                 "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("golfpin validate: interrupted (SIGTERM); ") and err.count("\n") == 1
    assert f"the designs solved so far are saved in {out / 'sweep'}" in err
    assert not (out / "scorecard.json").exists()
