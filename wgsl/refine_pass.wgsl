// needs: codes common march camera tiles pixel stats render_path antialias fill_pass lanes phases finish
// refine_pass.wgsl: the refine pass, after the march pass (and the fill pass): the pixels listed
// for it, traced again.

// The refine pass: the listed pixels, each traced again: with adaptive anti-aliasing the mean of
// the rotated grid, its evaluations all anti-aliasing's; with FILL a ray (or a grid at an edge:
// EDGE_SIDE). Its workgroups' counts fill the stats from the end backwards, after the march
// pass's (the Renderer clears them each frame, since fewer workgroups may run than last time).
// A list longer than REFINE_GROUPS workgroups is taken in turns: workgroup g takes groups g,
// g + n, g + 2n ... of it (n the workgroups dispatched).
// With FILL, each listed pixel is one ray (or a grid: EDGE_SIDE); with PHASE_STEPS too, a ray
// still running after that many steps, or one that hit, is listed for round 1 of the phases
// (phases.wgsl), as the march pass's rays are for round 0 (a grid is traced in one go).
@compute @workgroup_size(REFINE_GROUP)
fn refine_main(@builtin(local_invocation_index) local: u32,
               @builtin(workgroup_id) group: vec3u,
               @builtin(num_workgroups) groups: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    begin_stats(local);
    let count = listed_for_refining(local);
    for (var first = group.x * REFINE_GROUP; first < count; first += groups.x * REFINE_GROUP) {
        begin_runs(local);
        let k = first + local;
        var listing = not_listed();
        var s: Tracing;
        var pixel: vec2u;
        var rd: vec3f;
        if (k < count) {
            let i = refine.pixels[k];
            let width = u32(frame.march_size.x);
            pixel = vec2u(i % width, i / width);
            if (FILL && PHASE_STEPS > 0u && EDGE_SIDE == 1u) {
                rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
                s = sphere_steps(frame.eye, rd, tracing_from(fill_start(pixel)), PHASE_STEPS);
                listing = listing_of(pixel, s);
            } else {
                let px = refined_pixel(pixel);
                finish_refined(pixel, px);
                note_lane(LANES_REFINE, k, px.evals);
            }
        }
        let spilled = end_runs(local, ROUND_COUNTS, ROUND_COUNTS + SHADE_COUNT, listing);
        if (k < count && FILL && PHASE_STEPS > 0u && EDGE_SIDE == 1u) {
            if (listing.slot == NO_SLOT || spilled) {   // stopped, or no room left: finished here
                note_lane(LANES_REFINE, k, end_ray(pixel, rd, s, 1u));
            } else {
                count_pixel(cone_only(), 0u);
                note_lane(LANES_REFINE, k, evals_in(SLOT_TRACE, s.steps));
            }
        }
    }
    end_stats(local, arrayLength(&stats) - 1u - group.x);
}

// The pixels listed, the same for every invocation of the workgroup.
var<workgroup> refine_count: u32;

fn listed_for_refining(local: u32) -> u32 {
    if (local == 0u) {
        refine_count = atomicLoad(&refine.count);
    }
    return workgroupUniformLoad(&refine_count);
}

// A listed pixel traced again in one go: with FILL one ray (one the fill pass could not spare),
// or a grid of EDGE_SIDE x EDGE_SIDE where the pixels at an edge get one (the traced ones too);
// else the rotated grid of anti-aliasing.
fn refined_pixel(pixel: vec2u) -> Pixel {
    if (FILL && EDGE_SIDE > 1u) {
        return render_grid(pixel, fill_start(pixel), EDGE_SIDE);
    }
    if (FILL) {
        return render_pixel(pixel, fill_start(pixel), false);
    }
    var px = render_grid(pixel, 0.0, SAMPLES_SIDE);
    px.evals = evals_in(SLOT_ANTIALIAS, total_evals(px.evals));
    return px;
}
