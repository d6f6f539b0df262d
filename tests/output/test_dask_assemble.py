"""A series rendered on Dask is moved into place from the chunks' files (dask_client._assemble): a
name that cannot be written (a folder made there since) is found before any file moves, so every
frame of the earlier export stays as it was; a failure while they move (a full disk) keeps the
frames moved so far, each whole, and says which, as a series rendered in one process does. No
cluster is needed: the chunks' files stand in a staging folder as the client receives them."""

from __future__ import annotations

import errno
import shutil
from pathlib import Path

import pytest

from wgpu_lattice.errors import ExportError
from wgpu_lattice.output import dask_client


def series(folder: Path, text: str, frames: int = 8) -> list[Path]:
    folder.mkdir(exist_ok=True)
    files = [folder / f"f_{k:02d}.png" for k in range(frames)]
    for f in files:
        f.write_text(f"{text} {f.name}")
    return files


def contents(folder: Path) -> dict[str, str]:
    return {p.name: (p.read_text() if p.is_file() else "folder") for p in sorted(folder.iterdir())}


def test_a_name_that_cannot_be_written_leaves_the_earlier_series(tmp_path):
    out = tmp_path / "out"
    series(out, "earlier")
    (out / "f_05.png").unlink()
    (out / "f_05.png").mkdir()
    before = contents(out)
    staged = series(tmp_path / "staging", "new")
    with pytest.raises(ExportError, match=r"^.*f_05.png is a folder$"):
        dask_client._assemble(staged, out / "f_%02d.png", joins=False)
    assert contents(out) == before


def test_a_failure_while_moving_keeps_the_frames_moved(tmp_path, monkeypatch):
    out = tmp_path / "out"
    series(out, "earlier")
    staged = series(tmp_path / "staging", "new")
    copy = shutil.copyfile

    def full_at_the_fourth(source, dest):
        if Path(source).name == "f_03.png":
            raise OSError(errno.ENOSPC, "No space left on device")
        return copy(source, dest)

    monkeypatch.setattr(dask_client.shutil, "copyfile", full_at_the_fourth)
    with pytest.raises(ExportError) as err:
        dask_client._assemble(staged, out / "f_%02d.png", joins=False)
    assert str(err.value) == (
        f"cannot write {out / 'f_03.png'}: the disk is full (no space left on device); "
        "kept 3 frames, f_00.png .. f_02.png"
    )
    expected = {f"f_{k:02d}.png": f"{'new' if k < 3 else 'earlier'} f_{k:02d}.png" for k in range(8)}
    assert contents(out) == expected  # and no temporary file
