// needs: codes common sdf march shade legend
// march_pass.wgsl: the march/shade pass, and the refine pass of adaptive anti-aliasing.
// One invocation a pixel: a ray from the eye through it (or a grid of
// SAMPLES_SIDE x SAMPLES_SIDE rays), traced, shaded and written to one storage texture (HDR, or
// the final 8-bit image when no post pass runs: the loader substitutes OUTPUT_FORMAT). After the
// render path: the camera, anti-aliasing, the statistics, and the cone pass, which goes first and
// finds where each block's rays may start.

override GROUP: u32;          // workgroups of GROUP x GROUP pixels (march_pass.py GROUP)
override ENCODE_SRGB: bool;   // this pass writes the final image
override SAMPLES_SIDE: u32;   // anti-aliasing: a SAMPLES_SIDE x SAMPLES_SIDE grid per pixel
override ANTIALIAS: u32;      // ANTIALIAS_OFF, ANTIALIAS_ADAPTIVE or ANTIALIAS_FULL
override CONE: bool;          // start a block's rays where a cone march over the block stopped
override FILL: bool;          // trace one pixel of each 2 x 2 first, and fill in the rest (fill_main)
override FILL_CONTRAST: f32;  // fill: trace a pixel it cannot fill in where its neighbours differ more
override FILL_SEAMS: bool;    // fill: and where a probe of the field finds a seam between them

@group(0) @binding(1) var output: texture_storage_2d<OUTPUT_FORMAT, write>;

// ---- The render path -------------------------------------------------------------------------

// The march pass: a workgroup a tile of GROUP x GROUP pixels, an invocation a pixel. A dispatch
// covers the whole image, or a band of it (the Renderer may split a heavy frame into several
// submissions): its workgroups are the tiles from frame.band_origin on, so that the bands
// together render the pixels, cone marches included, and write the statistics records that one
// dispatch over the image would. A band's dispatch is (columns, rows, 1) workgroups.
@compute @workgroup_size(GROUP, GROUP)
fn main(@builtin(local_invocation_index) local: u32,
        @builtin(workgroup_id) group: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    let tile = group.xy + frame.band_origin;   // in the whole image's grid of workgroups
    begin_stats(local);
    let start = block_start(tile, local);
    let cell = tile * GROUP + tile_pixel(local);   // of the traced grid: a pixel, or one of 2 x 2
    if (all(cell < traced_grid())) {
        let pixel = cell * stride();
        let px = render_pixel(pixel, start.t, true);
        store(pixel, px.colour);
        count_pixel(px, start.evals);
        if (px.refined) {
            enlist(pixel);
        }
        if (FILL) {
            traced[cell.y * traced_grid().x + cell.x] = px.trace;
        }
    }
    let grid = tile_grid();
    if (all(tile < grid)) {   // a dispatch past the image writes no record (the refine pass's follow)
        end_stats(local, tile.y * grid.x + tile.x);
    }
}

// The image's grid of workgroups: columns and rows of GROUP x GROUP tiles covering the pixels
// the march pass traces (march_pass.py MarchPass.groups for one dispatch). Record y * columns + x
// of the statistics is tile (x, y)'s.
fn tile_grid() -> vec2u {
    return (traced_grid() + GROUP - 1u) / GROUP;
}

// The pixels the march pass traces: every one, or with FILL the even columns of the even rows
// (pixel 2 c for cell c), the rest left to the fill pass.
fn traced_grid() -> vec2u {
    return (vec2u(frame.march_size) + stride() - 1u) / stride();
}

fn stride() -> u32 {
    return select(1u, 2u, FILL);
}

// A pixel: the mean of the rotated grid with ANTIALIAS_FULL, else the sample at its centre; with
// ANTIALIAS_ADAPTIVE, a centre sample that finds an edge crossing the pixel lists it for refining
// (where find_edges: the march pass's pixels). What the centre sample saw is kept for the fill pass.
fn render_pixel(pixel: vec2u, t0: f32, find_edges: bool) -> Pixel {
    var px = Pixel(vec3f(0.0), 0u, 0u, 0u, false, vec4u(0u), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
    if (VIEW == VIEW_STEP_COST) {
        let key = legend(pixel);
        if (key.covers) {
            px.colour = key.colour;
            return px;
        }
    }
    if (ANTIALIAS == ANTIALIAS_FULL) {
        return render_grid(pixel, t0);
    }
    let centre = render_sample(screen_uv(pixel, vec2f(0.0)), t0, find_edges);
    add_sample(&px, centre);
    px.refined = ANTIALIAS == ANTIALIAS_ADAPTIVE && centre.edge;
    let near = select(centre.passed, min(centre.t, centre.passed), centre.t > 0.0);
    px.trace = Traced(centre.colour, near, centre.n, centre.t * dot(centre.ray, centre.n));
    return px;
}

// One ray through the screen point uv, traced from t0: its colour, what it cost, and where
// find_edges, whether an edge crosses its pixel.
fn render_sample(uv: vec2f, t0: f32, find_edges: bool) -> Sample {
    if (VIEW == VIEW_SDF_SLICE) {
        let none = vec3f(0.0);
        return Sample(slice_view(uv), 0u, false, false, vec4u(0u), -1.0, 1e30, none, none);   // no ray
    }
    let rd = camera_ray(uv);
    let tr = trace(frame.eye, rd, t0);
    let evals = vec4u(tr.steps, 0u, 0u, 0u);
    var out = Sample(BACKGROUND, tr.steps, true, grazed(tr), evals, tr.t, tr.passed, vec3f(0.0), rd);
    if (VIEW == VIEW_STEP_COST) {
        out.colour = cost_colour(tr.steps);
        out.edge = false;
        return out;
    }
    if (tr.t < 0.0) {
        return out;
    }
    let p = frame.eye + rd * tr.t;
    let s = surface(p, tr.t, rd, tr.d);
    out.evals.y = s.evals;
    out.n = s.n;
    if (find_edges && ANTIALIAS == ANTIALIAS_ADAPTIVE) {
        test_crease(&out, p, s.n, tr.t, tr.d);
    }
    if (VIEW == VIEW_NORMALS) {
        out.colour = 0.5 + 0.5 * s.n;
        return out;
    }
    let inside = thickness(p, rd, tr.d);
    out.colour = shade(p, rd, tr.t, s, inside.length);
    out.evals.z = inside.evals;
    return out;
}

struct Sample {
    colour: vec3f,
    steps: u32,
    traced: bool,     // false where no ray was traced (the SDF slice)
    edge: bool,       // an edge crosses the pixel: a surface grazed, or a crease at the hit
    evals: vec4u,     // map() evaluations: trace (one a step), normal, thickness, antialias
    t: f32,           // the hit's distance along the ray, -1 for a miss
    passed: f32,      // where it first passed a surface within PASS_NEAR footprints (1e30: nowhere)
    n: vec3f,         // the normal at the hit ((0, 0, 0) for a miss)
    ray: vec3f,       // the ray's direction
}

struct Pixel {
    colour: vec3f,
    steps: u32,       // over all its rays
    max_steps: u32,   // of its longest ray
    rays: u32,        // rays traced: none under the legend or in the SDF slice
    refined: bool,    // listed for the refine pass (adaptive anti-aliasing)
    evals: vec4u,     // over all its rays
    trace: Traced,    // its centre sample, for the fill pass
}

fn store(pixel: vec2u, colour: vec3f) {
    var c = colour;
    if (ENCODE_SRGB) {
        c = display(c);
    } else {
        c = half_safe(c);   // a GGX peak can pass rgba16float's largest value
    }
    textureStore(output, pixel, vec4f(c, 1.0));
}

// ---- The camera ------------------------------------------------------------------------------

// A point of a pixel (offset from its centre, in pixels) to screen coordinates: y up, the
// height spanning -0.5..0.5.
fn screen_uv(pixel: vec2u, offset: vec2f) -> vec2f {
    return screen_uv_at(vec2f(pixel) + 0.5 + offset);
}

// A point of the image, in pixels from its top-left corner, to screen coordinates, moved by the
// frame's sub-pixel jitter (zero unless accumulating). At a render scale the traced size is rounded
// each way, so its aspect is not quite the output's: x is stretched by the difference, and the
// image spans the output's field of view exactly.
fn screen_uv_at(point: vec2f) -> vec2f {
    let xy = point + frame.jitter;
    let x = (xy.x - 0.5 * frame.march_size.x) * frame.x_stretch;
    return vec2f(x, 0.5 * frame.march_size.y - xy.y) / frame.march_size.y;
}

fn camera_ray(uv: vec2f) -> vec3f {
    let s = 2.0 * frame.tan_half_fov * uv;
    return normalize(frame.forward + s.x * frame.right + s.y * frame.up);
}

// ---- Anti-aliasing ---------------------------------------------------------------------------

const EDGE_GRAZE = 1.0;   // adaptive: footprints a passed surface may come within
const EDGE_LIFT = 0.2;    // adaptive: how far off the face the tangent taps may be
const EDGE_TAPS = 4u;     // map() evaluations of face_ends

// Whether the ray passed within EDGE_GRAZE pixel footprints of a surface (graze is in sample
// footprints).
fn grazed(tr: Trace) -> bool {
    return tr.graze < EDGE_GRAZE * f32(SAMPLES_SIDE);
}

// Adaptive anti-aliasing's test at a hit p, t along the ray, with normal n and the field d there:
// whether a crease crosses the pixel.
fn test_crease(out: ptr<function, Sample>, p: vec3f, n: vec3f, t: f32, d: f32) {
    let crease = face_ends(p, n, t, d);
    (*out).edge = (*out).edge || crease;
    (*out).evals.w = EDGE_TAPS;
}

// Whether the face p lies on, t along the ray, ends within the pixel: on a flat face the field
// stays what it is at p (d: the hit lies within the hit epsilon of the face, not on it) along
// the plane through p parallel to the face, so four taps r (half the pixel's width) away in it
// move more than EDGE_LIFT r only where an edge, a crease or the face's end lies within the pixel.
fn face_ends(p: vec3f, n: vec3f, t: f32, d: f32) -> bool {
    let r = 0.5 * frame.footprint * f32(SAMPLES_SIDE) * t;
    let u = normalize(cross(n, select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(n.x) > 0.7)));
    let v = cross(n, u);
    let lift = max(max(abs(map(p + r * u) - d), abs(map(p - r * u) - d)),
                   max(abs(map(p + r * v) - d), abs(map(p - r * v) - d)));
    return lift > EDGE_LIFT * r;
}

// Sample k of an n x n grid over the pixel, turned by atan(1/2) (26.6 degrees) so that no two
// samples share a row or a column (the rotated grid; for n = 2, offsets of 1/8 and 3/8).
fn grid_offset(k: u32, n: u32) -> vec2f {
    let g = (vec2f(f32(k % n), f32(k / n)) + 0.5) / f32(n) - 0.5;
    let c = 0.894427191;   // cos(atan(1/2)) = 2 / sqrt(5)
    let s = 0.447213595;   // sin(atan(1/2)) = 1 / sqrt(5)
    return vec2f(c * g.x - s * g.y, s * g.x + c * g.y);
}

// The mean of the SAMPLES_SIDE x SAMPLES_SIDE samples on the rotated grid over a pixel.
fn render_grid(pixel: vec2u, t0: f32) -> Pixel {
    var px = Pixel(vec3f(0.0), 0u, 0u, 0u, false, vec4u(0u), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
    let n = SAMPLES_SIDE;
    for (var k = 0u; k < n * n; k++) {
        add_sample(&px, render_sample(screen_uv(pixel, grid_offset(k, n)), t0, true));
    }
    px.colour /= f32(n * n);
    return px;
}

fn add_sample(px: ptr<function, Pixel>, s: Sample) {
    (*px).colour += s.colour;
    (*px).steps += s.steps;
    (*px).max_steps = max((*px).max_steps, s.steps);
    (*px).rays += u32(s.traced);
    (*px).evals += s.evals;
}

// The pixels the refine pass takes, and its indirect dispatch: one workgroup per REFINE_GROUP.
// The Renderer resets dispatch to (0, 1, 1) and count to 0 before each frame. The march pass
// lists them rather than refining them itself, which would hold each SIMD group of pixels up
// for its slowest.
struct RefineList {
    dispatch: array<atomic<u32>, 3>,
    count: atomic<u32>,
    pixels: array<u32>,              // y * width + x
}
@group(0) @binding(3) var<storage, read_write> refine: RefineList;
const REFINE_GROUP = 64u;

fn enlist(pixel: vec2u) {
    let i = atomicAdd(&refine.count, 1u);
    if (i % REFINE_GROUP == 0u) {
        atomicAdd(&refine.dispatch[0], 1u);
    }
    refine.pixels[i] = pixel.y * u32(frame.march_size.x) + pixel.x;
}

// The refine pass: the listed pixels, each the mean of the rotated grid, its evaluations all
// anti-aliasing's. Its workgroups' counts fill the stats from the end backwards, after the march
// pass's (the Renderer clears them each frame, since fewer workgroups may run than last time).
@compute @workgroup_size(REFINE_GROUP)
fn refine_main(@builtin(global_invocation_id) gid: vec3u,
               @builtin(local_invocation_index) local: u32,
               @builtin(workgroup_id) group: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    begin_stats(local);
    if (gid.x < atomicLoad(&refine.count)) {
        let i = refine.pixels[gid.x];
        let width = u32(frame.march_size.x);
        let pixel = vec2u(i % width, i / width);
        var px: Pixel;
        if (FILL) {
            px = render_pixel(pixel, fill_start(pixel), false);   // one the fill pass could not spare
            px.refined = true;   // the stats' refined: the pixels traced here
        } else {
            px = render_grid(pixel, 0.0);
            px.refined = false;   // counted once, by the march pass
            px.evals = vec4u(0u, 0u, 0u, px.evals.x + px.evals.y + px.evals.z + px.evals.w);
        }
        store(pixel, px.colour);
        count_pixel(px, 0u);
    }
    end_stats(local, arrayLength(&stats) - 1u - group.x);
}

// ---- The statistics --------------------------------------------------------------------------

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

// ---- The tile: blocks of 4 x 2 pixels, a cone march each --------------------------------------

const BLOCK = 8u;   // pixels a block, 4 x 2: a tile has GROUP * GROUP / BLOCK blocks

// The pixel of its tile an invocation takes: each run of BLOCK invocations covers a 4 x 2 block
// rather than a row of 8. A CPU driver runs 8 invocations at a time in one SIMD register (lavapipe
// on AVX2), each loop as long as its slowest lane; neighbours in a block take more alike numbers
// of steps than neighbours along a row.
fn tile_pixel(local: u32) -> vec2u {
    let block = local / BLOCK;
    let lane = local % BLOCK;
    let blocks_across = GROUP / 4u;
    return vec2u((block % blocks_across) * 4u + lane % 4u, (block / blocks_across) * 2u + lane / 4u);
}

fn tile_blocks() -> u32 {
    return GROUP * GROUP / BLOCK;
}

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
             @builtin(workgroup_id) group: vec3u) {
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

// ---- Filling in: the pixels between the traced ones --------------------------------------------

// What the march pass found at a traced pixel, for the fill pass: its colour (linear, before the
// post pass), the nearest a surface came to its ray (where it hit, or first passed one within
// PASS_NEAR pixel footprints: march.wgsl; 1e30: neither), and the plane of its hit: the normal n
// ((0, 0, 0) for a miss) and the plane's distance from the eye along it, dot(hit - eye, n).
struct Traced {
    colour: vec3f,
    near: f32,
    n: vec3f,
    plane: f32,
}
@group(0) @binding(5) var<storage, read_write> traced: array<Traced>;

const EDGE = 2.0;          // fill: a spread past any FILL_CONTRAST
const FILL_TURN = 0.985;   // fill: two traced pixels face one way where their normals are within 10 degrees,
const FILL_SEAM = 0.25;    // and a face is there between them where the field is within this many footprints of 0

// The fill pass, after the march pass (with FILL): an invocation a traced pixel, 2 c for cell c,
// which fills in the three untraced pixels right of it, below it and between. Each takes the mean
// of the traced pixels about it (left and right, above and below, or the four diagonal ones) where
// their colours agree within FILL_CONTRAST, tone-mapped; where they do not (an edge, a crease, a
// highlight's peak), the refine pass traces it. This is adaptive sampling by contrast (Whitted
// 1980, Mitchell 1987): smooth regions cost a quarter of the rays, and every pixel where the
// picture changes faster than the tolerance is traced. What colours cannot show is a thin seam
// between two traced pixels on one face (a sliver of another face, seen through the joint of two
// bars): where both face one way, the field is probed where the untraced pixel's ray meets the plane.
@compute @workgroup_size(GROUP, GROUP)
fn fill_main(@builtin(global_invocation_id) gid: vec3u) {
    let grid = traced_grid();
    let cell = gid.xy;
    if (!FILL || any(cell >= grid)) {
        return;
    }
    origin = Origin(frame.z_cell, frame.z_phase);
    let pixel = 2u * cell;
    let more = pixel + 1u < vec2u(frame.march_size);   // an untraced pixel right of it, below it
    let past = cell + 1u < grid;                        // and a traced pixel past that one
    let a = seen(cell);
    var right = a;   // a where there is none past it
    var below = a;
    var corner = a;
    if (past.x) {
        right = seen(cell + vec2u(1u, 0u));
    }
    if (past.y) {
        below = seen(cell + vec2u(0u, 1u));
    }
    if (all(past)) {
        corner = seen(cell + 1u);
    }
    // an untraced pixel at the right or bottom edge, with no traced pixel past it, is traced; the
    // one between four is traced where a seam was found right of a or below it (fill_between)
    var seams = false;
    if (more.x) {
        let s = select(EDGE, spread(a.tone, right.tone, a.tone), past.x);
        seams = fill(pixel + vec2u(1u, 0u), 0.5 * (a.tone + right.tone), s, a, right);
    }
    if (more.y) {
        let s = select(EDGE, spread(a.tone, below.tone, a.tone), past.y);
        seams = fill(pixel + vec2u(0u, 1u), 0.5 * (a.tone + below.tone), s, a, below) || seams;
    }
    if (all(more)) {
        let s = max(spread(a.tone, right.tone, below.tone), spread(corner.tone, right.tone, below.tone));
        let mean = 0.25 * (a.tone + right.tone + below.tone + corner.tone);
        fill_between(pixel + 1u, mean, select(EDGE, s, all(past)) > FILL_CONTRAST || seams);
    }
}

// A traced pixel, as the fill pass compares it: its colour tone-mapped (c / (1 + c), so that a
// contrast means alike in dark and bright regions alike), and its hit's plane.
struct Seen {
    tone: vec3f,
    n: vec3f,
    plane: f32,
}

fn seen(cell: vec2u) -> Seen {
    let t = traced[cell.y * traced_grid().x + cell.x];
    return Seen(t.colour / (1.0 + t.colour), t.n, t.plane);
}

// A traced pixel's colour, tone-mapped (c / (1 + c)) so that a contrast means alike in dark and
// bright regions alike.
fn toned(cell: vec2u) -> vec3f {
    let c = traced[cell.y * traced_grid().x + cell.x].colour;
    return c / (1.0 + c);
}

// How far apart three tone-mapped colours are: the most any channel spans.
fn spread(a: vec3f, b: vec3f, c: vec3f) -> f32 {
    let d = max(max(a, b), c) - min(min(a, b), c);
    return max(d.x, max(d.y, d.z));
}

// Whether the traced pixels a and b, facing one way (normals within 10 degrees), part where the
// ray of the untraced pixel between them meets no face on a's plane or on b's: the field where it
// crosses either is more than FILL_SEAM footprints from 0. That finds a seam between two coplanar
// faces, and a step between two parallel ones, where their colours could agree; misses have no
// normal.
fn seam(a: Seen, b: Seen, pixel: vec2u) -> bool {
    if (!FILL_SEAMS || dot(a.n, b.n) < FILL_TURN) {
        return false;
    }
    let rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
    return off_face(rd, a) || off_face(rd, b);
}

// Whether the ray rd from the eye meets no face where it crosses the plane of what s saw (between
// two rays that meet a plane, it does too).
fn off_face(rd: vec3f, s: Seen) -> bool {
    let t = s.plane / dot(rd, s.n);
    return abs(map(frame.eye + rd * t)) > FILL_SEAM * frame.footprint * t;
}

// An untraced pixel beside a, across from b: the mean of the traced pixels about it (tone-mapped,
// mapped back), or listed to be traced where their colours' spread passes FILL_CONTRAST, or a
// seam parts a and b. Whether a seam listed it.
fn fill(pixel: vec2u, mean: vec3f, spread: f32, a: Seen, b: Seen) -> bool {
    if (spread > FILL_CONTRAST) {
        enlist(pixel);
        return false;
    }
    let parted = seam(a, b, pixel);
    fill_between(pixel, mean, parted);
    return parted;
}

// An untraced pixel: listed to be traced, or the mean of the traced pixels about it. The one
// between four is not probed: a seam through it that misses the pixels right of a and below it
// (both probed) crosses one of the four traced pixels about it, whose colour then differs. That
// is two of a cell's six map() calls fewer, which llvmpipe, running both sides of every branch,
// would pay for every pixel the fill pass takes.
fn fill_between(pixel: vec2u, mean: vec3f, listed: bool) {
    if (listed) {
        enlist(pixel);
    } else {
        store(pixel, mean / (1.0 - mean));
    }
}

// Where a ray the fill pass could not spare may start. A surface this ray meets lies within a
// pixel or so of its traced neighbours' rays (the cells about it): they hit it, or passed it
// within PASS_NEAR footprints. So it may start a little before the nearest that came to any of
// them; with no traced neighbour past it, where its block's cone stopped.
fn fill_start(pixel: vec2u) -> f32 {
    let cone = cone_stop_at(pixel / 2u);
    let lo = pixel / 2u;
    let odd = pixel % 2u;
    if (any(2u * (lo + odd) >= vec2u(frame.march_size))) {
        return cone;
    }
    var nearest = MAX_DIST;
    for (var k = 0u; k < 4u; k++) {
        let cell = lo + vec2u(k % 2u, k / 2u) * odd;   // the four diagonal cells, or two twice
        nearest = min(nearest, traced[cell.y * traced_grid().x + cell.x].near);
    }
    return max(cone, FILL_PULLBACK * nearest);
}
const FILL_PULLBACK = 0.9;   // fill: a traced pixel's ray starts at this share of the nearest
