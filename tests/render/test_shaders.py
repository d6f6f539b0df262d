"""The WGSL loader: where a line of a composed module comes from, WGSL errors reported in the
source file's terms, and a shader folder of one's own (WGPU_LATTICE_SHADERS)."""

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.errors import LatticeError
from wgpu_lattice.render import shaders


@pytest.mark.parametrize("chain", sorted(shaders.MODULES))
def test_every_composed_line_maps_to_its_source_line(chain):
    composed = shaders.compose(chain).split("\n")
    for number, text in enumerate(composed, start=1):
        file, line = shaders.locate(chain, number)
        name = file.removesuffix(".wgsl")
        assert shaders.source(name).split("\n")[line - 1] == text, (chain, number, file, line)
    with pytest.raises(ValueError):
        shaders.locate(chain, len(composed) + 1)


def test_a_syntax_error_names_the_source_file_and_line(wgsl_copy):
    lines = (wgsl_copy / "sdf.wgsl").read_text().split("\n")
    line = lines.index("}") + 2  # after the first function, at module scope
    lines.insert(line - 1, "fn broken( {")
    (wgsl_copy / "sdf.wgsl").write_text("\n".join(lines))
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.module("march")
    err = caught.value
    assert (err.file, err.line, err.column) == ("sdf.wgsl", line, 12)
    pad = " " * len(str(line))
    assert str(err).split("\n") == [
        f'sdf.wgsl:{line}:12: expected identifier, found "{{"',
        f"  {line} | fn broken( {{",
        f"  {pad} | {' ' * 11}^",
    ]


def test_a_validation_error_keeps_naga_s_reason(wgsl_copy):
    text = (wgsl_copy / "post.wgsl").read_text()
    (wgsl_copy / "post.wgsl").write_text(text + "fn broken() -> f32 { return vec2f(1.0); }\n")
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.module("post")
    err = caught.value
    assert (err.file, err.line) == ("post.wgsl", text.count("\n") + 1)
    assert "'broken' is invalid" in err.message and "does not match the declared return type" in err.message


def test_render_with_broken_shaders_shows_the_line_and_status_2(wgsl_copy, tmp_path, capsys):
    text = (wgsl_copy / "common.wgsl").read_text() + "\nlet = 1;\n"
    (wgsl_copy / "common.wgsl").write_text(text)
    assert main(["render", "--size", "32x18", "-o", str(tmp_path / "f.png")]) == 2
    err = capsys.readouterr().err.rstrip("\n").split("\n")
    line = text.count("\n")  # the last line: naga's "expected global item ..., found `let`" is there
    assert err[0].startswith(f"wgpu-lattice: error: common.wgsl:{line}:"), err
    assert err[1:] == [f"  {line} | let = 1;", f"  {' ' * len(str(line))} | ^"], err


def test_a_missing_shader_folder_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv(shaders.SHADERS_ENV, str(tmp_path / "nowhere"))
    with pytest.raises(LatticeError, match="WGPU_LATTICE_SHADERS=.*nowhere: no such folder"):
        shaders.wgsl_dir()


def test_a_gpu_error_keeps_the_line_that_says_what(wgsl_copy, tmp_path, capsys):
    text = (wgsl_copy / "march_pass.wgsl").read_text()
    (wgsl_copy / "march_pass.wgsl").write_text(text.replace("fn main(", "fn main_renamed("))
    assert main(["render", "--size", "32x18", "-o", str(tmp_path / "f.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("wgpu-lattice: GPU error: "), err
    assert "Unable to find entry point 'main'" in err and "Validation Error" not in err


def test_a_wgsl_file_that_is_not_utf8_names_the_file_and_the_byte(wgsl_copy, tmp_path, capsys):
    data = (wgsl_copy / "sdf.wgsl").read_bytes()
    at = data.index(b"\n", 100) + 1  # the start of a line past the first 100 bytes
    (wgsl_copy / "sdf.wgsl").write_bytes(data[:at] + b"// caf\xe9\n" + data[at:])
    line = data[:at].count(b"\n") + 1
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.module("march")
    assert (caught.value.file, caught.value.line, caught.value.column) == ("sdf.wgsl", line, 7)
    assert f"not UTF-8 text: byte {at + 6} is b'\\xe9'" in str(caught.value)
    assert main(["render", "--size", "32x18", "-o", str(tmp_path / "f.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"wgpu-lattice: error: sdf.wgsl:{line}:7: not UTF-8 text") and err.count("\n") == 3
    assert err.split("\n")[1:3] == [f"  {line} | // caf\ufffd", f"  {' ' * len(str(line))} | {' ' * 6}^"]
