//! Active-Brownian motility (MODEL.md §3.5): a force γ_b v0 p on both particles of a
//! cell along its polarity p = (cos θ, sin θ), and rotational diffusion of θ with D_R.

use super::Kernel;
use crate::PAR_MIN;
use crate::config::Params;
use crate::rng::{self, Purpose};

/// The polarity unit vector, or zero without motility (it only enters as γ_b v0 p, and
/// sin/cos of every cell is a few percent of a step).
#[inline(always)]
pub(crate) fn polarity(k: &Kernel, theta: f64) -> [f64; 2] {
    if k.f_mot != 0.0 {
        let (s, c) = theta.sin_cos();
        [c, s]
    } else {
        [0.0; 2]
    }
}

#[inline(always)]
pub(crate) fn force(k: &Kernel, p: [f64; 2]) -> [f64; 2] {
    [k.f_mot * p[0], k.f_mot * p[1]]
}

/// θ ← θ + √(2 D_R Δt) ξ, ξ from the cell's stream of step `s` (on the team's threads
/// if there is one).
pub(crate) fn diffuse_polarity(
    p: &Params,
    theta: &mut [f64],
    ids: &[u64],
    s: u64,
    team: Option<&crate::team::Team>,
) {
    let amp = p.derived().amp_theta;
    if amp == 0.0 {
        return;
    }
    let seed = p.seed;
    let th = super::Shared::new(theta);
    crate::team::for_blocks(team, ids.len(), 256, PAR_MIN, |s0, len| {
        // SAFETY: blocks are disjoint and in bounds.
        let th = unsafe { th.slice(s0, len) };
        for (t, &id) in th.iter_mut().zip(&ids[s0..s0 + len]) {
            let mut r = rng::stream(seed, s, Purpose::Polarity, id);
            *t += amp * rng::normal(&mut r);
        }
    });
}
