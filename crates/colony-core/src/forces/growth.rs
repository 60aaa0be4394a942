//! The within-cell pair (MODEL.md §3.3): the growth force G pushing a cell's two
//! particles apart, a dissipative force −γ_c (e·v_ab) e and its random partner
//! √(2γ_c k_BT/Δt) ξ e, all with weight 1 and no cutoff. Its energy is −G r.

use super::Kernel;

/// Unit vector from b to a; along x for coincident particles (a fresh daughter pair at
/// r_d > 0 never is, but a hand-made state may be).
#[inline(always)]
pub(crate) fn axis(dr: [f64; 2]) -> (f64, [f64; 2]) {
    let r = (dr[0] * dr[0] + dr[1] * dr[1]).sqrt();
    let e = if r > 0.0 {
        [dr[0] / r, dr[1] / r]
    } else {
        [1.0, 0.0]
    };
    (r, e)
}

/// Dissipative magnitude along e.
#[inline(always)]
pub(crate) fn dissipative(k: &Kernel, e: [f64; 2], dv: [f64; 2]) -> f64 {
    let ev = e[0] * dv[0] + e[1] * dv[1];
    -k.gamma_c * ev
}

/// Random magnitude √(2γ_c k_BT/Δt)·ξ.
#[inline(always)]
pub(crate) fn random(k: &Kernel, xi: f64) -> f64 {
    k.amp_c * xi
}

/// Growth plus random, summed as the drivers store it.
#[inline(always)]
pub(crate) fn growth_random(k: &Kernel, random: f64) -> f64 {
    k.g + random
}

/// Potential energy of a cell of length r: −G r.
pub fn energy(g: f64, r: f64) -> f64 {
    -g * r
}
