// needs: codes
// lanes.wgsl: a measurement (render/lanes.py, benchmarks/lanes.py): with LANES, each invocation
// of the cone, march and refine passes writes its map() evaluations, by slot, where the CPU reads
// them back to see how evenly the lanes of a SIMD group of 32 or 64 share their loops' work.

override LANES: bool;          // write the counts (off in every frame but the measurement's)
override LANES_CONE: u32;      // where each pass's invocations start in `lanes`, in records of
override LANES_MARCH: u32;     // EVAL_SLOTS words: invocation i of a pass writes record
override LANES_REFINE: u32;    // start + i, i in the order the GPU groups its lanes

@group(0) @binding(6) var<storage, read_write> lanes: array<u32>;

// A record: the slots' counts two to a word, 16 bits each (a count past 65,535 is kept as that).
const LANE_WORDS = (EVAL_SLOTS + 1u) / 2u;

// Invocation `invocation` of the pass whose records start at `start`: its evaluations.
fn note_lane(start: u32, invocation: u32, evals: array<u32, EVAL_SLOTS>) {
    if (!LANES) {
        return;
    }
    let at = (start + invocation) * LANE_WORDS;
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
