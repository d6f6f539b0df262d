// needs: codes common
// sdf.wgsl: the distance functions and the scene's map().
// The overrides are the scene's [geometry] table (Scene.geometry_constants).

override GEOMETRY: u32;          // GEOMETRY_LATTICE, or GEOMETRY_SPHERE (a single sphere)
override TWIST_FREQ: f32;        // twist angle = TWIST_AMPLITUDE sin(TWIST_FREQ z) + spin
override TWIST_AMPLITUDE: f32;
override VARIATION: f32;         // how much the outer frame's size varies per cell
override OUTER_THICKNESS: f32;
override INNER_SIZE: f32;
override INNER_THICKNESS: f32;

// Inigo Quilez's box frame: a box of half-size b with only its edges solid, e thick.
// Each of the three terms is the distance to the four edges along one axis.
fn sdBoxFrame(p_in: vec3f, b: vec3f, e: f32) -> f32 {
    let p = abs(p_in) - b;
    let q = abs(p + e) - e;
    return min(min(
        length(max(vec3f(p.x, q.y, q.z), vec3f(0.0))) + min(max(p.x, max(q.y, q.z)), 0.0),
        length(max(vec3f(q.x, p.y, q.z), vec3f(0.0))) + min(max(q.x, max(p.y, q.z)), 0.0)),
        length(max(vec3f(q.x, q.y, p.z), vec3f(0.0))) + min(max(q.x, max(q.y, p.z)), 0.0));
}

// A distance and its gradient: where the field is a distance, the surface's normal direction.
struct Graded {
    d: f32,
    g: vec3f,
}

// One of the box frame's terms, length(max(v, 0)) + min(max(v), 0): the distance to the four
// edges along one axis.
fn frame_term(v: vec3f) -> f32 {
    return length(max(v, vec3f(0.0))) + min(max(v.x, max(v.y, v.z)), 0.0);
}

// That term's gradient with respect to v: outside (some v > 0) max(v, 0) over its length;
// inside, along v's largest component.
fn frame_term_gradient(v: vec3f) -> vec3f {
    let out = max(v, vec3f(0.0));
    let largest = select(select(vec3f(0.0, 0.0, 1.0), vec3f(0.0, 1.0, 0.0), v.y >= v.z), vec3f(1.0, 0.0, 0.0),
                         v.x >= v.y && v.x >= v.z);
    return select(largest, out / max(length(out), 1e-30), max(v.x, max(v.y, v.z)) > 0.0);
}

// The term of a box frame nearest the point: its distance, its argument v and the signs of
// dv/dp that the folding's abs() took away (the gradient is s times frame_term_gradient(v)).
struct Term {
    d: f32,
    v: vec3f,
    s: vec3f,
}

fn nearer_term(a: Term, v: vec3f, s: vec3f) -> Term {
    let d = frame_term(v);
    if (d < a.d) {
        return Term(d, v, s);
    }
    return a;
}

// sdBoxFrame's nearest term: its distance is sdBoxFrame's.
fn sdBoxFrame_term(p_in: vec3f, b: vec3f, e: f32) -> Term {
    let p = abs(p_in) - b;
    let q = abs(p + e) - e;
    let sp = select(vec3f(-1.0), vec3f(1.0), p_in >= vec3f(0.0));   // d|p_in| / dp_in
    let sq = sp * select(vec3f(-1.0), vec3f(1.0), p + e >= vec3f(0.0));
    let x = vec3f(p.x, q.y, q.z);
    var t = Term(frame_term(x), x, vec3f(sp.x, sq.y, sq.z));
    t = nearer_term(t, vec3f(q.x, p.y, q.z), vec3f(sq.x, sp.y, sq.z));
    return nearer_term(t, vec3f(q.x, q.y, p.z), vec3f(sq.x, sq.y, sp.z));
}

fn sdSphere(p: vec3f, r: f32) -> f32 {
    return length(p) - r;
}

// A point in the twisted frame, and how fast the twist turns where it came from.
struct Twisted {
    p: vec3f,
    rate: f32,    // |d angle / dz|, radians per unit of z: what bounds the twist's stretch (march.wgsl)
    turn: vec2f,  // cos and sin of the amplitude's part of the angle (untwist)
}

// Twist about the z axis by pi*sin(0.15 z) + 0.25 T, as the seed's p.xy *= mat2(c, s, -s, c)
// (GLSL matrices are column-major). z is local, so the phase at the origin cell comes in reduced.
// The turn is two: the spin, whose cos and sin the frame brings (from float64), then the
// amplitude's part, A sin(phase), within [-pi, pi] for amplitudes up to pi (reduced past that).
// The phase itself, up to 2 pi + TWIST_FREQ * MAX_DIST, is not reduced: that would put a
// reduction on the critical path of every map().
// The angle's rate of turn, A f cos(phase), takes its |cos| from the sine already at hand.
fn twist(p: vec3f) -> Twisted {
    let w = sin(origin.z_phase + TWIST_FREQ * p.z);
    var a = TWIST_AMPLITUDE * w;
    if (abs(TWIST_AMPLITUDE) > PI) {
        a = wrap_pi(a);
    }
    let c = cos(a);
    let s = sin(a);
    let q = vec2f(p.x * frame.spin.x + p.y * frame.spin.y, -p.x * frame.spin.y + p.y * frame.spin.x);
    let rate = abs(TWIST_AMPLITUDE) * TWIST_FREQ * sqrt(max(1.0 - w * w, 0.0));
    return Twisted(vec3f(q.x * c + q.y * s, -q.x * s + q.y * c, p.z), rate, vec2f(c, s));
}

// The integer id of the diagonal slab floor(+-(x + y + z)) a local point lies in:
// the local floor plus the origin cell's z (or minus it, for the mirrored id), wrapping in u32.
fn slab_id(local_floor: f32, z_offset: u32) -> u32 {
    return bitcast<u32>(i32(local_floor)) + z_offset;
}

// The pulse's phase in a cell of phase offset h2 in [0, pi): frame.pulse + h2, in [-pi, pi).
fn pulse_phase(h2: f32) -> f32 {
    let x = frame.pulse + h2;
    return x - select(0.0, TAU, x >= PI);
}

// The outer frame's half-size at a twisted point: per-cell random values from integer slab ids,
// as the seed's hash(floor(+-(x + y + z))), one its size, the other its pulse's phase.
fn outer_size(p: vec3f) -> f32 {
    let s = p.x + p.y + p.z;
    let h = hash01(slab_id(floor(s), origin.z_cell));
    let h2 = PI * hash01(slab_id(floor(-s), 0u - origin.z_cell));
    return clamp(0.35 + VARIATION * h * (0.6 + 0.4 * sin(pulse_phase(h2))), 0.1, 0.46);
}

// mat2(sq, -sq, sq, sq) * p.xy, column-major: x' = sq (x + y), y' = sq (y - x): the inner frame's
// cell of 0.5, turned 45 degrees about z.
const SQ = 0.7071;

fn inner_point(p: vec3f) -> vec3f {
    let c = mod_glsl(p, 0.5) - 0.25;
    return vec3f(SQ * (c.x + c.y), SQ * (c.y - c.x), c.z);
}

// Outer frame: cell 1.0, size pulsing per cell; inner frame: cell 0.5, turned 45 degrees about z.
fn lattice(p_local: vec3f) -> Field {
    let twisted = twist(p_local);
    let p = twisted.p;
    let d1 = sdBoxFrame(mod_glsl(p, 1.0) - 0.5, vec3f(outer_size(p)), OUTER_THICKNESS);
    let d2 = sdBoxFrame(inner_point(p), vec3f(INNER_SIZE), INNER_THICKNESS);
    return Field(min(d1, d2), twisted.rate);
}

// The lattice's distance with its gradient, by the chain rule: the frames' gradients in the
// twisted frame (the repetition's Jacobian is 1, the cell's size is constant within it, the inner
// frame's turn is K = [[SQ, SQ, 0], [-SQ, SQ, 0], [0, 0, 1]], so its gradient goes back by K^T),
// then back through the twist. The twist turns p.xy by -alpha(z) (alpha the amplitude's part plus
// the spin) into u, so its Jacobian is that turn in xy, and d u / dz = alpha'(z) (u.y, -u.x): the
// gradient in world space is the turn undone on g.xy, and g.z + alpha' (u.y g.x - u.x g.y).
fn lattice_graded(p_local: vec3f) -> Graded {
    let twisted = twist(p_local);
    let u = twisted.p;
    let outer = sdBoxFrame_term(mod_glsl(u, 1.0) - 0.5, vec3f(outer_size(u)), OUTER_THICKNESS);
    let inner = sdBoxFrame_term(inner_point(u), vec3f(INNER_SIZE), INNER_THICKNESS);
    // only the nearer frame's nearest term is differentiated
    let in_inner = inner.d < outer.d;
    var near = outer;
    if (in_inner) {
        near = inner;
    }
    var g = near.s * frame_term_gradient(near.v);
    if (in_inner) {
        g = vec3f(SQ * (g.x - g.y), SQ * (g.x + g.y), g.z);
    }
    let rate = TWIST_AMPLITUDE * TWIST_FREQ * cos(origin.z_phase + TWIST_FREQ * p_local.z);   // alpha'(z), signed
    let xy = untwist(g.xy, twisted.turn);
    return Graded(near.d, vec3f(xy, g.z + rate * (u.y * g.x - u.x * g.y)));
}

// A vector of the twisted frame's xy back to world space: the turn by the amplitude's part
// (turn: its cos and sin) undone, then the spin's.
fn untwist(v: vec2f, turn: vec2f) -> vec2f {
    let q = vec2f(v.x * turn.x - v.y * turn.y, v.x * turn.y + v.y * turn.x);
    return vec2f(q.x * frame.spin.x - q.y * frame.spin.y, q.x * frame.spin.y + q.y * frame.spin.x);
}

// The sphere of the seed's first figures: radius 1, centred at (0, 0, 3), two units in front
// of a camera at the origin.
fn sphere_scene(p_local: vec3f) -> f32 {
    let z = f32(bitcast<i32>(origin.z_cell));
    return sdSphere(p_local + vec3f(0.0, 0.0, z) - vec3f(0.0, 0.0, 3.0), 1.0);
}

// The field at a point, with what the tracer's step bound needs to know of the space around it.
struct Field {
    d: f32,
    twist_rate: f32,   // the twist's |d angle / dz| there (0: no twist)
}

fn field(p: vec3f) -> Field {
    if (GEOMETRY == GEOMETRY_SPHERE) {
        return Field(sphere_scene(p), 0.0);
    }
    return lattice(p);
}

fn map(p: vec3f) -> f32 {
    return field(p).d;
}

// The field's gradient at a point, from the distance functions' own derivatives.
fn gradient(p: vec3f) -> vec3f {
    if (GEOMETRY == GEOMETRY_SPHERE) {
        let z = f32(bitcast<i32>(origin.z_cell));
        return p + vec3f(0.0, 0.0, z) - vec3f(0.0, 0.0, 3.0);
    }
    return lattice_graded(p).g;
}
