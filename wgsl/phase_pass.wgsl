// needs: codes common march camera pixel stats render_path lanes phases finish
// phase_pass.wgsl: the phases of the march after the march pass's or the refine pass's own, and
// the shading pass after them (phases.wgsl): the rays the last phase listed, traced on, and the
// hits shaded.

// A dispatch's own: its round, which phase it is, the steps it gives, and where its records start.
struct Phase {
    round: u32,     // 0: the march pass's rays; 1: the refine pass's
    index: u32,     // 1 for the first after the pass's own; one past the last for the shading pass
    steps: u32,     // phases.py STEPS times PHASE_STEPS, or MAX_STEPS for the last
    records: u32,   // its first workgroup's statistics record
    lanes: u32,     // where the lane measurement's records of its rays start
}
@group(1) @binding(0) var<uniform> dispatch_phase: Phase;
@group(1) @binding(5) var<storage, read> rays_in: array<Running>;   // the rays it takes

// A phase, or the shading pass: dispatched indirectly, a workgroup for each PHASE_GROUP rays of
// its list (phases.wgsl end_runs), each taking every n-th group of the list (n the workgroups
// dispatched: fewer than the groups only past the adapter's limit). The lanes of a SIMD group
// take consecutive rays of the list, which are neighbours in the image (a list is filled a
// workgroup at a time).
var<workgroup> phase_rays: u32;

// The rays in its list, the same for every invocation of the workgroup.
fn rays_listed(local: u32, count: u32) -> u32 {
    if (local == 0u) {
        phase_rays = min(atomicLoad(&run_counts[count]), arrayLength(&rays_in));
    }
    return workgroupUniformLoad(&phase_rays);
}

@compute @workgroup_size(PHASE_GROUP)
fn phase_main(@builtin(local_invocation_index) local: u32,
              @builtin(workgroup_id) group: vec3u,
              @builtin(num_workgroups) groups: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    begin_stats(local);
    let counts = ROUND_COUNTS * dispatch_phase.round;
    let count = rays_listed(local, counts + dispatch_phase.index - 1u);
    for (var first = group.x * PHASE_GROUP; first < count; first += groups.x * PHASE_GROUP) {
        begin_list(local);
        begin_runs(local);
        let k = first + local;
        var listing = not_listed();
        var s: Tracing;
        var pixel: vec2u;
        var rd: vec3f;
        var before = 0u;
        if (k < count) {
            let listed = rays_in[k];
            pixel = pixel_at(listed);
            let from_here = tracing_of(listed);
            before = from_here.steps;
            rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
            s = sphere_steps(frame.eye, rd, from_here, dispatch_phase.steps);
            listing = listing_of(pixel, s);
        }
        let spilled = end_runs(local, counts + dispatch_phase.index, counts + SHADE_COUNT, listing);
        if (k < count) {
            var own = evals_in(SLOT_TRACE, s.steps - before);   // the lanes' record: this phase's work
            if (listing.slot == NO_SLOT || spilled) {   // stopped, or no room left: finished here
                own = end_ray(pixel, rd, s, dispatch_phase.round);
                own[SLOT_TRACE] -= before;
            }
            note_lane(dispatch_phase.lanes, k, own);
        }
        end_list(local, PHASE_GROUP);
    }
    end_stats(local, dispatch_phase.records + group.x);
}

// The shading pass: the hits of a round's phases, shaded, written and counted, each listed for
// the refine pass where it found an edge (round 0).
@compute @workgroup_size(PHASE_GROUP)
fn shade_main(@builtin(local_invocation_index) local: u32,
              @builtin(workgroup_id) group: vec3u,
              @builtin(num_workgroups) groups: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    begin_stats(local);
    let count = rays_listed(local, ROUND_COUNTS * dispatch_phase.round + SHADE_COUNT);
    for (var first = group.x * PHASE_GROUP; first < count; first += groups.x * PHASE_GROUP) {
        begin_list(local);
        let k = first + local;
        if (k < count) {
            let hit = rays_in[k];
            let pixel = pixel_at(hit);
            let rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
            var own = end_pixel(pixel, pixel_of(sample_of(rd, trace_at(hit), dispatch_phase.round == 0u)), dispatch_phase.round);
            own[SLOT_TRACE] = 0u;   // the lanes' record: the shading's alone (the phases count the steps)
            note_lane(dispatch_phase.lanes, k, own);
        }
        end_list(local, PHASE_GROUP);
    }
    end_stats(local, dispatch_phase.records + group.x);
}
