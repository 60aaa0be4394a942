// Twin of growth.rs (docs/model.md §3.3), in f32: the within-cell pair, weight 1 and no
// cutoff.

// Unit vector from b to a; along x for coincident particles (growth::axis).
fn growth_axis(dr: vec2<f32>) -> vec2<f32> {
    let r = length(dr);
    return select(vec2<f32>(1.0, 0.0), dr / r, r > 0.0);
}

// Dissipative magnitude −γ_c (e·v_ab) along e (growth::dissipative).
fn growth_dissipative(e: vec2<f32>, dv: vec2<f32>, gamma_c: f32) -> f32 {
    return -gamma_c * dot(e, dv);
}

// Random magnitude √(2γ_c k_BT/Δt)·ξ (growth::random).
fn growth_random(xi: f32, amp_c: f32) -> f32 {
    return amp_c * xi;
}

// Growth plus random, summed as the kernels store it (growth::growth_random).
fn growth_growth_random(g: f32, random: f32) -> f32 {
    return g + random;
}
