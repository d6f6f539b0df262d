// needs: codes common
// pixel.wgsl: what a sample and a pixel of the march pass hold, and where a pixel goes: the image
// (a storage texture, HDR, or the final 8-bit image when no post pass runs: the loader substitutes
// OUTPUT_FORMAT), the refine pass's list, and the traced pixels the fill pass reads.

override ENCODE_SRGB: bool;   // this pass writes the final image

@group(0) @binding(1) var output: texture_storage_2d<OUTPUT_FORMAT, write>;

// map() evaluations by what they were for, a slot each (layouts.EVAL_SLOTS): SLOT_TRACE (a step
// each), SLOT_NORMAL, a slot for each effect that counts its own (SLOT_THICKNESS) and
// SLOT_ANTIALIAS. The loader declares the slots from Python's list.
alias Evals = array<u32, EVAL_SLOTS>;

// The evaluations of one slot alone.
fn evals_in(slot: u32, n: u32) -> Evals {
    var e = Evals();
    e[slot] = n;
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

fn enlist(pixel: vec2u) {
    let i = atomicAdd(&refine.count, 1u);
    if (i % REFINE_GROUP == 0u && i / REFINE_GROUP < REFINE_GROUPS) {
        atomicAdd(&refine.dispatch[0], 1u);
    }
    refine.pixels[i] = pixel.y * u32(frame.march_size.x) + pixel.x;
}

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
