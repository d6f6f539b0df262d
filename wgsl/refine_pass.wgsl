// needs: codes common tiles pixel stats render_path fill_pass
// refine_pass.wgsl: the refine pass, after the march pass (and the fill pass): the pixels listed
// for it, traced again.

// The refine pass: the listed pixels, each the mean of the rotated grid, its evaluations all
// anti-aliasing's. Its workgroups' counts fill the stats from the end backwards, after the march
// pass's (the Renderer clears them each frame, since fewer workgroups may run than last time).
// A list longer than REFINE_GROUPS workgroups is taken in turns: workgroup g takes groups g,
// g + n, g + 2n ... of it (n the workgroups dispatched).
@compute @workgroup_size(REFINE_GROUP)
fn refine_main(@builtin(global_invocation_id) gid: vec3u,
               @builtin(local_invocation_index) local: u32,
               @builtin(workgroup_id) group: vec3u,
               @builtin(num_workgroups) groups: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    begin_stats(local);
    let count = atomicLoad(&refine.count);
    for (var k = gid.x; k < count; k += groups.x * REFINE_GROUP) {
        let i = refine.pixels[k];
        let width = u32(frame.march_size.x);
        let pixel = vec2u(i % width, i / width);
        var px: Pixel;
        if (FILL) {
            px = render_pixel(pixel, fill_start(pixel), false);   // one the fill pass could not spare
            px.refined = true;   // the stats' refined: the pixels traced here
        } else {
            px = render_grid(pixel, 0.0);
            px.refined = false;   // counted once, by the march pass
            px.evals = evals_in(SLOT_ANTIALIAS, total_evals(px.evals));
        }
        store(pixel, px.colour);
        count_pixel(px, 0u);
    }
    end_stats(local, arrayLength(&stats) - 1u - group.x);
}
