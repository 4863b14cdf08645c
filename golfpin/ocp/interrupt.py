"""Ctrl-C and SIGTERM as a request to stop a solve, never as a lost result.

A :class:`StopRequest` owns the SIGINT and SIGTERM handlers of the main thread while
it is installed (``with StopRequest(): ...``). Every signal is recorded
(:attr:`StopRequest.received`). Until the request is armed, a signal also raises
KeyboardInterrupt, as Python's default handler does: nothing has been solved yet, so
the caller stops at once. The solver arms it as its first NLP starts; from then on a
signal is only recorded: the Ipopt iteration callback reads the record and asks
Ipopt to stop, between two NLPs the solver stops refining, and after the solve the
caller finishes its report and save before it stops. So from the moment Ipopt starts,
no signal can interrupt the code that keeps what Ipopt returned.

A KeyboardInterrupt raised inside some C extensions is lost (SWIG's overload
dispatch, a library that catches every exception): :meth:`StopRequest.checkpoint`
raises it again from a safe place, and :meth:`StopRequest.hold` defers it over a
few lines that must not be cut in two (a lock taken and its record written).

:func:`active` is the request installed now (the solver uses it, or installs its own
for its own duration when there is none). :class:`Interrupted` is the
KeyboardInterrupt of a stop that came once part of the work was kept (the command
line reports what is kept and exits 1, not 130).
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["Interrupted", "StopRequest", "active", "signal_name"]

_LOCAL = threading.local()  # per thread: the installed requests, innermost last


def _stack() -> list:
    if not hasattr(_LOCAL, "stack"):
        _LOCAL.stack = []
    return _LOCAL.stack


def active() -> StopRequest | None:
    """The innermost :class:`StopRequest` installed in this thread, or None."""
    stack = _stack()
    return stack[-1] if stack else None


def signal_name(signum: int | None) -> str:
    """How messages name a stop signal: ``Ctrl-C`` for SIGINT, else its name."""
    if signum is None or signum == signal.SIGINT:
        return "Ctrl-C"
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


class Interrupted(KeyboardInterrupt):
    """A stop that came once part of the work was kept.

    A plain KeyboardInterrupt means that nothing was written (the command line exits
    130); this one carries what is kept, for the command line to report (exit 1).

    Parameters
    ----------
    kept : str
        What is kept and how to go on, e.g. ``"the designs solved so far are kept in
        DIR"``.
    signum : int, optional
        The signal that stopped the work (None: not known).
    """

    def __init__(self, kept: str, signum: int | None = None):
        super().__init__(kept)
        self.kept = kept
        self.signum = signum


class StopRequest:
    """Signals as a request to stop (module docstring).

    Parameters
    ----------
    announce : str, optional
        Printed on standard error when the first signal is recorded once armed;
        ``{signal}`` in it becomes the signal's name (:func:`signal_name`).
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, announce: str | None = None):
        self.announce = announce
        self.armed = False
        self.received: int | None = None
        self._held = 0
        self._previous: dict = {}

    @property
    def requested(self) -> bool:
        """True once a signal has been recorded."""
        return self.received is not None

    @property
    def what(self) -> str:
        """The recorded signal's name for messages (``Ctrl-C``, ``SIGTERM``)."""
        return signal_name(self.received)

    def arm(self) -> None:
        """From now on record signals instead of raising KeyboardInterrupt."""
        self.armed = True

    def request(self, signum: int = signal.SIGINT) -> None:
        """Record a stop request as a signal would (armed or not)."""
        first = self.received is None
        self.received = signum
        if first:
            # the user asked the program to stop; without the compiled module loaded
            # there are no builds (and a handler should not import CasADi)
            compiled = sys.modules.get("golfpin.ocp.compiled")
            if compiled is not None:
                compiled.skip_builds_at_exit()
            if self.armed and self.announce:
                print(self.announce.replace("{signal}", self.what), file=sys.stderr,
                      flush=True)

    def checkpoint(self) -> None:
        """Raise KeyboardInterrupt if a signal came while unarmed (one that a C
        extension may have swallowed)."""
        if self.received is not None and not self.armed and not self._held:
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def hold(self):
        """Record signals without raising over the block; raise at its end if one
        came while unarmed."""
        self._held += 1
        try:
            yield self
        finally:
            self._held -= 1
        self.checkpoint()

    def _handler(self, signum, frame):
        self.request(signum)
        if not self.armed and not self._held:
            raise KeyboardInterrupt

    def __enter__(self) -> StopRequest:
        if threading.current_thread() is threading.main_thread():  # signals reach only it
            for sig in self.SIGNALS:
                previous = signal.getsignal(sig)
                if previous is signal.SIG_IGN:
                    continue  # a background job's ignored SIGINT stays ignored
                self._previous[sig] = signal.signal(sig, self._handler)
        _stack().append(self)
        return self

    def __exit__(self, *exc) -> None:
        stack = _stack()
        if stack and stack[-1] is self:
            stack.pop()
        self.restore()

    def restore(self) -> None:
        """Put back the handlers this request replaced."""
        for sig, previous in self._previous.items():
            signal.signal(sig, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()

    def ignore_from_now(self) -> None:
        """Ignore SIGINT and SIGTERM for the rest of the process, and forget the
        handlers this request replaced: for a program whose work is done, so that a
        late signal cannot kill it after its output is written. ``SIG_IGN``, not a
        Python handler: the interpreter's finalisation resets every Python-level
        handler to the default action (a signal then kills the process), while an
        ignored signal stays ignored to the end."""
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                signal.signal(sig, signal.SIG_IGN)
        self.armed = True
        stack = _stack()
        if stack and stack[-1] is self:
            stack.pop()
        self._previous.clear()
