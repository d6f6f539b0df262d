// needs: common
// post.wgsl: the bloom/vignette stage, several dispatches in one compute pass.
//
// Bloom as a pyramid (Jimenez, "Next Generation Post Processing in Call of Duty: Advanced
// Warfare", SIGGRAPH 2014): the bright pass (the seed's: squared and scaled above a threshold,
// here with a soft knee) is taken to half resolution by a 4x4 tent with a Karis average, so that
// one hot pixel cannot become a bead, and on through a few levels by a 13-tap filter;
// then each level is upsampled with a 3x3 tent and added to the one above it, each with its
// weight. The weights (bloom.py level_weights) follow a fixed share of the image height, so the
// glow scales with the image. The composite adds the bloom to the HDR image, applies the
// vignette, and writes the displayable image (or, for the HDR output, the linear one).

override BLOOM: bool;                // the effects and their settings (render/constants.py post)
override VIGNETTE: bool;
override BLOOM_THRESHOLD: f32;
override BLOOM_STRENGTH: f32;
override VIGNETTE_STRENGTH: f32;
override GROUP: u32;                 // workgroups of GROUP x GROUP pixels (post_pass.py GROUP)
override SCALED: bool;               // the HDR image is smaller (a render scale below 1): sample it
override ENCODE_SRGB: bool;          // the composite writes the display image (else the linear HDR one)
const KNEE = 0.1;                    // the bright pass ramps in over the threshold +- KNEE
const DESATURATE = 0.6;

// What an upsample adds: its source (the level below) times source, plus this level times level.
struct BloomWeights {
    source: f32,
    level: f32,
}

@group(0) @binding(1) var src: texture_2d<f32>;        // the level read (the HDR image at first)
@group(0) @binding(2) var linear: sampler;
@group(0) @binding(3) var dst: texture_storage_2d<rgba16float, write>;
@group(0) @binding(4) var level: texture_2d<f32>;      // upsample: this level's own downsample
@group(0) @binding(5) var<uniform> weights: BloomWeights;
@group(0) @binding(6) var output: texture_storage_2d<OUTPUT_FORMAT, write>;  // the loader substitutes it
@group(0) @binding(7) var bloom: texture_2d<f32>;      // composite: the top of the upsampled chain

fn luma(c: vec3f) -> f32 {
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}

// The seed's bright pass, squared and scaled above BLOOM_THRESHOLD, with a soft knee in place of
// its hard cut, so that a pixel crossing the threshold does not pop. Like the seed's, it works on
// display-range values: HDR is clamped to 1 first, since squaring a GGX peak of 50 would spread
// a blob of white over the glow's whole radius.
fn bright(c_hdr: vec3f) -> vec3f {
    let c = clamp(c_hdr, vec3f(0.0), vec3f(1.0));
    let ramp = smoothstep(BLOOM_THRESHOLD - KNEE, BLOOM_THRESHOLD + KNEE, luma(c));
    return BLOOM_STRENGTH * ramp * c * c;
}

fn tap(uv: vec2f, texel: vec2f, offset: vec2f) -> vec3f {
    return resolved(textureSampleLevel(src, linear, uv + offset * texel, 0.0));
}

// Karis average: a group's mean weighted by 1 / (1 + its luma), so a lone hot texel counts for
// little against its neighbours. Level 1 holds each texel times its weight, the weight in alpha:
// a bilinear tap of it divided by its alpha (resolved) is the Karis average of the four texels
// under it. Every other level's alpha is 1, and resolving changes nothing there.
fn karis(c: vec3f) -> f32 {
    return 1.0 / (1.0 + luma(c));
}

fn resolved(c: vec4f) -> vec3f {
    return c.rgb / c.a;
}

// Jimenez's 13-tap downsample around uv (a corner of four source texels): a centre box of four
// bilinear taps (weight 1/2) and four corner boxes sharing the outer taps (1/8 each).
fn downsample(uv: vec2f, texel: vec2f) -> vec3f {
    let a = tap(uv, texel, vec2f(-2.0, -2.0));
    let b = tap(uv, texel, vec2f(0.0, -2.0));
    let c = tap(uv, texel, vec2f(2.0, -2.0));
    let d = tap(uv, texel, vec2f(-1.0, -1.0));
    let e = tap(uv, texel, vec2f(1.0, -1.0));
    let f = tap(uv, texel, vec2f(-2.0, 0.0));
    let g = tap(uv, texel, vec2f(0.0, 0.0));
    let h = tap(uv, texel, vec2f(2.0, 0.0));
    let i = tap(uv, texel, vec2f(-1.0, 1.0));
    let j = tap(uv, texel, vec2f(1.0, 1.0));
    let k = tap(uv, texel, vec2f(-2.0, 2.0));
    let l = tap(uv, texel, vec2f(0.0, 2.0));
    let m = tap(uv, texel, vec2f(2.0, 2.0));
    let centre = 0.25 * (d + e + i + j);
    let corners = (a + b + f + g) + (b + c + g + h) + (f + g + k + l) + (g + h + l + m);
    return 0.5 * centre + 0.125 * 0.25 * corners;
}

// The 3x3 tent (1 2 1 / 2 4 2 / 1 2 1, over 16) of bilinear taps one source texel apart.
fn tent(t: texture_2d<f32>, uv: vec2f, texel: vec2f) -> vec3f {
    var sum = vec3f(0.0);
    for (var y = -1; y <= 1; y++) {
        for (var x = -1; x <= 1; x++) {
            let w = f32((2 - abs(x)) * (2 - abs(y)));
            sum += w * textureSampleLevel(t, linear, uv + vec2f(f32(x), f32(y)) * texel, 0.0).rgb;
        }
    }
    return sum / 16.0;
}

fn centre_uv(pixel: vec2u, size: vec2u) -> vec2f {
    return (vec2f(pixel) + 0.5) / vec2f(size);
}

fn downsample_to(pixel: vec2u) {
    let size = textureDimensions(dst);
    if (any(pixel >= size)) {
        return;
    }
    let texel = 1.0 / vec2f(textureDimensions(src));
    textureStore(dst, pixel, vec4f(downsample(centre_uv(pixel, size), texel), 1.0));
}

// The HDR image at a pixel of an output of `size`: its own texel (the last one past the edge), or,
// where the march pass rendered a smaller image, the bilinear sample of it there (pixel centres
// map to centres).
fn hdr_at(pixel: vec2u, size: vec2u) -> vec3f {
    if (SCALED) {
        return textureSampleLevel(src, linear, centre_uv(pixel, size), 0.0).rgb;
    }
    return textureLoad(src, min(pixel, textureDimensions(src) - 1u), 0).rgb;
}

// The pyramid's first level, half the output's size. Its texel p sits on the corner between the
// output's pixels 2p and 2p + 1 each way (where the width or height is odd too: the last texel
// reaches a pixel past the edge, which repeats the edge's). It takes the bright pass of the 4x4
// pixels about that corner, weighted 1 3 3 1 each way (the footprint of a bilinear tap at half
// size), so that a hot pixel's glow moves with it a pixel at a time. Each pixel is the HDR image
// as the composite sees it there, before any filtering: a hot pixel's energy is what the clamp
// leaves it. The mean is stored times its Karis weight, the weight in alpha. One pass, and no
// full-size bright image: on a CPU driver a texel's store costs about two loads.
fn bright_at(corner: vec2i, x: i32, y: i32, level_size: vec2u) -> vec3f {
    return bright(hdr_at(vec2u(max(corner + vec2i(x, y), vec2i(0))), 2u * level_size));
}

fn bright_row(corner: vec2i, y: i32, level_size: vec2u) -> vec3f {
    return 0.125 * (bright_at(corner, 0, y, level_size) + bright_at(corner, 3, y, level_size))
         + 0.375 * (bright_at(corner, 1, y, level_size) + bright_at(corner, 2, y, level_size));
}

@compute @workgroup_size(GROUP, GROUP)
fn bright_down(@builtin(global_invocation_id) gid: vec3u) {
    let size = textureDimensions(dst);
    if (any(gid.xy >= size)) {
        return;
    }
    let corner = vec2i(2u * gid.xy) - 1;   // the 4x4 pixels' top-left
    let mean = 0.125 * (bright_row(corner, 0, size) + bright_row(corner, 3, size))
             + 0.375 * (bright_row(corner, 1, size) + bright_row(corner, 2, size));
    let w = karis(mean);
    textureStore(dst, gid.xy, vec4f(w * mean, w));
}

// One level to the next, half its size.
@compute @workgroup_size(GROUP, GROUP)
fn down(@builtin(global_invocation_id) gid: vec3u) {
    downsample_to(gid.xy);
}

// The same tent at a texture's own texels: four bilinear taps, each the mean of the 2x2 texels
// about a corner of this one, half a texel off each way.
fn tent_at_texel(t: texture_2d<f32>, uv: vec2f, texel: vec2f) -> vec3f {
    var sum = vec3f(0.0);
    for (var k = 0u; k < 4u; k++) {
        let corner = select(vec2f(-0.5), vec2f(0.5), vec2u(k % 2u, k / 2u) == vec2u(1u));
        sum += resolved(textureSampleLevel(t, linear, uv + corner * texel, 0.0));
    }
    return 0.25 * sum;
}

// The level below, tent-upsampled and weighted, plus this level's own downsample, weighted: as it
// is (the 13-tap downsample filtered it over 6x6 texels of the level above), or at level 1, whose
// texels filter only 4x4 pixels, tent-filtered over its own 3x3 texels too (without it, a hot
// pixel's glow peaked half as high again).
fn upsample_to(pixel: vec2u, top: bool) {
    let size = textureDimensions(dst);
    if (any(pixel >= size)) {
        return;
    }
    let uv = centre_uv(pixel, size);
    let below = tent(src, uv, 1.0 / vec2f(textureDimensions(src)));
    var own = textureLoad(level, pixel, 0).rgb;
    if (top) {
        own = tent_at_texel(level, uv, 1.0 / vec2f(size));
    }
    textureStore(dst, pixel, vec4f(half_safe(weights.source * below + weights.level * own), 1.0));
}

@compute @workgroup_size(GROUP, GROUP)
fn up(@builtin(global_invocation_id) gid: vec3u) {
    upsample_to(gid.xy, false);
}

// The last upsample, into level 1.
@compute @workgroup_size(GROUP, GROUP)
fn up_top(@builtin(global_invocation_id) gid: vec3u) {
    upsample_to(gid.xy, true);
}

fn vignette(c: vec3f, pixel: vec2u, size: vec2u) -> vec3f {
    let res = vec2f(size);
    let uv = (vec2f(pixel) + 0.5 - 0.5 * res) / res.y;
    let edge = smoothstep(0.3, 0.95, length(uv));
    let grey = mix(c, vec3f(luma(c)), DESATURATE * edge);
    return grey * (1.0 - VIGNETTE_STRENGTH * edge);
}

// The HDR image plus the bloom (the chain's top, sampled bilinearly: a tent at this scale, times
// weights.source), vignetted, to the displayable image. The top is level 1, whose texel p sits
// between pixels 2p and 2p + 1, or level 2 (bloom.py chain_top), whose texel p sits between 4p + 1
// and 4p + 2: a scale of 2 or 4, which the heights give (each level's is its finer one's over 2,
// rounded up; the chain ends at level 2 only with 32 rows or more).
@compute @workgroup_size(GROUP, GROUP)
fn composite(@builtin(global_invocation_id) gid: vec3u) {
    let size = textureDimensions(output);
    if (any(gid.xy >= size)) {
        return;
    }
    var c = hdr_at(gid.xy, size);
    if (BLOOM) {
        let levels = textureDimensions(bloom);
        let scale = (size.y + levels.y - 1u) / levels.y;
        let uv = (vec2f(gid.xy) + 0.5) / vec2f(scale * levels);
        c += weights.source * resolved(textureSampleLevel(bloom, linear, uv, 0.0));
    }
    if (VIGNETTE) {
        c = vignette(c, gid.xy, size);
    }
    if (ENCODE_SRGB) {
        c = display(c);
    } else {
        c = half_safe(c);
    }
    textureStore(output, gid.xy, vec4f(c, 1.0));
}
