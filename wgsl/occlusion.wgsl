// needs: field
// occlusion.wgsl: ambient occlusion, the effect `ambient_occlusion` (scene/effects.py).
// After Inigo Quilez's few taps along the normal: a point whose open space above it is as deep as
// the taps reach is lit in full; where the field says a surface is nearer than a tap's height,
// the shortfall darkens it.

override AMBIENT_OCCLUSION: bool;
override AO_TAPS: u32;        // map() evaluations along the normal (quality.ao_taps)
override AO_RADIUS: f32;      // the highest tap, world units: how far a surface may be and still darken
override AO_STRENGTH: f32;    // how dark a point with no open space above it gets (1: black)

// How much light reaches a surface point p of normal n, in [0, 1], and what it cost.
struct Occlusion {
    light: f32,
    evals: u32,
}

// Taps at heights h_i = AO_RADIUS i / AO_TAPS. Above a flat, open surface the field at height h is
// h itself, so h - d is how much nearer another surface is than the open space would put it.
// Nearer taps weigh more (each half the one below), and the sum is divided by what it would be if
// every tap stood on a surface (d = 0), so full occlusion is 1 whatever AO_TAPS and AO_RADIUS are.
fn occlusion(p: vec3f, n: vec3f) -> Occlusion {
    if (!AMBIENT_OCCLUSION) {
        return Occlusion(1.0, 0u);
    }
    var short = 0.0;
    var most = 0.0;
    var weight = 1.0;
    for (var i = 1u; i <= AO_TAPS; i++) {
        let h = AO_RADIUS * f32(i) / f32(AO_TAPS);
        short += weight * clamp(h - map(p + n * h), 0.0, h);
        most += weight * h;
        weight *= 0.5;
    }
    return Occlusion(1.0 - AO_STRENGTH * short / most, AO_TAPS);
}
