"""Output files written whole or not at all, with respect for what stands at the target.

Every output (an exported PNG, each PNG of a series, an MP4 or GIF, a profile's JSON and trace,
the accuracy report and plot, a joined MP4) is written to a temporary file and only once it is
complete and flushed put where it belongs. What that means depends on what is at the target, by
one policy, checked before any work starts (check_writable) and again as the file is written:

- Nothing: a new file, with the mode a plain open() gives it (the umask).
- A regular file: the temporary file is made beside it, given its mode (and, where this process
  may, its owner and group, as `cp` onto an existing file keeps them) and renamed onto it
  (os.replace, atomic within a folder). A file whose mode allows nobody to write it (0444) is
  read-only and is refused with a line, root or not; so is one this user may not write. A file
  with other hard links gets a new inode at this name; its other names keep the old contents.
- A symbolic link: written through. The link's target takes the file, as above (the temporary
  file beside the target, renamed onto it), and the link stays a link. A dangling link is
  refused (as `cp` refuses to write through one).
- A character device (/dev/null, a terminal) or a FIFO (a named pipe; /dev/stdout where it is a
  pipe or a terminal): the whole file is written to a temporary file in a private temporary
  folder, then streamed to the target in order, so every format streams (an MP4 is complete, its
  index written, before its first byte goes out). Opening a FIFO waits for its reader, and a
  slow reader is waited for, a signal (signals.check) ending either wait.
- A folder (a name ending in /, . or ..), a block device or a socket: refused with a line.
- `-`: refused with a line; /dev/stdout writes to standard output, and ./- is a file named -.

Two outputs of one command are never one file (check_distinct): the second would overwrite the
first.

So:

- an interrupted or failed write leaves the file that was there before as it was;
- two processes writing one target leave one whole file, the last to finish;
- a full disk leaves no cut file behind, and the error names the target and says the disk is full.

The temporary file beside a target is a hidden ``.NAME.PID-TOKEN.part.EXT``, unique to its
process and call, with NAME cut short so that the whole fits the folder's limit on a name
(NAME_MAX, 255 bytes): any name that fits that limit can be written. A process killed outright
(SIGKILL, a power cut) can leave it behind; the target itself is never half-written.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import select
import shutil
import stat
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from .. import signals
from ..errors import ExportError

FULL_ERRNOS = (errno.ENOSPC, errno.EDQUOT)
FULL_TEXT = ("no space left on device", "disk quota exceeded")
# An encoder that died of a broken pipe (ffmpeg, after its own write failed) left this little room:
# the disk filled up under it.
FULL_MARGIN = 1 << 20
NAME_MAX = 255  # bytes in a file name, where the folder does not say
PATH_MAX = 4096  # bytes in a path, likewise
SUFFIX_MAX = 16  # a longer extension is not kept on the temporary file (the encoders need short ones)
WAIT_S = 0.05  # how often a stream waiting for its reader looks for a signal (signals.check)
BLOCK = 1 << 16  # bytes written to a stream at a time
REFUSED = ((stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))  # kinds of file not written to


@dataclass(frozen=True)
class Target:
    """Where an output goes, by the policy above: `path` as given, `real` the file it names (a
    symbolic link's target), `stream` for a character device or FIFO, and the mode, owner and
    group of the regular file it replaces (None for a new one)."""

    path: Path
    real: Path
    stream: bool = False
    existing: os.stat_result | None = None


def _limit(folder: Path, name: str, default: int) -> int:
    try:
        return os.pathconf(folder, name)
    except (OSError, ValueError):
        return default


def _strerror(err: OSError) -> str:
    return err.strerror or str(err)


def _check_name(path: Path) -> None:
    """An ExportError where the name, or the path with its temporary name, is over the limits of
    its folder."""
    size = len(os.fsencode(path.name))
    most = _limit(path.parent, "PC_NAME_MAX", NAME_MAX)
    if size > most:
        raise ExportError(
            f"the file name {path.name[:40]!r}... is {size} bytes, over the {most} a name may have in {path.parent}"
        )
    longest = len(os.fsencode(str(temporary_name(path))))
    most = _limit(path.parent, "PC_PATH_MAX", PATH_MAX)
    if longest >= most:
        raise ExportError(
            f"the path {str(path)[:40]!r}... is too long: with its temporary name it is over {most} bytes"
        )


def read_only_mount(path: Path) -> bool:
    """Whether `path` is on a file system mounted read-only (where os.access says only "no")."""
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def _check_folder(path: Path) -> None:
    if not path.parent.is_dir():
        raise ExportError(f"folder {path.parent} does not exist")
    if not os.access(path.parent, os.W_OK):
        if read_only_mount(path.parent):
            raise ExportError(f"folder {path.parent} is on a read-only file system")
        raise ExportError(f"folder {path.parent} is not writable")


def _check_file(path: Path, st: os.stat_result) -> None:
    """An ExportError where an existing regular file is not to be replaced: read-only, or not
    this user's to write."""
    mode = stat.S_IMODE(st.st_mode)
    if not mode & 0o222:
        raise ExportError(
            f"{path} is read-only (mode {mode:04o}): it is not replaced; make it writable (chmod u+w) or remove it"
        )
    if not os.access(path, os.W_OK):
        if read_only_mount(path):
            raise ExportError(f"{path} is on a read-only file system: it is not replaced")
        raise ExportError(f"{path} is not writable by this user (mode {mode:04o}): it is not replaced")


def target(out: str | Path) -> Target:
    """Where `out` is written, by the module's policy, or an ExportError saying why it cannot be."""
    text = os.fspath(out)
    if not text.strip():
        raise ExportError("the output name is empty: give a file name such as out.png")
    if text == "-":
        raise ExportError("'-' is not an output here: give a file name (./- for one named -), or /dev/stdout")
    if text.endswith(("/", os.sep)):
        raise ExportError(f"{text!r} ends in {text[-1]!r}, so it names a folder: give a file name such as out.png")
    if os.path.basename(text) in (".", ".."):
        raise ExportError(f"{text!r} names a folder: give a file name such as out.png")
    path = Path(text)
    _check_name(path)
    try:
        link = os.lstat(path)
    except FileNotFoundError:
        _check_folder(path)
        return Target(path, path)
    except OSError as err:
        raise ExportError(f"cannot write {path}: {_strerror(err)}") from None
    try:
        st = os.stat(path) if stat.S_ISLNK(link.st_mode) else link
    except FileNotFoundError:
        raise ExportError(
            f"{path} is a symbolic link to {os.readlink(path)}, which does not exist: not written through it"
        ) from None
    except OSError as err:
        raise ExportError(f"cannot write {path}: {_strerror(err)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ExportError(f"{path} is a folder")
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        if not os.access(path, os.W_OK):
            raise ExportError(f"{path} is not writable")
        return Target(path, path, stream=True)
    for test, kind in REFUSED:
        if test(st.st_mode):
            raise ExportError(f"{path} is {kind}: not written")
    real = Path(os.path.realpath(path)) if stat.S_ISLNK(link.st_mode) else path
    _check_file(real, st)
    _check_folder(real)
    _check_name(real)
    return Target(path, real, existing=st)


def check_writable(out: str | Path) -> Path:
    """The output path, or an ExportError saying what is wrong with the name given or with what
    stands there (see the module); checked before a long run, not after it."""
    return target(out).path


def _identity(path: str | Path) -> tuple | None:
    """What makes two names one file: its device and inode where it exists (a hard link, a
    symbolic link and ./name all match), else its resolved path; None for a character device or
    FIFO, which takes any number of outputs one after the other."""
    try:
        st = os.stat(path)
    except OSError:
        return ("name", os.path.realpath(path))
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return None
    return ("file", st.st_dev, st.st_ino)


def check_distinct(outputs: dict[str, str | Path | None], inputs: dict[str, str | Path | None] | None = None) -> None:
    """An ExportError where two of a command's outputs (each named by its option: {"--json": path})
    are one file, or an output is one of its inputs ({"the scene file": path}): one would
    overwrite the other. Checked before any work; None is an output not asked for."""
    seen: dict[tuple, str] = {}
    for what, path in (inputs or {}).items():
        if path is not None and (key := _identity(path)) is not None:
            seen.setdefault(key, what)
    for option, path in outputs.items():
        if path is None or (key := _identity(path)) is None:
            continue
        if key in seen:
            other = seen[key]
            if other.startswith("-"):
                raise ExportError(f"{other} and {option} both name {path}: give each its own file")
            raise ExportError(f"{option} {path} is {other}: it is not overwritten; give another name")
        seen[key] = option


def temporary_name(path: Path) -> Path:
    """A hidden name beside `path`, unique to this process and call, with the same extension (the
    encoders choose their format by it), its stem cut so that the name fits NAME_MAX."""
    suffix = path.suffix if len(os.fsencode(path.suffix)) <= SUFFIX_MAX else ""
    tail = f".{os.getpid()}-{secrets.token_hex(4)}.part{suffix}"
    room = _limit(path.parent, "PC_NAME_MAX", NAME_MAX) - 1 - len(os.fsencode(tail))
    stem = os.fsencode(path.stem)[: max(room, 0)].decode("utf-8", "ignore") if room > 0 else ""
    return path.with_name(f".{stem}{tail}")


def disk_full(err: BaseException, folder: Path) -> bool:
    """Whether a failed write failed for want of space: its errno, the text an encoder passed on,
    or a broken pipe to an encoder on a disk with (almost) no room left."""
    if isinstance(err, OSError) and err.errno in FULL_ERRNOS:
        return True
    text = str(err).lower()
    if any(words in text for words in FULL_TEXT):
        return True
    broken = isinstance(err, BrokenPipeError) or "broken pipe" in text
    if broken:
        try:
            return shutil.disk_usage(folder).free < FULL_MARGIN
        except OSError:
            return False
    return False


def write_error(path: Path, err: BaseException) -> ExportError:
    """One line for a write of `path` that failed with `err`: the disk is full, or the first line
    of what the writer said."""
    if isinstance(err, ExportError):
        return err
    if disk_full(err, path.parent):
        return ExportError(f"cannot write {path}: the disk is full (no space left on device)")
    if isinstance(err, OSError) and err.errno == errno.EFBIG:
        return ExportError(f"cannot write {path}: it is over this process's file size limit (ulimit -f)")
    reason = (err.strerror if isinstance(err, OSError) and err.strerror else str(err)).strip()
    return ExportError(f"cannot write {path}: {(reason.splitlines() or [type(err).__name__])[0]}")


def _reserve(t: Target) -> Path:
    """Create the temporary file beside the real target, empty: with the mode a plain open() would
    give a new file (umask), or the mode, owner and group of the file it replaces."""
    while True:
        tmp = temporary_name(t.real)
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            break
        except FileExistsError:  # pragma: no cover - 32 random bits
            continue
        except OSError as err:
            raise write_error(t.path, err) from None
    if t.existing is not None:
        try:
            os.chmod(tmp, stat.S_IMODE(t.existing.st_mode) & 0o777)
            if (t.existing.st_uid, t.existing.st_gid) != (os.geteuid(), os.getegid()):
                # not this process's to give away: the new file is then its writer's, as cp leaves it
                with contextlib.suppress(PermissionError):
                    os.chown(tmp, t.existing.st_uid, t.existing.st_gid)
        except OSError as err:
            tmp.unlink(missing_ok=True)
            raise write_error(t.path, err) from None
    return tmp


def _flush(tmp: Path) -> None:
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _wait() -> None:
    """One wait of a stream for its reader (a test puts its signal here)."""
    time.sleep(WAIT_S)


def _open_stream(path: Path) -> int:
    """A descriptor on a character device or FIFO, opened without O_CREAT (a target gone meanwhile
    is an error, not a new regular file) and without blocking: a FIFO with no reader yet is tried
    again every WAIT_S, a signal (signals.check) ending the wait."""
    while True:
        signals.check()
        try:
            return os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        except OSError as err:
            if err.errno != errno.ENXIO:  # ENXIO: a FIFO that no process has open for reading
                raise
        _wait()


def _write_all(fd: int, data: bytes) -> None:
    """Write `data` to a non-blocking descriptor, waiting (WAIT_S at a time, a signal ending the
    wait) while a slow reader leaves no room in the pipe."""
    view = memoryview(data)
    while view:
        signals.check()
        if not select.select([], [fd], [], WAIT_S)[1]:
            continue
        try:
            view = view[os.write(fd, view) :]
        except BlockingIOError:
            continue


def _stream(tmp: Path, path: Path) -> None:
    """Copy the finished file to a character device or FIFO, in order; a signal while its reader
    is awaited, or while it reads slowly, ends the copy (signals.Interrupted)."""
    fd = _open_stream(path)
    try:
        with open(tmp, "rb") as source:
            while block := source.read(BLOCK):
                _write_all(fd, block)
    finally:
        os.close(fd)


@contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path to write `path`'s contents to; when the block ends normally the file
    is flushed and put in place by the module's policy (renamed onto the file, or the link's
    target; or streamed to a device or FIFO), and when it raises (a failure, an interrupt) it is
    removed and `path` is left as it was. An OSError becomes an ExportError naming `path` (the
    disk full said as such)."""
    t = target(path)
    if t.stream:
        try:
            folder = Path(tempfile.mkdtemp(prefix="wgpu-lattice-stream-"))
        except OSError as err:
            raise write_error(t.path, err) from None
        tmp = folder / ("stream" + (t.path.suffix if len(os.fsencode(t.path.suffix)) <= SUFFIX_MAX else ""))
    else:
        folder, tmp = None, _reserve(t)
    try:
        yield tmp
        if t.stream:
            _stream(tmp, t.path)
        else:
            _flush(tmp)
            os.replace(tmp, t.real)
    except BaseException as err:
        if isinstance(err, OSError):
            raise write_error(t.path, err) from None
        raise
    finally:
        if folder is not None:
            shutil.rmtree(folder, ignore_errors=True)
        else:
            tmp.unlink(missing_ok=True)


def write_text(path: str | Path, text: str) -> None:
    """Write a text file (UTF-8) whole or not at all."""
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
