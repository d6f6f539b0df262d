// needs: common field march
// probe.wgsl: the scene's own map() and tracer, evaluated at points the CPU asks about.
// Positions arrive split in float64 on the CPU: an integer z cell and the
// small local offset from it, so a probe at z = 1e7 is as precise as one at the origin.

struct Probe {
    local: vec3f,     // position relative to (0, 0, z_cell)
    z_phase: f32,     // 0.15 * z_cell mod 2pi
    dir: vec3f,       // ray direction (march only), unit length
    z_cell: u32,
}

struct ProbeResult {
    value: f32,       // sdf: the distance; march: t, -1 for a miss
    steps: u32,       // march: steps taken; sdf: 0
}

override GROUP: u32;          // workgroups of GROUP probes (probes.PROBE_GROUP)

@group(0) @binding(1) var<storage, read> probes: array<Probe>;
@group(0) @binding(2) var<storage, read_write> results: array<ProbeResult>;

@compute @workgroup_size(GROUP)
fn sdf_main(@builtin(global_invocation_id) gid: vec3u) {
    if (gid.x >= arrayLength(&probes)) {
        return;
    }
    let q = probes[gid.x];
    origin = Origin(q.z_cell, q.z_phase);
    _ = frame.spin;   // bound for every field, whether or not it reads the frame (the sphere does not)
    results[gid.x] = ProbeResult(map(q.local), 0u);
}

@compute @workgroup_size(GROUP)
fn march_main(@builtin(global_invocation_id) gid: vec3u) {
    if (gid.x >= arrayLength(&probes)) {
        return;
    }
    let q = probes[gid.x];
    origin = Origin(q.z_cell, q.z_phase);
    let tr = trace(q.local, q.dir, 0.0);
    results[gid.x] = ProbeResult(tr.t, tr.steps);
}
