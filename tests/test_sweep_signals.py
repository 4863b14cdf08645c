"""Stops around ``golfpin sweep``'s output lock and cluster start: a stop leaves no
lock file, is reported once, and a signal while the local cluster starts stops the
sweep (exit 130, one line) with no design run and the half-built cluster closed."""

from __future__ import annotations

import signal
import threading

import distributed
import pytest

from golfpin.cli import main
from golfpin.commands._common import output_lock
from golfpin.io import LOCK, DirectoryLock
from golfpin.ocp.interrupt import StopRequest

SWEEP = """[swing]
swing_intervals = 8
[swing.refinement]
max_iterations = 0

[[sweep.design]]
"club.head_mass" = 0.200

[[sweep.design]]
"club.head_mass" = 0.215
"""


def test_a_stop_recorded_before_the_lock_leaves_no_lock_file(tmp_path):
    out = tmp_path / "a" / "out"
    with StopRequest() as stop:
        stop.request(signal.SIGTERM)
        with pytest.raises(KeyboardInterrupt):
            with output_lock(out, "golfpin test"):
                pass
    assert not (tmp_path / "a").exists()


def test_a_stop_while_the_lock_is_taken_leaves_no_lock_file(tmp_path, monkeypatch):
    import socket

    out = tmp_path / "a" / "out"
    with StopRequest() as stop:
        # a signal that arrives between taking the lock and writing its record
        monkeypatch.setattr(socket, "gethostname",
                            lambda: (stop.request(signal.SIGINT), "host")[1])
        with pytest.raises(KeyboardInterrupt):
            DirectoryLock(out, "golfpin test").acquire()
    assert not (tmp_path / "a").exists()


def test_release_after_a_stop_the_command_handled_does_not_raise(tmp_path):
    out = tmp_path / "out"
    with StopRequest() as stop:
        lock = DirectoryLock(out, "golfpin test").acquire()
        assert (out / LOCK).exists()
        stop.request(signal.SIGINT)  # reported by the command already
        lock.release()
        assert stop.requested  # still recorded
    assert not out.exists()


class _StartStopped:
    """A LocalCluster whose start is hit by ``signum``, sent to the driver's main
    thread (delivered before ``pthread_kill`` returns)."""

    signum = signal.SIGINT
    closed = 0

    def __init__(self, *args, **kwargs):
        signal.pthread_kill(threading.main_thread().ident, self.signum)
        self.workers = {}

    def close(self):
        type(self).closed += 1


class _NoClient:
    def __init__(self, *args, **kwargs):
        raise AssertionError("the sweep went on after the stop")


@pytest.mark.parametrize("signum, what", [(signal.SIGINT, "Ctrl-C"),
                                          (signal.SIGTERM, "SIGTERM")])
def test_a_signal_while_the_cluster_starts_stops_the_sweep(tmp_path, monkeypatch, capsys,
                                                          signum, what):
    monkeypatch.setattr(_StartStopped, "signum", signum)
    monkeypatch.setattr(_StartStopped, "closed", 0)
    monkeypatch.setattr(distributed, "LocalCluster", _StartStopped)
    monkeypatch.setattr(distributed, "Client", _NoClient)
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "out"
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    code = main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--workers", "1",
                 "--no-figures", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 130, err
    assert len(err) == 1 and f"interrupted ({what})" in err[0], err
    assert _StartStopped.closed == 1
    assert not out.exists()  # no design ran, and the lock's directory is gone
    assert {s: signal.getsignal(s) for s in previous} == previous
