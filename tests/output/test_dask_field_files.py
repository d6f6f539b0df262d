"""A scene's own field on Dask: the field file travels with the job as text and its sha256, the
worker writes it to its own cache and renders from that copy, a text changed on the way is
refused, and the frames are the one-process render's. The tests marked cluster start a local
Dask cluster whose worker has a cache folder of its own."""

import dataclasses
import tomllib
from pathlib import Path

import imageio.v3 as iio
import pytest

from tests.video import same_frames
from wgpu_lattice import Renderer, Scene
from wgpu_lattice.cli import main
from wgpu_lattice.output import dask_client, dask_worker
from wgpu_lattice.output.dask_job import ClusterError, Job, field_file_of
from wgpu_lattice.output.export import export
from wgpu_lattice.render.shader_error import ShaderError
from wgpu_lattice.scene import field_text
from wgpu_lattice.scene.clip import Clip
from wgpu_lattice.scene.model import load

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SIZE, GOP = (64, 36), 4
CLIP = Clip(time=1.0, fps=30.0, first=0, frames=8)


@pytest.fixture(autouse=True)
def client_cache(tmp_path, monkeypatch) -> Path:
    """This process's cache folder (the client's), the test's own."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "client-cache"))
    return tmp_path / "client-cache" / "wgpu-lattice" / "fields"


def gyroid() -> Scene:
    return load(str(EXAMPLES / "gyroid.toml"))


def gyroid_from_text() -> Scene:
    """examples/gyroid.toml with its field given as the text of gyroid.wgsl."""
    data = tomllib.loads((EXAMPLES / "gyroid.toml").read_text())
    lipschitz = data.pop("geometry")["lipschitz"]
    return Scene.from_wgsl((EXAMPLES / "gyroid.wgsl").read_text(), lipschitz, name="gyroid", **data)


def job(scene: Scene, name: str = "f_%02d.png", **field) -> Job:
    """The Job dask_client.render sends for `scene`, its field file's fields replaced by `field`."""
    sent = field_file_of(scene)
    return Job(scene, SIZE, name, GOP, "test", None, field=dataclasses.replace(sent, **field))


def test_the_field_file_travels_as_its_text_and_sha256():
    sent = field_file_of(gyroid())
    assert sent.text == (EXAMPLES / "gyroid.wgsl").read_text()
    assert sent.sha256 == field_text.sha256(sent.text) and sent.shown.endswith("gyroid.wgsl")
    assert field_file_of(load("lattice")) is None  # a built-in field: nothing travels


def test_a_changed_text_is_refused_by_the_worker(tmp_path, monkeypatch):
    worker_cache = tmp_path / "worker-cache"
    monkeypatch.setenv("XDG_CACHE_HOME", str(worker_cache))
    text = (EXAMPLES / "gyroid.wgsl").read_text()
    tampered = job(gyroid(), text=text.replace("0.35", "0.05"))
    with pytest.raises(ClusterError, match=r"the field file \S*gyroid.wgsl reached \S+ changed: its text's sha256"):
        dask_worker.render_chunk(tampered, Clip(1.0, 30.0, 0, 1))
    assert not worker_cache.exists()  # nothing of it written


def test_the_worker_renders_its_own_copy_and_names_the_client_s_file(tmp_path, monkeypatch):
    """The copy is in the worker's cache; an error in it names the file as the client does."""
    (tmp_path / "mine.wgsl").write_text("fn sdf(p: vec3f, time: f32) -> f32 {\n    return length(p) - 1.0\n}\n")
    monkeypatch.chdir(tmp_path)
    broken = Scene.from_dict({"geometry": {"wgsl": "mine.wgsl"}})
    worker_cache = tmp_path / "worker-cache"
    monkeypatch.setenv("XDG_CACHE_HOME", str(worker_cache))
    sent = job(broken)
    scene = dask_worker.worker_scene(sent)
    copy = Path(scene.geometry["wgsl"])
    assert copy.parent == (worker_cache / "wgpu-lattice" / "fields").resolve() and copy.read_text() == sent.field.text
    with pytest.raises(ShaderError) as error:
        dask_worker.render_chunk(sent, Clip(1.0, 30.0, 0, 1))
    assert str(error.value).startswith('mine.wgsl:2:27: expected `;`, found "}"\n  2 | return'), error.value


def test_a_wrong_sdf_is_one_error_before_any_cluster_starts(tmp_path, monkeypatch, capsys):
    (tmp_path / "mine.wgsl").write_text("// a ball\n\nfn sdf(p: vec3f) -> f32 { return length(p) - 1.0; }\n")
    (tmp_path / "mine.toml").write_text('[geometry]\nwgsl = "mine.wgsl"\n')
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(dask_client, "_connect", None)  # a cluster started would fail otherwise
    args = ["render", "--scene", "mine.toml", "--size", "16x9", "--frames", "4", "--workers", "1", "-q"]
    assert main([*args, "-o", "f_%02d.png"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: mine.wgsl:3:1: the field's distance is ") and err.count("\n") == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.toml", "mine.wgsl"]


# --- on a local Dask cluster ------------------------------------------------------------


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A client of a local cluster of one worker process, whose cache folder is its own; yields
    (client, the worker's cache folder)."""
    pytest.importorskip("distributed")
    home = tmp_path_factory.mktemp("worker-cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("XDG_CACHE_HOME", str(home))  # the worker process inherits it as it starts
        cm = dask_client.connect(workers=1)
        client = cm.__enter__()
    try:
        yield client, home / "wgpu-lattice" / "fields"
    finally:
        cm.__exit__(None, None, None)


@pytest.mark.cluster
def test_a_field_file_scene_on_dask_joins_to_the_one_process_frames(cluster, tmp_path, client_cache):
    client, worker_cache = cluster
    for name, scene in (("file", gyroid()), ("text", gyroid_from_text())):
        here = export(Renderer(scene, SIZE), tmp_path / f"{name}-here.mp4", CLIP, gop=GOP, progress=False)[0]
        out = tmp_path / f"{name}.mp4"
        result = dask_client.render(scene, SIZE, out, CLIP, client=client, gop=GOP, chunk=4)
        assert result.chunks == 2
        same_frames(iio.imread(out), iio.imread(here))
    sha = field_text.sha256((EXAMPLES / "gyroid.wgsl").read_text())
    assert [p.name for p in worker_cache.iterdir()] == [f"{sha}.wgsl"]  # the worker's own copy, one for both
    assert [p.name for p in client_cache.iterdir()] == [f"{sha}.wgsl"]  # the text's, here


@pytest.mark.cluster
def test_pngs_of_a_field_from_text_on_dask_are_the_one_process_bytes(cluster, tmp_path):
    client, _ = cluster
    scene = gyroid_from_text()
    here = export(Renderer(scene, SIZE), tmp_path / "here_%02d.png", CLIP, progress=False)
    (tmp_path / "out").mkdir()
    result = dask_client.render(scene, SIZE, tmp_path / "out" / "f_%02d.png", CLIP, client=client, chunk=3)
    assert result.chunks == 3 and len(result.files) == len(here) == 8
    for a, b in zip(here, result.files, strict=True):
        assert a.read_bytes() == b.read_bytes()


def tampering(job, chunk):
    """render_chunk on a job whose field text was changed on the way."""
    changed = dataclasses.replace(job.field, text=job.field.text.replace("0.35", "0.05"))
    return dask_worker.render_chunk(dataclasses.replace(job, field=changed), chunk)


@pytest.mark.cluster
def test_a_text_changed_on_the_way_fails_the_render_in_one_line(cluster, tmp_path):
    client, _ = cluster
    with pytest.raises(ClusterError) as error:
        dask_client.render(gyroid_from_text(), SIZE, tmp_path / "x.mp4", CLIP, client=client, gop=GOP, chunk=8,
                           retries=0, task=tampering)  # fmt: skip
    message = str(error.value)
    assert message.startswith("chunk 1 of 1 (frames 0..7) failed after 1 tries: ClusterError: the field file ")
    assert "<wgsl string> reached " in message and " changed: its text's sha256 is " in message
    assert not (tmp_path / "x.mp4").exists()
