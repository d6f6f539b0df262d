// needs: common pixel
// stats.wgsl: the march and refine passes' statistics, a record per workgroup.

// Per workgroup: the sum and the max of the steps, how many pixels traced a ray, and how many
// came out NaN or infinite (which the 8-bit image would hide).
struct WorkgroupStats {
    steps_sum: u32,
    steps_max: u32,
    rays: u32,        // rays traced (the legend and the SDF slice trace none)
    non_finite: u32,  // pixels whose colour came out NaN or infinite
    refined: u32,     // pixels adaptive anti-aliasing took more samples for
    trace_evals: u32, // map() evaluations: tracing (and the cone marches),
    normal_evals: u32,        // the normals,
    thickness_evals: u32,     // the thickness march,
    antialias_evals: u32,     // and anti-aliasing (its edge test and the refine pass's samples)
}
@group(0) @binding(2) var<storage, read_write> stats: array<WorkgroupStats>;

var<workgroup> wg_sum: atomic<u32>;
var<workgroup> wg_max: atomic<u32>;
var<workgroup> wg_rays: atomic<u32>;
var<workgroup> wg_bad: atomic<u32>;
var<workgroup> wg_refined: atomic<u32>;
var<workgroup> wg_evals: array<atomic<u32>, 4>;

fn begin_stats(local: u32) {
    if (local == 0u) {
        // explicit: not every driver zeroes workgroup memory
        atomicStore(&wg_sum, 0u);
        atomicStore(&wg_max, 0u);
        atomicStore(&wg_rays, 0u);
        atomicStore(&wg_bad, 0u);
        atomicStore(&wg_refined, 0u);
        for (var i = 0u; i < 4u; i++) {
            atomicStore(&wg_evals[i], 0u);
        }
    }
    workgroupBarrier();
}

// A pixel's counts, and the evaluations of the cone march its invocation ran for its block.
fn count_pixel(px: Pixel, cone_evals: u32) {
    atomicAdd(&wg_sum, px.steps);
    atomicMax(&wg_max, px.max_steps);
    atomicAdd(&wg_rays, px.rays);
    atomicAdd(&wg_bad, u32(non_finite(px.colour)));
    atomicAdd(&wg_refined, u32(px.refined));
    let evals = px.evals + vec4u(cone_evals, 0u, 0u, 0u);
    for (var i = 0u; i < 4u; i++) {
        atomicAdd(&wg_evals[i], evals[i]);
    }
}

fn end_stats(local: u32, index: u32) {
    workgroupBarrier();
    if (local == 0u) {
        stats[index] = WorkgroupStats(atomicLoad(&wg_sum), atomicLoad(&wg_max), atomicLoad(&wg_rays),
                                      atomicLoad(&wg_bad), atomicLoad(&wg_refined),
                                      atomicLoad(&wg_evals[0]), atomicLoad(&wg_evals[1]),
                                      atomicLoad(&wg_evals[2]), atomicLoad(&wg_evals[3]));
    }
}
