// needs: codes common pixel reduce
// stats.wgsl: the march and refine passes' statistics, a record per workgroup, where COUNT_STATS
// (pixel.wgsl): without it, none is counted or written.

// Per workgroup: the sum and the max of the steps, how many pixels traced a ray, and how many
// came out NaN or infinite (which the 8-bit image would hide).
struct WorkgroupStats {
    steps_sum: u32,
    steps_max: u32,
    rays: u32,        // rays traced (the legend and the SDF slice trace none)
    non_finite: u32,  // pixels whose colour came out NaN or infinite
    refined: u32,     // pixels adaptive anti-aliasing took more samples for
    evals: Evals,     // map() evaluations, by what for (the cone marches' are tracing's)
}
@group(0) @binding(2) var<storage, read_write> stats: array<WorkgroupStats>;

var<workgroup> wg_sum: atomic<u32>;
var<workgroup> wg_max: atomic<u32>;
var<workgroup> wg_rays: atomic<u32>;
var<workgroup> wg_bad: atomic<u32>;
var<workgroup> wg_refined: atomic<u32>;
var<workgroup> wg_evals: array<atomic<u32>, EVAL_SLOTS>;

fn begin_stats(local: u32) {
    if (!COUNT_STATS) {
        return;
    }
    if (local == 0u) {
        // explicit: not every driver zeroes workgroup memory
        atomicStore(&wg_sum, 0u);
        atomicStore(&wg_max, 0u);
        atomicStore(&wg_rays, 0u);
        atomicStore(&wg_bad, 0u);
        atomicStore(&wg_refined, 0u);
        for (var i = 0u; i < EVAL_SLOTS; i++) {
            atomicStore(&wg_evals[i], 0u);
        }
    }
    workgroupBarrier();
}

// A pixel's counts, and the evaluations of the cone march its invocation ran for its block, added
// to its workgroup's: summed over the active lanes of its subgroup, whose first adds them
// (reduce_subgroup.wgsl); without subgroups, each invocation adds its own.
fn count_pixel(px: Pixel, cone_evals: u32) {
    if (!COUNT_STATS) {
        return;
    }
    let steps = sum_lanes(px.steps);
    let most = max_lanes(px.max_steps);
    let rays = sum_lanes(px.rays);
    let bad = sum_lanes(u32(non_finite(px.colour)));
    let refined = sum_lanes(u32(px.refined));
    var evals = px.evals;
    evals[SLOT_TRACE] += cone_evals;
    for (var i = 0u; i < EVAL_SLOTS; i++) {
        evals[i] = sum_lanes(evals[i]);
    }
    if (first_lane()) {
        atomicAdd(&wg_sum, steps);
        atomicMax(&wg_max, most);
        atomicAdd(&wg_rays, rays);
        atomicAdd(&wg_bad, bad);
        atomicAdd(&wg_refined, refined);
        for (var i = 0u; i < EVAL_SLOTS; i++) {
            atomicAdd(&wg_evals[i], evals[i]);
        }
    }
}

fn end_stats(local: u32, index: u32) {
    if (!COUNT_STATS) {
        return;
    }
    workgroupBarrier();
    if (local == 0u) {
        var evals = Evals();
        for (var i = 0u; i < EVAL_SLOTS; i++) {
            evals[i] = atomicLoad(&wg_evals[i]);
        }
        stats[index] = WorkgroupStats(atomicLoad(&wg_sum), atomicLoad(&wg_max), atomicLoad(&wg_rays),
                                      atomicLoad(&wg_bad), atomicLoad(&wg_refined), evals);
    }
}
