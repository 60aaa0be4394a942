//! The ranges of the parameters, stated once. [`Config::params`](super::Config::params)
//! checks them on the values as configured, [`Params::validate`] on parameters set
//! directly (simulation units: the unit conversions are positive factors, so the ranges
//! are the same); each error names the field as the caller knows it and the allowed range.

use super::{BarostatConfig, Params};
use crate::error::{ColonyError, Result};
use crate::forces::elj;

/// A finite `v` with `ok`, else the error naming `field`, `v` and `allowed`.
pub(super) fn check(field: &str, v: f64, ok: bool, allowed: &str) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(ColonyError::range(field, v, allowed))
    }
}

/// Whose field names an error uses.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Names {
    /// The config's keys (`model.R_PP`).
    Config,
    /// The fields of [`Params`] (`params.r_pp`).
    Params,
}

impl Names {
    fn pick(self, config: &'static str, params: &'static str) -> &'static str {
        match self {
            Names::Config => config,
            Names::Params => params,
        }
    }
}

/// The parameters that are >= 0 after `k_a` and `mass`, in [`Model::check`]'s order: the
/// config's key, the field of [`Params`], the allowed range.
const NONNEGATIVE: [(&str, &str, &str); 8] = [
    ("model.kBT", "params.kbt", "k_BT >= 0"),
    ("model.epsilon", "params.epsilon", "ε >= 0"),
    ("model.G", "params.g", "G >= 0"),
    ("model.v0", "params.v0", "v0 >= 0"),
    ("model.gamma_c", "params.gamma_c", "friction >= 0"),
    ("model.gamma_t", "params.gamma_t", "friction >= 0"),
    ("model.gamma_b", "params.gamma_b", "friction >= 0"),
    (
        "model.sigma_bar",
        "params.sigma_bar",
        "plateau width σ̄ >= 0",
    ),
];

/// The values the model's rules look at (as configured, or in simulation units).
pub(super) struct Model {
    pub dt: f64,
    pub k_a: f64,
    pub mass: f64,
    pub kbt: f64,
    pub epsilon: f64,
    pub g: f64,
    pub v0: f64,
    pub gamma_c: f64,
    pub gamma_t: f64,
    pub gamma_b: f64,
    pub sigma_bar: f64,
    pub r_pp: f64,
    pub r_elj: f64,
    pub r_c: f64,
    pub division: bool,
    pub r_d: f64,
    pub skin: f64,
    /// D_R when given (a config may leave it to the fluctuation–dissipation default).
    pub d_r: Option<f64>,
}

impl Model {
    /// Every rule of the model, in this order (the first broken one is reported).
    pub(super) fn check(&self, n: Names) -> Result<()> {
        let m = self;
        check(
            n.pick("run.dt", "params.dt"),
            m.dt,
            m.dt > 0.0,
            "Δt > 0 (in τ)",
        )?;
        check(
            n.pick("model.k_a", "params.k_a"),
            m.k_a,
            m.k_a >= 0.0,
            "k_a >= 0 (in 1/τ)",
        )?;
        check(
            n.pick("model.mass", "params.mass"),
            m.mass,
            m.mass > 0.0,
            "m > 0",
        )?;
        let nonnegative = [
            m.kbt,
            m.epsilon,
            m.g,
            m.v0,
            m.gamma_c,
            m.gamma_t,
            m.gamma_b,
            m.sigma_bar,
        ];
        for (v, (config, params, allowed)) in nonnegative.into_iter().zip(NONNEGATIVE) {
            check(n.pick(config, params), v, v >= 0.0, allowed)?;
        }
        let r_m = elj::R_M;
        let plateau_end = r_m + m.sigma_bar;
        check(
            n.pick("model.R_PP", "params.r_pp"),
            m.r_pp,
            m.r_pp > plateau_end,
            &format!("R_PP > r_m + σ̄ = {plateau_end:.4}"),
        )?;
        // From r_m (below it would cut the repulsive core) up to the pair cutoff R_PP,
        // which bounds the neighbour list.
        check(
            n.pick("model.R_ELJ", "params.r_elj"),
            m.r_elj,
            m.r_elj >= r_m && m.r_elj <= m.r_pp,
            &format!("r_m = {r_m:.4} <= R_ELJ <= R_PP = {} σ", m.r_pp),
        )?;
        // r_c matters only when cells divide.
        check(
            n.pick("model.r_c", "params.r_c"),
            m.r_c,
            !m.division || (m.r_c >= r_m && m.r_c < plateau_end),
            &format!(
                "r_c on the ELJ plateau [{r_m:.4}, {plateau_end:.4}) σ, else the old particles get a kick at division"
            ),
        )?;
        check(
            n.pick("model.r_d", "params.r_d"),
            m.r_d,
            m.r_d > 0.0 && m.r_d < 0.1,
            "0 < r_d < 0.1 σ",
        )?;
        check(
            n.pick("run.skin", "params.skin"),
            m.skin,
            m.skin > 0.0 && m.skin <= 2.0,
            "0 < skin <= 2 σ",
        )?;
        if let Some(d) = m.d_r {
            check(n.pick("model.D_R", "params.d_r"), d, d >= 0.0, "D_R >= 0")?;
        }
        Ok(())
    }
}

/// The barostat's ranges (the same names in a config and in [`Params`]).
pub(super) fn check_barostat(b: &BarostatConfig) -> Result<()> {
    check("barostat.P0", b.p0, true, "a finite pressure")?;
    check("barostat.beta_t", b.beta_t, b.beta_t > 0.0, "β_T > 0")?;
    check("barostat.t_p", b.t_p, b.t_p > 0.0, "t_P > 0 (in τ)")
}

/// The cell list needs three cells of R_PP + skin along a periodic axis of length `l`.
pub(super) fn check_periodic(field: &str, l: f64, r_pp: f64, skin: f64) -> Result<()> {
    let lmin = 3.0 * (r_pp + skin);
    check(
        field,
        l,
        l >= lmin,
        &format!("a periodic length >= 3·(R_PP + skin) = {lmin:.3}σ (too small for the cutoff)"),
    )
}

impl Params {
    /// The rules' view of these parameters.
    fn model(&self) -> Model {
        Model {
            dt: self.dt,
            k_a: self.k_a,
            mass: self.mass,
            kbt: self.kbt,
            epsilon: self.epsilon,
            g: self.g,
            v0: self.v0,
            gamma_c: self.gamma_c,
            gamma_t: self.gamma_t,
            gamma_b: self.gamma_b,
            sigma_bar: self.sigma_bar,
            r_pp: self.r_pp,
            r_elj: self.r_elj,
            r_c: self.r_c,
            division: self.division,
            r_d: self.r_d,
            skin: self.skin,
            d_r: Some(self.d_r),
        }
    }

    /// Checks parameters set directly (not from a config), in simulation units: the
    /// same rules as [`Config::params`](super::Config::params) with the field names of
    /// [`Params`].
    ///
    /// ```
    /// let mut p = colony_core::Config::default().params().unwrap();
    /// p.validate().unwrap();
    /// p.r_c = 0.5;
    /// let e = p.validate().unwrap_err().to_string();
    /// assert!(e.contains("params.r_c") && e.contains("ELJ plateau"), "{e}");
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.model().check(Names::Params)?;
        if let Some(b) = &self.barostat {
            check_barostat(b)?;
        }
        self.check_time_step()
    }

    /// The cell list needs three cells of R_PP + skin along every periodic axis.
    pub fn check_box(&self, st: &crate::State) -> Result<()> {
        for (k, l) in st.sim_box.l.iter().enumerate() {
            if let Some(l) = *l {
                check_periodic(["box.Lx", "box.Ly"][k], l, self.r_pp, self.skin)?;
            }
        }
        Ok(())
    }

    /// Explicit integration is stable only when Δt resolves the fastest relaxation.
    pub(super) fn check_time_step(&self) -> Result<()> {
        let dt = self.dt;
        // Pair friction acts on the reduced mass m/2 (Δt·2γ/m); substrate friction on one
        // particle's mass (Δt·γ_b/m). The message names the value as configured.
        for (field, gamma, rate, rule) in [
            (
                "model.gamma_c",
                self.gamma_c,
                2.0 * self.gamma_c,
                "Δt·2γ_c/m",
            ),
            (
                "model.gamma_t",
                self.gamma_t,
                2.0 * self.gamma_t,
                "Δt·2γ_t/m",
            ),
            ("model.gamma_b", self.gamma_b, self.gamma_b, "Δt·γ_b/m"),
        ] {
            let x = rate * dt / self.mass;
            if x > 0.5 {
                return Err(ColonyError::range(
                    "run.dt",
                    dt,
                    format!(
                        "{rule} <= 0.5 for {field} = {gamma} (simulation units): Δt <= {:.3e}",
                        0.5 * self.mass / rate
                    ),
                ));
            }
        }
        // Stiffest conservative force: ELJ curvature at 0.9σ, reduced mass m/2.
        let omega = (2.0 * elj::curvature(0.9, self.epsilon, self.sigma_bar) / self.mass).sqrt();
        if omega * dt > 0.2 {
            return Err(ColonyError::range(
                "run.dt",
                dt,
                format!(
                    "Δt·ω <= 0.2 with ω = {omega:.1}/τ the ELJ vibration frequency at 0.9σ: Δt <= {:.3e}",
                    0.2 / omega
                ),
            ));
        }
        Ok(())
    }
}
