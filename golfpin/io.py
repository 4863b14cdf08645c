"""Atomic writes: a file, or a group of files that must change together.

Every file golfpin writes goes through this module, so that a run killed at any
moment (Ctrl-C, SIGTERM, SIGKILL, a full disk) leaves either the old content or
the new one, never half a file and never a pair of files from two runs.

- :func:`atomic_write` writes one file: a hidden temporary file in the same
  directory, flushed to disk, then renamed over the target (``os.replace`` is
  atomic on POSIX and Windows within one file system). The temporary file is
  removed on every exception, KeyboardInterrupt included, and one that a killed
  writer left behind is removed by the next write of the same file.
- :func:`commit_files` writes several files of one directory as a unit, with a
  journal: the files are written into a hidden staging directory
  (``.golfpin-staging-<pid>``) inside the target directory; renaming it to
  ``.golfpin-commit`` is the one atomic step that commits the group; the files are
  then moved into place and the journal directory removed. A reader calls
  :func:`recover` first: a complete journal left by a kill is rolled forward (the
  new group is installed), a staging directory of a dead process is removed.

A SIGKILL cannot run any clean-up, so the staging directory of a killed writer
stays until the next :func:`recover` or :func:`commit_files` on that directory
(every ``golfpin`` command that reads or writes a result calls one of them).
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
from collections.abc import Callable
from pathlib import Path

#: Name of the journal directory: present only between the commit and its end.
COMMIT = ".golfpin-commit"
#: Prefix of staging directories (followed by the writer's process id).
STAGING = ".golfpin-staging-"

Writer = Callable[[object], None]


def _fsync_dir(directory: Path) -> None:
    """Make a rename in ``directory`` durable (no-op where directories cannot be opened)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write(path: Path, content: bytes | str | Writer) -> None:
    """Write ``content`` (bytes, text as UTF-8, or a function of a binary file) to ``path``."""
    with open(path, "xb") as fh:
        if isinstance(content, str):
            fh.write(content.encode("utf-8"))
        elif isinstance(content, (bytes, bytearray)):
            fh.write(content)
        else:
            content(fh)
        fh.flush()
        os.fsync(fh.fileno())


def atomic_write(path: str | Path, content: bytes | str | Writer) -> Path:
    """Write one file atomically: readers see the old file or the whole new one.

    Parameters
    ----------
    path : str or Path
        Target file; its directory must exist.
    content : bytes, str or callable
        Bytes, text (written as UTF-8), or ``writer(fh)`` that writes to a binary
        file object.

    Returns
    -------
    Path
        The target path.
    """
    target = Path(path)
    prefix = f".{target.name}.tmp-"
    tmp = target.with_name(f"{prefix}{os.getpid()}")
    with contextlib.suppress(OSError):  # left by killed writers of this file
        for stale in target.parent.glob(prefix + "*"):
            pid = stale.name[len(prefix):]
            if stale == tmp or not pid.isdigit() or not _pid_alive(int(pid)):
                stale.unlink()
    try:
        _write(tmp, content)
        os.replace(tmp, target)
    except OSError as exc:  # a full disk's error names no file: the target's name, then
        with contextlib.suppress(OSError):
            tmp.unlink()
        if exc.filename is None or Path(exc.filename) == tmp:
            raise OSError(exc.errno, exc.strerror, str(target)) from None
        raise
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(target.parent)
    return target


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # somebody else's live process
    except OSError:
        return False
    return True


class CommittedError(OSError):
    """The files of a group commit are committed (the journal is complete and durable)
    but moving them into place failed: they are there once :func:`recover` runs (every
    read of a result runs it), so the write is not lost."""


def _staged_name(order: int, name: str) -> str:
    return f"{order:03d}-{name}"


def _roll_forward(directory: Path) -> None:
    """Move the journal's files into place in the order they were given (the last
    one, a result's record, last: until it moves, readers see the old record), then
    remove the journal."""
    journal = directory / COMMIT
    for item in sorted(journal.iterdir()):
        order, _, name = item.name.partition("-")
        os.replace(item, directory / (name if order.isdigit() and name else item.name))
    journal.rmdir()
    _fsync_dir(directory)


def recover(directory: str | Path) -> None:
    """Finish or discard a group commit that a killed process left in ``directory``.

    A complete journal (``.golfpin-commit``) is installed; staging directories of
    processes that no longer run are removed. Nothing happens in a directory
    without them, or one this process cannot write (the reader then sees the state
    before the interrupted commit).
    """
    d = Path(directory)
    if not d.is_dir():
        return
    with contextlib.suppress(OSError):
        if (d / COMMIT).is_dir():
            _roll_forward(d)
        for stale in d.glob(STAGING + "*"):
            pid = stale.name[len(STAGING):]
            if not pid.isdigit() or not _pid_alive(int(pid)):
                shutil.rmtree(stale, ignore_errors=True)


def commit_files(directory: str | Path, files: dict[str, bytes | str | Writer]) -> Path:
    """Write several files of ``directory`` (created if missing) as one unit.

    After a kill at any moment, a reader that calls :func:`recover` sees either
    every old file or every new one.

    Parameters
    ----------
    directory : str or Path
        Target directory; other files in it are left alone.
    files : dict
        ``file name -> content`` as for :func:`atomic_write`.

    Returns
    -------
    Path
        The directory.

    Raises
    ------
    OSError
        Nothing was written, the directory is as it was: a full disk, or a file in the
        way that refuses to be replaced (immutable, append-only, a directory), found
        before any file moved; the error names that file.
    CommittedError
        The unit is committed but not all in place (an I/O error moving it, or a
        refusal after some files moved): the next read completes it.
    """
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    recover(d)
    staging = d / f"{STAGING}{os.getpid()}"
    shutil.rmtree(staging, ignore_errors=True)
    try:
        staging.mkdir()
        for order, (name, content) in enumerate(files.items()):
            _write(staging / _staged_name(order, name), content)
        _fsync_dir(staging)
        os.rename(staging, d / COMMIT)  # the commit point
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    try:
        _roll_forward(d)
    except OSError as exc:
        # a refusal stays (the next read could not complete the journal either); if
        # nothing had moved, the journal goes and the directory is as it was
        if exc.errno in _REFUSED and _withdrawn(d, len(files)):
            raise OSError(exc.errno, exc.strerror,
                          getattr(exc, "filename2", None) or exc.filename) from None
        raise CommittedError(exc.errno, f"committed; moving the files into place failed "
                             f"({exc.strerror or exc}), the next read completes it") from exc
    return d


#: The errors of a move into place that a retry cannot pass: a file in the way that
#: refuses to be replaced, or a read-only file system.
_REFUSED = (errno.EPERM, errno.EACCES, errno.EROFS, errno.EISDIR)


def _withdrawn(d: Path, count: int) -> bool:
    """After a commit's moves failed: True if none of its ``count`` files had moved,
    and the journal is removed. It is renamed aside first, so that no reader's
    recovery moves a file of it meanwhile; one that was partly moved in is put back
    for the next read to complete."""
    aside = d / f"{STAGING}{os.getpid()}"
    try:
        os.rename(d / COMMIT, aside)
    except OSError:  # already installed by a reader's recovery, or immovable
        return False
    try:
        untouched = len(list(aside.iterdir())) == count
    except OSError:
        untouched = False
    if not untouched:
        with contextlib.suppress(OSError):
            os.rename(aside, d / COMMIT)
        return False
    shutil.rmtree(aside, ignore_errors=True)
    return True


#: Name of the lock file of a directory a command writes into (:class:`DirectoryLock`).
LOCK = ".golfpin-lock"


class LockedError(OSError):
    """Another live process holds the directory's lock (:class:`DirectoryLock`)."""

    def __init__(self, directory: Path, holder: str):
        super().__init__(f"{directory} is in use by {holder}")
        self.directory, self.holder = directory, holder


class DirectoryLock:
    """One writer at a time in a directory: an exclusive ``flock`` on its
    ``.golfpin-lock`` file, which names the holder (command, process id, host and
    start time) for whoever is refused.

    The kernel releases the lock when its process ends, however it ends, so the lock
    of a dead process is simply taken over. The file is removed, lock still held, on
    release; a taker checks that the file it locked is still the one at the path (a
    releaser may have removed it in between) and tries again if not. The directory is
    created if missing, and removed again on release if this lock created it and it
    is still empty (a run refused or stopped before it wrote anything leaves nothing).

    Parameters
    ----------
    directory : str or Path
    command : str
        Who holds it, for the message (``"golfpin optimize"``).
    """

    def __init__(self, directory: str | Path, command: str):
        self.directory = Path(directory)
        self.command = command
        self._fd: int | None = None
        self._created: list[Path] = []

    def acquire(self) -> DirectoryLock:
        """Take the lock (creating the directory if missing), or raise LockedError.
        A stop raises KeyboardInterrupt with no lock file and no created directory
        left behind."""
        from golfpin.ocp.interrupt import active

        stop = active()
        if stop is not None:
            stop.checkpoint()  # a stop recorded before: nothing is created
        try:
            self._take(stop)
        except BaseException:
            # the stop that the hold defers to its end raises once the lock is taken:
            # the lock and the directories it created go again
            self.release()
            raise
        return self

    def _take(self, stop) -> None:
        """Create the directory, lock its file and write the record (``stop``: the
        installed request, whose signals are deferred over it)."""
        import fcntl
        import json
        import socket
        import time

        # a signal between taking the lock and writing its record is deferred to the end
        with stop.hold() if stop is not None else contextlib.nullcontext():
            missing, p = [], self.directory.absolute()
            while not p.exists() and p != p.parent:
                missing.append(p)
                p = p.parent
            self.directory.mkdir(parents=True, exist_ok=True)
            self._created = missing  # deepest first
            path = self.directory / LOCK
            fd = None
            try:
                while True:
                    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
                    try:
                        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    except BlockingIOError:
                        holder = _read_holder(fd)
                        os.close(fd)
                        fd = None
                        raise LockedError(self.directory, holder) from None
                    try:
                        same = os.fstat(fd).st_ino == os.stat(path).st_ino
                    except FileNotFoundError:
                        same = False
                    if same:
                        break
                    os.close(fd)  # removed by its releaser after we opened it: again
                    fd = None
                record = {"command": self.command, "pid": os.getpid(),
                          "host": socket.gethostname(),
                          "started": time.strftime("%Y-%m-%d %H:%M:%S")}
                os.ftruncate(fd, 0)
                os.pwrite(fd, (json.dumps(record) + "\n").encode(), 0)
                self._fd = fd
            except BaseException:
                if fd is not None:  # locked by us: nobody else holds it, so it goes
                    with contextlib.suppress(OSError):
                        os.unlink(path)
                    os.close(fd)
                self._remove_created()
                raise

    def release(self) -> None:
        """Remove the lock file and the directories the lock created, with signals
        deferred over it. Never raises for a stop: the command that holds the lock
        reports its stops itself (a stop it has handled would be reported twice)."""
        if self._fd is None:
            return
        from golfpin.ocp.interrupt import active

        stop = active()
        try:
            with stop.hold() if stop is not None else contextlib.nullcontext():
                with contextlib.suppress(OSError):
                    os.unlink(self.directory / LOCK)
                os.close(self._fd)
                self._fd = None
                self._remove_created()
        except KeyboardInterrupt:
            # raised only by the hold's end, once the lock is released (signals do not
            # raise inside it); the stop stays recorded in the request
            pass

    def _remove_created(self) -> None:
        for d in self._created:  # deepest first; stops at the first that holds anything
            try:
                d.rmdir()
            except OSError:
                break
        self._created = []

    def __enter__(self) -> DirectoryLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _read_holder(fd: int) -> str:
    """The holder a lock file names, in words (``golfpin optimize, process 123 on
    host, since 2026-12-25 06:12:03``)."""
    import json

    try:
        record = json.loads(os.pread(fd, 4096, 0).decode() or "{}")
        return (f"{record['command']} (process {record['pid']} on {record['host']}, since "
                f"{record['started']})")
    except (OSError, ValueError, KeyError, TypeError):
        return "another golfpin process (its lock file names no holder yet)"
