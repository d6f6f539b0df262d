"""What `wgpu-lattice render` runs, as a library call: render_files, here or on Dask; and the size
text every command and benchmark reads (limits.parse_size)."""

from __future__ import annotations

import argparse

import pytest

from wgpu_lattice.output.export import ExportError
from wgpu_lattice.output.render_files import render_files
from wgpu_lattice.scene.clip import Clip
from wgpu_lattice.scene.limits import parse_size
from wgpu_lattice.scene.model import load


def test_render_here_reports_the_files_steps_and_passes(tmp_path):
    done = render_files(load("lattice"), (32, 18), tmp_path / "f_%02d.png", Clip(first=1, frames=2), progress=False)
    assert [f.name for f in done.files] == ["f_01.png", "f_02.png"] and all(f.is_file() for f in done.files)
    assert done.steps.rays > 0 and done.how.startswith("passes dispatched: ")


@pytest.mark.parametrize("options, named", [({"chunk": 4}, "chunk"), ({"shared_dir": "/tmp"}, "shared_dir")])
def test_dask_options_without_dask_are_refused(tmp_path, options, named):
    with pytest.raises(ExportError, match=f"^{named} is for a render on Dask: give workers or an address"):
        render_files(load("lattice"), (32, 18), tmp_path / "x.mp4", Clip(frames=4), **options)
    assert list(tmp_path.iterdir()) == []


def test_sizes_read_as_width_by_height():
    assert parse_size("640x360") == (640, 360) and parse_size("64X36") == (64, 36)
    for text, message in (("wide", "size must look like 640x360, got 'wide'"), ("0x10", "size must be positive")):
        with pytest.raises(ValueError, match=message):
            parse_size(text)
    # as an argparse type the message reaches the user as it is
    p = argparse.ArgumentParser(exit_on_error=False)
    p.add_argument("--size", type=parse_size)
    with pytest.raises(argparse.ArgumentError, match="size must look like 640x360"):
        p.parse_args(["--size", "wide"])
