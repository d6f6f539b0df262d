// needs: codes common march shade occlusion legend camera pixel antialias
// render_path.wgsl: a pixel of the march pass: its ray (or a grid of n x n rays) from the eye,
// traced from where its block's cone stopped, and shaded.

// A pixel: the mean of the rotated grid with ANTIALIAS_FULL, else the sample at its centre; with
// ANTIALIAS_ADAPTIVE, a centre sample that finds an edge crossing the pixel lists it for refining
// (where find_edges: the march pass's pixels). What the centre sample saw is kept for the fill pass.
fn render_pixel(pixel: vec2u, t0: f32, find_edges: bool) -> Pixel {
    var px = Pixel(vec3f(0.0), 0u, 0u, 0u, false, Evals(), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
    if (VIEW == VIEW_STEP_COST) {
        let key = legend(pixel);
        if (key.covers) {
            px.colour = key.colour;
            return px;
        }
    }
    if (ANTIALIAS == ANTIALIAS_FULL) {
        return render_grid(pixel, t0, SAMPLES_SIDE);
    }
    return pixel_of(render_sample(screen_uv(pixel, vec2f(0.0)), t0, find_edges));
}

// A pixel from its centre sample: listed for refining where an edge crosses it (with
// ANTIALIAS_ADAPTIVE), and what the sample saw kept for the fill pass.
fn pixel_of(centre: Sample) -> Pixel {
    var px = Pixel(vec3f(0.0), 0u, 0u, 0u, false, Evals(), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
    add_sample(&px, centre);
    px.refined = ANTIALIAS == ANTIALIAS_ADAPTIVE && centre.edge;
    // a hit at t = 0 (an eye inside the solid) is a hit: the fill's rays start there too
    let hit = centre.t >= 0.0;
    let near = select(centre.passed, min(centre.t, centre.passed), hit);
    let short = centre.passed < min(select(1e30, centre.t, hit), 1e30);   // passed one short of its hit
    px.trace = Traced(centre.colour, select(near, -near, short), centre.n, centre.t * dot(centre.ray, centre.n));
    return px;
}

// One ray through the screen point uv, traced from t0: its colour, what it cost, and where
// find_edges, whether an edge crosses its pixel.
fn render_sample(uv: vec2f, t0: f32, find_edges: bool) -> Sample {
    if (VIEW == VIEW_SDF_SLICE) {
        let none = vec3f(0.0);
        return Sample(slice_view(uv), 0u, false, false, Evals(), -1.0, 1e30, none, none);   // no ray
    }
    let rd = camera_ray(uv);
    return sample_of(rd, trace(frame.eye, rd, t0), find_edges, UNMARCHED);
}

// The sample of a ray along rd from the eye, once traced (tr): its colour, what it cost, and
// where find_edges, whether an edge crosses its pixel. The thickness behind its hit is `given`
// where it was marched apart (phase_pass.wgsl thick_main), else (UNMARCHED) marched here.
fn sample_of(rd: vec3f, tr: Trace, find_edges: bool, given: Thickness) -> Sample {
    let evals = evals_in(SLOT_TRACE, tr.steps);
    var out = Sample(BACKGROUND, tr.steps, true, grazed(tr), evals, tr.t, tr.passed, vec3f(0.0), rd);
    if (VIEW == VIEW_STEP_COST) {
        out.colour = cost_colour(tr.steps);
        out.edge = false;
        return out;
    }
    if (tr.t < 0.0) {
        return out;
    }
    let p = frame.eye + rd * tr.t;
    let s = surface(p, tr.t, rd, tr.d);
    out.evals[SLOT_NORMAL] = s.evals;
    out.n = s.n;
    if (find_edges && ANTIALIAS == ANTIALIAS_ADAPTIVE) {
        test_crease(&out, p, s.n, tr.t, tr.d);
    }
    if (VIEW == VIEW_NORMALS) {
        out.colour = 0.5 + 0.5 * s.n;
        return out;
    }
    var inside = given;
    if (inside.evals == UNMARCHED.evals) {
        inside = thickness(p, rd, tr.d);
    }
    let open = occlusion(p, s.n);
    out.colour = shade(p, rd, tr.t, s, inside.length, open.light);
    out.evals[SLOT_THICKNESS] = inside.evals;
    out.evals[SLOT_OCCLUSION] = open.evals;
    return out;
}

// The mean of the n x n samples on the rotated grid over a pixel, their rays from t0 on.
fn render_grid(pixel: vec2u, t0: f32, n: u32) -> Pixel {
    var px = Pixel(vec3f(0.0), 0u, 0u, 0u, false, Evals(), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
    for (var k = 0u; k < n * n; k++) {
        add_sample(&px, render_sample(screen_uv(pixel, grid_offset(k, n)), t0, true));
    }
    px.colour /= f32(n * n);
    return px;
}
