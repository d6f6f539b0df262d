// needs: codes common field march pixel
// antialias.wgsl: anti-aliasing's parts: the edge test of adaptive anti-aliasing, the rotated grid
// of samples over a pixel, and a pixel's sum of its samples.

override SAMPLES_SIDE: u32;   // anti-aliasing: a SAMPLES_SIDE x SAMPLES_SIDE grid per pixel
override ANTIALIAS: u32;      // ANTIALIAS_OFF, ANTIALIAS_ADAPTIVE or ANTIALIAS_FULL

const EDGE_GRAZE = 1.0;   // adaptive: footprints a passed surface may come within
const EDGE_LIFT = 0.2;    // adaptive: how far off the face the tangent taps may be
const EDGE_TAPS = 4u;     // map() evaluations of face_ends

// Whether the ray passed within EDGE_GRAZE pixel footprints of a surface (graze is in sample
// footprints).
fn grazed(tr: Trace) -> bool {
    return tr.graze < EDGE_GRAZE * f32(SAMPLES_SIDE);
}

// Adaptive anti-aliasing's test at a hit p, t along the ray, with normal n and the field d there:
// whether a crease crosses the pixel.
fn test_crease(out: ptr<function, Sample>, p: vec3f, n: vec3f, t: f32, d: f32) {
    let crease = face_ends(p, n, t, d);
    (*out).edge = (*out).edge || crease;
    (*out).evals[SLOT_ANTIALIAS] = EDGE_TAPS;
}

// Whether the face p lies on, t along the ray, ends within the pixel: on a flat face the field
// stays what it is at p (d: the hit lies within the hit epsilon of the face, not on it) along
// the plane through p parallel to the face, so four taps r (half the pixel's width) away in it
// move more than EDGE_LIFT r only where an edge, a crease or the face's end lies within the pixel.
fn face_ends(p: vec3f, n: vec3f, t: f32, d: f32) -> bool {
    let r = 0.5 * frame.footprint * f32(SAMPLES_SIDE) * t;
    let u = normalize(cross(n, select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(n.x) > 0.7)));
    let v = cross(n, u);
    let lift = max(max(abs(map(p + r * u) - d), abs(map(p - r * u) - d)),
                   max(abs(map(p + r * v) - d), abs(map(p - r * v) - d)));
    return lift > EDGE_LIFT * r;
}

// Sample k of an n x n grid over the pixel, turned by atan(1/2) (26.6 degrees) so that no two
// samples share a row or a column (the rotated grid; for n = 2, offsets of 1/8 and 3/8).
fn grid_offset(k: u32, n: u32) -> vec2f {
    let g = (vec2f(f32(k % n), f32(k / n)) + 0.5) / f32(n) - 0.5;
    let c = 0.894427191;   // cos(atan(1/2)) = 2 / sqrt(5)
    let s = 0.447213595;   // sin(atan(1/2)) = 1 / sqrt(5)
    return vec2f(c * g.x - s * g.y, s * g.x + c * g.y);
}

fn add_sample(px: ptr<function, Pixel>, s: Sample) {
    (*px).colour += s.colour;
    (*px).steps += s.steps;
    (*px).max_steps = max((*px).max_steps, s.steps);
    (*px).rays += u32(s.traced);
    if (COUNT_STATS) {
        for (var i = 0u; i < EVAL_SLOTS; i++) {   // (a pointer to the member trips naga's SPIR-V writer)
            (*px).evals[i] += s.evals[i];
        }
    }
}
