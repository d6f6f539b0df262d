"""The one pipeline object: a scene specialised into compute pipelines, run frame by frame.

    renderer = Renderer("lattice", size=(640, 360))
    renderer.render(time=2.0)
    image = renderer.read()          # (360, 640, 4) uint8, sRGB
    for k in range(16):              # a still converging: 16 jittered frames, averaged
        renderer.render(time=2.0, accumulate=k)

The exporter, the window, the profiler and the tests all drive this object; none of them
dispatches on its own. Its parts, each in its own module:

    plan.py        which passes a frame runs and which images lie between them (FramePlan)
    frames.py      the plan's passes at a size, in order (Frames): each a FramePass
                   (frame_pass.py, the protocol), from march_pass.py, refine_pass.py,
                   upscale_pass.py, accumulate.py and post_pass.py
    readback.py    frames back to the CPU while the next ones render (Readback)
    stats.py       what the march pass counts (MarchStats)
    timing.py      GPU time per pass (PassTimer)

The pipelines come compiled from shaders.compute_pipeline (once per process for a scene's
constants); the textures and buffers are made once per size (resize).
"""

from __future__ import annotations

import functools
import numbers
import operator
import threading
from collections import deque
from collections.abc import Iterable

import numpy as np
import wgpu

from .. import signals
from ..errors import LatticeError
from ..scene import camera
from ..scene.model import Scene, load
from . import frames as frame_passes
from . import gpu, limits, uniforms
from .accumulate import check_frame, check_jitter
from .accumulate import jitter as jitter_at
from .frame_pass import FramePass
from .layouts import FRAME
from .plan import PIXELS, FramePlan, check_pixels, march_size
from .readback import RING, Readback, row_bytes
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
    "check_storage",
]

StepStats = MarchStats  # the name it had: what one frame's march counted
NOT_COUNTED = "this Renderer counts no statistics (stats=False): make one with stats=True to read them"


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


def check_fits(size, device=None, pixels: str = "display") -> tuple[int, int]:
    """(width, height) (check_size) where the adapter can render it: its largest 2D texture each
    way, and a readback buffer of the image (of `pixels`, plan.PIXELS) within its largest buffer;
    else a SizeError. `device` is the shared device by default; the window checks its size with
    this before it opens."""
    width, height = check_size(size)
    limits = (device or gpu.device()).limits
    limit = limits["max-texture-dimension-2d"]
    if not (1 <= width <= limit and 1 <= height <= limit):
        raise SizeError(f"size {width}x{height} is outside 1..{limit} for this adapter")
    buffer_bytes, most = row_bytes(width, PIXELS[pixels][0]) * height, limits["max-buffer-size"]
    if buffer_bytes > most:
        raise SizeError(
            f"size {width}x{height} needs a {buffer_bytes >> 20} MiB readback buffer, "
            f"more than this adapter's {most >> 20} MiB"
        )
    return width, height


def check_storage(scene, size, device=None, pixels: str = "display", accumulating: bool = False) -> None:
    """A SizeError where a buffer a Renderer of `scene` makes at `size` (frames.storage_bytes; with
    `accumulating`, those of an accumulating frame too) is larger than the adapter binds as
    storage; nothing where every one fits. `size` is one check_fits passed."""
    most = (device or gpu.device()).limits["max-storage-buffer-binding-size"]
    q = scene.quality
    own = march_size(size, q["render_scale"], q["min_height"])
    sizes = frame_passes.storage_bytes(scene, FramePlan.of(scene, size, pixels), size, own, accumulating)
    name = max(sizes, key=sizes.get)
    if sizes[name] > most:
        what = "an accumulation" if accumulating else "a frame"
        raise SizeError(
            f"size {size[0]}x{size[1]} needs a {_bytes(sizes[name])} {name} buffer for {what} of "
            f"{scene.name}, more than the {_bytes(most)} this adapter binds"
        )


def _bytes(n: int) -> str:
    """A buffer's size in MiB (KiB under one), rounded up."""
    return f"{-(-n >> 20)} MiB" if n >= 1 << 20 else f"{-(-n >> 10)} KiB"


def notebook_png(renderer: Renderer) -> bytes | None:
    """The renderer's latest frame (a first one at time 0 where none is) as a PNG, for a notebook
    cell; None where it cannot be read (image=False, or too old) or holds float pixels: a display
    hook must not raise."""
    if renderer.pixels != "display":
        return None
    if renderer.frame_count == 0:
        renderer.render(0.0)
    try:
        return png_bytes(renderer.read())
    except RuntimeError:
        return None


def png_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 4) uint8 image as the bytes of a PNG."""
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG")
    return buffer.getvalue()


def _items(value) -> tuple:
    """`value`'s items where it is a tuple or a list, else (value,)."""
    return tuple(value) if isinstance(value, (tuple, list)) else (value,)


def frame_arguments(accumulate, jitter, pose, after) -> tuple[int | None, tuple[float, float]]:
    """render()'s `accumulate` and `jitter` as it uses them (the jitter of accumulating frame k by
    default), each checked with `pose` and `after`: a ValueError naming what it cannot use."""
    accumulate = None if accumulate is None else check_frame(accumulate)
    if jitter is None:
        jitter = (0.0, 0.0) if accumulate is None else jitter_at(accumulate)
    if pose is not None and not isinstance(pose, camera.Pose):
        raise ValueError(f"pose must be None or a camera.Pose, got {pose!r}")
    if after is not None and not callable(after):
        raise ValueError(f"after must be None or a function of the encoder, got {after!r}")
    return accumulate, check_jitter(jitter)


def frame_number(frame, latest: int) -> int:
    """A frame's number as read() and the others take it: `latest` where None; a ValueError where
    it is not an integer."""
    if frame is None:
        return latest
    if isinstance(frame, bool) or not isinstance(frame, numbers.Integral):
        raise ValueError(f"frame must be None or a frame number render() returned, got {frame!r}")
    return int(frame)


def accumulates(renderer: Renderer) -> bool:
    """Whether `renderer` can accumulate at its size (render(accumulate=k)): the buffers of an
    accumulating frame fit what the adapter binds (check_storage)."""
    try:
        check_storage(renderer.scene, renderer.size, renderer.device, renderer.pixels, accumulating=True)
    except SizeError:
        return False
    return True


def frames_in_flight(renderer: Renderer, times, on_sample=lambda: None):
    """Renderer.frames: the picture at each of `times` as an image, read while the next ones are
    rendered, up to ring - 1 of them (the ring's other sets of buffers)."""
    if isinstance(times, (str, bytes)) or not isinstance(times, Iterable):
        raise ValueError(f"times must be an iterable of scene times, got {times!r}")
    pending = deque()
    for t in times:
        pending.append(renderer.picture(t, on_sample=on_sample))
        if len(pending) == renderer.readback.ring:
            yield renderer.read(pending.popleft())
    while pending:
        yield renderer.read(pending.popleft())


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
    >>> images = list(renderer.frames([0.0, 1 / 30, 2 / 30]))   # a clip, frames in flight

    In a notebook a Renderer shows itself as the PNG of its latest frame. Arguments:

    scene         a built-in scene's name ("lattice"; `wgpu-lattice scenes` lists them), a .toml
                  path or a Scene (Scene.from_dict, load_scene(...).with_quality("high"))
    size          (width, height) of the output image
    timestamps    time each pass on the GPU (where the adapter has timestamp queries): timings()
    extra_passes  more passes the caller encodes into the frame and wants timed (the window's blit)
    pixels        what read() returns: "display" (uint8 sRGB), "display-float" or "linear" (float32; plan.PIXELS)
    ring          frames read back in flight (readback.py): each readable until `ring` more are rendered
    stats         count the march statistics for stats() (False compiles the counting out)

    The methods: render (a frame at a time, optionally at a pose of the camera), read, stats,
    timings and pass_spans (of a rendered frame, by default the latest), ready (whether those
    would wait), frames (a sequence of times), resize, wait and describe (its passes and
    effects). The pipelines are compiled once per process for a scene's constants (and stats).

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
        pixels: str = "display",
        ring: int = RING,
        stats: bool = True,
    ):
        self._in_use, self._user = threading.RLock(), None  # one_thread_at_a_time
        if isinstance(extra_passes, str) or not all(isinstance(name, str) for name in _items(extra_passes)):
            raise ValueError(f"extra_passes must be a tuple of pass names, got {extra_passes!r}")
        self.pixels = check_pixels(pixels)
        self.scene = load(scene)
        self.device = gpu.device()
        self.plan = FramePlan.of(self.scene, pixels=pixels, stats=stats)  # at any size: resize() takes it at its size
        self.passes = list(self.plan.passes)
        self._may_run = tuple(self.passes)  # the passes the timer holds a span for
        self.timer = None
        if timestamps and gpu.has_feature("timestamp-query"):
            self.timer = PassTimer(self.device, self.passes + list(extra_passes))
        self.sampler = self.device.create_sampler(mag_filter="linear", min_filter="linear")  # upscale, bloom
        self.uniforms = self.device.create_buffer(
            label="frame", size=FRAME.itemsize, usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST
        )
        self.frame_count = self.submits = 0  # frames; queue submissions (one a frame, one a band but the last)
        self.dispatched: list[str] = []  # the passes the last frame dispatched
        self.readback = Readback(self.device, self.timer, ring)
        self.size = None
        self.resize(size)

    @one_thread_at_a_time
    def resize(self, size: tuple[int, int]) -> None:
        """(Re)create the size-dependent textures and buffers (a no-op at the current size; frames unread are
        lost); a SizeError or LoopLimitError (an edge grid's loops) refuses a size first, the old one kept."""
        width, height = check_size(size)
        if (width, height) == self.size:
            return
        check_fits((width, height), self.device, self.pixels)
        check_storage(self.scene, (width, height), self.device, self.pixels)
        limits.check_loops(self.scene, gpu.adapter().info, (width, height))  # loops it would cut short
        self.size = (width, height)
        self._accumulating_frames = None  # made by the first accumulating frame at this size
        q = self.scene.quality
        self.march_size = march_size(self.size, q["render_scale"], q["min_height"])
        # where every pixel is traced, no upscale pass and no scaled sampling
        self.plan = FramePlan.of(self.scene, self.size, self.pixels, self.plan.stats)
        self.output = frame_passes.output(self.device, self.plan, self.size)
        self.own_frames = frame_passes.build(
            self.device, self.scene, self.plan, self.march_size, self.uniforms, self.output, self.sampler
        )
        self.passes = self.own_frames.names
        self.tracing = self.own_frames.tracing
        self.march_target = self.own_frames.target
        self.march, self.post = self.own_frames.march, self.own_frames.get("post")
        pixels, summed = self.march_size[0] * self.march_size[1], self.march.total is not None  # totals_on_gpu
        counts = getattr(self.march.counts, "size", 0)  # none counted: no statistics read back
        self.readback.resize(self.size, counts, pixels, self.plan.output_format, summed)

    def timestamp_writes(self, name: str) -> dict | None:
        """The timestamp_writes of a pass, for passes encoded here and by the window."""
        return self.timer.writes(name) if self.timer is not None else None

    def _accumulating(self) -> frame_passes.Frames:
        """The accumulating frames' passes at this size, made the first time they are asked for."""
        if self._accumulating_frames is None:
            check_storage(self.scene, self.size, self.device, self.pixels, accumulating=True)
            self._accumulating_frames = frame_passes.accumulating(
                self.device, self.scene, self.plan, self.uniforms, self.output, self.sampler
            )
        return self._accumulating_frames

    def _encode_pass(self, encoder, p: FramePass, n: int):
        """One pass of frame `n`, its bands but the last each submitted on their own (a signal noted
        while one ran stops the frame there); returns the encoder the frame goes on in."""
        p.prepare(encoder)
        for band in range(p.bands):
            p.begin_band(self.device.queue, band)
            writes = None if self.timer is None else self.timer.band_writes(p.name, band, p.bands)
            cpass = encoder.begin_compute_pass(label=p.name, timestamp_writes=writes)
            p.encode(cpass, band)
            cpass.end()
            if band < p.bands - 1:
                self._submit(encoder)
                signals.check()
                encoder = self.device.create_command_encoder(label=f"frame {n}")
        return encoder

    def _submit(self, encoder) -> None:
        self.readback.before_submit()
        self.device.queue.submit([encoder.finish()])
        self.submits += 1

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
        statistics (`stats`), are read back for timings(), read() and stats() while the next
        frames render (readback.py). `passes` limits the frame to some of self.passes (the
        profiler times them one by one). `after(encoder)` may encode more work into the frame (the
        window's blit). `pose` (camera.Pose) is where the window's user has taken the camera; by
        default the scene's own path. A pass in bands (a heavy frame's march pass) is submitted a
        band at a time (frame_pass.py).

        `accumulate` k adds this frame to the running mean of the k accumulating frames before
        it (0 starts afresh) and makes the output from the mean (accumulate.py): every pixel is
        traced whatever the render scale, each frame's samples moved by `jitter` (default:
        accumulate.jitter(k)), and the march statistics are not kept (`stats` is ignored).
        `jitter` (dx, dy) alone moves a frame's samples by that much of a traced pixel.
        """
        n = self.frame_count
        accumulate, jitter = frame_arguments(accumulate, jitter, pose, after)
        view = camera.view_at(self.scene, time, pose)
        frames = self.own_frames if accumulate is None else self._accumulating()
        dispatched = frames.select(passes)
        self.dispatched = [p.name for p in dispatched]
        frame = uniforms.frame_uniforms(
            view, frames.march_size, frames.tracing, self.size, jitter=jitter, accumulated=accumulate or 0
        )
        self.device.queue.write_buffer(self.uniforms, 0, frame)
        encoder = self.device.create_command_encoder(label=f"frame {n}")
        for p in dispatched:
            encoder = self._encode_pass(encoder, p, n)
        if after is not None:
            after(encoder)
        if readback:
            counts = frames.counted_into(encoder) if stats else None
            self.readback.encode(encoder, n, self.output, counts, image, counts is not None)
        self._submit(encoder)
        if readback:
            self.readback.submitted(n)
        self.frame_count += 1
        return n

    @one_thread_at_a_time
    def wait(self) -> None:
        """Block until the GPU has finished all work submitted so far."""
        self.readback.wait()

    @one_thread_at_a_time
    def ready(self, frame: int | None = None) -> bool:
        """Whether read(), stats() and timings() of a rendered frame (default: the latest) would
        return without waiting for the GPU; asked without waiting."""
        return self.readback.ready(frame_number(frame, self.frame_count - 1))

    @one_thread_at_a_time
    def read(self, frame: int | None = None) -> np.ndarray:
        """The image of a rendered frame (default: the latest) as (H, W, 4) uint8, sRGB (or `pixels`)."""
        return self.readback.image(frame_number(frame, self.frame_count - 1))

    @one_thread_at_a_time
    def stats(self, frame: int | None = None) -> MarchStats:
        """What the march pass counted in a rendered frame: steps per ray, rays, NaN/Inf pixels,
        refined pixels and map() evaluations."""
        if not self.plan.stats:
            raise RuntimeError(NOT_COUNTED)
        return self.readback.march_stats(frame_number(frame, self.frame_count - 1))

    def timings(self, frame: int | None = None) -> dict[str, float] | None:
        """GPU milliseconds per pass of a rendered frame, or None without timestamp queries."""
        spans = self.pass_spans(frame)
        return None if spans is None else durations_ms(spans)

    @one_thread_at_a_time
    def pass_spans(self, frame: int | None = None) -> dict[str, tuple[int, int]] | None:
        """(begin, end) GPU nanoseconds per pass of a rendered frame (those this size runs, and any
        extra), or None without timestamps."""
        spans = self.readback.spans(frame_number(frame, self.frame_count - 1))
        if spans is None:
            return None
        return {name: span for name, span in spans.items() if name in self.passes or name not in self._may_run}

    def picture(self, time: float, pose=None, on_sample=lambda: None) -> int:
        """Render the scene's picture at `time` (from `pose`): one frame, or where the scene says
        `accumulate` N (render --accumulate), N jittered frames averaged (render(accumulate=k)),
        on_sample() called after each; returns the frame number of the last, whose image is read back."""
        count = self.scene.accumulate
        if count is None:
            return self.render(time, pose=pose)
        for k in range(count):
            n = self.render(time, pose=pose, accumulate=k, readback=k == count - 1)
            on_sample()
            signals.check()
        return n

    def frames(self, times, on_sample=lambda: None):
        """The picture at each time (picture(t, on_sample=...)) as images, the next in flight as one is read."""
        return frames_in_flight(self, times, on_sample)

    def _repr_png_(self) -> bytes | None:
        """The latest frame as a PNG, for a notebook cell (notebook_png)."""
        return notebook_png(self)

    def describe(self) -> dict:
        """Which passes are dispatched and which effects are compiled in."""
        return {
            "scene": self.scene.name,
            "size": list(self.size),
            "passes": list(self.passes),
            "march_effects": list(self.scene.march_effects),
            "post_effects": list(self.scene.post_effects),
        }
