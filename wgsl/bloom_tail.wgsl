// needs: common post
// bloom_tail.wgsl: the bloom pyramid's coarsest levels, each too small to fill a GPU with a
// dispatch of its own, taken down and back up in one dispatch of one workgroup (bloom.py tail).

// The tail's levels, the first half the size of src (the last level before it), each the next
// half the one before, rounded up; and their weights, finest first (bloom.chain_weights). The
// workgroup keeps them in `texels`: each level's downsample, then each one's upsampled sum. The
// finest one's sum is the tail's output, dst, which the chain's next upsample reads as usual.
struct BloomTail {
    levels: u32,
    weights: array<f32>,
}
@group(0) @binding(8) var<storage, read> tail: BloomTail;
@group(0) @binding(9) var<storage, read_write> texels: array<vec4f>;
const TAIL_GROUP = 256u;
const TAIL_MOST = 12u;   // levels (bloom.py TAIL_MOST)

// A level of the tail in `texels`: where it starts, and its size.
struct TailLevel {
    start: u32,
    size: vec2u,
}

fn texel_of(level: TailLevel, p: vec2i) -> vec3f {
    let q = vec2u(clamp(p, vec2i(0), vec2i(level.size) - 1));
    return texels[level.start + q.y * level.size.x + q.x].rgb;
}

// A bilinear tap of a tail level at uv, as the sampler takes one (clamped to the edge).
fn tail_tap(level: TailLevel, uv: vec2f) -> vec3f {
    let x = uv * vec2f(level.size) - 0.5;
    let i = vec2i(floor(x));
    let f = x - floor(x);
    let above = mix(texel_of(level, i), texel_of(level, i + vec2i(1, 0)), f.x);
    let below = mix(texel_of(level, i + vec2i(0, 1)), texel_of(level, i + 1), f.x);
    return mix(above, below, f.y);
}

// Jimenez's 13 taps (post.wgsl downsample) of a tail level about uv: a box of four at +-1 texel
// (1/8 each) and nine at 0 and +-2 texels, weighted 1 2 1 each way over 32.
fn tail_downsample(level: TailLevel, uv: vec2f) -> vec3f {
    let texel = 1.0 / vec2f(level.size);
    var inner = vec3f(0.0);
    var outer = vec3f(0.0);
    for (var k = 0; k < 9; k++) {
        let o = vec2i(k % 3, k / 3) - 1;
        if (k < 4) {
            inner += tail_tap(level, uv + (2.0 * vec2f(vec2i(k % 2, k / 2)) - 1.0) * texel);
        }
        outer += f32((2 - abs(o.x)) * (2 - abs(o.y))) * tail_tap(level, uv + 2.0 * vec2f(o) * texel);
    }
    return 0.125 * inner + outer / 32.0;
}

// post.wgsl's tent (1 2 1 / 2 4 2 / 1 2 1, over 16) of bilinear taps of a tail level.
fn tail_tent(level: TailLevel, uv: vec2f) -> vec3f {
    let texel = 1.0 / vec2f(level.size);
    var sum = vec3f(0.0);
    for (var k = 0; k < 9; k++) {
        let o = vec2i(k % 3, k / 3) - 1;
        sum += f32((2 - abs(o.x)) * (2 - abs(o.y))) * tail_tap(level, uv + vec2f(o) * texel);
    }
    return sum / 16.0;
}

// Level l's downsample from the one before it (src, for the first), at its texel k.
fn tail_down(levels: ptr<function, array<TailLevel, TAIL_MOST>>, l: u32, k: u32) -> vec3f {
    let size = (*levels)[l].size;
    let uv = centre_uv(vec2u(k % size.x, k / size.x), size);
    if (l == 0u) {
        return downsample(uv, 1.0 / vec2f(textureDimensions(src)));
    }
    return tail_downsample((*levels)[l - 1u], uv);
}

// The tail, down and back up: a pass over each level, the workgroup's `TAIL_GROUP` invocations
// taking its texels in turn, and a barrier after it (storage written by one invocation is seen by
// the others after storageBarrier). The upsampled sums are as the chain's up entry makes them:
// the coarsest level weighted, and each finer one the tent of the one below plus its own downsample
// weighted; the finest goes to dst.
@compute @workgroup_size(TAIL_GROUP)
fn tail_main(@builtin(local_invocation_index) local: u32) {
    var down = array<TailLevel, TAIL_MOST>();
    var up = array<TailLevel, TAIL_MOST>();
    var size = textureDimensions(src);
    var at = 0u;
    let n = tail.levels;
    for (var l = 0u; l < n; l++) {
        size = (size + 1u) / 2u;
        down[l] = TailLevel(at, size);
        at += size.x * size.y;
    }
    for (var l = 0u; l < n; l++) {
        up[l] = TailLevel(at + down[l].start, down[l].size);
    }
    for (var l = 0u; l < n; l++) {
        for (var k = local; k < down[l].size.x * down[l].size.y; k += TAIL_GROUP) {
            texels[down[l].start + k] = vec4f(tail_down(&down, l, k), 1.0);
        }
        storageBarrier();
    }
    let last = n - 1u;
    for (var k = local; k < down[last].size.x * down[last].size.y; k += TAIL_GROUP) {
        texels[up[last].start + k] = tail.weights[last] * texels[down[last].start + k];
    }
    storageBarrier();
    for (var l = last; l > 0u; l--) {
        let to = up[l - 1u];
        for (var k = local; k < to.size.x * to.size.y; k += TAIL_GROUP) {
            let p = vec2u(k % to.size.x, k / to.size.x);
            let own = texels[down[l - 1u].start + k].rgb;
            let sum = tail_tent(up[l], centre_uv(p, to.size)) + tail.weights[l - 1u] * own;
            if (l == 1u) {
                textureStore(dst, p, vec4f(half_safe(sum), 1.0));
            } else {
                texels[to.start + k] = vec4f(sum, 1.0);
            }
        }
        storageBarrier();
    }
}
