// stats_total.wgsl: the march statistics' records, one a workgroup of the march and refine passes
// (stats.wgsl), summed on the GPU into one record of totals, so that a frame reads back a few
// bytes, not a record a workgroup (5.8 MB at 3840x2160). stats_total.py dispatches it, only for
// the frames whose statistics are read.
//
// A record is RECORD_WORDS u32s (layouts.WORKGROUP_STATS); every word is a count to sum but
// MAX_WORD, the most steps a ray took, whose total is the largest. A 4K frame's sums pass 2^32,
// so each total is 64 bits: a (low, high) pair of u32s, the carry from the low word added by hand
// (WGSL has no 64-bit integers).

const GROUP: u32 = 64u;       // invocations a workgroup, one record at a time each
const MOST_WORDS: u32 = 16u;  // the longest record this pass can sum (stats_total.py checks)

override RECORD_WORDS: u32;
override MAX_WORD: u32;

@group(0) @binding(0) var<storage, read> records: array<u32>;
// The totals: word w's low half at 2w and its high half at 2w + 1 (MAX_WORD: low only).
@group(0) @binding(1) var<storage, read_write> totals: array<atomic<u32>>;

// Each invocation's partial totals, a word each (8 KiB: within WebGPU's 16 KiB a workgroup).
var<workgroup> partial: array<array<vec2u, MOST_WORDS>, GROUP>;

// a + b for 64-bit (low, high) pairs: the low words' sum wrapped past 2^32 when it came out smaller.
fn add64(a: vec2u, b: vec2u) -> vec2u {
    let low = a.x + b.x;
    return vec2u(low, a.y + b.y + select(0u, 1u, low < a.x));
}

// Word w of two partial totals combined: summed, or for MAX_WORD the larger.
fn combine(w: u32, a: vec2u, b: vec2u) -> vec2u {
    if (w == MAX_WORD) {
        return vec2u(max(a.x, b.x), 0u);
    }
    return add64(a, b);
}

// Adds a workgroup's total of word w to the buffer's. The low word's atomicAdd returns what was
// there before: if adding wrapped it, this invocation owes the high word a carry.
fn add_total(w: u32, v: vec2u) {
    if (w == MAX_WORD) {
        atomicMax(&totals[2u * w], v.x);
        return;
    }
    let before = atomicAdd(&totals[2u * w], v.x);
    atomicAdd(&totals[2u * w + 1u], v.y + select(0u, 1u, before + v.x < before));
}

@compute @workgroup_size(GROUP)
fn main(@builtin(local_invocation_index) local: u32, @builtin(workgroup_id) group: vec3u,
        @builtin(num_workgroups) groups: vec3u) {
    // This invocation's records: every (GROUP * groups)-th from its own, a total a word (the
    // words outermost: a private array indexed by a loop variable is slow on some adapters).
    let count = arrayLength(&records) / RECORD_WORDS;
    let first = group.x * GROUP + local;
    let stride = GROUP * groups.x;
    for (var w = 0u; w < RECORD_WORDS; w++) {
        var total = vec2u(0u);
        if (w == MAX_WORD) {
            for (var r = first; r < count; r += stride) {
                total.x = max(total.x, records[r * RECORD_WORDS + w]);
            }
        } else {
            for (var r = first; r < count; r += stride) {
                total = add64(total, vec2u(records[r * RECORD_WORDS + w], 0u));
            }
        }
        partial[local][w] = total;
    }
    // Then the workgroup's: halving the invocations that hold partial totals, every word at
    // once (few barriers: a software adapter pays for each one in every invocation).
    workgroupBarrier();
    for (var half = GROUP / 2u; half > 0u; half /= 2u) {
        if (local < half) {
            for (var w = 0u; w < RECORD_WORDS; w++) {
                partial[local][w] = combine(w, partial[local][w], partial[local + half][w]);
            }
        }
        workgroupBarrier();
    }
    if (local < RECORD_WORDS) {  // a word an invocation
        add_total(local, partial[0][local]);
    }
}
