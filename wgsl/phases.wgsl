// needs: common march pixel
// phases.wgsl: tracing in phases, and shading apart. The march pass gives each ray PHASE_STEPS
// steps; a ray still running then is listed with its state (Running), and each phase after it
// (phase_pass.wgsl) takes the rays of the last one's list, the steps the Renderer gives it
// (phases.py STEPS), and lists those still running for the next; the last phase takes them to the end. A ray that
// hits is listed for the shading pass, which shades the hits of every phase together. So the
// long rays, which would hold a SIMD group of 32 or 64 lanes up while the others idle, are traced
// together in groups of their own, the shading's loops (the thickness march) run in groups of
// hits only, and each dispatch's groups start full.

override PHASE_STEPS: u32;    // the march pass's steps before a ray is listed (0: no phases)

// A listed ray: its pixel and its Tracing (march.wgsl), the field's fall in the top bit of steps;
// or a ray that hit, for the shading pass: its pixel and its Trace (t, steps, d in step, graze,
// passed).
struct Running {
    pixel: u32,       // y * width + x
    steps: u32,
    t: f32,
    step: f32,
    safe: f32,
    last_d: f32,
    last_t: f32,
    graze: f32,
    passed: f32,
}

// A dispatch's lists (its group 1, phases.py): what it lists, and in a phase, what it takes. The
// march pass (phase 0) and the refine pass list their rays for the phases after each (round 0 and
// round 1); a phase j reads the list phase j - 1 wrote, and lists into the other of two; every
// phase lists its hits into a third, for the shading pass. Rays past a list's end are finished
// where they are (end_runs).
@group(1) @binding(3) var<storage, read_write> runs_out: array<Running>;
@group(1) @binding(4) var<storage, read_write> hits_out: array<Running>;

// run_counts[ROUND_COUNTS r + j] counts the rays phase j of round r listed (phases.py PHASES),
// run_counts[ROUND_COUNTS r + THICK_COUNTS + i - 1] the thickness marches its thickness dispatch
// i listed (phase_pass.wgsl thick_main), run_counts[ROUND_COUNTS r + SHADE_COUNT] the round's
// hits. The Renderer zeroes them before each frame.
const ROUND_COUNTS = 16u;
@group(0) @binding(8) var<storage, read_write> run_counts: array<atomic<u32>, 32>;

// The dispatches of the next phase and of the shading pass, which a phase grows as it lists rays
// (as end_list grows the refine pass's): a workgroup for each PHASE_GROUP rays, at most
// REFINE_GROUPS (the adapter's most a dimension; a phase's workgroups then take its list in
// turns). A buffer each, apart from what the dispatch that reads them binds.
@group(1) @binding(1) var<storage, read_write> next_phase: array<atomic<u32>, 3>;
@group(1) @binding(2) var<storage, read_write> shading_dispatch: array<atomic<u32>, 3>;
const PHASE_GROUP = 64u;

const THICK_COUNTS = 9u;
const SHADE_COUNT = 15u;
const FELL = 0x80000000u;   // Running.steps: the field fell at the last sample
const NO_SLOT = 0xffffffffu;

fn running_of(pixel: vec2u, s: Tracing) -> Running {
    let steps = s.steps | select(0u, FELL, s.falling);
    return Running(pixel_index(pixel), steps, s.t, s.step, s.safe, s.last.x, s.last.y, s.graze, s.passed);
}

fn tracing_of(r: Running) -> Tracing {
    let steps = r.steps & ~FELL;
    return Tracing(r.t, r.step, r.safe, vec2f(r.last_d, r.last_t), (r.steps & FELL) != 0u,
                   r.graze, r.passed, steps, STOP_RUNNING, 0.0);
}

fn hit_of(pixel: vec2u, tr: Trace) -> Running {
    return Running(pixel_index(pixel), tr.steps, tr.t, tr.d, 0.0, 0.0, 0.0, tr.graze, tr.passed);
}

fn trace_at(r: Running) -> Trace {
    return Trace(r.t, r.steps, r.step, r.graze, r.passed);
}

fn pixel_index(pixel: vec2u) -> u32 {
    return pixel.y * u32(frame.march_size.x) + pixel.x;
}

fn pixel_at(r: Running) -> vec2u {
    let width = u32(frame.march_size.x);
    return vec2u(r.pixel % width, r.pixel / width);
}

// A workgroup lists its rays together: each takes a slot of the workgroup's share of a list, and
// one invocation takes each share with one atomicAdd (as begin_list / end_list do for the refine
// list). An invocation lists one ray at most, in the running list or the hits.
const RUNS = 0u;
const HITS = 1u;
var<workgroup> listing_counts: array<atomic<u32>, 2>;
var<workgroup> listing_at: array<u32, 2>;

struct Listing {
    slot: u32,      // in the workgroup's share, or NO_SLOT
    list: u32,      // RUNS or HITS
    ray: Running,
}

fn not_listed() -> Listing {
    return Listing(NO_SLOT, RUNS, Running());
}

// Before any invocation of the workgroup lists a ray, in uniform control flow.
fn begin_runs(local: u32) {
    if (PHASE_STEPS == 0u) {
        return;
    }
    if (local == 0u) {
        atomicStore(&listing_counts[RUNS], 0u);
        atomicStore(&listing_counts[HITS], 0u);
    }
    workgroupBarrier();
}

// A ray for list `list`, with its slot taken.
fn listed_in(list: u32, ray: Running) -> Listing {
    return Listing(atomicAdd(&listing_counts[list], 1u), list, ray);
}

// After every invocation has taken its slot, in uniform control flow: the shares taken (of the
// counts `runs` and `hits` of run_counts), and each ray written at its slot. Whether this
// invocation's ray found its list full, to be finished where it is.
fn end_runs(local: u32, runs: u32, hits: u32, listing: Listing) -> bool {
    if (PHASE_STEPS == 0u) {
        return false;
    }
    workgroupBarrier();
    if (local == 0u) {
        listing_at[RUNS] = take_share(runs, atomicLoad(&listing_counts[RUNS]), arrayLength(&runs_out), true);
        listing_at[HITS] = take_share(hits, atomicLoad(&listing_counts[HITS]), arrayLength(&hits_out), false);
    }
    workgroupBarrier();
    if (listing.slot == NO_SLOT) {
        return false;
    }
    let at = listing_at[listing.list] + listing.slot;
    if (listing.list == RUNS && at < arrayLength(&runs_out)) {
        runs_out[at] = listing.ray;
        return false;
    }
    if (listing.list == HITS && at < arrayLength(&hits_out)) {
        hits_out[at] = listing.ray;
        return false;
    }
    return true;
}

// `n` slots of a list of `room` rays counted by run_counts[count]: where they start, and the
// dispatch that takes the list grown to cover those that fit.
fn take_share(count: u32, n: u32, room: u32, runs: bool) -> u32 {
    if (n == 0u) {
        return 0u;
    }
    let at = atomicAdd(&run_counts[count], n);
    let groups = groups_for(min(at + n, room));
    if (runs) {
        atomicMax(&next_phase[0], groups);
    } else {
        atomicMax(&shading_dispatch[0], groups);
    }
    return at;
}

fn groups_for(rays: u32) -> u32 {
    return min((rays + PHASE_GROUP - 1u) / PHASE_GROUP, REFINE_GROUPS);
}

// A ray after its steps in a phase: listed for the next phase if still running, for the shading
// pass if it hit; a miss is not listed: its pixel is finished where it stopped.
fn listing_of(pixel: vec2u, s: Tracing) -> Listing {
    if (s.stop == STOP_RUNNING) {
        return listed_in(RUNS, running_of(pixel, s));
    }
    if (s.stop == STOP_HIT) {
        return listed_in(HITS, hit_of(pixel, trace_of(s)));
    }
    return not_listed();
}
