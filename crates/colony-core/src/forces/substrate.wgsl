// Twin of substrate.rs (docs/model.md §3.4), in f32: friction with the substrate and its
// random partner.

// −γ_b v (substrate::friction).
fn substrate_friction(v: vec2<f32>, gamma_b: f32) -> vec2<f32> {
    return -(gamma_b * v);
}

// Whether the noise is drawn at all (substrate::has_noise).
fn substrate_has_noise(amp_b: f32) -> bool {
    return amp_b > 0.0;
}

// √(2γ_b k_BT/Δt) ξ (substrate::noise).
fn substrate_noise(xi: vec2<f32>, amp_b: f32) -> vec2<f32> {
    return amp_b * xi;
}
