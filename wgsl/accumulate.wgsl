// needs: common
// accumulate.wgsl: the running mean of accumulating frames (accumulate.py). Each frame's samples
// were moved by a sub-pixel jitter (Frame.jitter); this pass adds the frame's HDR image to the
// mean of the frame.accumulated frames before it, and writes the mean for the post pass (HDR), or
// as the final 8-bit image where no post pass runs (the loader substitutes OUTPUT_FORMAT).

override GROUP: u32;          // workgroups of GROUP x GROUP pixels (accumulate.py GROUP)
override ENCODE_SRGB: bool;   // this pass writes the final image

@group(0) @binding(1) var samples: texture_2d<f32>;                       // this frame (march pass)
@group(0) @binding(2) var<storage, read_write> mean: array<vec4f>;        // y * width + x
@group(0) @binding(3) var shown: texture_storage_2d<OUTPUT_FORMAT, write>;

// The mean of k + 1 values from the mean m of k and the new value c: m + (c - m) / (k + 1), which
// stays in the values' range (a sum would grow) and is c itself for k = 0 (a restart).
fn running_mean(m: vec4f, c: vec4f, k: f32) -> vec4f {
    return select(m + (c - m) / (k + 1.0), c, k < 0.5);
}

@compute @workgroup_size(GROUP, GROUP)
fn main(@builtin(global_invocation_id) gid: vec3u) {
    let size = textureDimensions(shown);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let i = gid.y * size.x + gid.x;
    let m = running_mean(mean[i], textureLoad(samples, gid.xy, 0), frame.accumulated);
    mean[i] = m;
    var c = m.rgb;
    if (ENCODE_SRGB) {
        c = display(c);
    }
    textureStore(shown, gid.xy, vec4f(c, 1.0));
}
