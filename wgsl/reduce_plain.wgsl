// reduce_plain.wgsl: the sums over a subgroup's lanes that stats.wgsl and pixel.wgsl take, where
// the device has no subgroup operations: each invocation on its own, its own sum and its own first
// lane, so that every invocation does its own workgroup atomics (reduce_subgroup.wgsl shares them).

// The sum of x over the invocation's active lanes: here x itself.
fn sum_lanes(x: u32) -> u32 {
    return x;
}

fn max_lanes(x: u32) -> u32 {
    return x;
}

// The sum of x over the active lanes before this one: none.
fn sum_before(x: u32) -> u32 {
    return 0u;
}

// Whether this invocation does its lanes' atomics: every one does.
fn first_lane() -> bool {
    return true;
}

// The first active lane's x, as every active lane reads it.
fn from_first_lane(x: u32) -> u32 {
    return x;
}
