"""What an adapter is known not to honour beyond the limits wgpu reports, and the scenes that would
ask it to: one place for the adapters' known limits.

Loop iterations per invocation. Mesa's llvmpipe (lavapipe's Vulkan, and OpenGL on the CPU) ends a
shader invocation's loops after LP_MAX_TGSI_LOOP_ITERATIONS, 65,535, iterations in all: one counter
per invocation, shared by every loop it runs (gallivm's loop limiter; a loop of a SIMD group of
invocations counts as long as its slowest lane runs), after which each loop stops at its first
iteration. A ray cut short that way is a miss, with no error: the picture comes out wrong. No such
limit is known on other adapters (loop_limit answers None there).

loop_iterations counts a scene's worst case per invocation from the settings its march pass
compiles in, loop by loop as render_path.wgsl, march.wgsl, shade.wgsl and legend.wgsl run them;
the Renderer refuses a scene whose count passes the adapter's limit (check_loops), so every mode
refuses it up front.
"""

from __future__ import annotations

from ..errors import LatticeError
from ..plural import counted
from ..scene import effects
from ..scene.model import Scene
from .layouts import EVAL_SLOTS
from .plan import FramePlan

LLVMPIPE_LOOP_ITERATIONS = 65_535  # gallivm's LP_MAX_TGSI_LOOP_ITERATIONS

# Loops of fixed length, counted as they run (the compiler may unroll some; counting them errs high).
STATS_LOOP = len(EVAL_SLOTS)  # a loop over the evaluation counters (stats.wgsl, add_sample)
CONE_CORNERS = 4  # cone_over: the cone's four corners
# The step-cost views' legend (legend.wgsl): three labels of up to six digits (COST_SCALE is at
# most 100000), each digit_count twice and the digit loop once, five iterations at most each.
LEGEND = 3 + 3 * 3 * 5


# Estimated map evaluations in one submission (march_pass.bands), by how fast the adapter is: a
# GPU's budget keeps a band well under a watchdog's 2 s on an integrated GPU (march_pass.py); on
# the CPU (lavapipe, about 0.17 G evaluations a second on 2 cores, a third of the estimate) a
# submission blocks the thread that submits until the one before it is done, so its bands are
# small enough that a signal is acted on within a second: about 0.1 s each.
SUBMIT_EVALS = 7.5e8
SOFTWARE_SUBMIT_EVALS = 5e7


def software(info: dict) -> bool:
    """Whether the adapter of `info` runs on the CPU (lavapipe, llvmpipe)."""
    return info.get("adapter_type") == "CPU"


def submit_evals(info: dict) -> float:
    """The estimated map evaluations one submission may carry on the adapter of `info`."""
    return SOFTWARE_SUBMIT_EVALS if software(info) else SUBMIT_EVALS


def wide_simd(info: dict) -> bool:
    """Whether the adapter of `info` runs SIMD groups of 32 or 64 lanes (a GPU), where tracing in
    phases and shading apart keep them busy (render/phases.py); not the CPU's 8 lanes (lavapipe),
    where the extra dispatches cost more than the lanes gain (BENCHMARKS.md, tracing in phases)."""
    return not software(info)


def loose_fast_math(info: dict) -> bool:
    """Whether the adapter of `info` computes sin and cos accurately only within [-pi, pi] (Metal's
    fast math), so that the lattice's twist phase (up to about 12 rad) is wrapped first."""
    return info.get("backend_type") == "Metal"


def totals_on_gpu(info: dict) -> bool:
    """Whether the adapter of `info` sums the march statistics' records before they are read back
    (stats_total.py): a GPU does, so that a 4K frame sends 80 bytes over the bus, not 5.8 MB of
    records; the CPU (lavapipe) does not: there the copy is a memcpy, and numpy sums the records
    in a fraction of the summing pass's time (benchmarks/stats_readback.py)."""
    return info.get("adapter_type") != "CPU"


def bloom_tail(info: dict) -> bool:
    """Whether the adapter of `info` takes the bloom pyramid's coarsest levels down and back up
    in one dispatch (bloom.tail_start): a GPU does, where a dispatch a level leaves most of its SMs
    idle and waits for each; the CPU (lavapipe) does not: there one workgroup is one thread, and the
    tail's taps, bilinear by hand, cost 5 to 8 times the levels' own dispatches
    (benchmarks/bloom_tail.py)."""
    return info.get("adapter_type") != "CPU"


class LoopLimitError(LatticeError, ValueError):
    """A scene whose shader loops would run past what this adapter runs in one invocation."""


def loop_limit(info: dict) -> int | None:
    """The loop iterations one shader invocation may run in all on the adapter of `info` (wgpu's
    adapter info): llvmpipe's LLVMPIPE_LOOP_ITERATIONS; None where no such limit is known."""
    names = " ".join(str(info.get(key, "")) for key in ("device", "description")).lower()
    return LLVMPIPE_LOOP_ITERATIONS if "llvmpipe" in names else None


def _loops(scene: Scene, plan: FramePlan | None = None) -> dict:
    """What the loops depend on, as the march pass's constants set it (constants.march, and the
    frame plan's: at any size where it is None)."""
    q, mode = scene.quality, scene.view["mode"]
    plan = plan or FramePlan.of(scene)
    antialias = q["antialias"] if q["samples"] > 1 else "off"
    return {
        "steps": q["max_steps"],  # sphere_trace, fixed_march, cone_start
        "effects": effects.loops(scene.march_effects, q),  # a sample's effects' loops (effects.py)
        "samples": q["samples"] if antialias != "off" else 1,
        "fill": plan.fill,
        "edge": plan.edges**2,  # with fill: the refine pass's grid at an edge (render_grid; 1: none)
        "antialias": antialias,
        "traced": mode != "sdf-slice",
        "cone": q["cone"] and mode != "step-cost",  # the cost views show plain sphere tracing
        "legend": mode == "step-cost",
    }


def loop_iterations(scene: Scene, plan: FramePlan | None = None) -> dict[str, int]:
    """The most loop iterations one invocation of each of the scene's passes that loop can run in
    the frames of `plan` (None: at any size): {"march": n} and, with adaptive anti-aliasing or
    fill, {"refine": n}."""
    c = _loops(scene, plan)
    # render_sample: one ray and its effects; add_sample: its counts into its pixel's
    sample = (c["steps"] + c["effects"] if c["traced"] else 0) + STATS_LOOP
    grid = c["samples"] * (1 + sample)  # render_grid: its loop, and a sample each turn
    # begin_stats and count_pixel's two (the lanes' sums, the atomics); with adaptive anti-aliasing
    # the refine pass's sum into one slot (evals_in, total_evals) too
    march = 3 * STATS_LOOP + (CONE_CORNERS + c["steps"] if c["cone"] else 0) + (LEGEND if c["legend"] else 0)
    march += grid if c["antialias"] == "full" else sample
    counts = {"march": march}
    if c["antialias"] == "adaptive":
        counts["refine"] = 4 * STATS_LOOP + grid
    elif c["fill"]:  # a ray for each pixel fill could not fill, or a grid of them at an edge
        counts["refine"] = 3 * STATS_LOOP + (c["edge"] * (1 + sample) if c["edge"] > 1 else sample)
    return counts


def check_loops(scene: Scene, info: dict, size: tuple[int, int] | None = None) -> None:
    """A LoopLimitError where a pass of `scene` at `size` (None: at any) could run more loop
    iterations in one invocation than the adapter of `info` runs (loop_limit); nothing where it
    cannot, or no limit is known."""
    limit = loop_limit(info)
    if limit is None:
        return
    plan = FramePlan.of(scene, size)
    counts = loop_iterations(scene, plan)
    worst = max(counts, key=counts.get)
    if counts[worst] <= limit:
        return
    c = _loops(scene, plan)
    edges = worst == "refine" and c["edge"] > 1 and c["antialias"] == "off"  # fill's grid at an edge
    what = f"{counted(c['edge'] if edges else c['samples'], 'sample')} of up to {c['steps']} steps"
    if c["effects"]:
        what += f" and {c['effects']} steps of its effects"
    if worst == "march" and c["cone"]:
        what += f", after a cone march of up to {c['steps']}"
    knob = "edge_samples (or edge_below: the grid runs below that many rows)" if edges else "samples"
    raise LoopLimitError(
        f"{scene.name}: its {worst} pass may run {counts[worst]:,} loop iterations in one shader invocation "
        f"({what}), more than the {limit:,} llvmpipe runs before it cuts an invocation short (its rays "
        f"would come out wrong): lower quality.{knob}, max_steps or the effects' steps (thick_steps)"
    )
