// user_tint.wgsl: the surface colour of a field file that defines no fn colour of its own: the
// tint from the world position every field has (shade.wgsl).

fn surface_colour(q: vec3f, tint: vec3f) -> vec3f {
    return tint;
}
