"""``check_ipopt``: Ipopt's own verdict on every option, without side effects on the
program's output or the user's files."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import textwrap

import pytest

import golfpin.ocp.ipopt as ipm
from golfpin.errors import SpecError
from golfpin.ocp import Ipopt


def test_ipopts_range_and_settings_are_quoted():
    with pytest.raises(SpecError, match=r"^t\.options\.max_iter = -3 .* must be 0 <= value"):
        ipm.check_ipopt(Ipopt(options={"max_iter": -3}), "t")
    with pytest.raises(SpecError, match=r"^t\.refined_options\.alpha_for_y = 'x' .*one of "
                                        r"primal, bound-mult, "):
        ipm.check_ipopt(Ipopt(refined_options={"alpha_for_y": "x"}), "t")
    ipm.check_ipopt(Ipopt(warm_options={"mu_strategy": "monotone"}), "t")  # valid: silent


def test_a_field_the_options_override_is_not_asked_about():
    """``linear_solver = "ma57"`` (no HSL here) overridden by ``options.linear_solver =
    "mumps"``: Ipopt never receives ma57, so it is no error."""
    ipm.check_ipopt(Ipopt(linear_solver="ma57", options={"linear_solver": "mumps"}), "t")
    with pytest.raises(SpecError, match=r"^t\.linear_solver = 'ma57'"):
        ipm.check_ipopt(Ipopt(linear_solver="ma57"), "t")


def test_a_linear_solver_is_probed_with_its_library_options(monkeypatch):
    seen = []
    real = ipm.ca.nlpsol

    def recording(*args):
        seen.append(dict(args[3]["ipopt"]))
        return real(*args)

    monkeypatch.setattr(ipm.ca, "nlpsol", recording)
    ip = dataclasses.replace(Ipopt(), linear_solver="ma57",
                             options={"hsllib": "/opt/hsl/libcoinhsl-test.so"})
    with pytest.raises(SpecError, match="linear_solver = 'ma57'"):
        ipm.check_ipopt(ip, "t")  # the library is absent here: refused, but asked with it
    probe = [o for o in seen if o.get("linear_solver") == "ma57"]
    assert probe and probe[0]["hsllib"] == "/opt/hsl/libcoinhsl-test.so"


def test_the_probe_leaves_output_file_and_the_programs_output_alone(tmp_path):
    """In a process of its own (file descriptor 1 a file, C's stdout fully buffered):
    what the program printed before a probe, from Python and from C, is all there
    after it, in order, with nothing of Ipopt's; the user's Ipopt log is untouched."""
    log = tmp_path / "ipopt.log"
    log.write_text("an earlier run's log")
    script = textwrap.dedent(f"""
        import ctypes
        from golfpin.ocp import Ipopt
        from golfpin.ocp.ipopt import check_ipopt
        libc = ctypes.CDLL(None)
        print("python before", flush=False)
        libc.printf(b"C before\\n")
        check_ipopt(Ipopt(options={{"output_file": {str(log)!r}, "print_level": 5}}), "t")
        try:
            check_ipopt(Ipopt(options={{"alpha_for_y": "sideways"}}), "t")
        except Exception:
            print("refused", flush=True)
        libc.printf(b"C after\\n")
        libc.fflush(None)
        print("python after")
    """)
    out = tmp_path / "out.txt"
    env = {k: v for k, v in __import__("os").environ.items() if k != "PYTHONUNBUFFERED"}
    with open(out, "w") as fh:
        subprocess.run([sys.executable, "-c", script], stdout=fh, stderr=subprocess.STDOUT,
                       check=True, env=env, timeout=60)
    lines = out.read_text().splitlines()
    assert lines == ["python before", "C before", "refused", "C after", "python after"], lines
    assert log.read_text() == "an earlier run's log"


@pytest.mark.skipif((os.cpu_count() or 1) < 2,
                    reason="one core: OpenBLAS starts one thread, nothing to limit")
@pytest.mark.parametrize("mumps_first", [True, False], ids=["mumps first", "limit first"])
def test_the_blas_thread_limit_reaches_the_openblas_mumps_runs_on(mumps_first):
    """CasADi's wheel holds its OpenBLAS three times (identical files the loader keeps
    apart); MUMPS links ``libcasadi-tp-openblas.so.0``. In a process of its own (the
    thread variables removed from its environment, so OpenBLAS starts a thread per
    core), loading MUMPS (an Ipopt solve, as the option probe does) before or after the
    limit: one copy is mapped, MUMPS's, and it runs one thread."""
    script = textwrap.dedent(f"""
        import ctypes
        import json
        import casadi as ca
        from golfpin.ocp.ipopt import OPENBLAS_SONAME, _mapped_openblas, limit_threads

        def mumps():
            x = ca.SX.sym("x")
            ca.nlpsol("p", "ipopt", {{"x": x, "f": x * x}},
                      {{"ipopt": {{"print_level": 0, "sb": "yes"}},
                        "print_time": False}})(x0=1.0)

        before = None
        if {mumps_first!r}:
            mumps()
            before = [ctypes.CDLL(p).openblas_get_num_threads() for p in _mapped_openblas()]
            assert limit_threads(1)
        else:
            assert limit_threads(1)
            mumps()
        paths = _mapped_openblas()
        after = [ctypes.CDLL(p).openblas_get_num_threads() for p in paths]
        print("RESULT " + json.dumps({{"paths": paths, "before": before, "after": after,
                                      "soname": OPENBLAS_SONAME}}))
    """)
    env = {k: v for k, v in os.environ.items()
           if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "GOTO_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True, timeout=60, env=env).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("RESULT "))
    got = json.loads(line[len("RESULT "):])
    assert len(got["paths"]) == 1 and got["paths"][0].endswith(got["soname"]), got
    assert got["after"] == [1], got  # MUMPS's copy runs one thread
    if mumps_first:  # it started with more (one a core): the limit brought it to one
        assert len(got["before"]) == 1 and got["before"][0] > 1, got
