"""The one pipeline object: a scene specialised into compute pipelines, run frame by frame.

    renderer = Renderer("lattice", size=(640, 360))
    renderer.render(time=2.0)
    image = renderer.read()          # (360, 640, 4) uint8, sRGB
    for k in range(16):              # a still converging: 16 jittered frames, averaged
        renderer.render(time=2.0, accumulate=k)

The exporter, the window, the profiler and the tests all drive this object; none of them
dispatches on its own. Its parts, each in its own module:

    plan.py        which passes a frame runs and which images lie between them (FramePlan)
    march_pass.py  tracing and shading, and the refine pass (MarchPass)
    post_pass.py   bloom and vignette: the bloom pyramid and the composite (PostPass)
    readback.py    frames back to the CPU while the next ones render (Readback)
    stats.py       what the march pass counts (MarchStats)
    timing.py      GPU time per pass (PassTimer)
    accumulate.py  jittered frames added to a running mean (Accumulation), made on first use

The pipelines come compiled from shaders.compute_pipeline (once per process for a scene's
constants); the textures and buffers are made once per size (resize).
"""

from __future__ import annotations

import functools
import operator
import threading

import numpy as np
import wgpu

from .. import signals
from ..errors import LatticeError
from ..scene import camera
from ..scene.model import Scene, load
from . import gpu, limits, shaders, uniforms
from .accumulate import Accumulation
from .accumulate import jitter as jitter_at
from .layouts import FRAME
from .march_pass import BAND_ORIGIN, MarchPass
from .plan import HDR_FORMAT, OUTPUT_FORMAT, FramePlan, march_size
from .post_pass import PostPass
from .readback import Readback, row_bytes
from .stats import MarchStats, describe_evals
from .timing import PassTimer, durations_ms

__all__ = [
    "Renderer",
    "RendererBusy",
    "SizeError",
    "MarchStats",
    "StepStats",
    "describe_evals",
    "check_size",
    "check_fits",
]

StepStats = MarchStats  # the name it had: what one frame's march counted

UPSCALE_GROUP = 8  # upscale.wgsl's GROUP: workgroups of 8x8 pixels


class SizeError(LatticeError, ValueError):
    """A frame size this adapter cannot render."""


def check_size(size) -> tuple[int, int]:
    """(width, height) as two ints, or a SizeError saying what was given: two positive integers
    (Python or numpy), not floats to be cut short, not a third value, not one number."""
    try:
        width, height = size
        values = operator.index(width), operator.index(height)
    except (TypeError, ValueError):
        raise SizeError(f"size must be (width, height), two positive integers, got {size!r}") from None
    if isinstance(width, bool) or isinstance(height, bool) or min(values) < 1:
        raise SizeError(f"size must be (width, height), two positive integers, got {size!r}")
    return values


def check_fits(size, device=None) -> tuple[int, int]:
    """(width, height) (check_size) where the adapter can render it: its largest 2D texture each
    way, and a readback buffer of the image within its largest buffer; else a SizeError. `device`
    is the shared device by default; the window checks its size with this before it opens."""
    width, height = check_size(size)
    limits = (device or gpu.device()).limits
    limit = limits["max-texture-dimension-2d"]
    if not (1 <= width <= limit and 1 <= height <= limit):
        raise SizeError(f"size {width}x{height} is outside 1..{limit} for this adapter")
    buffer_bytes, most = row_bytes(width) * height, limits["max-buffer-size"]
    if buffer_bytes > most:
        raise SizeError(
            f"size {width}x{height} needs a {buffer_bytes >> 20} MiB readback buffer, "
            f"more than this adapter's {most >> 20} MiB"
        )
    return width, height


class RendererBusy(LatticeError, RuntimeError):
    """A Renderer called from one thread while another thread is inside one of its calls."""


def one_thread_at_a_time(method):
    """A Renderer method that refuses, with a RendererBusy naming the thread, to run while another
    thread is inside one of the Renderer's methods (its frames, buffers and readback ring are one
    thread's at a time); the same thread may call in again (frames() calls render and read)."""

    @functools.wraps(method)
    def guarded(self, *args, **kwargs):
        if not self._in_use.acquire(blocking=False):
            raise RendererBusy(
                f"this Renderer is in use by thread {self._user!r}: a Renderer takes calls from one thread "
                "at a time; hold a lock around its calls, or make a Renderer per thread"
            )
        outer, self._user = self._user, threading.current_thread().name
        try:
            return method(self, *args, **kwargs)
        finally:
            self._user = outer
            self._in_use.release()

    return guarded


class Renderer:
    """Renders one scene at one size on the GPU: frames at scene times, read back as images.

    >>> from wgpu_lattice import Renderer
    >>> renderer = Renderer("lattice", size=(160, 90))
    >>> frame = renderer.render(time=2.0)    # encoded and submitted; returns the frame's number
    >>> image = renderer.read(frame)         # waits for it: (height, width, 4) uint8, sRGB
    >>> image.shape, image.dtype.name
    ((90, 160, 4), 'uint8')
    >>> renderer.stats(frame).mean > 1       # march steps per ray
    True
    >>> images = list(renderer.frames([0.0, 1 / 30, 2 / 30]))   # a clip, one frame in flight

    In a notebook a Renderer shows itself as the PNG of its latest frame. Arguments:

    scene         a built-in scene's name ("lattice"; `wgpu-lattice scenes` lists them), a .toml
                  path or a Scene (Scene.from_dict, load_scene(...).with_quality("high"))
    size          (width, height) of the output image
    timestamps    time each pass on the GPU (where the adapter has timestamp queries): timings()
    extra_passes  more passes the caller encodes into the frame and wants timed (the window's blit)

    The methods: render (a frame at a time, optionally at a pose of the camera), read, stats,
    timings and pass_spans (of a rendered frame, by default the latest), frames (a sequence of
    times), resize, wait and describe (its passes and effects). The pipelines are compiled once
    per process for a scene's constants, so a second Renderer of the scene starts fast.

    It takes calls from one thread at a time (one_thread_at_a_time), and refuses a scene whose
    loops the adapter would cut short (limits.check_loops) or a size it cannot render (check_fits).
    """

    def __init__(
        self,
        scene: Scene | str = "lattice",
        size: tuple[int, int] = (640, 360),
        *,
        timestamps: bool = False,
        extra_passes: tuple[str, ...] = (),
    ):
        self._in_use, self._user = threading.RLock(), None  # one_thread_at_a_time
        self.scene = load(scene)
        self.device = gpu.device()
        limits.check_loops(self.scene, gpu.adapter().info)  # loops the adapter would cut short
        self.plan = FramePlan.of(self.scene)  # at any size: resize() takes the plan at its size
        self.passes = list(self.plan.passes)
        self._may_run = tuple(self.passes)  # the passes the timer holds a span for
        self.timer = None
        if timestamps and gpu.has_feature("timestamp-query"):
            self.timer = PassTimer(self.device, self.passes + list(extra_passes))
        self._build_pipelines()
        self.uniforms = self.device.create_buffer(
            label="frame", size=FRAME.itemsize, usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST
        )
        self.frame_count = 0
        self.dispatched: list[str] = []  # the passes the last frame dispatched
        self.readback = Readback(self.device, self.timer)
        self._fence = None
        self.size = None
        self.resize(size)

    # --- set-up -------------------------------------------------------------------------

    def _build_pipelines(self) -> None:
        """The pipelines that do not depend on the size: the upscale pass's and the sampler; the
        march and post passes are made per size, their pipelines from the same cache."""
        self.upscale_pipeline = None
        if "upscale" in self.plan.passes:
            constants = {**self.scene.display_constants(), "GROUP": UPSCALE_GROUP}
            self.upscale_pipeline = shaders.compute_pipeline("upscale", constants, OUTPUT_FORMAT)
        # bilinear taps for the upscale pass and the bloom pyramid
        self.sampler = self.device.create_sampler(mag_filter="linear", min_filter="linear")

    @one_thread_at_a_time
    def resize(self, size: tuple[int, int]) -> None:
        """(Re)create the size-dependent textures and buffers; a no-op at the current size. The
        frames still unread cannot be read after it."""
        width, height = check_size(size)
        if (width, height) == self.size:
            return
        self._check_limits(width, height)
        self.size = (width, height)
        self.accumulation = None  # made by the first accumulating frame at this size
        q = self.scene.quality
        self.march_size = march_size(self.size, q["render_scale"], q["min_height"])
        # where every pixel is traced, no upscale pass and no scaled sampling
        self.plan = FramePlan.of(self.scene, self.size)
        self.passes = list(self.plan.passes)
        self.tracing = self.scene.tracing(self.march_size[1])
        self.output = self._texture("output", self.size, OUTPUT_FORMAT, wgpu.TextureUsage.COPY_SRC)
        # what the march pass writes: the small image at a render scale, else the full-size HDR
        # image the post pass reads, else the output itself
        self.march_target = self.output
        if self.plan.scaled:
            self.march_target = self._texture("small", self.march_size, HDR_FORMAT)
        elif self.plan.full_size_hdr:
            self.march_target = self._texture("hdr", self.size, HDR_FORMAT)
        budget = limits.submit_evals(gpu.adapter().info)
        self.march = MarchPass(self.device, self.scene, self.plan, self.uniforms, self.march_target, budget)
        self.post = None
        if self.plan.post:
            self.post = PostPass(
                self.device, self.scene, self.march_target, self.output, self.sampler, self.plan.scaled
            )
        self.upscale_bind_group = None
        if self.upscale_pipeline is not None:
            resources = {
                "small": self.march_target.create_view(),
                "linear": self.sampler,
                "output": self.output.create_view(),
            }
            self.upscale_bind_group = shaders.bind_group(self.upscale_pipeline, "upscale", resources)
        pixels = self.march_size[0] * self.march_size[1]
        self.readback.resize(self.size, self.march.stats.size, pixels)

    def _check_limits(self, width: int, height: int) -> None:
        check_fits((width, height), self.device)

    def _texture(self, label: str, size: tuple[int, int], format: str, extra_usage: int = 0):
        usage = wgpu.TextureUsage.STORAGE_BINDING | wgpu.TextureUsage.TEXTURE_BINDING | extra_usage
        return self.device.create_texture(label=label, size=(*size, 1), format=format, usage=usage)

    # --- per frame ----------------------------------------------------------------------

    def timestamp_writes(self, name: str) -> dict | None:
        """The timestamp_writes of a pass, for passes encoded here and by the window."""
        return self.timer.writes(name) if self.timer is not None else None

    def _passes(self, passes, frames=None) -> list[str]:
        own = (self if frames is None else frames).passes
        passes = own if passes is None else list(passes)
        unknown = [name for name in passes if name not in own]
        if unknown:
            raise ValueError(f"unknown pass {unknown[0]!r}: this Renderer's passes are {', '.join(own)}")
        return [name for name in own if name in passes]

    def _accumulating(self) -> Accumulation:
        """The accumulating frames' passes at this size, made the first time they are asked for."""
        if self.accumulation is None:
            budget = limits.submit_evals(gpu.adapter().info)
            self.accumulation = Accumulation(
                self.device, self.scene, self.plan, self.uniforms, self.output, self.sampler, budget
            )
        return self.accumulation

    def _encode_pass(self, encoder, name: str, band: int | None = None, frames=None) -> None:
        """One pass of the frame; the march pass a band at a time (timestamps: the first band's
        beginning, the last one's end). `frames` holds the march and post passes: the Renderer
        itself, or its Accumulation."""
        frames = self if frames is None else frames
        timed = self.timer is not None and name in self.timer.names
        writes = self.timestamp_writes(name) if timed else None
        if name == "march" and writes is not None and len(frames.march.bands) > 1:
            ends = {0: "beginning_of_pass_write_index", len(frames.march.bands) - 1: "end_of_pass_write_index"}
            writes = {"query_set": writes["query_set"], ends[band]: writes[ends[band]]} if band in ends else None
        cpass = encoder.begin_compute_pass(label=name, timestamp_writes=writes)
        if name == "march":
            frames.march.encode(cpass, band)
        elif name == "refine":
            frames.march.encode_refine(cpass)
        elif name == "upscale":
            self._encode_upscale(cpass)
        elif name == "accumulate":
            frames.encode(cpass)
        else:
            frames.post.encode(cpass)
        cpass.end()

    def _encode_upscale(self, cpass) -> None:
        cpass.set_pipeline(self.upscale_pipeline)
        cpass.set_bind_group(0, self.upscale_bind_group)
        cpass.dispatch_workgroups(*shaders.covering(self.size, UPSCALE_GROUP), 1)

    def _submit(self, encoder) -> None:
        self.readback.before_submit()
        self.device.queue.submit([encoder.finish()])

    @one_thread_at_a_time
    def render(
        self,
        time: float,
        *,
        readback: bool = True,
        image: bool = True,
        stats: bool = True,
        passes=None,
        after=None,
        pose=None,
        accumulate: int | None = None,
        jitter: tuple[float, float] | None = None,
    ) -> int:
        """Encode and submit one frame at scene time `time` (seconds); returns its frame number.

        With readback, the pass times, and where asked the image (`image`) and the march
        statistics (`stats`), are copied for timings(), read() and stats(), and read back while
        the next frames render (readback.py). `passes` limits the frame to some of
        self.passes (the profiler times them one by one). `after(encoder)` may encode more work
        into the frame (the window's blit). `pose` (camera.Pose) is where the window's user has
        taken the camera; by default the scene's own path. A heavy frame's march pass is
        submitted in bands (march_pass.py), the rest of the frame after the last one.

        `accumulate` k adds this frame to the running mean of the k accumulating frames before
        it (0 starts afresh) and makes the output from the mean (accumulate.py): every pixel is
        traced whatever the render scale, each frame's samples moved by `jitter` (default:
        accumulate.jitter(k)), and the march statistics are not kept (`stats` is ignored).
        `jitter` (dx, dy) alone moves a frame's samples by that much of a traced pixel.
        """
        n = self.frame_count
        frames = self if accumulate is None else self._accumulating()
        self.dispatched = self._passes(passes, frames)
        if jitter is None:
            jitter = (0.0, 0.0) if accumulate is None else jitter_at(accumulate)
        view = camera.view_at(self.scene, time, pose)
        frame = uniforms.frame_uniforms(
            view, frames.march_size, frames.tracing, self.size, jitter=jitter, accumulated=accumulate or 0
        )
        self.device.queue.write_buffer(self.uniforms, 0, frame)
        march = frames.march
        encoder = self.device.create_command_encoder(label=f"frame {n}")
        if "march" in self.dispatched:  # always the first pass
            march.prepare(encoder)
            bands = len(march.bands)
            for band in range(bands):
                if bands > 1:
                    self.device.queue.write_buffer(self.uniforms, BAND_ORIGIN, march.band_origin(band))
                self._encode_pass(encoder, "march", band, frames)
                if band < bands - 1:  # every band but the last in a submission of its own
                    self._submit(encoder)
                    signals.check()  # a signal noted while a band ran stops the frame here
                    encoder = self.device.create_command_encoder(label=f"frame {n}")
        for name in self.dispatched:
            if name == "refine":
                march.copy_refine_dispatch(encoder)
            if name != "march":
                self._encode_pass(encoder, name, frames=frames)
        if after is not None:
            after(encoder)
        if readback:
            stats = stats and accumulate is None  # the readback holds the scaled march pass's records
            self.readback.encode(encoder, n, self.output, self.march.stats, image, stats)
        self._submit(encoder)
        if readback:
            self.readback.submitted(n)
        self.frame_count += 1
        return n

    @one_thread_at_a_time
    def wait(self) -> None:
        """Block until the GPU has finished all work submitted so far."""
        if self._fence is None:
            self._fence = self.device.create_buffer(size=8, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        encoder = self.device.create_command_encoder(label="wait")
        encoder.copy_buffer_to_buffer(self.march.stats, 0, self._fence, 0, 8)
        self.readback.before_submit()
        self.device.queue.submit([encoder.finish()])
        self._fence.map_sync(wgpu.MapMode.READ)
        self._fence.unmap()

    def _latest(self, frame: int | None) -> int:
        return self.frame_count - 1 if frame is None else frame

    @one_thread_at_a_time
    def read(self, frame: int | None = None) -> np.ndarray:
        """The image of a rendered frame (default: the latest) as (H, W, 4) uint8, sRGB."""
        return self.readback.image(self._latest(frame))

    @one_thread_at_a_time
    def stats(self, frame: int | None = None) -> MarchStats:
        """What the march pass counted in a rendered frame: steps per ray, rays, NaN/Inf pixels,
        refined pixels and map() evaluations."""
        return self.readback.march_stats(self._latest(frame))

    def timings(self, frame: int | None = None) -> dict[str, float] | None:
        """GPU milliseconds per pass of a rendered frame, or None without timestamp queries."""
        spans = self.pass_spans(frame)
        return None if spans is None else durations_ms(spans)

    @one_thread_at_a_time
    def pass_spans(self, frame: int | None = None) -> dict[str, tuple[int, int]] | None:
        """(begin, end) GPU nanoseconds per pass of a rendered frame, or None without timestamps:
        the passes this size runs (the timer has room for all a scene's frames may), and any extra."""
        spans = self.readback.spans(self._latest(frame))
        if spans is None:
            return None
        return {name: span for name, span in spans.items() if name in self.passes or name not in self._may_run}

    def picture(self, time: float, pose=None) -> int:
        """Render the scene's picture at `time` (from `pose`): one frame, or where the scene says
        `accumulate` N (a paused window's view, render --accumulate), N jittered frames averaged
        (render(accumulate=k); N = 1 is the accumulation's first frame, jittered, every pixel
        traced); returns the frame number of the last, whose image is read back."""
        count = self.scene.accumulate
        if count is None:
            return self.render(time, pose=pose)
        for k in range(count - 1):
            self.render(time, pose=pose, accumulate=k, readback=False)
            signals.check()
        return self.render(time, pose=pose, accumulate=count - 1)

    def frames(self, times):
        """Render the picture at each time (picture()) and yield the images, keeping the next
        frame in flight while one is read back."""
        pending = None
        for t in times:
            n = self.picture(t)
            if pending is not None:
                yield self.read(pending)
            pending = n
        if pending is not None:
            yield self.read(pending)

    def _repr_png_(self) -> bytes | None:
        """The latest frame as the bytes of a PNG, so that a Renderer that ends a notebook cell shows
        its picture (IPython asks for this); a frame at time 0 is rendered first where none has been.
        None (IPython then shows the repr) where the latest frame was rendered with image=False or
        can no longer be read, since a display hook must not raise."""
        import io

        from PIL import Image

        if self.frame_count == 0:
            self.render(0.0)
        try:
            image = self.read()
        except RuntimeError:
            return None
        buffer = io.BytesIO()
        Image.fromarray(image).save(buffer, format="PNG")
        return buffer.getvalue()

    def describe(self) -> dict:
        """Which passes are dispatched and which effects are compiled in."""
        return {
            "scene": self.scene.name,
            "size": list(self.size),
            "passes": list(self.passes),
            "march_effects": list(self.scene.march_effects),
            "post_effects": list(self.scene.post_effects),
        }
