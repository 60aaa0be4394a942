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
    // The cells' streams seeded a block at a time: the generators of
    // `rng::stream(seed, s, Polarity, id)`, for a fraction of the cost of one by one.
    const B: usize = super::STREAM_BLOCK;
    crate::team::for_blocks(team, ids.len(), B, PAR_MIN, |s0, len| {
        // SAFETY: blocks are disjoint and in bounds.
        let th = unsafe { th.slice(s0, len) };
        let mut index = [0u64; B];
        index[..len].copy_from_slice(&ids[s0..s0 + len]);
        let st = super::streams(seed, s, Purpose::Polarity, &index);
        for (l, t) in th.iter_mut().enumerate() {
            *t += amp * rng::normal(&mut st.lane(l));
        }
    });
}
