"""Standard output and error that may be closed, full or gone: a command's report is lost, never
its work.

`render | head -c 10` closes the pipe under the lines still to come; `> /dev/full` fails every
write; `2>&-` starts the process with no stderr at all (Python's sys.stderr is then None, and the
next file opened takes its descriptor, where a child process such as ffmpeg would write its
messages). So while a command runs (`guarded()`):

- a standard descriptor (0, 1, 2) closed at the start is opened on /dev/null, and sys.stdout and
  sys.stderr are made again where Python left them None;
- a write to stdout or stderr that fails is noted and the descriptor pointed at /dev/null, so the
  lines after it (and the interpreter's flush at exit) go nowhere instead of raising wherever a
  print happens to be: in a progress bar, halfway through the files a command writes;
- the command runs to its end, its files written as they would have been, and `failure()` says
  which stream failed first and how, for the command line's one line and exit status.
"""

from __future__ import annotations

import errno
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, suppress

STDOUT, STDERR = "standard output", "standard error"

_failures: dict[str, OSError] = {}  # STDOUT or STDERR -> the first error writing to it


def _closed(fd: int) -> bool:
    try:
        os.fstat(fd)
    except OSError:
        return True
    return False


def _to_null(fd: int) -> None:
    """/dev/null on `fd`, inherited by child processes (os.open's own descriptors are not: a
    closed stderr opened so was closed again in every child, and pyGLFW's probe of its library,
    a child Python, found none)."""
    null = os.open(os.devnull, os.O_RDWR)
    if null != fd:
        os.dup2(null, fd)
        os.close(null)
    else:
        os.set_inheritable(fd, True)


def reopen_closed() -> None:
    """Open /dev/null on each standard descriptor that is closed, and make sys.stdout and
    sys.stderr where Python could not (they are None when the process started without them)."""
    for fd in (0, 1, 2):
        if _closed(fd):
            _to_null(fd)
    for name, fd in (("stdout", 1), ("stderr", 2)):
        if getattr(sys, name) is None:
            setattr(sys, name, open(fd, "w", closefd=False))  # noqa: SIM115 - the process's own stream


class Guarded:
    """A text stream whose failed writes are noted (see the module) instead of raised."""

    def __init__(self, stream, name: str, fd: int):
        self._stream, self._name, self._fd = stream, name, fd

    def _failed(self, err: OSError) -> None:
        _failures.setdefault(self._name, err)
        with suppress(OSError):
            _to_null(self._fd)

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as err:
            self._failed(err)
            return len(text)

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as err:
            self._failed(err)
            with suppress(OSError):  # what was buffered now goes to /dev/null, none left for the next
                self._stream.flush()

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _descriptor(stream, default: int) -> int:
    try:
        return stream.fileno()
    except (OSError, ValueError, AttributeError):  # pytest's capture, a StringIO
        return default


@contextmanager
def guarded() -> Iterator[None]:
    """Within the block, sys.stdout and sys.stderr are Guarded; they are put back after it,
    flushed (a failure to flush them is noted too)."""
    reopen_closed()
    _failures.clear()
    saved = sys.stdout, sys.stderr
    sys.stdout = Guarded(saved[0], STDOUT, _descriptor(saved[0], 1))
    sys.stderr = Guarded(saved[1], STDERR, _descriptor(saved[1], 2))
    try:
        yield
    finally:
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        sys.stdout, sys.stderr = saved


def failure() -> tuple[str, OSError] | None:
    """A stream that failed under the last guarded() (STDOUT before STDERR) and its error, or
    None."""
    for name in (STDOUT, STDERR):
        if name in _failures:
            return name, _failures[name]
    return None


def exit_status(err: OSError) -> int:
    """A reader that went away (a broken pipe) ends the writer as SIGPIPE would (141, as a shell
    reports `yes | head`); any other stream that cannot be written is an output that cannot be
    written (2)."""
    return 141 if err.errno == errno.EPIPE else 2
