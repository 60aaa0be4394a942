// Twin of motility.rs (docs/model.md §3.5), in f32: active-Brownian motility.

// The polarity unit vector, or zero without motility (motility::polarity).
fn motility_polarity(theta: f32, f_mot: f32) -> vec2<f32> {
    if (f_mot != 0.0) {
        return vec2<f32>(cos(theta), sin(theta));
    }
    return vec2<f32>(0.0, 0.0);
}

// γ_b v0 p (motility::force).
fn motility_force(p: vec2<f32>, f_mot: f32) -> vec2<f32> {
    return f_mot * p;
}

// θ + √(2 D_R Δt) ξ (one cell of motility::diffuse_polarity).
fn motility_diffuse(theta: f32, xi: f32, amp_theta: f32) -> f32 {
    return theta + amp_theta * xi;
}
