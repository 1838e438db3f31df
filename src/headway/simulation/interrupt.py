"""Interruption by SIGINT and SIGTERM: the first signal asks for a clean stop, a second aborts.

Inside :func:`catching_interrupts` the first signal only records its number: the running work
notices it at its next safe point (:func:`requested`), stops there with what it has computed
(a :class:`~headway.simulation.result.Stop` with code ``"interrupted"``), and the caller writes
that. The handler must do no more than that: the right-hand sides of
:func:`~headway.simulation.integrate.integrate_segments` are Python called from Fortran, where an
exception raised by a handler is lost (the solver reports a failure of its own instead), and a
compiled kernel only returns to Python when it is done anyway.

A second signal restores the default dispositions (a third one kills the process outright) and
raises :class:`KeyboardInterrupt`; :func:`aborted` then stays true, so that a caller whose
exception was swallowed on the way still knows not to write anything.

Outside :func:`catching_interrupts` nothing is installed and :func:`requested` is 0.
"""
from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager
from typing import Iterator

__all__ = ["catching_interrupts", "requested", "aborted", "check", "exit_status", "signal_name", "Interrupted"]

_received = 0  # number of the first signal caught, 0 while none
_aborted = False
_depth = 0  # nesting of catching_interrupts (only the outermost installs handlers)


class Interrupted(Exception):
    """Raised where work stopped by a signal has no partial result to return (see :func:`check`).

    Parameters
    ----------
    signum : int
        The signal's number, kept as the attribute ``signum``.
    """

    def __init__(self, signum: int):
        super().__init__(f"interrupted by {signal_name(signum)}")
        self.signum = signum


def requested() -> int:
    """The number of the signal that asked the work to stop (``signal.SIGINT``, ...), else 0."""
    return _received


def aborted() -> bool:
    """Whether a second signal asked to abort without writing anything."""
    return _aborted


def check() -> None:
    """Raise :class:`Interrupted` if a stop was requested (for work without a partial result)."""
    if _received:
        raise Interrupted(_received)


def exit_status(signum: int) -> int:
    """The shell's exit status of a command ended by ``signum``: 128 + its number (130, 143).

    Parameters
    ----------
    signum : int
        The signal's number.

    Returns
    -------
    int
    """
    return 128 + int(signum)


def signal_name(signum: int) -> str:
    """``"SIGINT"``, ``"SIGTERM"``, ... for a signal number.

    Parameters
    ----------
    signum : int
        The signal's number.

    Returns
    -------
    str
        Its name, or ``"signal N"`` for a number that names none.
    """
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


@contextmanager
def catching_interrupts(signals=(signal.SIGINT, signal.SIGTERM), notice: str | None = None) -> Iterator[None]:
    """Catch ``signals`` for the duration of the block: the first sets :func:`requested`.

    A second signal restores the default dispositions and raises :class:`KeyboardInterrupt`.
    ``notice`` is written to stderr when the first signal arrives (the stop may take a moment).
    The previous handlers are restored, and the flags cleared, when the block ends. Handlers can
    only be installed in the main thread: elsewhere the block runs with nothing installed. Nested
    blocks keep the outer block's handlers and flags.

    Parameters
    ----------
    signals : tuple of int
        The signals caught.
    notice : str, optional
        Written to stderr when the first signal arrives (the stop may take a moment).

    Yields
    ------
    None
    """
    global _received, _aborted, _depth
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if _depth:  # already catching: the outer block's handlers and flags stay
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return

    def handler(signum, frame):
        global _received, _aborted
        if _received:
            _aborted = True
            for s in signals:
                signal.signal(s, signal.SIG_DFL)
            raise KeyboardInterrupt
        _received = signum
        if notice:
            # os.write, not print: a print interrupted inside another print raises RuntimeError
            try:
                os.write(2, notice.encode())
            except OSError:
                pass

    previous = {s: signal.getsignal(s) for s in signals}
    _received, _aborted = 0, False
    _depth = 1
    try:
        for s in signals:
            signal.signal(s, handler)
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
        _received, _aborted, _depth = 0, False, 0
