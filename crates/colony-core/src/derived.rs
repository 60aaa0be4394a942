//! The constants of a step derived from [`Params`], computed in this one place: the CPU
//! kernels, the GPU backend's uniform and the measurements all read them from here, so a
//! change of a formula (a noise amplitude, the apoptosis probability) reaches every backend.

use crate::config::Params;

/// Constants of the step, in simulation units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    /// R_PP², 1/R_PP.
    pub rpp2: f64,
    pub inv_rpp: f64,
    /// R_ELJ² (= R_PP² by default, so the cut is the same comparison).
    pub relj2: f64,
    /// (R_PP + skin)² and skin²: the neighbour list's reach and its rebuild trigger.
    pub rlist2: f64,
    pub skin2: f64,
    /// r_c²: the intracellular repulsion's range.
    pub rc2: f64,
    /// √(2 γ k_BT / Δt): the random force amplitudes of the DPD (γ_t), intracellular
    /// (γ_c) and substrate (γ_b) thermostats.
    pub amp_t: f64,
    pub amp_c: f64,
    pub amp_b: f64,
    /// The growth force G, 0 when growth is off.
    pub g: f64,
    /// The motility force on each particle (see [`Params::f_mot`]).
    pub f_mot: f64,
    /// Δt/(2m): the velocity half-kick per unit force.
    pub h: f64,
    /// √(2 D_R Δt): the polarity's rotational step; 0 when it does not move (v0 = 0 or D_R = 0).
    pub amp_theta: f64,
    /// 1 − e^(−k_a Δt): the apoptosis probability of a cell per step; 0 without apoptosis.
    pub p_apo: f64,
}

impl Params {
    /// The step's derived constants.
    pub fn derived(&self) -> Derived {
        let amp = |g: f64| (2.0 * g * self.kbt / self.dt).sqrt();
        let rl = self.r_pp + self.skin;
        Derived {
            rpp2: self.r_pp * self.r_pp,
            inv_rpp: 1.0 / self.r_pp,
            relj2: self.r_elj * self.r_elj,
            rlist2: rl * rl,
            skin2: self.skin * self.skin,
            rc2: self.r_c * self.r_c,
            amp_t: amp(self.gamma_t),
            amp_c: amp(self.gamma_c),
            amp_b: amp(self.gamma_b),
            g: if self.growth { self.g } else { 0.0 },
            f_mot: self.f_mot(),
            h: 0.5 * self.dt / self.mass,
            amp_theta: if self.v0 != 0.0 && self.d_r != 0.0 {
                (2.0 * self.d_r * self.dt).sqrt()
            } else {
                0.0
            },
            p_apo: if self.apoptosis {
                1.0 - (-self.k_a * self.dt).exp()
            } else {
                0.0
            },
        }
    }
}
