// needs: common tiles pixel stats cone_pass render_path
// march_pass.wgsl: the march pass's entry point: a workgroup a tile, an invocation a pixel, traced,
// shaded and written to the image (render_path.wgsl), its counts to the statistics.

// The march pass: a workgroup a tile of GROUP x GROUP pixels, an invocation a pixel. A dispatch
// covers the whole image, or a band of it (the Renderer may split a heavy frame into several
// submissions): its workgroups are the tiles from frame.band_origin on, so that the bands
// together render the pixels, cone marches included, and write the statistics records that one
// dispatch over the image would. A band's dispatch is (columns, rows, 1) workgroups.
@compute @workgroup_size(GROUP, GROUP)
fn main(@builtin(local_invocation_index) local: u32,
        @builtin(workgroup_id) group: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    let tile = group.xy + frame.band_origin;   // in the whole image's grid of workgroups
    begin_stats(local);
    begin_list(local);
    let start = block_start(tile, local);
    let cell = tile * GROUP + tile_pixel(local);   // of the traced grid: a pixel, or one of 2 x 2
    if (all(cell < traced_grid())) {
        let pixel = cell * stride();
        let px = render_pixel(pixel, start.t, true);
        store(pixel, px.colour);
        count_pixel(px, start.evals);
        if (px.refined) {
            enlist(pixel);
        }
        if (FILL) {
            traced[cell.y * traced_grid().x + cell.x] = px.trace;
        }
    }
    end_list(local, GROUP * GROUP);
    let grid = tile_grid();
    if (all(tile < grid)) {   // a dispatch past the image writes no record (the refine pass's follow)
        end_stats(local, tile.y * grid.x + tile.x);
    }
}
