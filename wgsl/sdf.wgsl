// sdf.wgsl: the distance functions the fields are built from, and their gradients. A scene's
// field is its own file, wgsl/field_NAME.wgsl (scene/fields.py).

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
