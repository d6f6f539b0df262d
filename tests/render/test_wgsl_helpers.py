"""WGSL helpers from common.wgsl, run on the GPU against numpy, with the default scene's display
curve (a white point of 4)."""

import numpy as np
import wgpu

from wgpu_lattice.render import constants, gpu, shaders
from wgpu_lattice.scene.model import load

ENTRY = """
@group(0) @binding(1) var<storage, read> inputs: array<f32>;
@group(0) @binding(2) var<storage, read_write> outputs: array<OUT>;

@compute @workgroup_size(1)
fn main(@builtin(global_invocation_id) gid: vec3u) {
    let x = inputs[gid.x];
    outputs[gid.x] = EXPRESSION;
}
"""


def run(values: np.ndarray, expression: str, out: str = "u32") -> np.ndarray:
    """`expression` (of x, a value of `values`) evaluated on the GPU with common.wgsl in scope."""
    device = gpu.device()
    code = shaders.source("common") + ENTRY.replace("EXPRESSION", expression).replace("OUT", out)
    module = device.create_shader_module(code=code)
    overrides = shaders.pipeline_constants(constants.display(load("lattice")))
    pipeline = device.create_compute_pipeline(
        layout="auto", compute={"module": module, "entry_point": "main", "constants": overrides}
    )
    inputs = device.create_buffer_with_data(data=values.astype(np.float32), usage=wgpu.BufferUsage.STORAGE)
    outputs = device.create_buffer(size=4 * len(values), usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bind = device.create_bind_group(
        layout=pipeline.get_bind_group_layout(0),
        entries=[{"binding": 1, "resource": {"buffer": inputs}}, {"binding": 2, "resource": {"buffer": outputs}}],
    )
    encoder = device.create_command_encoder()
    cpass = encoder.begin_compute_pass()
    cpass.set_pipeline(pipeline)
    cpass.set_bind_group(0, bind)
    cpass.dispatch_workgroups(len(values), 1, 1)
    cpass.end()
    device.queue.submit([encoder.finish()])
    dtype = np.uint32 if out == "u32" else np.float32
    return np.frombuffer(device.queue.read_buffer(outputs), dtype=dtype).copy()


def test_non_finite_flags_nan_and_inf_only():
    values = np.array([0.0, 1.0, -3.5, 3.4e38, 1e-40, np.inf, -np.inf, np.nan], dtype=np.float32)
    flags = run(values, "u32(non_finite(vec3f(1.0, x, 2.0)))")
    assert flags.tolist() == [0, 0, 0, 0, 0, 1, 1, 1]


def extended_reinhard(x, white=4.0):
    x = np.clip(x, 0.0, white)
    return x * (1.0 + x / white**2) / (1.0 + x)


def test_tone_curve_is_monotone_from_zero_and_finite_at_infinity():
    x = np.concatenate([np.linspace(0.0, 8.0, 801), [50.0, 1e4, 3.4e38, np.inf]]).astype(np.float32)
    y = run(x, "tone_map(vec3f(x)).x", "f32")
    assert y[0] == 0.0
    assert np.all(np.diff(y) >= 0.0)  # monotone
    assert np.all(np.isfinite(y)) and y[-1] == 1.0  # inf is white, not NaN
    assert np.allclose(y[:801], extended_reinhard(x[:801].astype(np.float64)), atol=1e-6)
    assert y[400] == 1.0  # the white point (4) maps to white
    assert abs(y[10] - 0.1 * (1 + 0.1 / 16) / 1.1) < 1e-6  # close to linear in the darks: 0.1 -> 0.0915


def test_display_is_tone_curve_then_srgb():
    x = np.array([0.0, 0.05, 0.5, 2.0, 4.0], dtype=np.float32)
    got = run(x, "display(vec3f(x)).x", "f32")
    t = extended_reinhard(x.astype(np.float64))
    srgb = np.where(t <= 0.0031308, 12.92 * t, 1.055 * t ** (1 / 2.4) - 0.055)
    assert np.allclose(got, srgb, atol=1e-5)


def test_wrap_pi_takes_whole_turns_off_to_float32_precision():
    x = np.concatenate([np.linspace(-40.0, 40.0, 2001), [np.pi, -np.pi, 3 * np.pi, 1e3, -1e4]]).astype(np.float32)
    y = run(x, "wrap_pi(x)", "f32").astype(np.float64)
    assert np.all(np.abs(y) <= np.pi + 1e-6)
    exact = x.astype(np.float64)
    turns = (exact - y) / (2 * np.pi)
    assert np.allclose(turns, np.round(turns), rtol=0.0, atol=1e-6)  # whole turns
    # the angle x holds, to about the float32 rounding of the result: no error grows with the turns
    err = np.abs(np.angle(np.exp(1j * (y - exact))))
    assert np.all(err <= 2 * np.spacing(np.float32(np.pi)))
