// fractal.wgsl: an endless Menger sponge, flown through along the square tunnel at its centre.
//
// Inigo Quilez's "Menger fractal" (iquilezles.org/articles/menger) and Mikael Hvidtfeldt
// Christensen's "Distance Estimated 3D Fractals" (blog.hvidtfeldts.net, part III: folding space).
// The sponge is a cube with a cross of three square tunnels cut through it, each a third of its
// width, then the same cut in each of the 20 smaller cubes left, and so on. Here the cube is
// endless: at each level space is folded into one cell of that level (the point taken to the
// nearest cell's centre), and that cell's cross is cut. The crosses are symmetric about their
// cells' faces, so the nearest cell's cross is the nearest of them all, and its distance exact.
// The solid is what is outside every level's tunnels: the field is the largest of the distances
// into them, negated (inside the solid, minus the distance to the nearest tunnel).
//
// Each level's term is a distance, and the largest of distances changes no faster than they do:
// the field is a bound with Lipschitz factor 1, exact inside the solid, and below the distance
// only in the tunnels, where they cross. A float64 sampler of its steepest slope over the
// camera's first 24 units (|x|, |y| <= 3) found 1.0000 (tests/example_fields.py's steepest_slope,
// 4 million close pairs refined about the steepest); the scene declares lipschitz = 1.0.

const HALF = 1.5;       // the half-width of the largest cells; their tunnels are a third of it
const LEVELS = 4;       // the levels of tunnels cut, each a third the size of the last

// The distance to the square bar along z of half-width w through the origin, in the xy plane.
fn bar(q: vec2f, w: f32) -> f32 {
    let d = abs(q) - w;
    return length(max(d, vec2f(0.0))) + min(max(d.x, d.y), 0.0);
}

// The distance to the cross of three bars, of half-width w, through the origin.
fn tunnels(q: vec3f, w: f32) -> f32 {
    return min(bar(q.xy, w), min(bar(q.yz, w), bar(q.zx, w)));
}

// Each level's term: the depth into the nearest of its tunnels (negative in the solid).
fn level(p: vec3f, i: i32) -> f32 {
    var cell = 2.0 * HALF;   // the period of this level's cells: the largest's, a third i times
    for (var j = 0; j < i; j++) {
        cell /= 3.0;
    }
    let q = p - cell * round(p / cell);   // from the nearest cell's centre
    return -tunnels(q, cell / 6.0);
}

fn sdf(p: vec3f, time: f32) -> f32 {
    var d = level(p, 0);
    for (var i = 1; i < LEVELS; i++) {
        d = max(d, level(p, i));
    }
    return d;
}

// The colour of the walls of the level whose tunnel the surface is: warm stone for the largest,
// cooler and darker for each smaller one.
fn colour(p: vec3f, time: f32) -> vec3f {
    var d = level(p, 0);
    var wall = 0;
    for (var i = 1; i < LEVELS; i++) {
        let e = level(p, i);
        if (e > d) {
            d = e;
            wall = i;
        }
    }
    let k = f32(wall) / f32(LEVELS - 1);
    return mix(vec3f(0.85, 0.62, 0.42), vec3f(0.25, 0.35, 0.55), k);
}
