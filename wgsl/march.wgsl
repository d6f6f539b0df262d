// needs: codes common field
// march.wgsl: the tracers and the normal.
// The overrides are the scene's quality and marcher (render/constants.py tracer; NORMALS, the march
// pass's only, constants.march).

override MAX_STEPS: u32;      // iterations before a ray gives up
override MAX_DIST: f32;       // a ray past it is a miss
override FIXED_STEP: f32;     // step length of the fixed-step marcher
override MARCHER: u32;        // MARCHER_SPHERE_TRACE or MARCHER_FIXED_STEP
override SAFE_STEP: bool;     // divide steps by the field's stretch (the lattice's twist)
override LIPSCHITZ: f32;      // the field's Lipschitz factor (scene/fields.py)
override RELAX: f32;          // over-relaxed sphere tracing: steps of RELAX times the safe radius
override NORMALS: u32;        // NORMALS_TETRAHEDRAL, NORMALS_CENTRAL or NORMALS_ANALYTIC

// The step bound: a step is the field's value times this, what the field's own bound allows
// (field_step_scale: the lattice divides by its twist's stretch) where the quality asks for a
// safe step, divided by the field's Lipschitz factor (scene/fields.py; 1 for a true distance).
// This bound holds in every direction: the cone march's, whose rays spread.
fn step_scale(p: vec3f, f: Field) -> f32 {
    if (!SAFE_STEP) {
        return 1.0 / LIPSCHITZ;
    }
    return field_step_scale(p, f) / LIPSCHITZ;
}

// Along one ray, of unit direction v whose moment about the z axis is m (ray_moment), the field
// may allow longer steps (field_ray_step_scale: the lattice's twist stretches less along a ray).
fn ray_step_scale(p: vec3f, f: Field, v: vec3f, m: f32) -> f32 {
    if (!SAFE_STEP) {
        return 1.0 / LIPSCHITZ;
    }
    return field_ray_step_scale(p, f, v, m) / LIPSCHITZ;
}

// |m| of the ray from o along v (ray_step_scale).
fn ray_moment(o: vec3f, v: vec3f) -> f32 {
    return abs(o.x * v.y - o.y * v.x);
}

// A ray hits where the field is below this: a share of the pixel's footprint at distance t, or
// an absolute epsilon (quality.tracing sets the slope and the floor).
fn hit_eps(t: f32) -> f32 {
    return max(frame.epsilon_slope * t, frame.epsilon_floor);
}

// The normals' finite-difference step at distance t: a share of a sample's footprint, or an
// absolute step (quality.tracing).
fn normal_step(t: f32) -> f32 {
    return max(frame.normal_epsilon_slope * t, frame.normal_epsilon_floor);
}

struct Trace {
    t: f32,        // distance along the ray, -1 for a miss
    steps: u32,    // each one map() evaluation
    d: f32,        // the field where the ray stopped
    graze: f32,    // the closest the ray came to a surface it passed, in sample footprints
    passed: f32,   // where it first passed one within PASS_NEAR footprints (1e30: nowhere)
}

const PASS_NEAR = 1.5;   // sample footprints: what Trace.passed counts as passing close

// Sphere tracing: step by the distance bound, so empty space is crossed in large jumps.
fn sphere_trace(ro: vec3f, rd: vec3f, t0: f32) -> Trace {
    return trace_of(sphere_steps(ro, rd, tracing_from(t0), MAX_STEPS));
}

// A sphere-traced ray part of the way: where it is and what it has seen, so that a later phase
// of the march (phases.wgsl) can take it up again and end where one loop would have.
struct Tracing {
    t: f32,
    step: f32,      // the step that led here
    safe: f32,      // the safe radius of the sample it left
    last: vec2f,    // the previous sample's field and distance
    falling: bool,  // the field fell at the last sample
    graze: f32,     // Trace.graze and Trace.passed so far
    passed: f32,
    steps: u32,     // each one map() evaluation
    stop: u32,      // STOP_RUNNING, or why the ray stopped
    d: f32,         // the field where it stopped
}

const STOP_RUNNING = 0u;   // out of the steps its phase gave it
const STOP_HIT = 1u;
const STOP_MISS = 2u;      // past MAX_DIST, or out of MAX_STEPS

fn tracing_from(t0: f32) -> Tracing {
    return Tracing(t0, 0.0, 0.0, vec2f(1e30, 0.0), false, 1e30, 1e30, 0u, STOP_RUNNING, 0.0);
}

fn trace_of(s: Tracing) -> Trace {
    return Trace(select(-1.0, s.t, s.stop == STOP_HIT), s.steps, s.d, s.graze, s.passed);
}

// Up to `limit` more steps of a sphere-traced ray (its whole trace for MAX_STEPS).
// Over-relaxed (Keinert et al., "Enhanced Sphere Tracing", 2014): each step is RELAX times the
// safe radius r, which is where a ray sliding along a surface (r shrinking a little each step)
// spends its steps. Such a step is sound where the sphere it lands on overlaps the last one
// (r + last r >= the step: together they cover the segment between); where they do not, a
// surface may lie between, and the ray goes back to where the plain step would have ended and
// steps on from there (relaxed again after it). A sample that landed past a surface never counts
// as a hit: its spheres cannot overlap.
// On the way it notes where the field had a local minimum (it fell, then rose again): there the
// ray passed a surface, and where that is within a pixel's footprint the pixel straddles an edge.
fn sphere_steps(ro: vec3f, rd: vec3f, start: Tracing, limit: u32) -> Tracing {
    let m = ray_moment(ro, rd);
    var s = start;
    let end = min(MAX_STEPS, s.steps + limit);
    for (; s.steps < end; s.steps++) {
        let p = ro + rd * s.t;
        let f = field(p);
        let d = f.d;
        let r = d * ray_step_scale(p, f, rd, m);
        if (RELAX > 1.0 && abs(r) + s.safe < s.step) {
            s.t -= s.step - s.safe;      // back to the plain step's end
            s.step = s.safe;
            continue;
        }
        if (d < hit_eps(s.t)) {
            return stopped(s, STOP_HIT, d);
        }
        if (s.falling && d > s.last.x) {
            let g = s.last.x / (frame.footprint * max(s.last.y, 1e-3));
            s.graze = min(s.graze, g);
            s.passed = select(s.passed, min(s.passed, s.last.y), g < PASS_NEAR);
        }
        s.falling = d < s.last.x;
        s.last = vec2f(d, s.t);
        if (s.t + r > MAX_DIST) {
            return stopped(s, STOP_MISS, d);
        }
        s.safe = r;
        s.step = r * RELAX;
        s.t += s.step;
    }
    if (s.steps == MAX_STEPS) {
        s.stop = STOP_MISS;
        s.d = 0.0;
    }
    return s;
}

// A ray stopped at the sample of step s.steps, where the field is d.
fn stopped(s: Tracing, stop: u32, d: f32) -> Tracing {
    var out = s;
    out.stop = stop;
    out.d = d;
    out.steps = s.steps + 1u;
    return out;
}

// Fixed-step ray marching: the same surface, found by walking until the field turns negative.
fn fixed_march(ro: vec3f, rd: vec3f) -> Trace {
    var t = 0.0;
    for (var i = 0u; i < MAX_STEPS; i++) {
        let d = map(ro + rd * t);
        if (d < 0.0) {
            return Trace(t, i + 1u, d, 1e30, 1e30);
        }
        t += FIXED_STEP;
        if (t > MAX_DIST) {
            return Trace(-1.0, i + 1u, d, 1e30, 1e30);
        }
    }
    return Trace(-1.0, MAX_STEPS, 0.0, 1e30, 1e30);
}

// A ray from ro along rd, from distance t0 on (where a cone march found nothing before it).
fn trace(ro: vec3f, rd: vec3f, t0: f32) -> Trace {
    if (MARCHER == MARCHER_FIXED_STEP) {
        return fixed_march(ro, rd);
    }
    return sphere_trace(ro, rd, t0);
}

struct Cone {
    t: f32,        // how far every ray of the cone may go
    steps: u32,    // each one map() evaluation
}

// Cone marching: how far every ray within a cone around rd can go before it may meet a surface.
// A ray of the cone is at most chord * t from the axis at distance t (chord: |rd' - rd| for the
// widest ray), so where the axis has a safe sphere of radius d, every ray of the cone has one of
// d - chord t: the cone advances by that while it is at least as wide as the cone itself.
fn cone_start(ro: vec3f, rd: vec3f, chord: f32) -> Cone {
    var t = 0.0;
    for (var i = 0u; i < MAX_STEPS; i++) {
        let p = ro + rd * t;
        let f = field(p);
        let free = f.d * step_scale(p, f) - chord * t;
        if (free < chord * t + hit_eps(t) || t > MAX_DIST) {
            return Cone(t, i + 1u);
        }
        t += free;
    }
    return Cone(t, MAX_STEPS);
}

// The field near a point, from finite differences: its gradient (the normal's direction) and
// its Laplacian, the sum of the surface's curvatures where the field is a distance, which grows
// large where the stencil straddles an edge.
struct Differences {
    gradient: vec3f,
    laplacian: f32,
}

// Tetrahedral differences (Quilez, "normalsSDF"): four taps at corners k of a cube, h sqrt(3)
// from p. Their weighted sum is 4 h times the gradient; since the k k^T add up to 4 I, their plain
// sum is 4 f + 2 h^2 times the Laplacian.
fn differences_tetrahedral(p: vec3f, h: f32, f: f32) -> Differences {
    let k = vec2f(1.0, -1.0);
    let a = map(p + k.xyy * h);
    let b = map(p + k.yyx * h);
    let c = map(p + k.yxy * h);
    let d = map(p + k.xxx * h);
    let g = k.xyy * a + k.yyx * b + k.yxy * c + k.xxx * d;
    return Differences(g, (a + b + c + d - 4.0 * f) / (2.0 * h * h));
}

// Central differences: six taps, two along each axis; their sum is 6 f + h^2 times the Laplacian.
fn differences_central(p: vec3f, h: f32, f: f32) -> Differences {
    let e = vec2f(h, 0.0);
    let x = vec2f(map(p + e.xyy), map(p - e.xyy));
    let y = vec2f(map(p + e.yxy), map(p - e.yxy));
    let z = vec2f(map(p + e.yyx), map(p - e.yyx));
    let g = vec3f(x.x - x.y, y.x - y.y, z.x - z.y);
    return Differences(g, (x.x + x.y + y.x + y.y + z.x + z.y - 6.0 * f) / (h * h));
}

struct Surface {
    n: vec3f,          // unit normal
    curvature: f32,    // |Laplacian|: how fast the normal turns, per unit of length
    evals: u32,        // map() evaluations of the differences: 4 taps, or 6 (analytic: 1, the gradient)
}

// The surface at a hit at distance t, where the field is f: the normal from the distance
// functions' own gradient (NORMALS_ANALYTIC, one evaluation, no curvature: nothing for specular
// anti-aliasing to widen by) or from finite differences. Where the field is flat (the gradient
// vanishes) the normal faces back along the ray.
fn surface(p: vec3f, t: f32, rd: vec3f, f: f32) -> Surface {
    if (NORMALS == NORMALS_ANALYTIC) {
        let g = gradient(p);
        let len = length(g);
        return Surface(select(-rd, g / len, len > 1e-12), 0.0, 1u);
    }
    let h = normal_step(t);
    var diff: Differences;
    if (NORMALS == NORMALS_CENTRAL) {
        diff = differences_central(p, h, f);
    } else {
        diff = differences_tetrahedral(p, h, f);
    }
    let len = length(diff.gradient);
    let taps = select(4u, 6u, NORMALS == NORMALS_CENTRAL);
    return Surface(select(-rd, diff.gradient / len, len > 1e-12), abs(diff.laplacian), taps);
}
