// needs: common
// camera.wgsl: the march pass's camera: a point of the image to screen coordinates, and the ray
// from the eye through it.

// A point of a pixel (offset from its centre, in pixels) to screen coordinates: y up, the
// height spanning -0.5..0.5.
fn screen_uv(pixel: vec2u, offset: vec2f) -> vec2f {
    return screen_uv_at(vec2f(pixel) + 0.5 + offset);
}

// A point of the image, in pixels from its top-left corner, to screen coordinates, moved by the
// frame's sub-pixel jitter (zero unless accumulating). At a render scale the traced size is rounded
// each way, so its aspect is not quite the output's: x is stretched by the difference, and the
// image spans the output's field of view exactly.
fn screen_uv_at(point: vec2f) -> vec2f {
    let xy = point + frame.jitter;
    let x = (xy.x - 0.5 * frame.march_size.x) * frame.x_stretch;
    return vec2f(x, 0.5 * frame.march_size.y - xy.y) / frame.march_size.y;
}

fn camera_ray(uv: vec2f) -> vec3f {
    let s = 2.0 * frame.tan_half_fov * uv;
    return normalize(frame.forward + s.x * frame.right + s.y * frame.up);
}
