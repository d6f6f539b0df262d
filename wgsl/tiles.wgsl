// needs: common
// tiles.wgsl: the march pass's workgroups: tiles of GROUP x GROUP pixels in blocks of 4 x 2, over
// every pixel, or with FILL one of each 2 x 2 (the traced grid).

override GROUP: u32;          // workgroups of GROUP x GROUP pixels (march_pass.py GROUP)
override FILL: bool;          // trace one pixel of each 2 x 2 first, and fill in the rest (fill_main)

// The image's grid of workgroups: columns and rows of GROUP x GROUP tiles covering the pixels
// the march pass traces (march_pass.py MarchPass.groups for one dispatch). Record y * columns + x
// of the statistics is tile (x, y)'s.
fn tile_grid() -> vec2u {
    return (traced_grid() + GROUP - 1u) / GROUP;
}

// The pixels the march pass traces: every one, or with FILL the even columns of the even rows
// (pixel 2 c for cell c), the rest left to the fill pass.
fn traced_grid() -> vec2u {
    return (vec2u(frame.march_size) + stride() - 1u) / stride();
}

fn stride() -> u32 {
    return select(1u, 2u, FILL);
}

const BLOCK = 8u;   // pixels a block, 4 x 2: a tile has GROUP * GROUP / BLOCK blocks

// The pixel of its tile an invocation takes: each run of BLOCK invocations covers a 4 x 2 block
// rather than a row of 8. A CPU driver runs 8 invocations at a time in one SIMD register (lavapipe
// on AVX2), each loop as long as its slowest lane; neighbours in a block take more alike numbers
// of steps than neighbours along a row.
fn tile_pixel(local: u32) -> vec2u {
    let block = local / BLOCK;
    let lane = local % BLOCK;
    let blocks_across = GROUP / 4u;
    return vec2u((block % blocks_across) * 4u + lane % 4u, (block / blocks_across) * 2u + lane / 4u);
}

fn tile_blocks() -> u32 {
    return GROUP * GROUP / BLOCK;
}
