// gyroid.wgsl: a gyroid's walls, with a tunnel along the z axis for the camera to fly through.
//
// The gyroid g(q) = sin(q.x) cos(q.y) + sin(q.y) cos(q.z) + sin(q.z) cos(q.x) is no distance: its
// gradient is sqrt(3) long at q = 0, and no longer at two million random points (1.732 at the
// steepest). The scene file declares lipschitz = 1.75 for it, and the tracer steps by the value
// over that. The walls are where |g| is below WALL; scaling space by CELL scales the distance
// back by 1 / CELL, and the tunnel is carved out of them with max().

const CELL = 3.0;     // gyroid periods per 2 pi world units
const WALL = 0.35;    // half the walls' thickness, in g
const TUNNEL = 0.6;   // the radius of the open tunnel about the z axis

fn gyroid(q: vec3f) -> f32 {
    return dot(sin(q), cos(q.yzx));
}

fn sdf(p: vec3f, time: f32) -> f32 {
    let q = p * CELL + vec3f(0.0, 0.0, 0.2 * time);
    let walls = (abs(gyroid(q)) - WALL) / CELL;
    let tunnel = TUNNEL - length(p.xy);   // inside it, negative: carved out of the walls
    return max(walls, tunnel);
}
