"""The ``golfpin`` command line.

Each sub-command lives in its own module under :mod:`golfpin.commands` and provides
two functions: ``configure(parser)`` adds its arguments to an ``argparse`` parser and
``run(args) -> int`` does the work and returns the exit status. Modules are imported
only when their command runs, so ``golfpin flight`` does not pay for Pinocchio.

Exit status: 0 success, 1 a solve or run that failed (or was interrupted once part
of its work was saved: the message names the signal and what is kept), 2 bad input
(the message names the field and its allowed range, and no file is written), 130
interrupted (Ctrl-C) before anything was written. Every error is one line on stderr,
never a traceback (set ``GOLFPIN_TRACEBACK=1`` to see one for an unexpected error).
"""

from __future__ import annotations

import argparse
import importlib
import os
import select
import signal
import sys
import threading

from golfpin import __version__

# golfpin.errors (NumPy) is imported in _main, once the signal handlers are in place

#: command name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "model": ("golfpin.commands.model", "write a golfer-with-driver URDF from height, mass, sex"),
    "flight": ("golfpin.commands.flight", "ball flight calculator: carry, apex, landing angle"),
    "optimize": ("golfpin.commands.optimize", "optimise the swing for maximum carry"),
    "fit": ("golfpin.commands.fit", "fit club and golfer fields with the swing, in one NLP"),
    "replay": ("golfpin.commands.replay", "replay a saved swing in meshcat (live or static HTML)"),
    "plot": ("golfpin.commands.plot", "the paper's figures from a saved swing"),
    "sweep": ("golfpin.commands.sweep", "optimise many golfer and club designs on Dask"),
    "compare": ("golfpin.commands.compare", "saved swings side by side: metrics and torques"),
    "validate": ("golfpin.commands.validate", "the model against published measurements"),
}


def _version_text() -> str:
    try:
        from golfpin.dynamics import aba_backend_name

        backend = aba_backend_name()
    except Exception as exc:  # noqa: BLE001 - version output must never fail
        backend = f"unavailable ({type(exc).__name__})"
    return f"golfpin {__version__} (ABA backend: {backend})"


class _VersionAction(argparse.Action):
    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, help="print the version and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        print(_version_text())
        parser.exit(0)


class _Parser(argparse.ArgumentParser):
    """argparse's parser with bad flags reported in one line (not the usage too)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(available: dict[str, tuple[str, str]] | None = None) -> argparse.ArgumentParser:
    """The argument parser with every available sub-command."""
    parser = _Parser(prog="golfpin", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (modname, helptext) in (available or COMMANDS).items():
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name == modname:
                continue  # command not built yet in this checkout
            raise
        p = sub.add_parser(name, help=helptext, description=helptext)
        mod.configure(p)
        p.set_defaults(_run=mod.run)
    return parser


def _stdout_gone() -> bool:
    """True if standard output is a pipe whose reader has closed it: its descriptor
    polls as in error (Linux, macOS), or, buffered, its flush breaks the pipe."""
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        if any(event & select.POLLERR for _, event in poller.poll(0)):
            return True
    except (OSError, ValueError, AttributeError):
        pass
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        return True
    except (OSError, ValueError):
        return False
    return False


def _silence_stdout() -> None:
    """Point standard output at /dev/null, so that the flush at exit does not fail
    again on a closed pipe (where stdout has a file descriptor at all)."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, sys.stdout.fileno())
        finally:
            os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: list[str] | None = None, *, _entry: bool = False) -> int:
    """Run one ``golfpin`` command; returns its exit status.

    SIGINT and SIGTERM are a :class:`~golfpin.ocp.interrupt.StopRequest` for the whole
    command: before a solve starts they stop it at once (exit 130); once a solve has
    started they are recorded and the command saves what it has. ``_entry`` (the
    console script) ignores them once the command has returned, so a late Ctrl-C
    cannot kill the process after its output is written.
    """
    stop = None
    try:
        try:  # a Ctrl-C from here on is one line, not a traceback
            from golfpin.ocp.interrupt import StopRequest

            stop = StopRequest().__enter__()
        except KeyboardInterrupt:
            print(_interrupted_at_start(argv, "Ctrl-C"), file=sys.stderr)
            return 130
        return _main(argv, stop)
    finally:
        if _entry:
            _ignore_stop_signals(stop)
        elif stop is not None:
            stop.__exit__(None, None, None)


def _ignore_stop_signals(stop) -> None:
    """SIGINT and SIGTERM ignored for the rest of the process (the console script's
    end: see :meth:`~golfpin.ocp.interrupt.StopRequest.ignore_from_now`)."""
    if stop is not None:
        stop.ignore_from_now()
    elif threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)


def _command_of(argv: list[str] | None) -> str | None:
    """The sub-command named in ``argv`` (default ``sys.argv[1:]``), before parsing."""
    words = sys.argv[1:] if argv is None else argv
    return next((w for w in words if not str(w).startswith("-")), None)


def _interrupted_at_start(argv: list[str] | None, what: str) -> str:
    """The line for a stop while the command line starts (imports, parsing)."""
    command = _command_of(argv)
    prefix = f"golfpin {command}" if command in COMMANDS else "golfpin"
    return f"{prefix}: interrupted ({what}) before the command started; nothing was written"


def _main(argv, stop) -> int:
    try:
        from golfpin.errors import GolfpinError

        parser = build_parser()
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad flag (one line printed)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    except (KeyboardInterrupt, Exception) as exc:
        # also a KeyboardInterrupt that a C extension's import turned into another
        # error (NumPy's ImportError "... bad install")
        if not isinstance(exc, KeyboardInterrupt) and not stop.requested:
            raise
        print(_interrupted_at_start(argv, stop.what), file=sys.stderr)
        return 130
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    prefix = f"golfpin {args.command}"
    try:
        code = int(args._run(args) or 0)
        sys.stdout.flush()  # a reader that went away shows here, not at exit
        return code
    except GolfpinError as exc:
        print(f"{prefix}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        return _interrupted(prefix, args.command, stop, exc)
    except BrokenPipeError as exc:  # the reader went away (``golfpin compare A B | head``)
        if not _stdout_gone():
            print(f"{prefix}: error: {exc}", file=sys.stderr)
            return 1
        _silence_stdout()
        return 141  # as a process killed by SIGPIPE
    except OSError as exc:  # a path the user gave that the system refuses
        if stop.requested and not stop.armed:
            return _interrupted(prefix, args.command, stop)
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{prefix}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - one line, not a traceback, for the user
        if stop.requested and not stop.armed:
            # a KeyboardInterrupt that a C extension turned into another error
            return _interrupted(prefix, args.command, stop)
        if os.environ.get("GOLFPIN_TRACEBACK"):
            raise
        print(f"{prefix}: internal error (please report it): {type(exc).__name__}: {exc} "
              "(GOLFPIN_TRACEBACK=1 shows the traceback)", file=sys.stderr)
        return 1


def _interrupted(prefix: str, command: str, stop, exc: BaseException | None = None) -> int:
    """Exit 130 after a stop before any solve began (optimize turns one during or
    after its solve into a saved result); exit 1 for an
    :class:`~golfpin.ocp.interrupt.Interrupted` stop, which names what it kept."""
    from golfpin.ocp.interrupt import Interrupted, signal_name

    compiled = sys.modules.get("golfpin.ocp.compiled")
    if compiled is not None:
        compiled.skip_builds_at_exit()  # the user asked the program to stop
    if isinstance(exc, Interrupted):
        what = signal_name(exc.signum) if exc.signum is not None else stop.what
        print(f"{prefix}: interrupted ({what}); {exc.kept}", file=sys.stderr)
        return 1
    what = ("before the solve; nothing was written" if command in ("optimize", "fit")
            else "no file is left half-written")
    print(f"{prefix}: interrupted ({stop.what}) {what}", file=sys.stderr)
    return 130


def entry() -> None:
    """The ``golfpin`` console script: :func:`main`, with SIGINT and SIGTERM ignored
    once it has returned (through the interpreter's exit)."""
    sys.exit(main(_entry=True))


if __name__ == "__main__":  # pragma: no cover
    entry()
