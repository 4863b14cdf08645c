"""Checks the commands share: configuration files, output paths, failed results.

Every check raises :class:`~golfpin.errors.SpecError` (the command line prints its
one line and exits 2) before anything is solved or written.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from pathlib import Path

from golfpin.errors import SpecError, path_kind


def path_arg(text: str) -> Path:
    """An argparse type for paths: a non-empty string (``''``, an unset shell variable,
    would be the current directory)."""
    import argparse

    if text == "":
        raise argparse.ArgumentTypeError("an empty path (a path was expected)")
    return Path(text)


#: Tables a configuration file may hold.
CONFIG_TABLES = ("golfer", "club", "swing")


def load_config(path: Path, option: str = "--config") -> dict:
    """Read a TOML configuration file and check its tables.

    Parameters
    ----------
    path : Path
        The file given on the command line.
    option : str
        The flag that named it (for the message).

    Returns
    -------
    dict
        ``table name -> dict`` for the tables present (only :data:`CONFIG_TABLES`).

    Raises
    ------
    SpecError
        A missing file, a directory, unreadable or non-UTF-8 bytes, invalid TOML, an
        unknown table or a table that is not a table (``swing = 3``).
    """
    from golfpin.anthropometry import load_toml

    data = load_toml(path, option)
    for name, value in data.items():
        if name not in CONFIG_TABLES:
            raise SpecError(f"config table [{name}]", "unknown",
                            ", ".join(f"[{t}]" for t in CONFIG_TABLES))
        if not isinstance(value, dict):
            raise SpecError(f"config [{name}]", value, f"a table ([{name}] with key = value lines)")
        check_types(name, value, _table_class(name))
    return data


def _table_class(name: str):
    if name == "golfer":
        from golfpin.anthropometry import GolferSpec

        return GolferSpec
    if name == "club":
        from golfpin.club import ClubSpec

        return ClubSpec
    from golfpin.swing import SwingConfig

    return SwingConfig


def _kind(example) -> str:
    if isinstance(example, bool):
        return "true or false"
    if isinstance(example, (int, float)):
        return "a number"
    if isinstance(example, str):
        return "a string in quotes"
    return "a list"


def _plural(example) -> str:
    """``_kind`` of a list's items: "numbers", "strings in quotes", "lists"."""
    if isinstance(example, str):
        return "strings in quotes"
    if isinstance(example, bool):
        return "true or false values"
    return _kind(example).replace("a ", "", 1) + "s"


def _fits(value, example) -> bool:
    """True if a TOML ``value`` has the type of the default ``example``."""
    if example is None:
        return True  # an optional field: its own validator decides
    if isinstance(example, bool):
        return isinstance(value, bool)
    if isinstance(example, (int, float)):
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if isinstance(example, str):
        return isinstance(value, str)
    if isinstance(example, (tuple, list)):
        if not isinstance(value, list):
            return False
        return not example or all(_fits(v, example[0]) for v in value)
    return True


def check_types(table: str, data: dict, dataclass_type) -> None:
    """Raise SpecError for the first known field of ``data`` whose TOML type differs
    from its default's (a string where a number belongs, a number for a list...)."""
    from dataclasses import MISSING, fields

    for f in fields(dataclass_type):
        if f.name not in data:
            continue
        example = f.default if f.default is not MISSING else (
            f.default_factory() if f.default_factory is not MISSING else None)
        if "|" in str(f.type) and "None" not in str(f.type):
            continue  # a field of several kinds (a name or a table): its validator says
        if not _fits(data[f.name], example):
            inner = ""
            if isinstance(example, (tuple, list)) and example:
                inner = " of " + _plural(example[0])
                if isinstance(example[0], (tuple, list)) and example[0]:
                    inner = " of lists of " + _plural(example[0][0])
            raise SpecError(f"{table}.{f.name}", data[f.name], _kind(example) + inner)


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _check_parents(path: Path, option: str, shown: Path | None = None) -> None:
    """Every existing ancestor of ``path`` is a directory this process may write in
    (the message names ``shown``, by default ``path``)."""
    existing = _nearest_existing(path.parent if path.parent != path else path)
    path = path if shown is None else shown
    if not existing.is_dir():
        raise SpecError(option, str(path), f"a path under directories ({existing} is a file)")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise SpecError(option, str(path), f"a writable location ({existing} is read-only)")
    # os.access trusts the permission bits; root passes them everywhere, and some
    # file systems (/sys, /proc, a read-only mount) refuse only the write itself: so a
    # hidden file is created there and removed (a file watcher sees it come and go)
    try:
        fd, probe = tempfile.mkstemp(prefix=".golfpin-probe-", dir=existing)
    except OSError as exc:
        raise SpecError(option, str(path), f"a writable location (no file can be created "
                        f"in {existing}: {exc.strerror or exc})") from None
    os.close(fd)
    with contextlib.suppress(OSError):  # an append-only directory keeps it: harmless
        os.unlink(probe)


def result_in(directory: Path) -> bool:
    """True if ``directory`` holds a result (either file of the pair, or a pending commit)."""
    d = Path(directory)
    return any((d / name).exists() for name in ("result.json", "result.npz", ".golfpin-commit"))


def check_result_dir(directory: Path, force: bool, option: str = "--out",
                     files: tuple[str, ...] = ()) -> None:
    """Before a solve: the result directory can be written and holds no result
    unless ``force`` (golfpin never replaces a result silently), in which case the
    files it holds can be replaced. ``files`` names the other files the save writes
    beside the pair (a fit's ``fitted.urdf``): each target that exists must be a
    regular file that can be replaced (an append-only or immutable file, or one in
    such a directory, refuses a rename over it even to root)."""
    if str(directory) == "":
        raise SpecError(option, "", "a directory name (it is empty)")
    d = Path(directory)
    if d.exists() and not d.is_dir():
        raise SpecError(option, str(d), "a directory (it is a file)")
    _check_parents(d / "result.json", option, shown=d)
    if result_in(d) and not force:
        raise SpecError(option, str(d), "a directory without a result: it holds one "
                        f"({describe_result(d)}); choose another {option} or pass --force "
                        "to replace it")
    for name in (*files, "result.json", "result.npz"):
        f = d / name
        kind = path_kind(f)
        if kind is not None:
            raise SpecError(option, str(d), f"a result directory ({name} is {kind})")
        if force and f.exists():
            try:  # an immutable file (chattr +i) refuses even root, which access() hides
                with open(f, "ab"):
                    pass
            except OSError as exc:
                raise SpecError(option, str(d), f"a directory whose result --force can "
                                f"replace ({name}: {exc.strerror or exc})") from None
        if f.exists():
            _check_replaceable(f, option, d)


#: Linux's ``FS_IOC_GETFLAGS`` ioctl and the inode flags that refuse a rename over a
#: file (``chattr +i``, ``+a``), even to root.
_FS_IOC_GETFLAGS = 0x80086601
_NO_REPLACE = {0x10: "immutable", 0x20: "append-only"}


def _replace_refused(path: Path) -> str | None:
    """Why ``path``'s attributes refuse a rename over it or in it (``"append-only"``,
    ``"immutable"``), read without touching it; None where they do not, or where the
    system cannot say (not Linux, a file system without the flags)."""
    try:
        import fcntl
    except ImportError:
        return None
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError:
        return None
    try:
        flags = int.from_bytes(fcntl.ioctl(fd, _FS_IOC_GETFLAGS, bytes(8))[:4], sys.byteorder)
    except OSError:
        return None
    finally:
        os.close(fd)
    return next((why for bit, why in _NO_REPLACE.items() if flags & bit), None)


def _check_replaceable(f: Path, option: str, d: Path) -> None:
    """``f`` (which exists) can be replaced by the save's rename into place: neither it
    nor its directory is append-only or immutable (such a file still opens for
    appending)."""
    for what in (f, d):
        why = _replace_refused(what)
        if why is not None:
            raise SpecError(option, str(d), f"a directory whose files the save can replace "
                            f"({f} cannot be replaced: {what} is {why})")


def check_output_file(path: Path, option: str) -> None:
    """Before any work: ``path`` is a file name that can be written: not a directory,
    and, if it exists, a regular file (a FIFO or a device would be replaced by one)."""
    p = Path(path)
    if str(path) == "":
        raise SpecError(option, "", "a file name (it is empty)")
    if p.is_dir() or str(path).endswith(os.sep):
        raise SpecError(option, str(p), "a file name (it is a directory)")
    kind = path_kind(p)
    if kind is not None:
        raise SpecError(option, str(p), f"a regular file or a new name (it is {kind})")
    _check_parents(p, option)
    if p.exists() and not os.access(p, os.W_OK):
        raise SpecError(option, str(p), "a writable file (it is read-only)")


def check_output_dir(path: Path, option: str) -> None:
    """Before any work: ``path`` is, or can be created as, a writable directory."""
    if str(path) == "":
        raise SpecError(option, "", "a directory name (it is empty)")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise SpecError(option, str(p), "a directory (it is a file)")
    _check_parents(p / "x", option, shown=p)


def load_guess(directory: Path, option: str = "--guess"):
    """The saved result ``--guess`` names, or SpecError naming the option and why
    (missing, corrupt, edited: :meth:`golfpin.result.SwingResult.load`'s reason)."""
    from golfpin.result import ResultError, SwingResult

    try:
        return SwingResult.load(directory)
    except ResultError as exc:
        raise SpecError(option, str(directory), f"a saved result ({exc})") from None


def describe_result(directory: Path) -> str:
    """One line about the result in ``directory`` (status and carry), never raising."""
    from golfpin.result import ResultError, SwingResult

    try:
        r = SwingResult.load(directory)
    except ResultError as exc:
        return f"unreadable: {exc}"
    carry = r.metrics.get("carry")
    status = f"FAILED: {r.failure}" if r.failure else "converged"
    return status + (f", carry {carry:.1f} m" if isinstance(carry, (int, float)) else "")


def warn_if_failed(result, directory: Path, command: str) -> None:
    """Print one line to stderr when ``result`` is not a converged optimum."""
    if result.failure:
        print(f"golfpin {command}: warning: {directory} holds a FAILED result "
              f"({result.failure}); what is shown is its last iterate", file=sys.stderr)


@contextlib.contextmanager
def output_lock(directory: Path, command: str, option: str = "--out"):
    """Hold ``directory``'s lock (:class:`golfpin.io.DirectoryLock`) for the ``with``
    block, or raise SpecError naming the run that holds it: two runs never write
    into one directory together."""
    from golfpin.io import DirectoryLock, LockedError

    lock = DirectoryLock(directory, command)
    try:
        lock.acquire()
    except LockedError as exc:
        raise SpecError(option, str(directory), f"a directory no other run writes into "
                        f"({exc.holder} writes there: wait for it, or choose another "
                        f"{option})") from None
    except OSError as exc:  # the disk filled, or the directory went away, since the probe
        raise SpecError(option, str(directory), f"a writable directory (taking its lock: "
                        f"{exc.strerror or exc})") from None
    try:
        yield lock
    finally:
        lock.release()

