//! Substrate friction −γ_b v on every particle and its random partner
//! √(2γ_b k_BT/Δt) ξ (MODEL.md §3.4), ξ from the particle's own stream.

use super::Kernel;

/// −γ_b v.
#[inline(always)]
pub(crate) fn friction(k: &Kernel, v: [f64; 2]) -> [f64; 2] {
    [-(k.gamma_b * v[0]), -(k.gamma_b * v[1])]
}

/// Whether the noise is drawn at all (k_BT = 0 or γ_b = 0 draws nothing).
#[inline(always)]
pub(crate) fn has_noise(k: &Kernel) -> bool {
    k.amp_b > 0.0
}

#[inline(always)]
pub(crate) fn noise(k: &Kernel, xi: [f64; 2]) -> [f64; 2] {
    [k.amp_b * xi[0], k.amp_b * xi[1]]
}
