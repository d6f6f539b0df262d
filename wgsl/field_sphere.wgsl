// needs: common sdf
// field_sphere.wgsl: the field `sphere` (scene/fields.py), the seed's first figures' sphere:
// radius 1, centred at (0, 0, 3), two units in front of a camera at the origin. A true distance,
// so its step bound is the distance itself.

struct Field {
    d: f32,
}

// The sphere's centre less the point's cell: the point relative to the centre.
fn from_centre(p_local: vec3f) -> vec3f {
    let z = f32(bitcast<i32>(origin.z_cell));
    return p_local + vec3f(0.0, 0.0, z) - vec3f(0.0, 0.0, 3.0);
}

fn field(p: vec3f) -> Field {
    return Field(sdSphere(from_centre(p), 1.0));
}

fn map(p: vec3f) -> f32 {
    return field(p).d;
}

fn gradient(p: vec3f) -> vec3f {
    return from_centre(p);
}

fn field_step_scale(p: vec3f, f: Field) -> f32 {
    return 1.0;
}

fn field_ray_step_scale(p: vec3f, f: Field, v: vec3f, m: f32) -> f32 {
    return 1.0;
}

// The surface's colour at p: the tint from the world position (shade.wgsl), as it is.
fn field_colour(p: vec3f, tint: vec3f) -> vec3f {
    return tint;
}
