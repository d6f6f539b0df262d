// needs: common user
// user_colour.wgsl: the surface colour of a field file that defines fn colour(p, time): its own,
// at the world position q, in place of the tint (linear RGB, lit as the tint is).

fn surface_colour(q: vec3f, tint: vec3f) -> vec3f {
    return colour(q, frame.time);
}
