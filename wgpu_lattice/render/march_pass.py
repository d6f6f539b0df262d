"""The march pass (march_pass.wgsl) for one traced size: tracing and shading into the image it is
given, listing the pixels the refine pass (refine_pass.py) traces again.

    cone_main     with the cone knob, first: one invocation a block of 4x2 pixels, each a cone
                  march over its block's rays, whose stops it writes for the march pass
    main          one invocation a pixel, workgroups of GROUP x GROUP pixels; each workgroup
                  writes one WorkgroupStats record (layouts.py) and appends the pixels it found an
                  edge in to the RefineList, counting the refine pass's workgroups as it goes; with
                  the fill knob, a pixel of each 2x2 only, each also writing what it saw (pixel.wgsl Traced)
    fill_main     with fill, after the last band: the other pixels, each the mean of its traced
                  neighbours where they agree, else appended to the RefineList

A measurement may have a frame's march pass run some of these alone (`dispatching`), to see
where its time goes.

The pass owns its statistics buffer (readback.py copies it; the refine pass's workgroups write
their records after the march pass's), the cone stops, the refine list and the copy of its
dispatch (an indirect dispatch cannot come from a buffer the pass binds).

A heavy frame is marched in bands of whole workgroup rows, a submission each, so that no
submission carries more estimated map evaluations than the adapter's budget (limits.py): a GPU driver's watchdog
(Windows resets a device after 2 s) never sees one that long, and a signal is acted on between
them. Each band sets the Frame's band_origin to its first row; the bands together render the
pixels and statistics one dispatch would (the cone pass runs over the same band first).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..scene import effects, fields
from ..scene.model import Scene
from . import constants, gpu, lanes, limits, phases, shaders
from .frame_pass import FramePass
from .layouts import CONE_STOP, FRAME, REFINE_LIST_HEADER, REFINE_LIST_PIXEL, TRACED, TRACED_PLANE, WORKGROUP_STATS
from .plan import FramePlan
from .stats_total import StatsTotal

GROUP = 8  # tiles.wgsl's GROUP: workgroups of 8x8 pixels
TRACE_TYPICAL = 48  # trace steps of a typical ray, for the estimate (a ray stops by max_steps)
BAND_ORIGIN = FRAME.fields["band_origin"][1]  # its offset in the Frame uniforms
DISPATCHES = ("cone", "main", "fill")  # the pass's dispatches, in order (those its plan has)


def estimated_evals(scene: Scene) -> float:
    """Map evaluations a traced pixel is expected to need, erring high: for each sample, a
    trace, a normal (6 taps central, 4 tetrahedral, about 2 analytic) and what the effects that
    are on add (scene/effects.py: the thickness march's steps, say), in evaluations of the
    lattice's map() (the field's cost, scene/fields.py)."""
    q = scene.quality
    samples = q["samples"] if q["antialias"] == "full" else 1
    normal = {"central": 6, "tetrahedral": 4, "analytic": 2}[q["normals"]]
    evals = samples * (min(q["max_steps"], TRACE_TYPICAL) + normal + effects.evals(scene.march_effects, q))
    return evals * fields.of_scene(scene).cost  # in lattice map() evaluations


def bands(groups: tuple[int, int], evals_per_pixel: float, budget: float) -> list[tuple]:
    """The march pass's dispatches: ((first column, first row), (columns, rows)) of workgroups,
    whole rows each, as few as keep each under `budget` estimated evaluations (the adapter's:
    limits.submit_evals); one row at least."""
    columns, rows = groups
    per_row = columns * GROUP * GROUP * evals_per_pixel
    step = max(1, min(rows, int(budget // per_row)))
    return [((0, first), (columns, min(step, rows - first))) for first in range(0, rows, step)]


def refine_groups(device) -> int:
    """The most workgroups the refine pass's indirect dispatch may ask for: the adapter's most a
    dimension (65,535 where WebGPU's defaults hold; a dispatch past it is dropped, and a 4K frame
    may list 8.3 million pixels, 129,600 workgroups). A longer list is taken in turns
    (refine_pass.wgsl)."""
    return int(device.limits["max-compute-workgroups-per-dimension"])


def empty_refine_list() -> np.ndarray:
    """A refine list's header with no pixels: dispatching (0, 1, 1) workgroups, count 0."""
    header = np.zeros((), dtype=REFINE_LIST_HEADER)
    header["dispatch"] = (0, 1, 1)
    return header


def buffer_bytes(scene: Scene, plan: FramePlan, size: tuple[int, int]) -> dict[str, int]:
    """The bytes of each storage buffer a march pass of `plan` over an image of `size` makes
    (MarchPass._buffers): the statistics (a record for each workgroup of either pass; one, bound
    but never written, where the plan counts none), the cone stops (with the cone pass, one for
    each block of the tiles), what each traced pixel saw (with fill; its hit's plane with
    fill_seams too) and the refine list (its header, then a pixel for each pixel, where it
    refines)."""
    pixels, seams = size[0] * size[1], scene.quality["fill_seams"]
    traced = size if not plan.fill else tuple(-(-n // 2) for n in size)  # traced_grid()
    groups = shaders.covering(traced, GROUP)
    refine_groups = -(-pixels // shaders.wgsl_const("pixel", "REFINE_GROUP")) if plan.refines else 0
    blocks = groups[0] * groups[1] * GROUP * GROUP // shaders.wgsl_const("tiles", "BLOCK")
    phased = constants.march(scene)["PHASE_STEPS"] > 0
    rays = list_capacity(traced, phased)
    phase_records = phases.records(rays) if phased else 0
    records = groups[0] * groups[1] + phase_records + refine_groups if plan.stats else 1
    return {
        **phases.buffer_bytes(rays),
        "stats": WORKGROUP_STATS.itemsize * records,
        "cones": CONE_STOP.itemsize * (blocks if constants.march(scene)["CONE"] else 1),
        "traced": TRACED.itemsize * (traced[0] * traced[1] if plan.fill else 1),
        "planes": TRACED_PLANE.itemsize * (traced[0] * traced[1] if plan.fill and seams else 1),
        "refine list": REFINE_LIST_HEADER.itemsize + REFINE_LIST_PIXEL.itemsize * (pixels if plan.refines else 1),
    }


def list_capacity(traced: tuple[int, int], phased: bool) -> int:
    """The rays each list of the phases holds (phases.py): a traced pixel's each, as many as the
    adapter binds; one without phases."""
    binding = int(gpu.device().limits["max-storage-buffer-binding-size"])
    return phases.capacity(traced[0] * traced[1], binding) if phased else 1


class MarchPass(FramePass):
    """Tracing and shading `target` (the march pass's image: the output itself, the full-size HDR
    image, or the small one at a render scale) with the frame uniforms in `uniforms`.

    scene      the scene: its geometry, tracer, quality and effects become override constants
    plan       the frame plan: whether the pass refines, and what format it writes
    uniforms   the Frame uniform buffer (uniforms.py fills it each frame)
    target     the storage texture the pass writes, of the traced size
    budget     estimated map evaluations a submission may carry (limits.submit_evals)
    """

    name, chain = "march", "march"

    def __init__(self, device, scene: Scene, plan: FramePlan, uniforms, target, budget: float):
        self.device, self.scene, self.plan, self.refines, self.fill = device, scene, plan, plan.refines, plan.fill
        self.chain = shaders.of_scene("march", scene)  # its WGSL, with the scene's field
        if gpu.subgroups():  # its statistics and refine list summed a subgroup at a time
            self.chain = shaders.with_subgroups(self.chain)
        self.uniforms_buffer = uniforms
        values = {**constants.march(scene), **constants.display(scene), **constants.fill(plan), "GROUP": GROUP,
                  "REFINE_GROUPS": refine_groups(device), "COUNT_STATS": plan.stats}  # fmt: skip
        self.cone = values["CONE"]  # the cone pass runs first
        values["ENCODE_SRGB"] = plan.march_writes_output and not plan.linear
        self.constants, self.format = values, plan.march_format
        self.fill_pipeline = None
        self.refine_group = shaders.wgsl_const("pixel", "REFINE_GROUP")  # refined pixels a workgroup
        self.size = tuple(target.size[:2])
        self.traced = self.size if not self.fill else tuple(-(-n // 2) for n in self.size)  # traced_grid()
        self.groups = shaders.covering(self.traced, GROUP)
        self.lane_starts = lanes.starts(self.groups, GROUP * GROUP, self.traced, self.size[0] * self.size[1])
        self.constants.update(lanes.constants(self.lane_starts))  # counted only in a measurement
        self.pipeline = shaders.compute_pipeline(self.chain, self.constants, self.format)
        if self.fill:
            self.fill_pipeline = shaders.compute_pipeline(self.chain, self.constants, self.format, entry="fill_main")
        self.band_list = bands(self.groups, estimated_evals(scene), budget)
        self.bands = len(self.band_list)
        self._buffers(plan)
        # What a frame's readback copies: the records' totals where the adapter sums them, else the
        # records; nothing where the plan counts none
        summed = plan.stats and limits.totals_on_gpu(gpu.adapter().info)
        self.total = StatsTotal(device, self.stats) if summed else None
        self.counts = None if not plan.stats else self.stats if self.total is None else self.total.buffer
        self.resources = {
            "frame": {"buffer": uniforms},
            "output": target.create_view(),
            "stats": {"buffer": self.stats},
            "refine": {"buffer": self.refine_list},
            "cones": {"buffer": self.cones},
            "traced": {"buffer": self.traced_buffer},
            "planes": {"buffer": self.planes},
            "lanes": {"buffer": self.lanes},
            "run_counts": {"buffer": self.phase_lists.counts},
        }
        if self.phases is not None:
            self.phases.bind(self.used("phase_main"), self.used("thick_main"))
        self.bind_group = shaders.bind_group(self.pipeline, self.chain, self.used("main"))
        self.main_group1 = self.phase_lists.pass_group(self.pipeline, self.chain, 0)  # its lists for the phases
        if self.fill:
            self.fill_bind_group = shaders.bind_group(self.fill_pipeline, self.chain, self.used("fill_main"))
        self.dispatches = self.present()  # what a frame of it dispatches (dispatching)
        self.cone_pipeline = None
        if self.cone:
            self.cone_pipeline = shaders.compute_pipeline(self.chain, self.constants, self.format, entry="cone_main")
            cone_resources = {
                "frame": {"buffer": uniforms},
                "cones": {"buffer": self.cones},
                "lanes": {"buffer": self.lanes},
            }
            self.cone_bind_group = shaders.bind_group(self.cone_pipeline, self.chain, cone_resources)
            self.cone_tiles = shaders.wgsl_const("tiles", "BLOCK")  # a cone workgroup's tiles of a row

    def present(self) -> tuple[str, ...]:
        """The dispatches this pass has: the cone pass's with the cone knob, the march pass's, and
        with fill the fill pass's."""
        return tuple(name for name in DISPATCHES if name == "main" or {"cone": self.cone, "fill": self.fill}[name])

    def dispatching(self, names=None) -> None:
        """Have the frames from now on dispatch only the dispatches `names` (DISPATCHES) of this
        pass, in their order, or with None all it has: a measurement's, which leaves the picture
        unfinished. A ValueError names one it does not have."""
        present = self.present()
        unknown = [name for name in names or () if name not in present]
        if unknown:
            raise ValueError(f"unknown dispatch {unknown[0]!r}: this march pass has {', '.join(present)}")
        self.dispatches = present if names is None else tuple(name for name in present if name in names)

    def used(self, entry: str) -> dict:
        """The resources an entry point binds (wgpu's automatic layout holds only those it uses)."""
        unused = {
            "main": (),
            "phase_main": ("cones",),
            "thick_main": ("cones", "output", "stats", "refine", "traced", "planes"),
            "refine_main": (),
            "fill_main": ("stats", "cones", "lanes", "run_counts"),
        }[entry]
        return {name: r for name, r in self.resources.items() if name not in unused}

    def cost(self) -> float:
        return self.traced[0] * self.traced[1] * estimated_evals(self.scene)

    def loops(self) -> int:
        return limits.loop_iterations(self.scene, self.plan)["march"]

    def _buffers(self, plan: FramePlan) -> None:
        """The storage buffers of buffer_bytes (the dispatch the refine pass reads is its own:
        refine_pass.py)."""
        sizes = buffer_bytes(self.scene, plan, self.size)
        storage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST
        self.stats = self.device.create_buffer(label="stats", size=sizes["stats"], usage=storage)
        self.cones = self.device.create_buffer(label="cones", size=sizes["cones"], usage=wgpu.BufferUsage.STORAGE)
        self.traced_buffer = self.device.create_buffer(
            label="traced", size=sizes["traced"], usage=wgpu.BufferUsage.STORAGE
        )
        self.planes = self.device.create_buffer(label="planes", size=sizes["planes"], usage=wgpu.BufferUsage.STORAGE)
        self.refine_list = self.device.create_buffer(label="refine list", size=sizes["refine list"], usage=storage)
        self.lanes = lanes.buffer(self.device, self.lane_starts)
        self.phases = None  # with the phases knob: the phases after this pass's and the refine pass's (phases.py)
        phased = self.constants["PHASE_STEPS"] > 0
        rays = list_capacity(self.traced, phased)
        if phased:
            first_record = self.groups[0] * self.groups[1]  # after the march pass's
            self.phases = phases.Phases(self.device, self, rays, first_record)
        self.phase_lists = self.phases or phases.Lists(self.device, rays)

    def prepare(self, encoder) -> None:
        """Before a frame's march pass, with refinement: an empty list and, where it counts them, no
        counts from before (the refine pass adds to the records it writes)."""
        if (self.refines or self.phases is not None) and self.counts is not None:  # fewer may run than last frame
            encoder.clear_buffer(self.stats)
        if self.refines:
            self.device.queue.write_buffer(self.refine_list, 0, empty_refine_list())
        if self.phases is not None:
            self.phases.prepare(self.device.queue, self.lanes if self.constants["LANES"] else None)

    def begin_band(self, queue, band: int) -> None:
        """The Frame's band_origin of band `band`, where the pass is split into bands."""
        if self.bands > 1:
            queue.write_buffer(self.uniforms_buffer, BAND_ORIGIN, self.band_origin(band))

    def encode(self, cpass, band: int = 0) -> None:
        """The dispatches of one band (the only one for most frames): the cone pass over its
        blocks, then the march pass, and after the last band, with fill, the fill pass over the
        whole image; the Frame's band_origin must be that band's origin (begin_band)."""
        columns, rows = self.band_list[band][1]
        if "cone" in self.dispatches:
            cpass.set_pipeline(self.cone_pipeline)
            cpass.set_bind_group(0, self.cone_bind_group)
            cpass.dispatch_workgroups(-(-columns // self.cone_tiles), rows, 1)
        if "main" in self.dispatches:
            cpass.set_pipeline(self.pipeline)
            cpass.set_bind_group(0, self.bind_group)
            cpass.set_bind_group(1, self.main_group1)
            cpass.dispatch_workgroups(*self.band_list[band][1], 1)
            if band == self.bands - 1:
                self.phase_lists.encode(cpass, 0)
        if "fill" in self.dispatches and band == self.bands - 1:
            cpass.set_pipeline(self.fill_pipeline)
            cpass.set_bind_group(0, self.fill_bind_group)
            cpass.dispatch_workgroups(*self.groups, 1)  # an invocation a traced pixel

    def band_origin(self, band: int) -> np.ndarray:
        """The Frame's band_origin of one band, for queue.write_buffer at BAND_ORIGIN."""
        return np.array(self.band_list[band][0], dtype=np.uint32)
