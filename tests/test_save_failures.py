"""Saves that cannot complete: a sweep design whose files do not fit on the disk is
recorded as failed, naming its directory, with nothing half-written and the other
designs run; ``fit`` and ``optimize`` refuse before solving a directory whose
targets cannot be replaced (a directory in the way, an append-only file); a save
that meets a directory in the way leaves the old files and raises a plain OSError.

The full disk is simulated (``open`` replaced for the one path); the append-only file
is real (``chattr +a``; skipped where it cannot be set).
"""

from __future__ import annotations

import builtins
import contextlib
import errno
import io
import json
import os
from pathlib import Path

import numpy as np
import pytest

from golfpin.cli import main
from golfpin.io import COMMIT, CommittedError
from golfpin.model import DEFAULT_URDF
from golfpin.result import SwingResult
from golfpin.sweep import sweep_from_dict, table
from golfpin.sweep.table import read_summary


class _FullFile:
    """A file opened for writing on a full disk: half of the first write lands, then
    ENOSPC (with no file name, as the kernel gives it)."""

    def __init__(self, fh):
        self._fh = fh

    def write(self, data):
        self._fh.write(data[: max(1, len(data) // 2)])
        self._fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._fh.close()

    def __getattr__(self, name):
        return getattr(self._fh, name)


def _full_disk_for(monkeypatch, *match: str) -> None:
    """Writes to a path whose text holds every string of ``match`` fail as on a full
    disk (through ``open`` and pathlib alike)."""
    real = builtins.open

    def fake(file, mode="r", *args, **kwargs):
        fh = real(file, mode, *args, **kwargs)
        if all(m in str(file) for m in match) and any(c in mode for c in "wxa"):
            return _FullFile(fh)
        return fh

    monkeypatch.setattr(builtins, "open", fake)
    monkeypatch.setattr(io, "open", fake)


def _leftovers(d: Path) -> list[str]:
    return sorted(str(p.relative_to(d)) for p in d.rglob("*")
                  if "tmp" in p.name or p.name.startswith(".golfpin-"))


OUTCOME = {"status": "ok", "reason": "", "solver": {"status": "Solve_Succeeded"},
           "metrics": {}, "worker": "here:1"}


def _files():
    return {"result.npz": b"n" * 4096, "result.json": b'{"x": 1}'}


def test_a_design_whose_files_do_not_fit_is_failed_naming_its_directory(tmp_path,
                                                                      monkeypatch):
    sweep = sweep_from_dict({"sweep": {"club.head_mass": [0.19, 0.20]}})
    d0 = sweep.designs[0]
    where = table.design_dir(tmp_path, d0)
    _full_disk_for(monkeypatch, "result.npz")
    kept = table.write_outcome(tmp_path, d0, {**OUTCOME, "files": _files()})
    monkeypatch.undo()
    assert kept["status"] == "failed" and not kept["has_result"]
    assert str(where) in kept["reason"] and "No space left on device" in kept["reason"]
    assert _leftovers(tmp_path) == []
    assert not (where / "result.npz").exists() and not (where / "result.json").exists()
    assert table.read_record(tmp_path, d0)["status"] == "failed"


def test_a_design_whose_record_does_not_fit_is_failed_naming_the_record(tmp_path,
                                                                        monkeypatch):
    sweep = sweep_from_dict({"sweep": {"club.head_mass": [0.19, 0.20]}})
    d0 = sweep.designs[0]
    _full_disk_for(monkeypatch, table.RECORD)
    kept = table.write_outcome(tmp_path, d0, {**OUTCOME, "files": {}})
    monkeypatch.undo()
    assert kept["status"] == "failed"
    assert str(table.design_dir(tmp_path, d0) / table.RECORD) in kept["reason"]
    assert _leftovers(tmp_path) == []
    assert table.read_record(tmp_path, d0) is None  # it runs again next time


class _Future:
    def __init__(self, value):
        self._value = value

    def done(self):
        return True

    def result(self):
        return self._value


class _Client:
    """The few calls of a Dask client the driver makes; each design's outcome is
    :data:`OUTCOME` with result files, at once."""

    def nthreads(self):
        return {"worker": 1}

    def submit(self, task, t, key=None):
        return _Future({**OUTCOME, "index": t.index, "key": t.key, "files": _files()})

    def cancel(self, *args, **kwargs):
        pass


def test_a_sweep_on_a_full_disk_fails_the_design_and_runs_the_others(tmp_path,
                                                                    monkeypatch, capsys):
    from golfpin.sweep import driver

    monkeypatch.setattr(driver, "connect",
                        lambda workers, scheduler: contextlib.nullcontext(_Client()))
    (tmp_path / "w.toml").write_text('[sweep]\n"club.head_mass" = [0.19, 0.20, 0.21]\n')
    sweep = sweep_from_dict({"sweep": {"club.head_mass": [0.19, 0.20, 0.21]}})
    full = table.design_dir(tmp_path / "out", sweep.designs[1])
    _full_disk_for(monkeypatch, str(full), "result.npz")
    code = main(["sweep", str(tmp_path / "w.toml"), "--out", str(tmp_path / "out"),
                 "--workers", "1", "--quiet", "--no-figures", "--no-continuation"])
    monkeypatch.undo()
    err = capsys.readouterr().err
    assert code == 1, err
    rows = read_summary(tmp_path / "out" / "summary.csv")
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert str(full) in rows[1]["reason"]
    assert f"design 1 failed: its result could not be written in {full}" in err
    assert _leftovers(tmp_path / "out") == []


def _result() -> SwingResult:
    rng = np.random.default_rng(0)
    return SwingResult(arrays={"t": np.linspace(0, 0.25, 11), "q": rng.normal(size=(11, 12))},
                       joint_names=[f"j{i}" for i in range(12)],
                       metrics={"carry": 231.5}, solver={"success": True, "iterations": 4},
                       urdf_text=DEFAULT_URDF.read_text())


def test_a_save_over_a_directory_in_the_way_keeps_the_old_files(tmp_path):
    old = _result()
    old.save(tmp_path)
    before = {n: (tmp_path / n).read_bytes() for n in ("result.npz", "result.json")}
    (tmp_path / "fitted.urdf" / "x").mkdir(parents=True)
    new = _result()
    new.metrics["carry"] = 200.0
    with pytest.raises(OSError) as info:
        new.save(tmp_path, files={"fitted.urdf": "<robot/>"})
    assert not isinstance(info.value, CommittedError)
    assert info.value.errno == errno.EISDIR
    assert "fitted.urdf" in str(info.value.filename)
    assert not (tmp_path / COMMIT).exists()
    assert {n: (tmp_path / n).read_bytes() for n in before} == before


def _no_solve(*args, **kwargs):
    pytest.fail("the command solved before refusing its --out")


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def test_fit_refuses_a_fitted_urdf_that_is_a_directory_before_solving(tmp_path, capsys,
                                                                      monkeypatch):
    from golfpin.commands import fit

    monkeypatch.setattr(fit, "_fit_and_save", _no_solve)
    out = tmp_path / "out"
    (out / "fitted.urdf" / "x").mkdir(parents=True)
    code = main(["fit", "--free", "club.loft=6:16", "--out", str(out), "--force"])
    line = _one_line(capsys.readouterr().err)
    assert code == 2
    assert "fitted.urdf is a directory" in line and str(out) in line


def _append_only(request, target: Path) -> None:
    """``chattr +a`` on ``target`` (append-only: it opens for appending, a rename over
    it is refused, even to root), taken off after the test; skipped where the
    file system or the user cannot set it."""
    import shutil
    import subprocess

    if shutil.which("chattr") is None:
        pytest.skip("no chattr")
    if subprocess.run(["chattr", "+a", str(target)], capture_output=True).returncode:
        pytest.skip("append-only attribute not settable here")
    request.addfinalizer(lambda: subprocess.run(["chattr", "-a", str(target)]))


def test_fit_refuses_an_append_only_fitted_urdf_before_solving(tmp_path, capsys,
                                                               monkeypatch, request):
    from golfpin.commands import fit

    monkeypatch.setattr(fit, "_fit_and_save", _no_solve)
    out = tmp_path / "out"
    out.mkdir()
    (out / "fitted.urdf").write_text("<robot/>")
    _append_only(request, out / "fitted.urdf")
    code = main(["fit", "--free", "club.loft=6:16", "--out", str(out)])
    line = _one_line(capsys.readouterr().err)
    assert code == 2
    assert f"{out / 'fitted.urdf'} cannot be replaced" in line
    assert (out / "fitted.urdf").read_text() == "<robot/>"


def test_optimize_refuses_an_append_only_result_json_before_solving(tmp_path, capsys,
                                                                    monkeypatch, request):
    from golfpin.commands import optimize

    monkeypatch.setattr(optimize, "_prepare_and_solve", _no_solve)
    out = tmp_path / "out"
    _result().save(out)
    before = (out / "result.json").read_bytes()
    _append_only(request, out / "result.json")
    code = main(["optimize", "--out", str(out), "--force"])
    line = _one_line(capsys.readouterr().err)
    assert code == 2
    assert f"{out / 'result.json'} cannot be replaced" in line
    assert (out / "result.json").read_bytes() == before
    assert sorted(p.name for p in out.iterdir()) == ["result.json", "result.npz"]
    json.loads(before)
