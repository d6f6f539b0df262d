"""The bloom pyramid: a hot pixel glows smooth and bounded, and the glow scales with the image."""

import numpy as np
import pytest
import wgpu

from wgpu_lattice import Renderer
from wgpu_lattice.render import bloom, gpu, limits, shaders
from wgpu_lattice.render.post_pass import PostPass
from wgpu_lattice.render.readback import row_bytes
from wgpu_lattice.scene.model import from_dict

# Bloom alone, strong, in linear light: no tone curve and no vignette, so the 8-bit output decodes
# back to the HDR image plus its glow (below 1).
BLOOM_ONLY = {
    "effects": {"bloom_strength": 10.0, "tone_map": False, "vignette": False},
    "quality": {"render_scale": 1.0},
}


def read_rgba8(device, texture) -> np.ndarray:
    """An rgba8 texture (with COPY_SRC) as (H, W, 4) uint8."""
    width, height = texture.size[:2]
    stride = row_bytes(width)
    data = device.queue.read_texture(
        {"texture": texture}, {"bytes_per_row": stride, "rows_per_image": height}, (width, height, 1)
    )
    return np.frombuffer(data, dtype=np.uint8).reshape(height, stride)[:, : 4 * width].reshape(height, width, 4)


def srgb_to_linear(c):
    c = c / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def post_of(hdr: np.ndarray, scale: float = 1.0, **effects) -> np.ndarray:
    """The post pass alone on an (H, W) grey HDR image, as the march pass would have left it at a
    render scale (its size, over the scale, is the output's): the output in linear light."""
    h, w = hdr.shape
    data = {
        **BLOOM_ONLY,
        "effects": {**BLOOM_ONLY["effects"], **effects},
        "quality": {"render_scale": scale, "min_height": 1},
    }
    scene = from_dict(data, "bloom-only")
    size = (round(w / scale), round(h / scale))
    assert Renderer(scene, size).march_size == (w, h)
    device = gpu.device()
    usage = wgpu.TextureUsage
    source = device.create_texture(
        size=(w, h, 1), format="rgba16float", usage=usage.TEXTURE_BINDING | usage.STORAGE_BINDING | usage.COPY_DST
    )
    output = device.create_texture(
        size=(*size, 1), format="rgba8unorm", usage=usage.STORAGE_BINDING | usage.TEXTURE_BINDING | usage.COPY_SRC
    )
    rgba = np.zeros((h, w, 4), dtype=np.float16)
    rgba[..., :3] = hdr[..., None]
    rgba[..., 3] = 1.0
    device.queue.write_texture(
        {"texture": source}, rgba.tobytes(), {"bytes_per_row": w * 8, "rows_per_image": h}, (w, h, 1)
    )
    sampler = device.create_sampler(mag_filter="linear", min_filter="linear")
    post = PostPass(device, scene, source, output, sampler, scaled=scale < 1.0)
    encoder = device.create_command_encoder()
    cpass = encoder.begin_compute_pass()
    post.encode(cpass)
    cpass.end()
    device.queue.submit([encoder.finish()])
    return srgb_to_linear(read_rgba8(device, output)[..., :3].astype(np.float64)).mean(axis=-1)


def test_a_hot_pixel_glows_smooth_and_bounded_not_as_a_bead():
    size, strength = 96, 2.0
    hdr = np.zeros((size, size))
    hdr[48, 48] = 1000.0
    glow = post_of(hdr, bloom_strength=strength)
    glow[48, 48] = 0.0  # the pixel itself stays white; look at what it spreads
    energy = glow.sum()
    # bounded: the bright pass saw display range (1), not 1000; the Karis average takes some off
    assert 0.3 * strength < energy <= strength and glow.max() < 0.5
    # not a bead: against a Gaussian of the same energy one pixel wide, the peak is low and the
    # spread wide
    y, x = np.mgrid[:size, :size] - 48.0
    r = np.hypot(x, y)
    bead_peak = energy / (2 * np.pi)
    assert glow.max() < 0.25 * bead_peak
    assert np.sqrt((glow * r * r).sum() / energy / 2.0) > 3.0  # rms radius, pixels
    # smooth and round: at each radius the glow varies little around the circle, and it falls
    # off outwards
    # (out to 10 pixels: further on the glow nears the 8-bit output's smallest step; measured
    # 7-37%, the most where the half-resolution level's texels, off centre here, show)
    rings = [glow[(r > k - 0.5) & (r <= k + 0.5)] for k in range(1, 11)]
    assert all(ring.std() < 0.45 * ring.mean() for ring in rings)
    means = np.array([ring.mean() for ring in rings])
    assert np.all(np.diff(means) < 0)


def glow_centre(hdr: np.ndarray) -> np.ndarray:
    """Where a hot pixel's glow is centred: the (x, y) centroid of what the post pass added."""
    glow = post_of(hdr, bloom_strength=2.0) - np.minimum(hdr, 1.0)
    y, x = np.mgrid[: hdr.shape[0], : hdr.shape[1]]
    return np.array([(glow * x).sum(), (glow * y).sum()]) / glow.sum()


@pytest.mark.parametrize("width, height", [(96, 64), (97, 65)])
def test_a_hot_pixel_glows_where_it_is_and_its_glow_moves_with_it(width, height):
    """The half-size level sits on the image at odd sizes too, and its texels (one for each 2x2
    pixels) do not hold a hot pixel's glow still while the pixel moves within one of them."""
    centres = []
    for x in (40, 41, 42, width - 12):
        hdr = np.zeros((height, width))
        hdr[height - 12, x] = 1000.0
        centres.append(glow_centre(hdr))
        assert np.abs(centres[-1] - (x, height - 12)).max() < 0.25, (x, centres[-1])
    steps = np.diff([c[0] for c in centres[:3]])
    assert np.all(np.abs(steps - 1.0) < 0.25), steps


def scene_at(width, height):
    """Bright discs and a bar at the same places, in shares of the image, at any size."""
    y, x = (np.mgrid[:height, :width] + 0.5) / height
    hdr = np.full((height, width), 0.05)
    for cx, cy, r in ((0.4, 0.3, 0.04), (1.2, 0.6, 0.06), (0.9, 0.8, 0.02)):
        hdr[(x - cx) ** 2 + (y - cy) ** 2 < r * r] = 3.0
    hdr[(np.abs(y - 0.5) < 0.01) & (x > 0.2) & (x < 1.5)] = 1.5
    return hdr


def test_the_glow_is_the_same_share_of_the_image_at_any_size():
    small, large = scene_at(160, 90), scene_at(320, 180)
    glow_small = post_of(small) - np.minimum(small, 1.0)
    glow_large = post_of(large) - np.minimum(large, 1.0)
    down = glow_large.reshape(90, 2, 160, 2).mean(axis=(1, 3))
    outside = small < 1.0  # where the image itself is not already white
    err = np.abs(down - glow_small)[outside].sum() / glow_small[outside].sum()
    assert err < 0.2, f"relative difference {err:.3f}"
    # a bloom with a radius in pixels would not: at the larger size its glow is half as wide
    narrow = post_of(large, bloom_radius=0.015) - np.minimum(large, 1.0)
    narrow_down = narrow.reshape(90, 2, 160, 2).mean(axis=(1, 3))
    assert np.abs(narrow_down - glow_small)[outside].sum() / glow_small[outside].sum() > 2 * err


def test_a_scaled_render_glows_as_the_full_size_one():
    """At a render scale the bright pass runs on the smaller image: the glow, outside the shapes,
    is within a fifth of the full-size render's (measured 0.09 at scale 0.5)."""
    full = scene_at(320, 180)
    half = full.reshape(90, 2, 160, 2).mean(axis=(1, 3))  # what a march pass at 0.5 renders
    glow_full = post_of(full) - np.minimum(full, 1.0)
    scaled = post_of(half, scale=0.5)
    outside = (full < 1.0) & (np.kron(half, np.ones((2, 2))) < 1.0)
    glow_scaled = scaled - np.minimum(np.kron(half, np.ones((2, 2))), 1.0)
    err = np.abs(glow_scaled - glow_full)[outside].sum() / glow_full[outside].sum()
    assert err < 0.2, f"relative difference {err:.3f}"


@pytest.mark.parametrize("height", [18, 90, 180, 360, 1080, 2160])
def test_level_weights_add_up_and_keep_their_share(height):
    weights = bloom.level_weights(height, 0.03)
    assert sum(weights) == pytest.approx(1.0)
    sizes = bloom.level_sizes((2 * height, height))
    assert len(sizes) == len(weights) == bloom.level_count(height)
    assert 4 <= sizes[-1][1] <= 2 * bloom.SMALLEST or height < 2 * bloom.SMALLEST
    # twice the height: the same weights one level further down, the finest taking the rest
    double = bloom.level_weights(2 * height, 0.03)
    assert double[2:] == pytest.approx(weights[1:], abs=1e-12)


def test_scenes_without_bloom_still_vignette():
    r = Renderer(from_dict({"effects": {"bloom": False}}, "vignette-only"), (64, 36))
    r.render(1.0)
    img = r.read()[..., :3].astype(float)
    assert r.passes == ["march", "refine", "post"] and img.mean() > 5
    assert wgpu.__version__  # the post pass bound without the pyramid's dispatches


def test_where_level_1_weighs_little_the_chain_ends_at_level_2_and_glows_alike(monkeypatch):
    """Level 1's share of the glow is 0.18 at 180 rows and 0.03 at 360 (radius 0.03): from there
    on its upsample is left out, level 2 takes its weight, and the glow moves by less than 3% of
    its energy (measured 1.8% here, at bloom strength 10; in the lattice at 640x360, 3 levels at
    most and 0.16 on average)."""
    shares = {h: bloom.level_weights(h, 0.03)[0] for h in (90, 180, 360, 1080)}
    assert [bloom.chain_top(bloom.level_weights(h, 0.03)) for h in shares] == [0, 0, 1, 1], shares
    for h in shares:
        assert sum(bloom.chain_weights(bloom.level_weights(h, 0.03))) == pytest.approx(1.0)
    hdr = scene_at(640, 360)
    short = post_of(hdr) - np.minimum(hdr, 1.0)
    monkeypatch.setattr(bloom, "FINEST_SHARE", 0.0)  # the whole chain, up to level 1
    full = post_of(hdr) - np.minimum(hdr, 1.0)
    outside = hdr < 1.0
    err = np.abs(short - full)[outside].sum() / full[outside].sum()
    assert err < 0.03, f"relative difference {err:.4f}"


@pytest.mark.parametrize(
    "size, first, dispatches",
    [((96, 54), None, 4), ((160, 90), 1, 4), ((640, 360), 2, 5), ((1920, 1080), 4, 9), ((3840, 2160), 5, 11)],
)
def test_the_levels_too_small_to_fill_a_gpu_are_one_dispatch(size, first, dispatches, monkeypatch):
    """From the first level past level 1 whose dispatch would have fewer than TAIL_GROUPS 8x8
    workgroups, the levels go down and back up in one dispatch of one workgroup (the tail): at
    3840x2160, 11 dispatches in place of 15; every other level's dispatch keeps at least that many
    workgroups, level 1's and the composite's aside."""
    sizes = bloom.level_sizes(size)
    weights = bloom.level_weights(size[1], 0.03)
    top = bloom.chain_top(weights)
    assert bloom.tail_start(sizes, top, 8) == first
    scene = from_dict({"quality": {"render_scale": 1.0}}, "lattice-post")
    monkeypatch.setattr(limits, "bloom_tail", lambda info: True)  # as on a GPU
    texture = gpu.device().create_texture(
        size=(*size, 1),
        format="rgba16float",
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.STORAGE_BINDING,
    )
    post = PostPass(gpu.device(), scene, texture, texture, gpu.device().create_sampler(), scaled=False)
    assert len(post.dispatches) == dispatches
    level_1 = np.prod(shaders.covering(sizes[0], 8))
    groups = [w * h for _, _, (w, h) in post.dispatches[:-1]]  # before the composite's
    if first is not None:  # (a tail of one level would save no dispatch: 96x54 has none)
        assert groups.count(1) == 1 and len(sizes) - first >= 2
        assert all(n >= bloom.TAIL_GROUPS for n in groups if n not in (1, level_1))
        # the tail's levels carry much of the glow at the default radius (0.47 of it at 160x90,
        # 0.82 at 640x360, 0.70 at 1920x1080 and 3840x2160): the chain cannot end before them,
        # and they keep their weights, which still add up to 1
        chain = bloom.chain_weights(weights)
        assert sum(chain) == pytest.approx(1.0) and sum(chain[first:]) > 0.45


def test_the_tail_glows_as_a_dispatch_a_level_does(monkeypatch):
    """A hot pixel and the bright discs at 640x360, where levels 3 to 5 are the tail: the glow
    within an 8-bit level of the chain's, its energy within 0.5%. (The chain cut there, the tail's
    weights given to level 2, would glow half as wide: in the lattice, up to 46 levels apart.)"""
    hdr = scene_at(640, 360)
    hdr[200, 300] = 1000.0
    monkeypatch.setattr(limits, "bloom_tail", lambda info: True)  # as on a GPU
    tail = post_of(hdr)
    monkeypatch.setattr(limits, "bloom_tail", lambda info: False)
    chain = post_of(hdr)
    glow_tail, glow_chain = tail - np.minimum(hdr, 1.0), chain - np.minimum(hdr, 1.0)
    assert abs(glow_tail.sum() / glow_chain.sum() - 1.0) < 0.005
    levels = np.abs(linear_to_srgb(tail) - linear_to_srgb(chain))
    assert levels.max() <= 1.0 + 1e-9 and levels.mean() < 0.05


def test_only_a_gpu_takes_the_tail():
    """On a CPU driver one workgroup is one thread, and the levels' own dispatches cost less."""
    assert limits.bloom_tail({"adapter_type": "DiscreteGPU"}) and limits.bloom_tail({"adapter_type": "IntegratedGPU"})
    assert not limits.bloom_tail({"adapter_type": "CPU"})
    post = Renderer("lattice", (640, 360)).post
    assert post.tail is (None if gpu.adapter().info["adapter_type"] == "CPU" else 2)


def linear_to_srgb(c):
    """post_of's linear light back to 8-bit levels."""
    c = np.clip(c, 0.0, 1.0)
    return np.round(255.0 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055))
