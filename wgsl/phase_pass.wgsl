// needs: codes common march shade camera pixel stats render_path lanes phases finish
// phase_pass.wgsl: the phases of the march after the march pass's or the refine pass's own, the
// thickness dispatches and the shading pass after them (phases.wgsl): the rays the last phase
// listed, traced on, the thickness march behind each hit taken apart, and the hits shaded.

// A dispatch's own: its round, which phase it is, the steps it gives, and where its records start.
struct Phase {
    round: u32,     // 0: the march pass's rays; 1: the refine pass's
    index: u32,     // 1 for the first after the pass's own (or the first thickness dispatch); one
                    // past the last phase for the shading pass
    steps: u32,     // phases.py STEPS times PHASE_STEPS, or MAX_STEPS for the last; a thickness
                    // dispatch's evaluations (phases.py THICK_BUDGETS, or all for the last)
    records: u32,   // its first workgroup's statistics record
    lanes: u32,     // its order among the dispatches after its pass, both rounds' (listed_lanes)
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
    let lanes_at = listed_lanes(dispatch_phase.lanes, count, group.x == 0u && local == 0u);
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
            note_lane(lanes_at, k, own);
        }
        end_list(local, PHASE_GROUP);
    }
    end_stats(local, dispatch_phase.records + group.x);
}

// A hit's thickness march once thick_main has done it: its length and evaluations, kept in the
// fields of its record that a hit leaves 0 (safe and last_t), so (0, 0) where none ran: what
// thickness gives without TRANSLUCENCY.
fn hit_thickness(hit: Running) -> Thickness {
    return Thickness(hit.safe, bitcast<u32>(hit.last_t));
}

// A thickness march still going, listed for the next thickness dispatch: the index of its hit in
// the round's hits (as `pixel`), its evaluations walking in and inside and whether it is in (in
// `steps`: 16 bits each, FELL), where it is (t), its last step, where it got in (safe) and the
// field at its last point inside (last_d).
fn listed_march(hit: u32, m: Marching) -> Running {
    let counts = m.stepped | (m.walked << 16u) | select(0u, FELL, m.entered);
    return Running(hit, counts, m.t, m.step, m.entry, m.inside, 0.0, 0.0, 0.0);
}

fn march_of(r: Running) -> Marching {
    let walked = (r.steps & ~FELL) >> 16u;
    return Marching(r.t, (r.steps & FELL) != 0u, r.safe, r.last_d, r.step, walked, r.steps & 0xffffu, false, 0.0);
}

// A thickness dispatch, between a round's phases and its shading pass (phases.py): dispatch i
// takes the marches the one before it listed (the first: the round's hits, each from its start),
// gives each its evaluations (dispatch_phase.steps; the last, all it needs), writes a march that
// is done into its hit's record for the shading pass and lists one still going for the next. So
// the long marches behind thick joints run in SIMD groups of their own, not holding up every hit's
// shading; a march finds the same length as in one loop, going on from exactly where it stopped.
@compute @workgroup_size(PHASE_GROUP)
fn thick_main(@builtin(local_invocation_index) local: u32,
              @builtin(workgroup_id) group: vec3u,
              @builtin(num_workgroups) groups: vec3u) {
    origin = Origin(frame.z_cell, frame.z_phase);
    let counts = ROUND_COUNTS * dispatch_phase.round;
    let from_hits = dispatch_phase.index == 1u;
    let count = rays_listed(local, counts + select(THICK_COUNTS + dispatch_phase.index - 2u, SHADE_COUNT, from_hits));
    let lanes_at = listed_lanes(dispatch_phase.lanes, count, group.x == 0u && local == 0u);
    for (var first = group.x * PHASE_GROUP; first < count; first += groups.x * PHASE_GROUP) {
        begin_runs(local);
        let k = first + local;
        var listing = not_listed();
        var hit = k;
        var m: Marching;
        var before = 0u;
        if (k < count) {
            if (from_hits) {
                m = thick_start(hits_out[k].step);   // a hit's d (hit_of)
            } else {
                hit = rays_in[k].pixel;
                m = march_of(rays_in[k]);
            }
            before = m.walked + m.stepped;
            let h = hits_out[hit];
            let rd = camera_ray(screen_uv(pixel_at(h), vec2f(0.0)));
            m = thick_steps(frame.eye + rd * h.t, rd, m, dispatch_phase.steps);   // p as sample_of has it
            if (!m.done) {
                listing = listed_in(RUNS, listed_march(hit, m));
            }
        }
        // (a list of marches is never longer than the hits, so never full: end_runs spills none)
        end_runs(local, counts + THICK_COUNTS + dispatch_phase.index - 1u, counts + SHADE_COUNT, listing);
        if (k < count) {
            if (m.done) {
                hits_out[hit].safe = m.length;
                hits_out[hit].last_t = bitcast<f32>(m.walked + m.stepped);
            }
            note_lane(lanes_at, k, evals_in(SLOT_THICKNESS, m.walked + m.stepped - before));
        }
    }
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
    let lanes_at = listed_lanes(dispatch_phase.lanes, count, group.x == 0u && local == 0u);
    for (var first = group.x * PHASE_GROUP; first < count; first += groups.x * PHASE_GROUP) {
        begin_list(local);
        let k = first + local;
        if (k < count) {
            let hit = rays_in[k];
            let pixel = pixel_at(hit);
            let rd = camera_ray(screen_uv(pixel, vec2f(0.0)));
            let sample = sample_of(rd, trace_at(hit), dispatch_phase.round == 0u, hit_thickness(hit));
            var own = end_pixel(pixel, pixel_of(sample), dispatch_phase.round);
            own[SLOT_TRACE] = 0u;   // the lanes' record: the shading's alone (the phases count the steps,
            own[SLOT_THICKNESS] = 0u;   // the thickness dispatches the thickness march)
            note_lane(lanes_at, k, own);
        }
        end_list(local, PHASE_GROUP);
    }
    end_stats(local, dispatch_phase.records + group.x);
}
