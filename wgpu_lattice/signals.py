"""SIGINT, SIGTERM, SIGHUP, SIGQUIT and the other signals whose default ends the process (SIGNALS)
while a command runs: noted when they arrive, acted on at a safe point.

A Python signal handler that raises does so wherever the main thread happens to be: inside a
finaliser (wgpu's GPUObjectBase.__del__, where the exception is printed as "ignored" and lost, and
the export renders on), or halfway through building an object (whose finaliser then fails on the
attributes it never got). So while a command runs (`handled()`), the handler only notes the signal;
the loops that take time (export, profile, accuracy) call `check()` between frames, which raises
`Interrupted` there, and the clean-up that any failure runs (atomic.py's temporary files) runs for
an interrupt too; the window's event loop looks at `pending()` between frames (cli.cmd_run). A
second signal raises at once, for a command stuck between checks: one that comes STUCK_S or more
after the first, which a command that is not stuck has acted on by then. Sooner (a second SIGTERM
20 ms after the first, a terminal's Ctrl-C and then its SIGHUP as it closes) it is only noted,
like the first, since raised where it lands it may be lost in a finaliser, printed as "Exception
ignored"; and never once `Interrupted` has been raised, while the clean-up runs: raised there, it
would cut the clean-up short and leave the temporary files it was removing.

SIGHUP (a closed terminal or ssh session), SIGQUIT (Ctrl-\\), SIGUSR1, SIGUSR2, SIGALRM and
SIGXCPU (a CPU-time limit, ulimit -t) are handled as SIGINT and SIGTERM are: their default would
end the process where it stands, temporary files and all. (SIGPIPE and SIGXFSZ Python ignores,
so that a write fails instead, streams.py and atomic.py say how; SIGTSTP stops the process and
SIGCONT lets it go on, as they should; SIGKILL and SIGSTOP cannot be caught.)

The command line installs the handler first thing (early(), as the package loads), before even
its own light imports (argparse, dataclasses, re: some 50 ms on a busy machine), let alone its
heavy ones (numpy, wgpu), and
turns `Interrupted` into one line and exit status 128 + the signal's number: 130 for SIGINT, 143
for SIGTERM, 129 for SIGHUP, 131 for SIGQUIT (138, 140, 142 and 152 for the others).
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

NAMES = ("SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGUSR1", "SIGUSR2", "SIGALRM", "SIGXCPU")
SIGNALS = tuple(getattr(signal, name) for name in NAMES if hasattr(signal, name))


class Interrupted(KeyboardInterrupt):
    """One of SIGNALS, raised at a safe point; `outcome` says what the interrupted work kept
    or removed, for the user (set by the code that cleaned up)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum
        self.outcome = ""

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


STUCK_S = 1.0  # a second signal this long after the first raises where it lands

_pending: int | None = None  # the first signal received under handled(), until it ends
_raised = False  # whether Interrupted has been raised for it: the clean-up is running
_noted_at = 0.0  # when it came (time.monotonic)
_ending = False  # set by ending(): handled() leaves the signals ignored, for the process's exit


def _note(signum: int, _frame) -> None:
    global _pending, _raised, _noted_at
    if _pending is None:
        _pending, _noted_at = signum, time.monotonic()
    elif not _raised and time.monotonic() - _noted_at >= STUCK_S:
        _raised = True
        raise Interrupted(signum)


def pending() -> int | None:
    """The signal received and not yet acted on, or None."""
    return _pending


def check() -> None:
    """Raise Interrupted if a signal has arrived (a no-op outside handled())."""
    global _raised
    if _pending is not None:
        _raised = True
        raise Interrupted(_pending)


def install() -> None:
    """(Re)install the noting handler, over any another library put in its place."""
    for sig in SIGNALS:
        signal.signal(sig, _note)


def ending() -> None:
    """The process ends when handled() does, for a signal: let it ignore SIGNALS from then on, so
    that a second one during the interpreter's own exit (its finalisers take a while) does not
    end it by the signal's default instead of the exit status that says so."""
    global _ending
    _ending = True


def early() -> None:
    """The command line's handlers, as `python -m wgpu_lattice` or the wgpu-lattice script starts
    (the package's __init__): what arrives before main() is noted, and main() acts on it."""
    if threading.current_thread() is threading.main_thread():
        install()


@contextmanager
def handled() -> Iterator[None]:
    """Within the block, SIGNALS are noted for check() instead of raising where they
    land; the previous handlers come back after it. Only the main thread can handle signals:
    elsewhere this does nothing."""
    global _pending, _raised
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}
    install()
    try:
        yield
    finally:
        for sig, handler in previous.items():
            if _ending:
                signal.signal(sig, signal.SIG_IGN)
            elif handler is not None:  # None: a handler set outside Python, which cannot be put back
                signal.signal(sig, handler)
        _pending, _raised = None, False
