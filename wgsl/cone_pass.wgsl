// needs: codes common march shade camera tiles pixel lanes
// cone_pass.wgsl: the cone pass, which goes before the march pass and finds where each block's
// rays may start, and the march pass's reading of it.

override CONE: bool;          // start a block's rays where a cone march over the block stopped

// Where a cone march over a block stopped: every ray of the block may start there.
struct ConeStop {
    t: f32,
    steps: u32,   // map() evaluations of the march
}

// The cone pass's answers, tile_blocks() a tile, the tiles in the order of the statistics records
// (y * columns + x), each tile's blocks in tile_pixel's order.
@group(0) @binding(4) var<storage, read_write> cones: array<ConeStop>;

// The cone pass, before the march pass: an invocation a block, so that every lane marches a cone
// of its own. A workgroup takes BLOCK tiles of a row (GROUP * GROUP blocks), from frame.band_origin
// on, like the march pass's workgroups: a dispatch of (ceil(columns / BLOCK), rows, 1) covers the
// blocks of a band of `rows` workgroup rows. Lanes that march: 8 of 8 on a CPU driver (a SIMD
// register holds one tile's blocks), 32 of 32 on a 32-wide warp, 64 of 64 on a 64-wide wave; the
// march pass then traces with none waiting on them. Marching the cones in the march pass, its
// first tile_blocks() invocations would march while the rest wait at a barrier: 8 of a 32-wide
// warp's lanes, 8 of a 64-wide wave's.
@compute @workgroup_size(GROUP, GROUP)
fn cone_main(@builtin(local_invocation_index) local: u32,
             @builtin(workgroup_id) group: vec3u,
             @builtin(num_workgroups) groups: vec3u) {
    if (!CONE || VIEW == VIEW_STEP_COST) {
        return;
    }
    origin = Origin(frame.z_cell, frame.z_phase);
    let grid = tile_grid();
    let tile = frame.band_origin + vec2u(group.x * BLOCK + local / tile_blocks(), group.y);
    if (any(tile >= grid)) {
        return;
    }
    let block = local % tile_blocks();
    let lo = vec2f((tile * GROUP + tile_pixel(block * BLOCK)) * stride());   // the block's first pixel
    let cone = cone_over(lo, lo + vec2f(4.0, 2.0) * f32(stride()));   // with FILL, its untraced ones too
    let march = cone_start(frame.eye, cone.xyz, cone.w);
    cones[(tile.y * grid.x + tile.x) * tile_blocks() + block] = ConeStop(march.t, march.steps);
    let invocation = ((frame.band_origin.y + group.y) * groups.x + group.x) * GROUP * GROUP + local;
    note_lane(LANES_CONE, invocation, evals_in(SLOT_TRACE, march.steps));
}

struct Start {
    t: f32,        // where the rays of this invocation's block may start
    evals: u32,    // map() evaluations of cone marches this invocation counts (0 for most)
}

// Where this invocation's block may start tracing: where the cone pass stopped over it; each ray
// skips the open space its block shares. The tile's first tile_blocks() invocations count a cone's
// evaluations each.
fn block_start(tile: vec2u, local: u32) -> Start {
    if (!CONE || VIEW == VIEW_STEP_COST) {
        return Start(0.0, 0u);   // the cost views show plain sphere tracing
    }
    let grid = tile_grid();
    let first = (tile.y * grid.x + tile.x) * tile_blocks();
    var evals = 0u;
    if (local < tile_blocks()) {
        evals = cones[first + local].steps;
    }
    return Start(cones[first + local / BLOCK].t, evals);
}

// Where the cone pass stopped over the block that holds cell (of the traced grid): with FILL, the
// start of the rays the refine pass traces between that block's cells.
fn cone_stop_at(cell: vec2u) -> f32 {
    if (!CONE || VIEW == VIEW_STEP_COST) {
        return 0.0;
    }
    let tile = cell / GROUP;
    let local = cell % GROUP;   // tile_pixel's inverse: 4 x 2 blocks, GROUP / 4 of them a row
    let block = (local.y / 2u) * (GROUP / 4u) + local.x / 4u;
    return cones[(tile.y * tile_grid().x + tile.x) * tile_blocks() + block].t;
}

// The cone over a rectangle of the image (in pixels from its top-left corner): the ray through
// its centre, and the chord from it to the ray through the farthest corner, half a pixel and a
// little more out (a pixel's samples reach half a pixel from its centre).
fn cone_over(lo: vec2f, hi: vec2f) -> vec4f {
    let axis = camera_ray(screen_uv_at(0.5 * (lo + hi)));
    var chord = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let corner = select(lo - 0.6, hi + 0.6, vec2u(k % 2u, k / 2u) == vec2u(1u));
        chord = max(chord, length(camera_ray(screen_uv_at(corner)) - axis));
    }
    return vec4f(axis, chord);
}
