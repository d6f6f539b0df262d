// needs: codes common march camera tiles pixel stats cone_pass render_path lanes phases finish
// march_pass.wgsl: the march pass's entry point: a workgroup a tile, an invocation a pixel, traced,
// shaded and written to the image (render_path.wgsl), its counts to the statistics.

// The march pass: a workgroup a tile of GROUP x GROUP pixels, an invocation a pixel. A dispatch
// covers the whole image, or a band of it (the Renderer may split a heavy frame into several
// submissions): its workgroups are the tiles from frame.band_origin on, so that the bands
// together render the pixels, cone marches included, and write the statistics records that one
// dispatch over the image would. A band's dispatch is (columns, rows, 1) workgroups.
// With PHASE_STEPS, a ray still running after that many steps is listed for the next phase, and
// one that hit for the shading pass (phases.wgsl); its invocation here counts only its cone.
@compute @workgroup_size(GROUP, GROUP)
fn main(@builtin(local_invocation_index) local: u32,
        @builtin(workgroup_id) group: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    let tile = group.xy + frame.band_origin;   // in the whole image's grid of workgroups
    begin_stats(local);
    begin_list(local);
    begin_runs(local);
    let start = block_start(tile, local);
    let cell = tile * GROUP + tile_pixel(local);   // of the traced grid: a pixel, or one of 2 x 2
    let invocation = (tile.y * tile_grid().x + tile.x) * GROUP * GROUP + local;
    var listing = not_listed();
    var s: Tracing;
    var rd: vec3f;
    let pixel = cell * stride();
    let traces = all(cell < traced_grid());
    if (traces && PHASE_STEPS == 0u) {
        let px = render_pixel(pixel, start.t, true);
        finish_pixel(cell, px, start.evals);
        note_lane(LANES_MARCH, invocation, px.evals);
    } else if (traces) {
        rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
        s = sphere_steps(frame.eye, rd, tracing_from(start.t), PHASE_STEPS);
        listing = listing_of(pixel, s);
    }
    let spilled = end_runs(local, 0u, SHADE_COUNT, listing);
    if (traces && PHASE_STEPS > 0u) {
        if (listing.slot == NO_SLOT || spilled) {   // stopped, or no room left: finished here
            let evals = end_ray(pixel, rd, s, 0u);
            count_pixel(cone_only(), start.evals);
            note_lane(LANES_MARCH, invocation, evals);
        } else {
            count_pixel(cone_only(), start.evals);   // the pixel's are counted where it ends
            note_lane(LANES_MARCH, invocation, evals_in(SLOT_TRACE, s.steps));
        }
    }
    end_list(local, GROUP * GROUP);
    let grid = tile_grid();
    if (all(tile < grid)) {   // a dispatch past the image writes no record (the refine pass's follow)
        end_stats(local, tile.y * grid.x + tile.x);
    }
}
