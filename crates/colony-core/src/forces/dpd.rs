//! The DPD thermostat between particles of different cells (MODEL.md §3.2): weight
//! w = 1 − r/R_PP, dissipative −γ_t w² (e·v_ij) e, random √(2γ_t k_BT/Δt) w ξ_ij e, with
//! ξ_ij drawn from the counter-based stream of the pair (keyed by both ids and the step).
//!
//! These functions are the only definition of the pair law: the per-pair driver, the
//! batched driver and the measurements all call them, so they agree bit for bit.

use super::{Kernel, elj};

/// What the pair law needs of a pair besides its random number.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairGeom {
    pub r2: f64,
    pub r: f64,
    pub inv_r: f64,
    /// Unit vector from j to i.
    pub e: [f64; 2],
    pub w: f64,
}

/// The deterministic magnitudes of one pair: conservative ELJ and dissipative, along e.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairMags {
    pub elj: f64,
    pub dissipative: f64,
}

#[inline(always)]
pub(crate) fn geometry(k: &Kernel, dr: [f64; 2], r2: f64) -> PairGeom {
    let r = r2.sqrt();
    let inv_r = 1.0 / r;
    PairGeom {
        r2,
        r,
        inv_r,
        e: [dr[0] * inv_r, dr[1] * inv_r],
        w: 1.0 - r * k.inv_rpp,
    }
}

/// ELJ and F^D magnitudes from the geometry and the relative velocity.
#[inline(always)]
pub(crate) fn magnitudes(k: &Kernel, g: &PairGeom, dv: [f64; 2]) -> PairMags {
    let ev = g.e[0] * dv[0] + g.e[1] * dv[1];
    let c = k.gamma_t * g.w * g.w;
    let f = elj::force_inv(g.r, g.inv_r, k.eps, k.sigma_bar);
    PairMags {
        // r² against R_ELJ² as the pair loop compares r² with R_PP²: with the default
        // R_ELJ = R_PP no pair inside the cutoff changes.
        elj: if g.r2 < k.relj2 { f } else { 0.0 },
        dissipative: -c * ev,
    }
}

/// Random magnitude √(2γ_t k_BT/Δt)·w·ξ.
#[inline(always)]
pub(crate) fn random(k: &Kernel, w: f64, xi: f64) -> f64 {
    k.amp_t * w * xi
}

/// F^C + F^R magnitude, summed as the drivers store it.
#[inline(always)]
pub(crate) fn conservative_random(elj: f64, random: f64) -> f64 {
    elj + random
}

/// q = √γ_t·w·e, cached per pair: DPD-VV step 5 needs F^D = −(q·v_ij) q at unchanged
/// positions.
#[inline(always)]
pub(crate) fn q(k: &Kernel, w: f64, e: [f64; 2]) -> [f64; 2] {
    let sw = k.sqrt_gamma_t * w;
    [sw * e[0], sw * e[1]]
}

/// F^D of step 5 from the cached q.
#[inline(always)]
pub(crate) fn dissipative_from_q(q: [f64; 2], dv: [f64; 2]) -> [f64; 2] {
    let qv = q[0] * dv[0] + q[1] * dv[1];
    [-qv * q[0], -qv * q[1]]
}
