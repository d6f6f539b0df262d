// needs: common march shade tiles pixel stats render_path
// finish.wgsl: where a traced pixel goes once its ray has stopped and it is shaded: the image, the
// statistics, the refine list and the fill pass's record; the same from the march pass, the refine
// pass or a phase after either (phases.wgsl).

// A traced pixel of the march pass, or of a phase after it: written, counted (with its cone's
// evaluations, where its invocation counts a cone), listed for the refine pass where it found an
// edge, and kept for the fill pass.
fn finish_pixel(cell: vec2u, px: Pixel, cone_evals: u32) {
    let pixel = cell * stride();
    store(pixel, px.colour);
    count_pixel(px, cone_evals);
    if (px.refined) {
        enlist(pixel);
    }
    if (FILL) {
        keep_traced(cell.y * traced_grid().x + cell.x, px.trace);
    }
}

// A pixel that counts nothing of its own: its invocation's cone evaluations alone.
fn cone_only() -> Pixel {
    return Pixel(vec3f(0.0), 0u, 0u, 0u, false, Evals(), Traced(vec3f(0.0), 1e30, vec3f(0.0), 0.0));
}

// A pixel of the refine pass, or of the phases after it: written and counted. With FILL its
// traced pixel is counted as the refine pass's (the stats' refined); without, as the march pass
// counted it once already.
fn finish_refined(pixel: vec2u, px: Pixel) {
    var counted = px;
    counted.refined = FILL;
    store(pixel, px.colour);
    count_pixel(counted, 0u);
}

// A ray of round `round` at the end of its phase, not listed: traced on to its end if it is still
// running (its list was full), then shaded and finished; its evaluations.
fn end_ray(pixel: vec2u, rd: vec3f, s: Tracing, round: u32) -> Evals {
    var done = s;
    if (done.stop == STOP_RUNNING) {
        done = sphere_steps(frame.eye, rd, s, MAX_STEPS);
    }
    return end_pixel(pixel, pixel_of(sample_of(rd, trace_of(done), round == 0u, UNMARCHED)), round);
}

// A finished pixel of round `round`: the march pass's (finish_pixel), or the refine pass's
// (finish_refined); its evaluations.
fn end_pixel(pixel: vec2u, px: Pixel, round: u32) -> Evals {
    if (round == 0u) {
        finish_pixel(pixel / stride(), px, 0u);
    } else {
        finish_refined(pixel, px);
    }
    return px.evals;
}
