"""Join MP4 chunks of one render into one file without re-encoding.

    join(["part0.mp4", "part1.mp4"], "flight.mp4")

Each MP4 the exporter writes carries its scene, clip (frame range) and encoder settings as JSON in
its `comment` tag (export.chunk_metadata) and starts with a closed GOP, so the chunks of consecutive
ranges concatenate with ffmpeg's concat demuxer and stream copy: the joined file's packets are
the chunks' packets. Before joining, every chunk is probed (its metadata, and its video stream:
codec, size, time base, codec headers, packet count; metadata missing a field, or with one of
the wrong kind, is refused with one line naming it) and the set is refused, with one line, when
the chunks differ in anything but their range (the encoder settings, x264's preset among them, must
be identical), or their ranges leave a gap or overlap. They are
joined in the order of their ranges, whatever the order given. The output is written as every
output is (atomic.py): whole or not at all, so a failed join leaves nothing behind, and by the
one policy for what stands at the target (a link written through, a FIFO streamed to, a
read-only file refused). ffmpeg runs out of the terminal's reach, and a signal to the command stops
it at once (child_process.py).
"""

from __future__ import annotations

import itertools
import json
import os
import re
import reprlib
import struct
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import imageio_ffmpeg

from .. import signals
from ..errors import LatticeError
from ..scene.clip import Clip
from . import atomic, child_process
from .export import CHUNK_FORMAT
from .mp4 import ffmpeg_path, ffmpeg_version, tag_file

# What must be equal for chunks to join, in the order a mismatch is reported.
MATCHING = ("size", "fps", "encoder", "time", "scene", "wgpu_lattice")
FIELDS = ("wgpu_lattice", "scene", "size", "time", "fps", "first", "frames", "encoder")  # every chunk's metadata
CODECS = {"libx264": "h264"}  # encoder -> the codec_id ffmpeg reports for its streams
HEADER_LINE = re.compile(r"^#(\w+)(?: \d+)?[:,]\s*(.*)$")  # "#tb 0: 1/15360", "#extradata 0, 45, md5"


class JoinError(LatticeError, ValueError):
    """Chunks that cannot be joined into one file; the message names the chunk and why."""


@dataclass(frozen=True)
class Chunk:
    """One probed MP4: its metadata and what its video stream really holds."""

    path: Path
    meta: dict
    clip: Clip  # the frames it holds, from its metadata
    codec: str  # ffmpeg's codec_id, "h264"
    dimensions: str  # "64x36"
    time_base: str  # "1/15360"
    headers: str  # the codec headers (H.264 SPS and PPS): size and CRC
    packets: int


def _ffmpeg(*args: str) -> subprocess.CompletedProcess:
    """ffmpeg run to its end, or killed and the command interrupted on a signal (child_process)."""
    return child_process.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", "-v", "error", *args])


def _failure(proc: subprocess.CompletedProcess) -> str:
    return (proc.stderr.strip().splitlines() or [f"ffmpeg: {child_process.exit_text(proc.returncode)}"])[-1]


def _unescape(text: str) -> dict[str, str]:
    """The global tags of ffmpeg's ffmetadata format (backslash escapes `=;#\\` and newlines)."""
    tags, key, value, in_value, chars = {}, [], [], False, iter(text)
    for c in chars:
        if c == "\\":
            (value if in_value else key).append(next(chars, ""))
        elif c == "\n":
            if in_value:
                tags["".join(key)] = "".join(value)
            key, value, in_value = [], [], False
        elif c == "=" and not in_value:
            in_value = True
        elif c == "[" and not key and not in_value:
            break  # a [STREAM] or [CHAPTER] section: the global tags are over
        else:
            (value if in_value else key).append(c)
    if in_value:
        tags["".join(key)] = "".join(value)
    return tags


def metadata(path: str | Path) -> dict | None:
    """The chunk metadata an MP4 carries, or None when it has none (its comment tag is another
    program's: not JSON, not UTF-8, or nested deeper than Python's JSON reader goes)."""
    proc = _ffmpeg("-i", ffmpeg_path(path), "-f", "ffmetadata", "-")
    if proc.returncode != 0:
        raise JoinError(f"{Path(path).name} does not open as a video: {_failure(proc)}")
    try:
        meta = json.loads(_unescape(proc.stdout).get("comment", ""))
    except (ValueError, RecursionError):
        return None
    return meta if isinstance(meta, dict) and meta.get("format") == CHUNK_FORMAT else None


class Packet(NamedTuple):
    dts: int
    pts: int
    duration: int  # in the stream's time base
    size: int
    md5: str  # of the packet's data


def packets(path: str | Path) -> tuple[dict[str, str], list[Packet]]:
    """The video stream's header lines (time base, codec, dimensions, codec headers) and its
    packets in decoding order, read by stream copy, never decoded."""
    proc = _ffmpeg("-i", ffmpeg_path(path), "-map", "0:v:0", "-c", "copy", "-f", "framemd5", "-")
    if proc.returncode != 0:
        raise JoinError(f"{Path(path).name} does not open as a video: {_failure(proc)}")
    header, rows = {}, []
    for line in proc.stdout.splitlines():
        if line.startswith("#"):
            field = HEADER_LINE.match(line)
            if field:
                header[field[1]] = " ".join(field[2].split())
        elif line.strip():
            _, dts, pts, duration, size, md5 = (f.strip() for f in line.split(","))
            rows.append(Packet(int(dts), int(pts), int(duration), int(size), md5))
    return header, rows


def _check_metadata(path: Path, meta: dict) -> Clip:
    """The clip a chunk's metadata holds, or a JoinError naming the field that is missing or not
    what the exporter writes (metadata edited by hand, or by another program)."""
    missing = [k for k in FIELDS if k not in meta]
    if missing:
        raise JoinError(f"{path.name}: its chunk metadata has no {', '.join(missing)} (was it edited?)")
    size = meta["size"]
    if not (isinstance(size, list) and len(size) == 2 and all(type(v) is int and v >= 1 for v in size)):
        raise JoinError(f"{path.name}: its chunk metadata's size is {reprlib.repr(size)}, not [width, height]")
    for name, needs in (("encoder", "codec"), ("scene", "name")):
        value = meta[name]
        if not (isinstance(value, dict) and isinstance(value.get(needs), str)):
            raise JoinError(
                f"{path.name}: its chunk metadata's {name} is {reprlib.repr(value)}, not a table with a {needs}"
            )
    try:
        return Clip.from_dict(meta)
    except (TypeError, ValueError) as err:
        raise JoinError(f"{path.name}: its chunk metadata holds no frame range it could render ({err})") from None


def cut_short(path: Path) -> bool:
    """Whether the MP4's top-level boxes run past the end of the file: a copy or download that
    stopped part way (ffmpeg may still open one whose cut fell in its index, and find no tags)."""
    size = path.stat().st_size
    with open(path, "rb") as f:
        at = 0
        while at + 8 <= size:
            f.seek(at)
            length, kind = struct.unpack(">I4s", f.read(8))
            if length == 1:  # a 64-bit size follows the type
                length = struct.unpack(">Q", f.read(8))[0]
            elif length == 0:  # to the end of the file
                return False
            if length < 8 or not kind.isascii():
                return False  # not boxes at all: ffmpeg says what it is
            at += length
        return at > size


def probe(path: str | Path) -> Chunk:
    path = Path(path)
    if not path.is_file():
        raise JoinError(f"{path} not found" if not path.exists() else f"{path} is not a file")
    if cut_short(path):
        raise JoinError(f"{path.name} is cut short: it ends part way through its last MP4 box (an unfinished copy?)")
    meta = metadata(path)
    if meta is None:
        raise JoinError(f"{path.name} is not a wgpu-lattice chunk: its comment tag holds no chunk metadata")
    clip = _check_metadata(path, meta)
    header, rows = packets(path)
    return Chunk(
        path=path,
        meta=meta,
        clip=clip,
        codec=header.get("codec_id", "?"),
        dimensions=header.get("dimensions", "?"),
        time_base=header.get("tb", "?"),
        headers=header.get("extradata", ""),
        packets=len(rows),
    )


def _difference(name: str, a, b) -> tuple[str, str, str]:
    """What differs between two values of a metadata field: (what, a's value, b's value), down to
    the first differing key of a table (the scene, the encoder settings)."""
    if name == "scene" and a and b and a.get("name") != b.get("name"):
        return "the scene", repr(a.get("name")), repr(b.get("name"))
    while isinstance(a, dict) and isinstance(b, dict):
        key = next(k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k))
        name, a, b = f"{name}.{key}", a.get(key), b.get(key)
    if name == "size" and a and b:
        return name, f"{a[0]}x{a[1]}", f"{b[0]}x{b[1]}"
    show = (lambda v: f"{v:g}") if isinstance(a, float) and isinstance(b, float) else repr
    return name, show(a), show(b)


def _mismatch(c: Chunk, reference: Chunk, what: str, mine, theirs) -> JoinError:
    return JoinError(
        f"{c.path.name} does not match {reference.path.name}: "
        f"{what} is {mine} in {c.path.name}, {theirs} in {reference.path.name}"
    )


def _check_stream(c: Chunk) -> None:
    """A JoinError where a chunk's video is not what its metadata says it is."""
    expected = CODECS.get(c.meta["encoder"]["codec"], c.meta["encoder"]["codec"])
    if c.codec != expected:
        raise JoinError(f"{c.path.name}: its video is {c.codec}, not the {expected} its metadata names")
    width, height = c.meta["size"]
    if c.dimensions != f"{width}x{height}":
        raise JoinError(f"{c.path.name}: its video is {c.dimensions}, not the {width}x{height} its metadata names")
    if c.packets != c.clip.frames:
        raise JoinError(
            f"{c.path.name} holds {c.packets} frames where its metadata says {c.clip.frames} (is it cut short?)"
        )


def _check_match(c: Chunk, reference: Chunk) -> None:
    """A JoinError where a chunk differs from the reference in anything but its range."""
    for name in MATCHING:
        if c.meta.get(name) != reference.meta.get(name):
            raise _mismatch(c, reference, *_difference(name, c.meta.get(name), reference.meta.get(name)))
    for what, mine, theirs in (
        ("codec", c.codec, reference.codec),
        ("time base", c.time_base, reference.time_base),
        ("codec headers", c.headers, reference.headers),
    ):
        if mine != theirs:
            raise _mismatch(c, reference, what, mine, theirs)


def _check_ranges(ordered: list[Chunk]) -> None:
    """A JoinError where chunks in the order of their ranges overlap or leave frames out."""
    for a, b in itertools.pairwise(ordered):
        where = f"{a.path.name} ({a.clip.span()}) and {b.path.name} ({b.clip.span()})"
        if b.clip.first < a.clip.end:
            raise JoinError(f"{where} overlap")
        if b.clip.first > a.clip.end:
            raise JoinError(f"frames {a.clip.end}..{b.clip.first - 1} are missing between {where}")


def check(chunks: list[Chunk]) -> list[Chunk]:
    """The chunks in the order of their ranges, or a JoinError naming the first that does not fit."""
    if not chunks:
        raise JoinError("no chunks to join")
    for c in chunks:
        _check_stream(c)
    for c in chunks[1:]:
        _check_match(c, chunks[0])
    ordered = sorted(chunks, key=lambda c: (c.clip.first, c.clip.end))
    _check_ranges(ordered)
    return ordered


def concat_list(chunks: list[Chunk], files: list[str] | None = None) -> str:
    """An ffconcat script for the chunks, each listed as the matching entry of `files` (a name
    relative to the script's folder; default: the chunk's own path). Each file's duration is given
    in whole microseconds that add up to the exact start of the next chunk, so the timestamps run
    on without a seam (the MP4's own duration is rounded to milliseconds)."""
    fps, origin = chunks[0].clip.fps, chunks[0].clip.first
    bounds = [c.clip.first for c in chunks] + [chunks[-1].clip.end]
    starts = [round((k - origin) / fps * 1e6) for k in bounds]
    files = files if files is not None else [str(c.path.resolve()) for c in chunks]
    lines = ["ffconcat version 1.0"]
    for f, (start, end) in zip(files, itertools.pairwise(starts), strict=True):
        lines += ["file '" + f.replace("'", "'\\''") + "'", f"duration {end - start}us"]
    return "\n".join(lines) + "\n"


class Joined(NamedTuple):
    path: Path
    clip: Clip  # the frames it holds


def join(paths, out: str | Path) -> Path:
    """Join the MP4 chunks `paths` into `out` by stream copy; returns the path written. The
    output carries the metadata of the whole range, so it can itself be joined further."""
    return join_chunks(paths, out).path


def join_chunks(paths, out: str | Path) -> Joined:
    """join(), returning the path written and the clip it holds (an output that is streamed, to a
    FIFO, cannot be read back for it). A signal (signals.py) stops it at once, ffmpeg and all,
    with nothing written (the earlier file at `out` kept)."""
    out = atomic.check_writable(out)
    existed = out.is_file()
    try:
        return _join(paths, out)
    except signals.Interrupted as err:
        err.outcome = "nothing written" + (f"; the earlier {out.name} is kept" if existed else "")
        raise


def _join(paths, out: Path) -> Joined:
    """join_chunks() for an output checked."""
    if out.suffix.lower() != ".mp4":
        raise JoinError(f"the joined file is an MP4: {out.name!r} must end in .mp4")
    ffmpeg_version()  # an ffmpeg that does not run is said before any chunk is probed
    chunks = check([probe(p) for p in paths])
    for c in chunks:
        if out.exists() and os.path.samefile(c.path, out):
            raise JoinError(f"the output {out} is one of the chunks")
    whole = chunks[0].clip.part(chunks[0].clip.first, chunks[-1].clip.end - chunks[0].clip.first)
    meta = {**chunks[0].meta, **whole.as_dict()}
    frames = whole.frames
    with tempfile.TemporaryDirectory(prefix="wgpu-lattice-join-") as tmp:
        # The script lists links beside it, by plain names: a chunk's own path may hold anything a
        # file name can (a newline ends a line of the script), and so may the working folder.
        names = []
        for k, c in enumerate(chunks):
            names.append(f"{k}.mp4")
            (Path(tmp) / names[-1]).symlink_to(c.path.resolve())
        listing = Path(tmp) / "chunks.ffconcat"
        listing.write_text(concat_list(chunks, names), encoding="utf-8")
        with atomic.replacing(out) as partial, tag_file(meta) as tags:
            # auto_convert 0: no Annex B conversion, which would put the codec headers back into
            # every keyframe; the packets go through as they are.
            proc = _ffmpeg(
                "-f", "concat", "-safe", "0", "-auto_convert", "0", "-i", ffmpeg_path(listing),
                *tags, "-map", "0:v:0", "-c", "copy", "-f", "mp4", "-y", ffmpeg_path(partial),
            )  # fmt: skip
            if proc.returncode != 0:
                raise JoinError(f"joining into {out.name} failed: {_failure(proc)}")
            written = len(packets(partial)[1])
            if written != frames:
                raise JoinError(f"joining into {out.name} failed: {written} of {frames} frames are in it")
    return Joined(out, whole)
