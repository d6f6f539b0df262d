// needs: codes
// lanes.wgsl: a measurement (render/lanes.py, benchmarks/lanes.py): with LANES, each invocation
// of the cone, march and refine passes and of the phases after them writes its map()
// evaluations, by slot, where the CPU reads them back to see how evenly the lanes of a SIMD group
// of 32 or 64 share their loops' work.

override LANES: bool;          // write the counts (off in every frame but the measurement's)
override LANES_CONE: u32;      // where each pass's invocations start in `lanes`, in records of
override LANES_MARCH: u32;     // EVAL_SLOTS words: invocation i of a pass writes record
override LANES_REFINE: u32;    // start + i, i in the order the GPU groups its lanes
override LANES_LISTED: u32;    // where the records of the dispatches after the pass start (listed_lanes)

@group(0) @binding(6) var<storage, read_write> lanes: array<u32>;

// A record: the slots' counts two to a word, 16 bits each (a count past 65,535 is kept as that).
const LANE_WORDS = (EVAL_SLOTS + 1u) / 2u;

// The buffer's first LANE_ENDS words: where the records of the phases' dispatches end, by their
// order (phases.py), 0 for a dispatch of no rays. The records follow.
const LANE_ENDS = 32u;

// Where the records of the `count` rays of the dispatch `order` after the pass start: after those
// of the dispatches before it, whose lists are known only once made (so a short list takes no
// more room than it needs); one invocation of the dispatch (`notes`) notes where they end. The
// Renderer zeroes the ends before each frame.
fn listed_lanes(order: u32, count: u32, notes: bool) -> u32 {
    if (!LANES) {
        return 0u;
    }
    var start = LANES_LISTED;
    for (var e = 0u; e < order; e++) {
        start = max(start, lanes[e]);
    }
    if (notes) {
        lanes[order] = start + count;
    }
    return start;
}

// Invocation `invocation` of the pass whose records start at `start`: its evaluations.
fn note_lane(start: u32, invocation: u32, evals: array<u32, EVAL_SLOTS>) {
    if (!LANES) {
        return;
    }
    let at = LANE_ENDS + (start + invocation) * LANE_WORDS;
    if (at + LANE_WORDS > arrayLength(&lanes)) {
        return;   // past what the measurement keeps (the adapter's largest binding)
    }
    for (var i = 0u; i < LANE_WORDS; i++) {
        let low = min(evals[2u * i], 0xffffu);
        var high = 0u;
        if (2u * i + 1u < EVAL_SLOTS) {
            high = min(evals[2u * i + 1u], 0xffffu);
        }
        lanes[at + i] = low | (high << 16u);
    }
}
