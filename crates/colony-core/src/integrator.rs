//! DPD-VV (MODEL.md §4): the half kicks and the drift. The force passes between them
//! are the backend's (`forces`); the loop that orders them is `backend::cpu`.

use crate::PAR_MIN_LIGHT;
use crate::config::Params;
use crate::error::{ColonyError, Result};
use crate::forces::Shared;
use crate::neighbor::LIGHT_BLOCK;
use crate::state::Particles;
use crate::team::{Team, for_blocks, max_over_blocks};

/// Steps 1–2: v ← v + Δt/(2m)·F, r ← r + Δt·v. Returns the largest squared
/// displacement (infinite if any became NaN). On the team's threads if there is one.
pub(crate) fn kick_drift(p: &Params, parts: &mut Particles, team: Option<&Team>) -> f64 {
    let h = p.derived().h;
    let dt = p.dt;
    let n = parts.len();
    let (vel, pos) = (Shared::new(&mut parts.vel), Shared::new(&mut parts.pos));
    let (f_cr, f_d) = (&parts.f_cr, &parts.f_d);
    max_over_blocks(team, n, LIGHT_BLOCK, PAR_MIN_LIGHT, |s, len| {
        // SAFETY: blocks are disjoint and in bounds.
        let (vel, pos) = unsafe { (vel.slice(s, len), pos.slice(s, len)) };
        let mut m = 0.0f64;
        for (k, (v, r)) in vel.iter_mut().zip(pos.iter_mut()).enumerate() {
            let (fc, fd) = (f_cr[s + k], f_d[s + k]);
            v[0] += h * (fc[0] + fd[0]);
            v[1] += h * (fc[1] + fd[1]);
            let d = [dt * v[0], dt * v[1]];
            r[0] += d[0];
            r[1] += d[1];
            let d2 = d[0] * d[0] + d[1] * d[1];
            m = m.max(if d2.is_finite() { d2 } else { f64::INFINITY });
        }
        m
    })
}

/// Step 4: v ← v + Δt/(2m)·F with the new forces.
pub(crate) fn kick(p: &Params, parts: &mut Particles, team: Option<&Team>) {
    let h = p.derived().h;
    let vel = Shared::new(&mut parts.vel);
    let (f_cr, f_d) = (&parts.f_cr, &parts.f_d);
    for_blocks(team, f_cr.len(), LIGHT_BLOCK, PAR_MIN_LIGHT, |s, len| {
        // SAFETY: blocks are disjoint and in bounds.
        let vel = unsafe { vel.slice(s, len) };
        for (k, v) in vel.iter_mut().enumerate() {
            let (fc, fd) = (f_cr[s + k], f_d[s + k]);
            v[0] += h * (fc[0] + fd[0]);
            v[1] += h * (fc[1] + fd[1]);
        }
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
