"""An MP4's metadata and the paths around it: a scene description of any size the scene rules
allow reaches the MP4 (and a join of such chunks) whole; chunk, output and shared-folder paths
with newlines in them render and join; hand-edited chunk metadata is refused by `join` in one line
naming the chunk, never a traceback."""

from __future__ import annotations

import json
import subprocess

import imageio_ffmpeg
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output.join import metadata

RENDER = ["render", "--size", "64x36", "--gop", "2", "-q"]


def one_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgpu-lattice: error: "), captured.err
    return lines[0]


@pytest.fixture(scope="module")
def chunks(tmp_path_factory):
    """Frames 0..1 and 2..3 of the default scene."""
    folder = tmp_path_factory.mktemp("chunks")
    for name, first in (("a.mp4", 0), ("b.mp4", 2)):
        assert main([*RENDER, "--first", str(first), "--frames", "2", "-o", str(folder / name)]) == 0
    return folder / "a.mp4", folder / "b.mp4"


# --- a large scene description -------------------------------------------------------------


def test_a_200_kib_description_reaches_the_mp4_and_the_join(tmp_path, capsys):
    """One argument on a command line holds at most 128 KiB: the tags do not go there."""
    description = 'a lattice, described at length; with = and # and \\ and "quotes" ' * 3300
    assert len(description) > 200 * 1024
    scene = tmp_path / "long.toml"
    scene.write_text(f"description = {json.dumps(description)}\n", encoding="utf-8")
    parts = []
    for first in (0, 2):
        parts.append(tmp_path / f"part{first}.mp4")
        args = [*RENDER, "--scene", str(scene), "--first", str(first), "--frames", "2", "-o", str(parts[-1])]
        assert main(args) == 0, capsys.readouterr().err
        assert metadata(parts[-1])["scene"]["description"] == description
    out = tmp_path / "whole.mp4"
    assert main(["join", *map(str, parts), "-o", str(out)]) == 0, capsys.readouterr().err
    meta = metadata(out)
    assert meta["scene"]["description"] == description and (meta["first"], meta["frames"]) == (0, 4)


# --- newlines in paths ---------------------------------------------------------------------


def test_chunks_with_newlines_in_their_paths_join(tmp_path, chunks, capsys):
    folder = tmp_path / "two\nlines"
    folder.mkdir()
    inputs = [folder / "a\n.mp4", tmp_path / "b\n\n.mp4"]
    for source, copy in zip(chunks, inputs, strict=True):
        copy.write_bytes(source.read_bytes())
    out = tmp_path / "out\nput.mp4"
    assert main(["join", *map(str, inputs), "-o", str(out)]) == 0, capsys.readouterr().err
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 4


def test_a_render_into_a_folder_with_a_newline(tmp_path):
    folder = tmp_path / "new\nline"
    folder.mkdir()
    assert main([*RENDER, "--frames", "2", "-o", str(folder / "clip\n.mp4")]) == 0
    assert metadata(folder / "clip\n.mp4")["frames"] == 2


@pytest.mark.cluster
@pytest.mark.parametrize("shared", [False, True], ids=["bytes", "shared-dir"])
def test_a_dask_render_with_newlines_in_its_paths(tmp_path, shared):
    """The output's folder (where the chunks are staged) and the shared folder have newlines."""
    pytest.importorskip("distributed")
    folder = tmp_path / "out\nput"
    folder.mkdir()
    more = []
    if shared:
        (tmp_path / "sha\nred").mkdir()
        more = ["--shared-dir", str(tmp_path / "sha\nred")]
    out = folder / "clip.mp4"
    args = [*RENDER, "--frames", "4", "--chunk", "2", "--workers", "1", "-o", str(out), *more]
    assert main(args) == 0
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 4


# --- hand-edited chunk metadata ------------------------------------------------------------


EDITS = {
    "no encoder": (lambda m: m.pop("encoder"), "b.mp4: its chunk metadata has no encoder"),
    "no size": (lambda m: m.pop("size"), "b.mp4: its chunk metadata has no size"),
    "no scene": (lambda m: m.pop("scene"), "b.mp4: its chunk metadata has no scene"),
    "no time": (lambda m: m.pop("time"), "b.mp4: its chunk metadata has no time"),
    "size text": (lambda m: m.update(size="64x36"), "b.mp4: its chunk metadata's size is '64x36', not [width, height]"),
    "size zero": (lambda m: m.update(size=[0, 36]), "b.mp4: its chunk metadata's size is [0, 36], not [width, height]"),
    "encoder number": (lambda m: m.update(encoder=5), "b.mp4: its chunk metadata's encoder is 5, not a table"),
    "encoder empty": (lambda m: m.update(encoder={}), "b.mp4: its chunk metadata's encoder is {}, not a table"),
    "scene number": (lambda m: m.update(scene=3), "b.mp4: its chunk metadata's scene is 3, not a table"),
    "fps 0": (lambda m: m.update(fps=0), "b.mp4: its chunk metadata holds no frame range it could render (fps must"),
    "frames text": (lambda m: m.update(frames="2"), "(frames must be an integer, got '2')"),
    "time text": (lambda m: m.update(time="soon"), "(time must be"),
}


@pytest.mark.parametrize("edit, message", EDITS.values(), ids=EDITS.keys())
def test_hand_edited_chunk_metadata_is_one_line(tmp_path, chunks, capsys, edit, message):
    meta = metadata(chunks[1])
    edit(meta)
    edited = tmp_path / "b.mp4"
    subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(chunks[1]), "-c", "copy",
         "-metadata", "comment=" + json.dumps(meta), str(edited)],
        check=True,
    )  # fmt: skip
    for order in ([chunks[0], edited], [edited, chunks[0]]):
        assert main(["join", *map(str, order), "-o", str(tmp_path / "out.mp4")]) == 2
        line = one_error(capsys)
        assert message in line, line
    assert not (tmp_path / "out.mp4").exists()
