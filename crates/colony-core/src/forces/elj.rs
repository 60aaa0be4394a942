//! Extended Lennard-Jones (MODEL.md §3.1): the LJ core, a flat plateau of width σ̄ at
//! depth −ε, and the LJ tail shifted outwards by σ̄. Cut at R_PP without a shift: the
//! force, not the energy, is what the dynamics uses.

/// r_m = 2^(1/6) σ, the LJ minimum.
pub const R_M: f64 = 1.122_462_048_309_373;

/// LJ force magnitude from 1/s (one division fewer when 1/r is known).
#[inline(always)]
fn lj_force_inv(inv_s: f64, eps: f64) -> f64 {
    let s2 = inv_s * inv_s;
    let s6 = s2 * s2 * s2;
    24.0 * eps * s6 * (2.0 * s6 - 1.0) * inv_s
}

#[inline]
fn lj_energy(s: f64, eps: f64) -> f64 {
    let s6 = 1.0 / (s * s).powi(3);
    4.0 * eps * (s6 * s6 - s6)
}

/// Force magnitude −dV/dr (positive = repulsive) at distance r.
#[inline]
pub fn force(r: f64, eps: f64, sigma_bar: f64) -> f64 {
    force_inv(r, 1.0 / r, eps, sigma_bar)
}

/// [`force`] given 1/r as well. Selects instead of branches: r is random from pair to
/// pair, so branches would mispredict, and the batched driver runs it lane-parallel.
#[inline(always)]
pub fn force_inv(r: f64, inv_r: f64, eps: f64, sigma_bar: f64) -> f64 {
    let tail = r >= R_M + sigma_bar;
    let inv_t = 1.0 / (r - sigma_bar);
    let f = lj_force_inv(if tail { inv_t } else { inv_r }, eps);
    if r < R_M || tail { f } else { 0.0 }
}

/// Potential V(r), not shifted at the cutoff.
pub fn energy(r: f64, eps: f64, sigma_bar: f64) -> f64 {
    if r < R_M {
        lj_energy(r, eps)
    } else if r < R_M + sigma_bar {
        -eps
    } else {
        lj_energy(r - sigma_bar, eps)
    }
}

/// d²V/dr², for the time-step check.
pub fn curvature(r: f64, eps: f64, sigma_bar: f64) -> f64 {
    let s = if r < R_M { r } else { (r - sigma_bar).max(R_M) };
    4.0 * eps * (156.0 * s.powi(-14) - 42.0 * s.powi(-8))
}
