// needs: common field march
// shade.wgsl: lighting, the thickness march, colour and the debug views.
// Every effect is an override constant, its name in upper case (render/constants.py): a disabled
// one is folded out by the compiler.

override LAMBERT: bool;
override GGX: bool;
override TRANSLUCENCY: bool;
override COLOUR: bool;
override FOG: bool;
override VIEW: u32;           // VIEW_SHADED, VIEW_SDF_SLICE, VIEW_NORMALS or VIEW_STEP_COST
override ROUGHNESS: f32;
override SPECULAR_AA: f32;    // how much the normal's turn across a pixel widens GGX (0: off)
override SPECULAR_FOOTPRINT: f32;   // the share of GGX taken a pixel about the hit (0: off)
override FOG_DENSITY: f32;
override THICK_STEPS: u32;    // steps of the thickness march
override THICK_STEP: f32;     // the thickness march's shortest step inside the solid
override SLICE_SCALE: f32;    // half-height of the SDF slice view, in world units
override COST_SCALE: u32;     // march steps at full brightness in the cost views
override DRIFT_Z: f32;        // the colour's z weight; camera.py reduces DRIFT_Z * z_cell

const F0 = 0.6;                      // metal: a bright specular colour at normal incidence
const ABSORPTION = 15.0;             // how fast light dies inside the solid, per unit of thickness
const TRANSLUCENCY_GAIN = 0.3;
const TAP_REACH = 1.0;               // footprint_ggx's points, pixels away (half a pixel keeps fewer glints)
const LIGHT_FALLOFF = 0.35;          // 1 / (1 + k d^2)
const BACKGROUND = vec3f(0.015, 0.02, 0.035);
const BLUE = vec3f(0.18, 0.42, 1.0);

fn lambert(n: vec3f, l: vec3f) -> f32 {
    return max(dot(n, l), 0.0);
}

// GGX microfacet specular in the form that needs only dot(L, H) for the Fresnel and visibility
// terms (John Hable's optimisation on Filmic Worlds): D * F * Vis * N.L.
// a2 is the GGX alpha squared (alpha = roughness^2).
fn ggx(n: vec3f, v: vec3f, l: vec3f, a2: f32, f0: f32) -> f32 {
    let h = normalize(v + l);
    let n_l = max(dot(n, l), 0.0);
    let l_h = clamp(dot(l, h), 0.0, 1.0);   // rounding takes it past 1 where v meets l: pow's NaN
    let n_h = max(dot(n, h), 0.0);
    let denom = n_h * n_h * (a2 - 1.0) + 1.0;
    let d = a2 / (PI * denom * denom);
    let f = f0 + (1.0 - f0) * pow(1.0 - l_h, 5.0);
    let k2 = 0.25 * a2;                                  // k = a / 2
    let vis = 1.0 / (l_h * l_h * (1.0 - k2) + k2);
    return n_l * d * f * vis;
}

struct Thickness {
    length: f32,   // of the ray inside the solid
    evals: u32,    // map() evaluations of the march
}

const THICK_ENTRY = 8u;   // the steps that walk into the solid first (effects.py THICK_ENTRY)

// The backwards march: from the hit point carry on along the ray into the solid, then step by
// the interior distance -map (at least THICK_STEP) until the field turns positive again, the exit
// placed between the last two points by the secant. Thin joints pass more light. The hit lies
// within hit_eps of the surface, often still outside, so the march first walks in until the field
// is negative. A grazing ray that never gets in within THICK_ENTRY steps skims the surface: its
// length inside, 0, passes the most light. In one go (the one loop; thick_steps is the same march
// in dispatches of a GPU's own, which tests/render/test_phases.py holds to the same bits).
fn thickness(p: vec3f, rd: vec3f, d_hit: f32) -> Thickness {
    if (!TRANSLUCENCY) {
        return Thickness(0.0, 0u);   // only the translucency needs it
    }
    var evals = 0u;
    var t = max(d_hit, 0.0) + 0.001;   // the field at p is known: its first step in is free
    for (var i = 0u; i < THICK_ENTRY; i++) {
        let d = map(p + rd * t);
        evals += 1u;
        if (d < 0.0) {
            break;
        }
        t += d + 0.001;
    }
    let entry = t;
    var inside = -1e-6;   // the field at the last point inside, and the step that left it
    var step = 0.0;
    for (var i = 0u; i < THICK_STEPS; i++) {
        let q = p + rd * t;
        let f = field(q);
        evals += 1u;
        let d = f.d;
        if (d > 0.0) {
            // out: the field crossed zero within the last step; place the exit by the secant
            return Thickness(t - step * d / (d - inside) - entry, evals);
        }
        inside = d;
        step = max(-d * step_scale(q, f), THICK_STEP);
        t += step;
    }
    return Thickness(t - entry, evals);
}

// A thickness march under way (thick_steps): where it is along the ray, whether it is in yet and
// where it got in, the field at the last point inside and the step that left it, its evaluations
// walking in and inside; once done, the length inside.
struct Marching {
    t: f32,
    entered: bool,
    entry: f32,
    inside: f32,
    step: f32,
    walked: u32,
    stepped: u32,
    done: bool,
    length: f32,
}

// The march behind a hit d_hit from the surface, as thickness starts it.
fn thick_start(d_hit: f32) -> Marching {
    return Marching(max(d_hit, 0.0) + 0.001, false, 0.0, -1e-6, 0.0, 0u, 0u, false, 0.0);
}

// thickness's march from `start`, at most `budget` evaluations of it, so that a GPU can take the
// marches still going on in a dispatch of their own (phase_pass.wgsl thick_main), each from
// exactly where it stopped. (thickness itself, written so, took about 6% more of lavapipe's
// one-loop march pass: BENCHMARKS.md.)
fn thick_steps(p: vec3f, rd: vec3f, start: Marching, budget: u32) -> Marching {
    var m = start;
    var left = budget;
    while (!m.entered && left > 0u) {
        left -= 1u;
        let d = map(p + rd * m.t);
        m.walked += 1u;
        if (d < 0.0) {
            m.entered = true;
        } else {
            m.t += d + 0.001;
            m.entered = m.walked == THICK_ENTRY;
        }
        m.entry = m.t;
    }
    while (m.entered && !m.done && left > 0u) {
        left -= 1u;
        let q = p + rd * m.t;
        let f = field(q);
        m.stepped += 1u;
        let d = f.d;
        if (d > 0.0) {
            m.length = m.t - m.step * d / (d - m.inside) - m.entry;
            m.done = true;
        } else {
            m.inside = d;
            m.step = max(-d * step_scale(q, f), THICK_STEP);
            m.t += m.step;
            m.done = m.stepped == THICK_STEPS;
            m.length = m.t - m.entry;
        }
    }
    return m;
}

// A Thickness not marched yet: sample_of marches it.
const UNMARCHED = Thickness(0.0, 0xffffffffu);

// Colour from the world position: a weighted sum through sin, drifting with time, white to blue.
// The z weight's share at the origin cell arrives in frame.drift, reduced in float64.
fn tint(p: vec3f) -> vec3f {
    let w = 0.5 + 0.5 * sin(wrap_pi(dot(p, vec3f(0.11, 0.07, DRIFT_Z)) + frame.drift));
    return mix(vec3f(1.0), BLUE, w);
}

// Geometric specular anti-aliasing (Tokuyoshi and Kaplanyan, "Improved Geometric Specular
// Antialiasing", I3D 2019): GGX's alpha^2 grows by twice the variance of the normal over the
// pixel's filter, capped at 0.18. The normal turns by about curvature x footprint across a pixel;
// 0.25 is the variance of the pixel filter in pixels^2, as in their paper.
fn filtered_alpha2(roughness: f32, curvature: f32, footprint: f32) -> f32 {
    let a = roughness * roughness;
    let turn = curvature * footprint;
    let variance = 0.25 * SPECULAR_AA * turn * turn;
    return clamp(a * a + min(2.0 * variance, 0.18), 0.0, 1.0);
}

// GGX over the pixel's footprint w at p, the hit of a ray -v whose normal is n: the normal
// distribution filtered over the footprint (Kaplanyan et al. 2016) as a mixture of lobes, the
// hit's and those of the field's gradient at four points of the surface's tangent plane a pixel
// away on screen: either way across the plane of the ray and the normal (w), and either way along
// the surface's slope to the ray (w over the slant, at most 4 footprints). On a flat face the
// five are one; where the footprint reaches past a bar's edge, the gradient beyond it is the next
// face's normal, and its lobe is the glint along the edge that a ray through the pixel's centre
// misses. A face turned away from the camera counts as the hit's (what lies behind it is unknown
// here). SPECULAR_FOOTPRINT is the four points' share.
fn footprint_ggx(p: vec3f, n: vec3f, v: vec3f, l: vec3f, a2: f32, w: f32) -> f32 {
    let centre = ggx(n, v, l, a2, F0);
    let along = n * dot(n, v) - v;   // the ray's direction along the surface
    let len = length(along);
    if (len < 1e-6) {
        return centre;   // a ray along the normal: no slope to follow
    }
    let slope = along * (TAP_REACH * w / (max(dot(n, v), 0.25) * len));
    let across = cross(n, along) * (TAP_REACH * w / len);
    let taps = array<vec3f, 4>(slope, -slope, across, -across);
    var ends = 0.0;
    for (var i = 0u; i < 4u; i++) {
        let g = gradient(p + taps[i]);
        let m = g / max(length(g), 1e-12);
        ends += select(centre, ggx(m, v, l, a2, F0), dot(m, v) > 0.0);
    }
    return mix(centre, 0.25 * ends, SPECULAR_FOOTPRINT);
}

// The colour of the surface s at p, t along the ray rd; thick is the ray's length inside the
// solid behind it (thickness), which the light from behind passes through, and open the share of
// the light that reaches p past the surfaces about it (occlusion: 1 with the effect off; the
// seed's light casts no shadows, and this darkens every term alike).
fn shade(p: vec3f, rd: vec3f, t: f32, s: Surface, thick: f32, open: f32) -> vec3f {
    let n = s.n;
    let to_light = frame.light - p;
    let l = normalize(to_light);
    let falloff = 1.0 / (1.0 + LIGHT_FALLOFF * dot(to_light, to_light));   // a point light
    let v = -rd;
    var base = vec3f(0.85);
    if (COLOUR) {
        base = field_colour(p, tint(p));   // the field's own colour, or the tint
    }
    var col = 0.02 * base;                             // ambient
    if (LAMBERT) {
        col += base * lambert(n, l) * falloff;
    }
    if (GGX) {
        let a2 = filtered_alpha2(ROUGHNESS, s.curvature, frame.footprint * t);
        var specular = 0.0;
        if (SPECULAR_FOOTPRINT > 0.0) {
            specular = footprint_ggx(p, n, v, l, a2, frame.footprint * t);
        } else {
            specular = ggx(n, v, l, a2, F0);
        }
        col += base * specular * falloff;
    }
    if (TRANSLUCENCY) {
        // light leaking through from behind, through the joint's thickness
        let back = 0.5 + 0.5 * max(dot(rd, l), 0.0);
        col += TRANSLUCENCY_GAIN * base * back * falloff * exp(-ABSORPTION * thick);
    }
    col *= open;   // the light a crease or a corner keeps out (the fog lies in front of it)
    if (FOG) {
        col = mix(BACKGROUND, col, exp(-FOG_DENSITY * t));
    }
    return col;
}

// Figure 3: the field on a z-plane, SLICE_SCALE world units from the centre to the top edge.
// Blue outside (banded every 0.1), red at zero (a line about 1.5 pixels wide), white inside.
fn slice_view(uv: vec2f) -> vec3f {
    let d = map(vec3f(2.0 * SLICE_SCALE * uv, frame.slice_z));
    let pixel = 2.0 * SLICE_SCALE / frame.march_size.y;
    if (abs(d) < 0.75 * pixel) {
        return vec3f(1.0, 0.05, 0.05);
    }
    if (d < 0.0) {
        return vec3f(1.0);
    }
    let bands = 0.85 - 0.15 * cos(TAU * (fract(d / 0.1) - 0.5));   // 0.85 + 0.15 cos(2 pi d / 0.1)
    return BLUE * bands * exp(-0.75 * d / SLICE_SCALE);
}

// Figures 6 and 7: march cost, black (no steps) to white (COST_SCALE steps or more), through
// blue and pink.
fn cost_colour(steps: u32) -> vec3f {
    let x = clamp(f32(steps) / f32(COST_SCALE), 0.0, 1.0);
    return clamp(vec3f(3.0 * x - 1.0, 3.0 * x - 1.5, 2.0 * x) , vec3f(0.0), vec3f(1.0)) * 0.7 + 0.3 * x;
}
