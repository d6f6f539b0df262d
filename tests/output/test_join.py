"""Frame ranges and joining: chunks rendered with --first/--frames join, by stream copy, into the
file a whole export would be; chunks that do not belong together are refused with one line."""

import os
import subprocess
import sys

import imageio.v3 as iio
import imageio_ffmpeg
import pytest

from tests.video import same_frames
from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.output.export import chunk_metadata, export
from wgpu_lattice.output.join import join, metadata, packets
from wgpu_lattice.output.mp4 import Encoder, Mp4Writer
from wgpu_lattice.scene.clip import Clip

SIZE = (64, 36)
TIME, FPS, GOP = 1.0, 30.0, 4


@pytest.fixture(scope="module")
def chunks(tmp_path_factory):
    """A whole 12-frame export, its two chunks (0..7, 8..11), and chunks for 12..15 that differ
    from them in one thing each (or leave a gap, or overlap)."""
    tmp = tmp_path_factory.mktemp("chunks")
    renderer = Renderer("lattice", SIZE)

    def render(name, first, frames, *, r=renderer, **kw):
        options = {"time": TIME, "fps": FPS, "gop": GOP, **kw}
        export(r, tmp / name, first=first, frames=frames, progress=False, **options)
        return tmp / name

    files = {
        "whole": render("whole.mp4", 0, 12),
        "a": render("a.mp4", 0, 8),
        "b": render("b.mp4", 8, 4),
        "fps": render("fps24.mp4", 12, 4, fps=24.0),
        "gop": render("gop8.mp4", 12, 4, gop=8),
        "time": render("time2.mp4", 12, 4, time=2.0),
        "gap": render("gap.mp4", 16, 4),
        "overlap": render("overlap.mp4", 6, 4),
        "scene": render("normals.mp4", 12, 4, r=Renderer("normals", SIZE)),
    }
    # frames 12..15 encoded as the exporter would, but with x264's "medium" preset
    encoder, clip = Encoder(preset="medium", gop=GOP), Clip(TIME, FPS, 12, 4)
    files["preset"] = tmp / "medium.mp4"
    writer = Mp4Writer(files["preset"], FPS, encoder, chunk_metadata(renderer.scene, SIZE, clip, encoder))
    for image in renderer.frames(clip.times()):
        writer.append_data(image[:, :, :3])
    writer.close()
    renderer.resize((32, 18))
    files["size"] = render("small.mp4", 12, 4)
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    for name, args in {
        "plain": ["-map_metadata", "-1", "-c", "copy"],  # no chunk metadata
        "short": ["-frames:v", "3", "-c", "copy"],  # metadata says 4 frames
        "codec": ["-c:v", "mpeg4"],  # metadata says H.264
    }.items():
        files[name] = tmp / f"{name}.mp4"
        source = files["b"] if name != "codec" else render("c.mp4", 12, 4)
        subprocess.run([ffmpeg, "-v", "error", "-i", str(source), *args, str(files[name])], check=True)
    return files


def test_chunks_join_into_the_whole_export(chunks, tmp_path):
    out = join([chunks["b"], chunks["a"]], tmp_path / "joined.mp4")  # any order: by their ranges
    same_frames(iio.imread(out), iio.imread(chunks["whole"]))
    meta = metadata(out)
    assert (meta["first"], meta["frames"], meta["fps"], meta["time"]) == (0, 12, FPS, TIME)


def test_joined_packets_are_the_chunks_packets(chunks, tmp_path):
    """Stream copy: the same bytes, the same codec headers, and timestamps one frame apart with
    no seam where the chunks meet."""
    out = join([chunks["a"], chunks["b"]], tmp_path / "joined.mp4")
    header, joined = packets(out)
    parts = [packets(chunks[k]) for k in ("a", "b")]
    assert [(p.size, p.md5) for p in joined] == [(p.size, p.md5) for _, rows in parts for p in rows]
    assert header["extradata"] == parts[0][0]["extradata"] != ""
    step = joined[0].duration
    assert sorted(p.pts for p in joined) == [joined[0].pts + k * step for k in range(12)]
    assert sorted(p.dts for p in joined) == [p.dts for p in joined]


def test_chunks_start_with_closed_gops_of_fixed_length(chunks):
    """A keyframe every GOP frames, in the whole export and in a chunk (framecrc marks every
    packet that is not a keyframe with F=0x0); a closed GOP decodes before the next begins."""
    for name, frames in (("whole", 12), ("a", 8), ("b", 4)):
        proc = subprocess.run(
            [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(chunks[name]), "-map", "0:v", "-c", "copy",
             "-f", "framecrc", "-"],
            capture_output=True, text=True, check=True,
        )  # fmt: skip
        rows = [line for line in proc.stdout.splitlines() if not line.startswith("#")]
        assert len(rows) == frames
        assert [k for k, row in enumerate(rows) if "F=" not in row] == list(range(0, frames, GOP))


def test_the_metadata_names_the_settings_the_video_was_encoded_with(chunks):
    """x264 writes its options into the stream: they are the ones the chunk's metadata records."""
    settings = metadata(chunks["a"])["encoder"]
    options = chunks["a"].read_bytes().split(b"options: ", 1)[1].split(b"\x00", 1)[0].decode().split()
    assert settings["codec"] == "libx264" and settings["pixelformat"] == "yuv420p"
    assert {f"crf={settings['crf']:.1f}", f"keyint={settings['gop']}", "scenecut=0", "open_gop=0"} <= set(options)
    # superfast's own choices, where x264's default (medium) differs: one reference, the fastest search
    assert settings["preset"] == "superfast" and {"ref=1", "subme=1", "me=dia"} <= set(options), options


def test_a_range_renders_the_frames_of_the_whole_export(tmp_path):
    renderer = Renderer("lattice", SIZE)
    whole = export(renderer, tmp_path / "w_%03d.png", time=TIME, frames=6, fps=FPS, progress=False)
    part = export(renderer, tmp_path / "p_%03d.png", time=TIME, first=3, frames=2, fps=FPS, progress=False)
    assert [p.name for p in part] == ["p_003.png", "p_004.png"]
    assert [p.read_bytes() for p in part] == [w.read_bytes() for w in whole[3:5]]


def test_cli_first_and_join(tmp_path, capsys):
    common = ["render", "--size", "32x18", "--gop", "2", "--fps", "10"]
    assert main([*common, "--frames", "4", "-o", str(tmp_path / "a.mp4")]) == 0
    assert main([*common, "--first", "4", "--frames", "3", "-o", str(tmp_path / "b.mp4")]) == 0
    assert "(frames 4..6)" in capsys.readouterr().out
    assert main(["join", str(tmp_path / "a.mp4"), str(tmp_path / "b.mp4"), "-o", str(tmp_path / "ab.mp4")]) == 0
    assert "frames 0..6 (7 frames)" in capsys.readouterr().out
    assert iio.imread(tmp_path / "ab.mp4").shape == (7, 18, 32, 3)


# the chunk joined after a and b (a key of the chunks fixture), and the line it is refused with
REFUSALS = {
    "size": ("size", "size is 32x18 in small.mp4, 64x36 in a.mp4"),
    "fps": ("fps", "fps is 24 in fps24.mp4, 30 in a.mp4"),
    "gop": ("gop", "encoder.gop is 8 in gop8.mp4, 4 in a.mp4"),
    "preset": ("preset", "encoder.preset is 'medium' in medium.mp4, 'superfast' in a.mp4"),
    "time": ("time", "time is 2 in time2.mp4, 1 in a.mp4"),
    "scene": ("scene", "the scene is 'normals' in normals.mp4, 'lattice' in a.mp4"),
    "codec": ("codec", "c.mp4: its video is mpeg4, not the h264 its metadata names"),
    "gap": ("gap", "frames 12..15 are missing between b.mp4 (frames 8..11) and gap.mp4 (frames 16..19)"),
    "overlap": ("overlap", "a.mp4 (frames 0..7) and overlap.mp4 (frames 6..9) overlap"),
    "no-metadata": ("plain", "plain.mp4 is not a wgpu-lattice chunk"),
    "cut-short": ("short", "short.mp4 holds 3 frames where its metadata says 4"),
}


@pytest.mark.parametrize("key, message", REFUSALS.values(), ids=REFUSALS.keys())
def test_join_refuses_chunks_that_do_not_belong_together(chunks, tmp_path, capsys, key, message):
    out = tmp_path / "out.mp4"
    code = main(["join", str(chunks["a"]), str(chunks["b"]), str(chunks[key]), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("wgpu-lattice: error: ") and message in err, err
    assert list(tmp_path.iterdir()) == []  # nothing written, no partial file


@pytest.mark.parametrize(
    "args, message",
    [
        (["{tmp}/missing.mp4", "-o", "{tmp}/out.mp4"], "missing.mp4 not found"),
        (["{a}", "-o", "{tmp}/out.mkv"], "must end in .mp4"),
        (["{a}", "-o", "{a}"], "is one of the chunks"),
        (["{a}", "-o", "{tmp}/no/out.mp4"], "does not exist"),
    ],
    ids=["missing-chunk", "not-mp4", "output-is-a-chunk", "no-folder"],
)
def test_join_output_errors(chunks, tmp_path, capsys, args, message):
    code = main(["join", *(a.format(tmp=tmp_path, a=chunks["a"]) for a in args)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1, err


# another program's comment tag on a chunk's video, as the bytes ffmpeg is given
FOREIGN = {
    "latin-1": b"caf\xe9 au lait",
    "nested-arrays": b"[" * 100_000,
    "nested-tables": b'{"format": ' * 5_000 + b"1" + b"}" * 5_000,
    "huge-number": b'{"format": ' + b"9" * 5_000 + b"}",
}


@pytest.mark.parametrize("comment", FOREIGN.values(), ids=FOREIGN.keys())
def test_a_chunk_with_another_programs_comment_is_refused_with_one_line(chunks, tmp_path, capsys, comment):
    foreign = tmp_path / "foreign.mp4"
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    args = [ffmpeg, "-v", "error", "-i", str(chunks["b"]), "-c", "copy", "-metadata", b"comment=" + comment]
    subprocess.run([*args, str(foreign)], check=True)
    code = main(["join", str(chunks["a"]), str(foreign), "-o", str(tmp_path / "out.mp4")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err == (
        "wgpu-lattice: error: foreign.mp4 is not a wgpu-lattice chunk: its comment tag holds no chunk metadata\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["foreign.mp4"]


def test_a_chunk_whose_name_is_not_utf8_is_named_in_one_line(chunks, tmp_path):
    """A name in another encoding, of a file of whole MP4 boxes that is no video: ffmpeg's own
    message holds the name. Run as a user runs it, where stderr shows what is not UTF-8 in the
    name as escapes."""
    folder = bytes(tmp_path) + b"/"
    with open(folder + b"caf\xe9.mp4", "wb") as f:
        f.write(b"\x00\x00\x00\x10free" + b"\x00" * 8)  # one whole box, and no video in it
    args = ["join", str(chunks["a"]), folder + b"caf\xe9.mp4", "-o", str(tmp_path / "out.mp4")]
    proc = subprocess.run([sys.executable, "-m", "wgpu_lattice", *args], capture_output=True, timeout=120)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and err.count("\n") == 1, err
    assert err.startswith("wgpu-lattice: error: caf\\udce9.mp4 does not open as a video: ")
    assert os.listdir(folder) == [b"caf\xe9.mp4"]
