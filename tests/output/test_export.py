"""Exports (output/export.py): MP4, GIF, one PNG and numbered PNGs hold the frames rendered, and a bad
output, an odd MP4 size or a failing encoder is a clear error, never a hang or a half file."""

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.output.export import ExportError, export

SIZE = (64, 36)


@pytest.fixture(scope="module")
def renderer():
    return Renderer("lattice", SIZE)


def test_mp4_round_trip(renderer, tmp_path):
    out = tmp_path / "clip.mp4"
    export(renderer, out, time=1.0, frames=6, fps=24, progress=False)
    frames = iio.imread(out)
    assert frames.shape == (6, SIZE[1], SIZE[0], 3)
    assert frames.mean() > 20  # not black
    # H.264 in yuv420p, so that common players open it
    meta = next(imageio_ffmpeg.read_frames(str(out)))
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 24


def test_video_frames_follow_time(renderer, tmp_path):
    """Frame k is the frame at time + k/fps: the MP4's frames match single renders."""
    out = tmp_path / "clip.mp4"
    export(renderer, out, time=2.0, frames=3, fps=10, progress=False)
    frames = iio.imread(out)
    renderer.render(2.2)
    third = renderer.read()[..., :3].astype(int)
    errors = [np.abs(f.astype(int) - third).mean() for f in frames]
    assert int(np.argmin(errors)) == 2 and errors[2] < 12


def test_numbered_pngs(renderer, tmp_path):
    files = export(renderer, tmp_path / "f_%04d.png", time=0.0, frames=3, fps=30, progress=False)
    assert [f.name for f in files] == ["f_0000.png", "f_0001.png", "f_0002.png"]
    images = [iio.imread(f) for f in files]
    assert all(im.shape == (SIZE[1], SIZE[0], 4) for im in images)
    renderer.render(1 / 30)
    assert images[1].tobytes() == renderer.read().tobytes()


def test_single_png_is_the_frame(renderer, tmp_path):
    out = tmp_path / "one.png"
    export(renderer, out, time=3.0, progress=False)
    renderer.render(3.0)
    assert iio.imread(out).tobytes() == renderer.read().tobytes()


def test_gif(renderer, tmp_path):
    out = tmp_path / "loop.gif"
    export(renderer, out, frames=4, fps=10, progress=False)
    frames = iio.imread(out, index=None)
    assert frames.shape[0] == 4 and frames.shape[1:3] == (SIZE[1], SIZE[0])


@pytest.mark.parametrize(
    "name, frames, fps, message",
    [
        ("out.jpg", 1, 30, "must end in"),
        ("out.png", 3, 30, "numbered name"),
        ("out.mp4", 0, 30, "at least 1"),
        ("missing/out.png", 1, 30, "does not exist"),
        ("out.gif", 2, 0.0001, "fps must be between"),
        ("out.mp4", 2, float("nan"), "fps must be between"),
    ],
)
def test_bad_outputs_are_clear_errors(renderer, tmp_path, name, frames, fps, message):
    with pytest.raises(ExportError, match=message):
        export(renderer, tmp_path / name, frames=frames, fps=fps, progress=False)


def test_odd_sizes_are_refused_for_mp4(tmp_path):
    with pytest.raises(ExportError, match="even width and height"):
        export(Renderer("lattice", (33, 19)), tmp_path / "odd.mp4", frames=2, progress=False)


def test_a_failed_encode_is_an_error_not_a_success(renderer):
    """ffmpeg cannot create a file under /proc: that must not be reported as written."""
    with pytest.raises(ExportError):
        export(renderer, "/proc/wgpu-lattice-test.mp4", frames=2, progress=False)


def test_pattern_with_one_frame_is_numbered(renderer, tmp_path):
    files = export(renderer, tmp_path / "f_%04d.png", frames=1, progress=False)
    assert [f.name for f in files] == ["f_0000.png"]


@pytest.mark.parametrize("suffix, where", [(".mp4", "write"), (".gif", "close"), (".mp4", "close")])
def test_encoder_failure_is_an_error_and_does_not_hang(renderer, tmp_path, monkeypatch, suffix, where):
    """A disk that fills up mid-export (on the third frame, or when the file is finished): the
    error reaches the caller, nothing hangs, and the partial file is removed."""
    import threading

    from wgpu_lattice.output import export as export_module

    original = getattr(export_module._Writer, where)

    def fail_later(self, *args, **kwargs):
        if where == "close" or self.index >= 2:
            original(self, *args, **kwargs)  # let a real partial file exist first
            raise OSError(28, "No space left on device")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(export_module._Writer, where, fail_later)
    out = tmp_path / f"full{suffix}"
    outcome = []

    def run():
        try:
            export(renderer, out, frames=5, fps=10, progress=False)
        except ExportError as err:
            outcome.append(str(err))

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=120)
    assert not thread.is_alive(), "export hung"
    assert outcome and outcome[0] == f"cannot write {out}: the disk is full (no space left on device)"
    assert not out.exists() and not list(tmp_path.iterdir())  # nor a temporary file


def test_truncated_video_is_caught(renderer, tmp_path, monkeypatch):
    """ffmpeg reports a failed write only on its stderr: the exporter counts the frames back."""
    import imageio_ffmpeg

    monkeypatch.setattr(imageio_ffmpeg, "count_frames_and_secs", lambda path: (3, 0.3))
    out = tmp_path / "short.mp4"
    with pytest.raises(ExportError, match="3 of 5 frames"):
        export(renderer, out, frames=5, fps=10, progress=False)
    assert not out.exists()


def test_percent_in_a_folder_name_is_literal(renderer, tmp_path):
    folder = tmp_path / "50%off"
    folder.mkdir()
    files = export(renderer, folder / "f_%02d.png", frames=2, progress=False)
    assert [f.parent for f in files] == [folder, folder] and files[1].name == "f_01.png"
