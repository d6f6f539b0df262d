// common.wgsl: the frame uniforms, constants and the integer hash shared by every pass.
// Each file's first line names the files it uses (`// needs: common sdf`), and the loader
// (shaders.py) composes a module from them, each after the files it needs. "codes" is no file: the
// loader declares the codes the passes switch on (VIEW_*, MARCHER_*, NORMALS_*) from CODES in
// scene/model.py. Python sets every override of every pass when it builds the pipeline
// (render/constants.py and the passes' own); none has a default, so a pipeline built without one
// fails (but for one computed from others, as the lattice's TWIST_AMPLITUDE from TWIST).

const PI = 3.14159265358979;
const TAU = 6.28318530717959;

// x less the whole turns nearest it: the same angle in [-pi, pi], where sin and cos are accurate
// on every adapter (Metal's fast math is good to about 2^-13 there only). The turns come off in
// two parts (Cody and Waite): 6.28125 has 8 significant bits, so k times it is exact, and the rest
// of 2 pi follows, so the reduced angle is as close as float32 holds it.
const TAU_HEAD = 6.28125;
const TAU_TAIL = 1.9353071795864769e-3;   // 2 pi - TAU_HEAD
fn wrap_pi(x: f32) -> f32 {
    let k = round(x * (1.0 / TAU));
    return (x - k * TAU_HEAD) - k * TAU_TAIL;
}

// Per-frame values, computed once in float64 on the CPU (camera.py; uniforms.py packs them) and
// reduced there, so nothing in here grows with the distance flown or the time elapsed.
struct Frame {
    eye: vec3f,          // camera position relative to the origin cell (0, 0, z_cell)
    tan_half_fov: f32,
    right: vec3f,
    z_phase: f32,        // 0.15 * z_cell mod 2pi: the twist's phase at the origin cell
    up: vec3f,
    twist: f32,          // twist_spin * T mod 2pi: the twist's spin angle (the shaders take spin)
    forward: vec3f,
    pulse: f32,          // 3 * T mod 2pi: the frame-size pulse
    light: vec3f,        // point light, relative to the origin cell
    drift: f32,          // colour phase at the origin cell: (weight.z * z_cell + 0.1 T) mod 2pi
    march_size: vec2f,   // the march pass's image in pixels (at a render scale, less than the output)
    slice_z: f32,        // z of the plane the SDF-slice view cuts, relative to the origin cell
    z_cell: u32,         // the origin cell's integer z, two's complement, wrapping
    epsilon_slope: f32,  // the hit test: map < max(epsilon_slope * t, epsilon_floor) (hit_eps)
    epsilon_floor: f32,
    normal_epsilon_slope: f32,  // the normals' step: the same of these two (normal_step)
    normal_epsilon_floor: f32,
    footprint: f32,      // a sample's width at distance t is footprint * t
    band_origin: vec2u,  // the march pass's first workgroup (column, row) in the whole image's grid
                         // of workgroups: (0, 0) for one dispatch over the image, (0, r) for a
                         // band of whole workgroup rows from row r (march_pass.wgsl main)
    spin: vec2f,         // (cos, sin) of twist, for the turn of sdf.wgsl's twist
    x_stretch: f32,      // the output's aspect over march_size's: a traced pixel's width over its
                         // height, so the traced image spans the output's field of view (1 at full size)
    accumulated: f32,    // frames already in the accumulation (accumulate.wgsl): 0 starts it afresh
    jitter: vec2f,       // this frame's sub-pixel offset of every sample, in traced pixels (0 unless
                         // accumulating: accumulate.py's sequence), added by screen_uv_at
    time: f32,           // the scene time T, seconds: what a scene's own field animates by
}

// The integer cell the shader's local coordinates are measured from. The render pass
// takes it from the frame; the probes set it per point. map() reads it.
struct Origin {
    z_cell: u32,
    z_phase: f32,
}
var<private> origin: Origin;

// PCG hash (Jarzynski and Olano, "Hash Functions for GPU Rendering", JCGT 2020).
// Pure integer arithmetic, so every GPU gives the same bits.
fn pcg(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// A value in [0, 1) for an integer cell id: the top 24 bits, exact in float32.
fn hash01(cell: u32) -> f32 {
    return f32(pcg(cell) >> 8u) * (1.0 / 16777216.0);
}

// Whether any component is NaN or infinite, by its bits (all exponent bits set), which no
// compiler's fast-math can fold away as it may fold x != x.
fn non_finite(v: vec3f) -> bool {
    let e = bitcast<vec3u>(v) & vec3u(0x7f800000u);
    return any(e == vec3u(0x7f800000u));
}

// GLSL's mod: x - y * floor(x / y), which keeps the sign of y (WGSL's % keeps the sign of x).
fn mod_glsl(x: vec3f, y: f32) -> vec3f {
    return x - y * floor(x / y);
}

@group(0) @binding(0) var<uniform> frame: Frame;

// rgba16float and half floats end at 65504: clamp an HDR colour below that before it is stored.
fn half_safe(c: vec3f) -> vec3f {
    return min(c, vec3f(65000.0));
}

// The display curve of whichever pass writes the final image (render/constants.py display).
override TONE_MAP: bool;      // off for the debug views: they show their values as they are
override WHITE_POINT: f32;    // HDR value that maps to white
override SRGB: bool;          // off for the debug views: written linear, as the Shadertoy figures are

// Extended Reinhard, per channel, with a white point (Reinhard et al. 2002, eq. 4): close to
// linear in the darks, so the seed's look is kept, and highlights roll off to white at
// WHITE_POINT instead of clipping at 1. Monotone, 0 maps to 0, and anything at or past the white
// point (infinity too) maps to 1.
fn tone_map(c: vec3f) -> vec3f {
    let x = clamp(c, vec3f(0.0), vec3f(WHITE_POINT));
    return x * (1.0 + x / (WHITE_POINT * WHITE_POINT)) / (1.0 + x);
}

// HDR to the 8-bit displayable image: the tone curve, then the sRGB transfer curve (a debug view's
// values are stored as they are, clamped to [0, 1], so a normal's n * 0.5 + 0.5 reads back as written).
fn display(c: vec3f) -> vec3f {
    let toned = select(c, tone_map(c), TONE_MAP);
    return select(clamp(toned, vec3f(0.0), vec3f(1.0)), srgb_encode(toned), SRGB);
}

// Linear light to the sRGB transfer curve, for the 8-bit displayable image.
fn srgb_encode(c: vec3f) -> vec3f {
    let x = clamp(c, vec3f(0.0), vec3f(1.0));
    return select(1.055 * pow(x, vec3f(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3f(0.0031308));
}
