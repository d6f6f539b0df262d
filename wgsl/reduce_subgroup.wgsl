// reduce_subgroup.wgsl: the sums over a subgroup's lanes that stats.wgsl and pixel.wgsl take,
// where the device has subgroup operations ("subgroup"): over the lanes of the invocation's
// subgroup active where it is called (its control flow may have diverged: lanes that took another
// branch count apart), so that one lane does their workgroup atomics instead of each (8 times
// fewer on lavapipe's 8-wide SIMD, up to 32 on a warp).

fn sum_lanes(x: u32) -> u32 {
    return subgroupAdd(x);
}

fn max_lanes(x: u32) -> u32 {
    return subgroupMax(x);
}

// The sum of x over the active lanes below this one.
fn sum_before(x: u32) -> u32 {
    return subgroupExclusiveAdd(x);
}

// Whether this invocation is the first active lane: no active lane comes before it (this naga
// has no subgroupElect).
fn first_lane() -> bool {
    return subgroupExclusiveAdd(1u) == 0u;
}

// The first active lane's x, as every active lane reads it.
fn from_first_lane(x: u32) -> u32 {
    return subgroupBroadcastFirst(x);
}
