// needs: common sdf
// field_lattice.wgsl: the field `lattice` (scene/fields.py): the seed's box frames, repeated,
// varied per cell and twisted about z; its gradient, and its step bound, the twist's stretch.
// The overrides are the field's [geometry] keys by their upper case (render/constants.py).

override TWIST_FREQ: f32;        // twist angle = TWIST_AMPLITUDE sin(TWIST_FREQ z) + spin
override TWIST: f32;             // the twist's amplitude, in units of pi
override TWIST_AMPLITUDE: f32 = PI * TWIST;   // in radians
// The twist's phase wrapped into [-pi, pi] before its sine and cosine, for adapters whose fast
// math is accurate only there (Metal's: render/limits.py loose_fast_math); elsewhere the phase,
// up to 2 pi + TWIST_FREQ * MAX_DIST (about 12 rad), goes in as it is.
override REDUCE_PHASE: bool;
override VARIATION: f32;         // how much the outer frame's size varies per cell
override OUTER_THICKNESS: f32;
override INNER_SIZE: f32;
override INNER_THICKNESS: f32;

// The field at a point, with what its step bound needs to know of the space around it.
struct Field {
    d: f32,
    twist_rate: f32,   // the twist's |d angle / dz| there
}

fn map(p: vec3f) -> f32 {
    return field(p).d;
}

// The field's gradient at a point, from the distance functions' own derivatives.
fn gradient(p: vec3f) -> vec3f {
    return lattice_graded(p).g;
}

// The twist's phase at local z: the origin cell's (reduced on the CPU) plus the way from it.
fn twist_phase(z: f32) -> f32 {
    let phase = origin.z_phase + TWIST_FREQ * z;
    if (REDUCE_PHASE) {
        return wrap_pi(phase);
    }
    return phase;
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
// The phase itself, up to 2 pi + TWIST_FREQ * MAX_DIST, is not reduced (that would put a
// reduction on the critical path of every map()) but where the adapter needs it (REDUCE_PHASE).
// The angle's rate of turn, A f cos(phase), takes its |cos| from the sine already at hand.
fn twist(p: vec3f) -> Twisted {
    let w = sin(twist_phase(p.z));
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
fn field(p_local: vec3f) -> Field {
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
    let rate = TWIST_AMPLITUDE * TWIST_FREQ * cos(twist_phase(p_local.z));   // alpha'(z), signed
    let xy = untwist(g.xy, twisted.turn);
    return Graded(near.d, vec3f(xy, g.z + rate * (u.y * g.x - u.x * g.y)));
}

// A vector of the twisted frame's xy back to world space: the turn by the amplitude's part
// (turn: its cos and sin) undone, then the spin's.
fn untwist(v: vec2f, turn: vec2f) -> vec2f {
    let q = vec2f(v.x * turn.x - v.y * turn.y, v.x * turn.y + v.y * turn.x);
    return vec2f(q.x * frame.spin.x - q.y * frame.spin.y, q.x * frame.spin.y + q.y * frame.spin.x);
}

// The twist turns the plane at a rate of A f cos(phase) rad per unit of z (at most A f = 0.15 pi).
// At radius r from the axis its Jacobian is a rotation times the shear [[1, k], [0, 1]],
// k = rate * r, which stretches by at most its largest singular value (k + sqrt(k^2 + 4)) / 2
// (a little over sqrt(1 + k^2)). A step of length d from p stays within radius r + d, and within
// d of p's z, where the rate is at most A f^2 d more than at p (|cos| moves no faster than its
// phase): dividing d by the stretch there keeps the step inside the region the field vouches for.
// This bound holds in every direction: the cone march's, whose rays spread.
fn field_step_scale(p: vec3f, f: Field) -> f32 {
    let reach = twist_reach(p, f);
    let k = reach.x * reach.y;
    return 2.0 / (k + sqrt(k * k + 4.0));
}

// Along one ray, of unit direction v, less is needed: only how fast the field can change along
// v. The Jacobian takes v to (R (v.xy + v.z rate w), v.z), w being p.xy turned by 90 degrees, so
// |J v|^2 = 1 + 2 v.z rate cross(p.xy, v.xy) + (v.z rate r)^2; and cross(p.xy, v.xy) is the
// same at every point of the ray: its moment about the axis, m = cross(origin.xy, v.xy). From the
// camera on the axis, m = 0, and the stretch is sqrt(1 + (v.z k)^2): steps up to 1.6 times as
// long as field_step_scale's where the twist turns fastest.
fn field_ray_step_scale(p: vec3f, f: Field, v: vec3f, m: f32) -> f32 {
    let reach = twist_reach(p, f);
    let z = abs(v.z) * reach.x;   // |v.z| rate
    return inverseSqrt(1.0 + 2.0 * z * m + (z * reach.y) * (z * reach.y));
}

// The most the twist's rate of turn can be within |d| of p, and the most the radius can be:
// r + |d|.
fn twist_reach(p: vec3f, f: Field) -> vec2f {
    let d = abs(f.d);
    let top = abs(TWIST_AMPLITUDE) * TWIST_FREQ;
    // 1e-3 of the top rate covers float32's error in |cos| near the sine's peaks
    let rate = min(f.twist_rate + top * (TWIST_FREQ * d + 1e-3), top);
    return vec2f(rate, length(p.xy) + d);
}

// The surface's colour at p: the tint from the world position (shade.wgsl), as it is.
fn field_colour(p: vec3f, tint: vec3f) -> vec3f {
    return tint;
}
