// blit.wgsl: draws the renderer's 8-bit output into the window with one fullscreen triangle.
// The output holds sRGB-encoded values; when the window's format is *-srgb the hardware encodes
// again on write, so DECODE_SRGB undoes ours first.

override DECODE_SRGB: bool;   // the window's format is *-srgb (window.py)

@group(0) @binding(0) var image: texture_2d<f32>;

struct Varyings {
    @builtin(position) position: vec4f,
}

// Three vertices that cover the screen: (-1,-1), (3,-1), (-1,3).
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> Varyings {
    let xy = vec2f(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    return Varyings(vec4f(xy, 0.0, 1.0));
}

fn srgb_decode(c: vec3f) -> vec3f {
    return select(pow((c + 0.055) / 1.055, vec3f(2.4)), c / 12.92, c <= vec3f(0.04045));
}

@fragment
fn fs_main(v: Varyings) -> @location(0) vec4f {
    let size = vec2i(textureDimensions(image));
    let c = textureLoad(image, clamp(vec2i(v.position.xy), vec2i(0), size - 1), 0).rgb;
    return vec4f(select(c, srgb_decode(c), DECODE_SRGB), 1.0);
}
