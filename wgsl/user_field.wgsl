// needs: common user surface
// user_field.wgsl: a scene's own field, the fn sdf(p, time) of its WGSL file (docs/fields.md),
// as the field interface the tracers call (what field_lattice.wgsl is for the lattice).

// A field file's field: its distance alone. Its step bound is its declared Lipschitz factor,
// which march.wgsl divides by; nothing is known of a stretch along rays.
struct Field {
    d: f32,
}

// The world position of a point of the shaders' local coordinates (measured from the origin
// cell, (0, 0, z_cell)): what a field file's sdf takes.
fn world(p_local: vec3f) -> vec3f {
    return p_local + vec3f(0.0, 0.0, f32(bitcast<i32>(origin.z_cell)));
}

fn field(p: vec3f) -> Field {
    return Field(sdf(world(p), frame.time));
}

fn map(p: vec3f) -> f32 {
    return field(p).d;
}

// The gradient by tetrahedral differences (Quilez, "normalsSDF"): a field file gives no
// derivative of its own. The step is small against the features a field of world units has, and
// large against float32's spacing near the origin cell.
const USER_GRADIENT_STEP = 5e-4;

fn gradient(p: vec3f) -> vec3f {
    let k = vec2f(1.0, -1.0);
    let h = USER_GRADIENT_STEP;
    return k.xyy * map(p + k.xyy * h) + k.yyx * map(p + k.yyx * h) + k.yxy * map(p + k.yxy * h)
        + k.xxx * map(p + k.xxx * h);
}

// The surface's colour at p: the field file's fn colour where it has one, else the tint
// (`surface`: user_colour.wgsl or user_tint.wgsl).
fn field_colour(p: vec3f, tint: vec3f) -> vec3f {
    return surface_colour(world(p), tint);
}

fn field_step_scale(p: vec3f, f: Field) -> f32 {
    return 1.0;
}

fn field_ray_step_scale(p: vec3f, f: Field, v: vec3f, m: f32) -> f32 {
    return 1.0;
}
