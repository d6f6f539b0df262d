// needs: codes common reduce
// pixel.wgsl: what a sample and a pixel of the march pass hold, and where a pixel goes: the image
// (a storage texture, HDR, or the final 8-bit image when no post pass runs: the loader substitutes
// OUTPUT_FORMAT), the refine pass's list, and the traced pixels the fill pass reads.

override ENCODE_SRGB: bool;   // this pass writes the final image

@group(0) @binding(1) var output: texture_storage_2d<OUTPUT_FORMAT, write>;

// map() evaluations by what they were for, a slot each (layouts.EVAL_SLOTS): SLOT_TRACE (a step
// each), SLOT_NORMAL, a slot for each effect that counts its own (SLOT_THICKNESS) and
// SLOT_ANTIALIAS. The loader declares the slots from Python's list.
alias Evals = array<u32, EVAL_SLOTS>;

// Whether the statistics are counted (the Renderer's `stats`): where not, count_pixel, begin_stats
// and end_stats (stats.wgsl) and the evaluations' counting compile to nothing.
override COUNT_STATS: bool;

// The evaluations of one slot alone.
fn evals_in(slot: u32, n: u32) -> Evals {
    var e = Evals();
    if (COUNT_STATS) {
        e[slot] = n;
    }
    return e;
}

fn total_evals(e: Evals) -> u32 {
    var n = 0u;
    for (var i = 0u; i < EVAL_SLOTS; i++) {
        n += e[i];
    }
    return n;
}

struct Sample {
    colour: vec3f,
    steps: u32,
    traced: bool,     // false where no ray was traced (the SDF slice)
    edge: bool,       // an edge crosses the pixel: a surface grazed, or a crease at the hit
    evals: Evals,     // map() evaluations, by what for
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
    evals: Evals,     // over all its rays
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

// The pixels the refine pass takes, and its indirect dispatch: one workgroup per REFINE_GROUP,
// up to REFINE_GROUPS (the adapter's most workgroups a dimension, past which a dispatch is
// dropped), each then taking every REFINE_GROUPS-th group of the list (refine_pass.wgsl).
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
override REFINE_GROUPS: u32;
override EDGE_SIDE: u32;   // fill: a listed pixel is traced as an EDGE_SIDE x EDGE_SIDE grid (1: one ray)

// A workgroup lists its pixels in its own memory first, then adds them to the list together, at
// one place it takes with a single atomicAdd: so neighbouring pixels stay together in the list
// and a refine workgroup takes pixels of one tile, whose rays cost alike, rather than the order
// in which invocations across the image happened to list them (which left most of each SIMD
// group idle behind its slowest ray). LISTED_MOST: the most a workgroup lists, 4 a pixel of an
// 8 x 8 tile in the fill pass, the traced one too where EDGE_SIDE > 1
// (tests/render/test_refine_dispatch.py checks GROUP against it).
const LISTED_MOST = 256u;
var<workgroup> listed: array<u32, LISTED_MOST>;
var<workgroup> listed_count: atomic<u32>;
var<workgroup> listed_at: u32;   // where the workgroup's pixels start in the list

// Before a workgroup lists any pixel, in uniform control flow (its barrier follows).
fn begin_list(local: u32) {
    if (local == 0u) {
        atomicStore(&listed_count, 0u);
    }
    workgroupBarrier();
}

// Lists `pixel`. The active lanes of a subgroup that list one take their places together: the
// first adds their count (reduce_subgroup.wgsl), each lane takes the place after those of the
// lanes before it; without subgroups, each invocation takes its own.
fn enlist(pixel: vec2u) {
    let n = sum_lanes(1u);
    var at = 0u;
    if (first_lane()) {
        at = atomicAdd(&listed_count, n);
    }
    listed[from_first_lane(at) + sum_before(1u)] = pixel.y * u32(frame.march_size.x) + pixel.x;
}

// After every invocation of the workgroup has listed its pixels, in uniform control flow: one
// invocation takes room for them in the list and grows the dispatch to cover it, then the
// workgroup's `invocations` copy them. The dispatch's count is the list's groups, at most
// REFINE_GROUPS, whichever workgroup adds last: atomicMax of each one's end.
fn end_list(local: u32, invocations: u32) {
    workgroupBarrier();
    let n = atomicLoad(&listed_count);
    if (local == 0u && n > 0u) {
        listed_at = atomicAdd(&refine.count, n);
        atomicMax(&refine.dispatch[0], min((listed_at + n + REFINE_GROUP - 1u) / REFINE_GROUP, REFINE_GROUPS));
    }
    workgroupBarrier();
    for (var k = local; k < n; k += invocations) {
        refine.pixels[listed_at + k] = listed[k];
    }
}

// What the march pass found at a traced pixel, for the fill pass: its colour (linear, before the
// post pass), the nearest a surface came to its ray (where it hit, or first passed one within
// PASS_NEAR pixel footprints: march.wgsl; 1e30: neither; negative where it passed one before its
// hit, or passed one and missed: a surface it did not meet lies within a pixel or so of it), and
// the plane of its hit: the normal n
// ((0, 0, 0) for a miss) and the plane's distance from the eye along it, dot(hit - eye, n).
struct Traced {
    colour: vec3f,
    near: f32,
    n: vec3f,
    plane: f32,
}

// A Traced as the fill pass reads it, in two arrays, 16 bytes a traced pixel in place of 32 where
// it probes for no seams (the default): its colour and near, which it always reads, and its
// plane, which only the seam probe does (else the array is one record). Both exact: a colour
// rounded to halves, or a normal to two 16-bit snorms, moved which pixels a contrast or a probe
// let through (BENCHMARKS.md).
struct TracedColour {
    colour: vec3f,
    near: f32,
}
struct TracedPlane {
    n: vec3f,
    plane: f32,
}
override FILL_SEAMS: bool;    // fill: and where a probe of the field finds a seam between them
@group(0) @binding(5) var<storage, read_write> traced: array<TracedColour>;
@group(0) @binding(9) var<storage, read_write> planes: array<TracedPlane>;

// Traced pixel i's record (y * width + x of the traced grid).
fn keep_traced(i: u32, t: Traced) {
    traced[i] = TracedColour(t.colour, t.near);
    if (FILL_SEAMS) {
        planes[i] = TracedPlane(t.n, t.plane);
    }
}
