// needs: common
// upscale.wgsl: the render-scale pass of a scene with no post pass. The march pass ran at a
// fraction of the size; this resamples its image bilinearly to the full size and writes the final
// image, display-encoded (or linear, for the linear output). (A post pass samples the smaller
// image itself: post.wgsl hdr_at.)

override GROUP: u32;          // workgroups of GROUP x GROUP pixels (renderer.UPSCALE_GROUP)
override ENCODE_SRGB: bool;   // write the display image (else the linear HDR one)

@group(0) @binding(1) var small: texture_2d<f32>;
@group(0) @binding(2) var linear: sampler;
@group(0) @binding(3) var output: texture_storage_2d<OUTPUT_FORMAT, write>;

@compute @workgroup_size(GROUP, GROUP)
fn main(@builtin(global_invocation_id) gid: vec3u) {
    let size = textureDimensions(output);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    // pixel centres map to pixel centres: uv is the same fraction of either image
    let uv = (vec2f(gid.xy) + 0.5) / vec2f(size);
    var c = textureSampleLevel(small, linear, uv, 0.0).rgb;
    if (ENCODE_SRGB) {
        c = display(c);
    }
    textureStore(output, gid.xy, vec4f(c, 1.0));
}
