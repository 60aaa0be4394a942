//! DPD-VV (MODEL.md §4): the half kicks and the drift. The force passes between them
//! are the backend's (`forces`); the loop that orders them is `backend::cpu`.

use crate::PAR_MIN;
use crate::config::Params;
use crate::error::{ColonyError, Result};
use crate::state::Particles;
use rayon::prelude::*;

/// Steps 1–2: v ← v + Δt/(2m)·F, r ← r + Δt·v. Returns the largest squared
/// displacement (infinite if any became NaN).
pub(crate) fn kick_drift(p: &Params, parts: &mut Particles) -> f64 {
    let h = p.derived().h;
    let dt = p.dt;
    parts
        .vel
        .par_iter_mut()
        .zip(parts.pos.par_iter_mut())
        .zip(parts.f_cr.par_iter().zip(parts.f_d.par_iter()))
        .with_min_len(PAR_MIN)
        .map(|((v, r), (fc, fd))| {
            v[0] += h * (fc[0] + fd[0]);
            v[1] += h * (fc[1] + fd[1]);
            let d = [dt * v[0], dt * v[1]];
            r[0] += d[0];
            r[1] += d[1];
            let d2 = d[0] * d[0] + d[1] * d[1];
            if d2.is_finite() { d2 } else { f64::INFINITY }
        })
        .reduce(|| 0.0, f64::max)
}

/// Step 4: v ← v + Δt/(2m)·F with the new forces.
pub(crate) fn kick(p: &Params, parts: &mut Particles) {
    let h = p.derived().h;
    parts
        .vel
        .par_iter_mut()
        .zip(parts.f_cr.par_iter().zip(parts.f_d.par_iter()))
        .with_min_len(PAR_MIN)
        .for_each(|(v, (fc, fd))| {
            v[0] += h * (fc[0] + fd[0]);
            v[1] += h * (fc[1] + fd[1]);
        });
}

/// A step that moved a particle farther than the skin can no longer be trusted (the
/// neighbour list may miss pairs): the run has blown up.
pub(crate) fn check_displacement(p: &Params, step: u64, max_step2: f64) -> Result<()> {
    if max_step2 <= p.skin * p.skin {
        return Ok(());
    }
    Err(ColonyError::BlowUp {
        step,
        reason: if max_step2.is_finite() {
            format!(
                "a particle moved {:.3}σ in one step, more than the skin {}σ (forces too large for Δt = {})",
                max_step2.sqrt(),
                p.skin,
                p.dt
            )
        } else {
            "a position or velocity became NaN or infinite".into()
        },
    })
}
