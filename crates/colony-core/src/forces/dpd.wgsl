// Twin of dpd.rs (docs/model.md §3.2), in f32: the DPD thermostat between particles of
// different cells, with the ELJ cut. Uses elj.wgsl's elj_force.

// Weight w = 1 − r/R_PP (dpd::geometry's w).
fn dpd_weight(r: f32, inv_rpp: f32) -> f32 {
    return 1.0 - r * inv_rpp;
}

// ELJ magnitude cut at R_ELJ, r² against R_ELJ² (dpd::magnitudes' elj).
fn dpd_conservative(r2: f32, r: f32, inv_r: f32, relj2: f32, eps: f32, sigma_bar: f32) -> f32 {
    return select(0.0, elj_force(r, inv_r, eps, sigma_bar), r2 < relj2);
}

// Dissipative magnitude −γ_t w² (e·v_ij) along e (dpd::magnitudes' dissipative).
fn dpd_dissipative(w: f32, ev: f32, gamma_t: f32) -> f32 {
    return -(gamma_t * w * w * ev);
}

// Random magnitude √(2γ_t k_BT/Δt)·w·ξ (dpd::random).
fn dpd_random(w: f32, xi: f32, amp_t: f32) -> f32 {
    return amp_t * w * xi;
}

// F^C + F^R magnitude, summed as the kernels store it (dpd::conservative_random).
fn dpd_conservative_random(elj: f32, random: f32) -> f32 {
    return elj + random;
}
