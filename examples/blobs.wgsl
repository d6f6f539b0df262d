// blobs.wgsl: a box and two orbiting balls melted together, repeated through space, with the
// camera's path (the z axis) left clear between the columns of cells.
//
// Inigo Quilez's articles: "smooth minimum" (iquilezles.org/articles/smin), whose quadratic
// smooth minimum joins the three shapes, "distance functions" (articles/distfunctions) for the
// sphere and the rounded box, "domain repetition" (articles/sdfrepetition) for the cells, and
// "palettes" (articles/palettes) for the balls' colours, one a cell.
//
// The smooth minimum of a and b is min(a, b) - k h^2 / 4, h = max(k - |a - b|, 0) / k. Its
// derivatives are 1 - h/2 by the nearer and h/2 by the farther, which sum to 1: so it changes no
// faster than a and b do, and of two distances it is a bound with Lipschitz factor 1 (no longer a
// distance: it lies below one where the shapes melt together). It is never more than k/4 below
// min(a, b).
//
// Each cell's shape turns with the cell (the balls orbit at a phase of its own), so a point's own
// cell is not always the nearest: the field is the least of its own cell and the seven neighbours
// on its side (the nearer cell along each axis). Every shape keeps MARGIN clear of its cell's
// faces, and MARGIN >= k/4, so any cell not looked at is at least CELL / 2 away; the field is
// the least of those eight and CELL / 2, the nearest shape's bound capped at CELL / 2, which
// changes no faster than they do: Lipschitz 1. A float64 sampler of its steepest slope over the
// camera's first 24 units (|x|, |y| <= 3) at four times found 1.0000 (tests/example_fields.py's
// steepest_slope, 500,000 close pairs a time refined about the steepest); the scene declares
// lipschitz = 1.0.

const CELL = 1.6;                               // the cells' period along every axis
const OFFSET = vec3f(0.8, 0.8, 0.0);            // cell centres: the z axis runs between them
const CORE = vec3f(0.2, 0.2, 0.2);              // the rounded box's half-size
const CORE_ROUND = 0.08;                        // and the radius of its rounded edges
const BALL = 0.18;                              // the orbiting balls' radius
const ORBIT = 0.42;                             // their distance from the cell's centre
const SPIN = 0.6;                               // their angular speed, radians per second
const MELT = 0.3;                               // k: the smooth minimum's blend width
// MARGIN = CELL / 2 - (ORBIT + BALL) = 0.2 >= MELT / 4 (the rounded box lies inside the orbit)

fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = max(k - abs(a - b), 0.0) / k;
    return min(a, b) - 0.25 * k * h * h;
}

fn sdRoundBox(p: vec3f, b: vec3f, r: f32) -> f32 {
    let q = abs(p) - b + r;
    return length(max(q, vec3f(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0) - r;
}

// A number of the cell's own, smooth in its id (so float32 and float64 agree on it).
fn phase(id: vec3f) -> f32 {
    return dot(id, vec3f(1.9, 2.7, 1.3));
}

// Where the cell `id`'s first ball is from its centre (the other is opposite): on an orbit whose
// plane tilts, and whose phase starts, with the cell.
fn arm(id: vec3f, time: f32) -> vec3f {
    let a = SPIN * time + phase(id);
    let tilt = 0.7 * phase(id);
    return ORBIT * vec3f(cos(a), sin(a) * cos(tilt), sin(a) * sin(tilt));
}

fn balls(q: vec3f, id: vec3f, time: f32) -> f32 {
    let r = arm(id, time);
    return min(length(q - r), length(q + r)) - BALL;
}

// The shape of the cell `id`, at q from its centre: the core and its two balls, melted.
fn cell_shape(q: vec3f, id: vec3f, time: f32) -> f32 {
    return smin(sdRoundBox(q, CORE, CORE_ROUND), balls(q, id, time), MELT);
}

// The i-th of the eight cells sdf looks at (bit k of i: the neighbour along axis k).
fn looked_at(p: vec3f, i: u32) -> vec3f {
    let c = (p - OFFSET) / CELL;
    let id = round(c);
    let side = sign(c - id);   // towards the nearer neighbour along each axis
    return id + side * vec3f(f32(i & 1u), f32((i >> 1u) & 1u), f32(i >> 2u));
}

fn sdf(p: vec3f, time: f32) -> f32 {
    var d = 0.5 * CELL;
    for (var i = 0u; i < 8u; i++) {
        let n = looked_at(p, i);
        d = min(d, cell_shape(p - OFFSET - CELL * n, n, time));
    }
    return d;
}

// A cosine palette, a + b cos(2 pi (t + d)): warm to cool as t runs through a period.
fn palette(t: f32) -> vec3f {
    return vec3f(0.5, 0.45, 0.5) + vec3f(0.45, 0.4, 0.45) * cos(TAU * (t + vec3f(0.0, 0.15, 0.3)));
}

// The nearest cell's colours, the core's pale and its balls' from the palette, mixed as its
// smooth minimum mixes their distances (by h / 2 the farther's).
fn colour(p: vec3f, time: f32) -> vec3f {
    var best = 1e9;
    var near = vec3f(0.0);
    for (var i = 0u; i < 8u; i++) {
        let n = looked_at(p, i);
        let d = cell_shape(p - OFFSET - CELL * n, n, time);
        if (d < best) {
            best = d;
            near = n;
        }
    }
    let q = p - OFFSET - CELL * near;
    let core = sdRoundBox(q, CORE, CORE_ROUND);
    let b = balls(q, near, time);
    let h = max(MELT - abs(core - b), 0.0) / MELT;
    let ball_share = select(0.5 * h, 1.0 - 0.5 * h, b < core);
    return mix(vec3f(0.8, 0.8, 0.78), palette(0.37 * phase(near)), ball_share);
}
