//! Berendsen barostat (MODEL.md §9): after each step all lengths scale by
//! μ = [1 − β_T (Δt/t_P)(P0 − P)]^(1/2), P the virial pressure of that step.

use crate::PAR_MIN_LIGHT;
use crate::config::{BarostatConfig, Params};
use crate::error::{ColonyError, Result};
use crate::state::State;
use rayon::prelude::*;

/// μ for the pressure `pressure` measured at `step`.
pub fn scale_factor(b: &BarostatConfig, p: &Params, pressure: f64, step: u64) -> Result<f64> {
    let mu2 = 1.0 - b.beta_t * (p.dt / b.t_p) * (b.p0 - pressure);
    if mu2.is_nan() || mu2 <= 0.0 || !mu2.is_finite() {
        return Err(ColonyError::BlowUp {
            step,
            reason: format!("barostat scale factor squared {mu2} is not positive (P = {pressure})"),
        });
    }
    Ok(mu2.sqrt())
}

/// Scales the box and every position by μ.
pub fn rescale(st: &mut State, mu: f64) {
    for l in st.sim_box.l.iter_mut().flatten() {
        *l *= mu;
    }
    st.particles
        .pos
        .par_iter_mut()
        .with_min_len(PAR_MIN_LIGHT)
        .for_each(|r| {
            r[0] *= mu;
            r[1] *= mu;
        });
}
