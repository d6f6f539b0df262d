// needs: common field march camera tiles pixel cone_pass
// fill_pass.wgsl: the fill pass, after the march pass with FILL: the pixels between the traced
// ones, filled in or listed for the refine pass to trace, and where such a ray may start.

override FILL_CONTRAST: f32;  // fill: trace a pixel it cannot fill in where its neighbours differ more
override FILL_GRAZES: bool;   // and where a neighbour's ray passed a surface short of its hit

const EDGE = 2.0;          // fill: a spread past any FILL_CONTRAST
const FILL_TURN = 0.985;   // fill: two traced pixels face one way where their normals are within 10 degrees,
const FILL_SEAM = 0.25;    // and a face is there between them where the field is within this many footprints of 0

// The fill pass, after the march pass (with FILL): an invocation a traced pixel, 2 c for cell c,
// which fills in the three untraced pixels right of it, below it and between. Each takes the mean
// of the traced pixels about it (left and right, above and below, or the four diagonal ones) where
// their colours agree within FILL_CONTRAST, tone-mapped; where they do not (an edge, a crease, a
// highlight's peak), the refine pass traces it. This is adaptive sampling by contrast (Whitted
// 1980, Mitchell 1987): smooth regions cost a quarter of the rays, and every pixel where the
// picture changes faster than the tolerance is traced. What colours cannot show is a thin seam
// between two traced pixels on one face (a sliver of another face, seen through the joint of two
// bars): where both face one way, the field is probed where the untraced pixel's ray meets the plane.
@compute @workgroup_size(GROUP, GROUP)
fn fill_main(@builtin(global_invocation_id) gid: vec3u, @builtin(local_invocation_index) local: u32) {
    if (!FILL) {
        return;
    }
    begin_list(local);
    if (all(gid.xy < traced_grid())) {
        fill_cell(gid.xy);
    }
    end_list(local, GROUP * GROUP);
}

// The three untraced pixels of traced pixel `cell` (the fill pass's invocation).
fn fill_cell(cell: vec2u) {
    let grid = traced_grid();
    origin = Origin(frame.z_cell, frame.z_phase);
    let pixel = 2u * cell;
    let more = pixel + 1u < vec2u(frame.march_size);   // an untraced pixel right of it, below it
    let past = cell + 1u < grid;                        // and a traced pixel past that one
    let a = seen(cell);
    var right = a;   // a where there is none past it
    var below = a;
    var corner = a;
    if (past.x) {
        right = seen(cell + vec2u(1u, 0u));
    }
    if (past.y) {
        below = seen(cell + vec2u(0u, 1u));
    }
    if (all(past)) {
        corner = seen(cell + 1u);
    }
    if (EDGE_SIDE > 1u && differs(a, right, below, corner, cell)) {
        enlist(pixel);   // the traced pixel itself, traced again as a grid
    }
    // an untraced pixel at the right or bottom edge, with no traced pixel past it, is traced; the
    // one between four is traced where a seam was found right of a or below it (fill_between)
    var seams = false;
    if (more.x) {
        let s = select(EDGE, spread(a.tone, right.tone, a.tone), past.x);
        seams = fill(pixel + vec2u(1u, 0u), 0.5 * (a.tone + right.tone), s, a, right);
    }
    if (more.y) {
        let s = select(EDGE, spread(a.tone, below.tone, a.tone), past.y);
        seams = fill(pixel + vec2u(0u, 1u), 0.5 * (a.tone + below.tone), s, a, below) || seams;
    }
    if (all(more)) {
        let s = max(spread(a.tone, right.tone, below.tone), spread(corner.tone, right.tone, below.tone));
        let mean = 0.25 * (a.tone + right.tone + below.tone + corner.tone);
        let grazed = a.grazed || right.grazed || below.grazed || corner.grazed;
        fill_between(pixel + 1u, mean, select(EDGE, s, all(past)) > FILL_CONTRAST || seams || grazed);
    }
}

// A traced pixel, as the fill pass compares it: its colour tone-mapped (c / (1 + c), so that a
// contrast means alike in dark and bright regions alike), and its hit's plane.
struct Seen {
    tone: vec3f,
    n: vec3f,
    plane: f32,
    grazed: bool,   // with FILL_GRAZES: its ray passed a surface short of its hit (Traced.near)
}

fn seen(cell: vec2u) -> Seen {
    let i = cell.y * traced_grid().x + cell.x;
    let c = traced[i].colour;
    var s = Seen(c / (1.0 + c), vec3f(0.0), 0.0, FILL_GRAZES && traced[i].near < 0.0);
    if (FILL_SEAMS) {   // else nothing reads them
        s.n = planes[i].n;
        s.plane = planes[i].plane;
    }
    return s;
}

// Whether traced pixel a (of `cell`) differs by more than FILL_CONTRAST from any traced pixel
// about it: the right, below and corner ones its invocation read (a where there is none), and
// the five left of and above it. Then an edge crosses a's pixel or the untraced ones beside it,
// and with EDGE_SIDE > 1 a's own ray is not enough.
fn differs(a: Seen, right: Seen, below: Seen, corner: Seen, cell: vec2u) -> bool {
    var most = max(max(spread(a.tone, right.tone, a.tone), spread(a.tone, below.tone, a.tone)),
                   spread(a.tone, corner.tone, a.tone));
    var before = array<vec2i, 5>(vec2i(-1, -1), vec2i(0, -1), vec2i(1, -1), vec2i(-1, 0), vec2i(-1, 1));
    let grid = vec2i(traced_grid());
    for (var k = 0u; k < 5u; k++) {
        let c = vec2i(cell) + before[k];
        if (all(c >= vec2i(0)) && all(c < grid)) {
            most = max(most, spread(a.tone, seen(vec2u(c)).tone, a.tone));
        }
    }
    return most > FILL_CONTRAST;
}

// How far apart three tone-mapped colours are: the most any channel spans.
fn spread(a: vec3f, b: vec3f, c: vec3f) -> f32 {
    let d = max(max(a, b), c) - min(min(a, b), c);
    return max(d.x, max(d.y, d.z));
}

// Whether the traced pixels a and b, facing one way (normals within 10 degrees), part where the
// ray of the untraced pixel between them meets no face on a's plane or on b's: the field where it
// crosses either is more than FILL_SEAM footprints from 0. That finds a seam between two coplanar
// faces, and a step between two parallel ones, where their colours could agree; misses have no
// normal.
fn seam(a: Seen, b: Seen, pixel: vec2u) -> bool {
    if (!FILL_SEAMS || dot(a.n, b.n) < FILL_TURN) {
        return false;
    }
    let rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
    return off_face(rd, a) || off_face(rd, b);
}

// Whether the ray rd from the eye meets no face where it crosses the plane of what s saw (between
// two rays that meet a plane, it does too).
fn off_face(rd: vec3f, s: Seen) -> bool {
    let t = s.plane / dot(rd, s.n);
    return abs(map(frame.eye + rd * t)) > FILL_SEAM * frame.footprint * t;
}

// An untraced pixel beside a, across from b: the mean of the traced pixels about it (tone-mapped,
// mapped back), or listed to be traced where their colours' spread passes FILL_CONTRAST, a seam
// parts a and b, or (FILL_GRAZES) either's ray passed a surface short of its hit: a bar thinner
// than the traced pixels' spacing, between them, that neither colour shows. Whether a seam listed it.
fn fill(pixel: vec2u, mean: vec3f, spread: f32, a: Seen, b: Seen) -> bool {
    if (spread > FILL_CONTRAST || a.grazed || b.grazed) {
        enlist(pixel);
        return false;
    }
    let parted = seam(a, b, pixel);
    fill_between(pixel, mean, parted);
    return parted;
}

// An untraced pixel: listed to be traced, or the mean of the traced pixels about it. The one
// between four is not probed: a seam through it that misses the pixels right of a and below it
// (both probed) crosses one of the four traced pixels about it, whose colour then differs. That
// is two of a cell's six map() calls fewer, which llvmpipe, running both sides of every branch,
// would pay for every pixel the fill pass takes.
fn fill_between(pixel: vec2u, mean: vec3f, listed: bool) {
    if (listed) {
        enlist(pixel);
    } else {
        store(pixel, mean / (1.0 - mean));
    }
}

// Where a ray the fill pass could not spare may start. A surface this ray meets lies within a
// pixel or so of its traced neighbours' rays (the cells about it): they hit it, or passed it
// within PASS_NEAR footprints. So it may start a little before the nearest that came to any of
// them; with no traced neighbour past it, where its block's cone stopped.
fn fill_start(pixel: vec2u) -> f32 {
    let cone = cone_stop_at(pixel / 2u);
    let lo = pixel / 2u;
    let odd = pixel % 2u;
    if (any(2u * (lo + odd) >= vec2u(frame.march_size))) {
        return cone;
    }
    var nearest = MAX_DIST;
    for (var k = 0u; k < 4u; k++) {
        let cell = lo + vec2u(k % 2u, k / 2u) * odd;   // the four diagonal cells, or two twice
        nearest = min(nearest, abs(traced[cell.y * traced_grid().x + cell.x].near));
    }
    return max(cone, FILL_PULLBACK * nearest);
}
const FILL_PULLBACK = 0.9;   // fill: a traced pixel's ray starts at this share of the nearest
