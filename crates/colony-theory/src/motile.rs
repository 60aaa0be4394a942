//! The front of a large strip (x0 ≫ λ), optionally motile (MODEL.md §10 "Motile").
//!
//! Front frame u = x − x0 ≤ 0. The motility force density is modelled as
//! 2ργv0⟨cos θ⟩ = F·e^{u/λm}, whose integral is the motility tension T = F·λm. Force balance
//! ∂x σ_xx − 2ργv + F e^{u/λm} = 0 with ∂x v = (κ/2)(P_H − P_x) gives
//! P_x = P_H(1 − e^{u/λ}) + T·λ²/(λ² − λm²)·(e^{u/λm} − e^{u/λ}).
//! At λm = λ the last term has the finite limit T·u·e^{u/λ}/(2λ); it is evaluated in a form
//! that is exact and smooth through λm = λ (no 0/0).

use serde::{Deserialize, Serialize};

use crate::error::{Result, finite, positive};
use crate::ode::expm1_over;
use crate::params::BulkParams;
use crate::phase::{PhaseDecision, classify};

/// Exponential motility force density F·e^{(x−x0)/λm} at a front.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Motility {
    f: f64,
    lambda_m: f64,
}

impl Motility {
    /// F (force density at the front, outward positive) finite; λm finite and > 0.
    pub fn new(f: f64, lambda_m: f64) -> Result<Self> {
        Ok(Self {
            f: finite("f", f)?,
            lambda_m: positive("lambda_m", lambda_m, "decay length of the polarization")?,
        })
    }

    /// From the motility tension T = F·λm and λm.
    pub fn from_tension(t: f64, lambda_m: f64) -> Result<Self> {
        let lambda_m = positive("lambda_m", lambda_m, "decay length of the polarization")?;
        Self::new(finite("t", t)? / lambda_m, lambda_m)
    }

    /// Amplitude F.
    pub fn f(&self) -> f64 {
        self.f
    }

    /// Decay length λm.
    pub fn lambda_m(&self) -> f64 {
        self.lambda_m
    }

    /// Motility tension T = F·λm (the integral of the force density).
    pub fn tension(&self) -> f64 {
        self.f * self.lambda_m
    }

    /// Force density at u = x − x0 (0 outside the colony).
    pub fn force_density(&self, u: f64) -> f64 {
        if u > 0.0 {
            0.0
        } else {
            self.f * (u / self.lambda_m).exp()
        }
    }

    /// T/(1 + λm/λ): how much of the tension supports front growth.
    pub fn effective_tension(&self, lambda: f64) -> f64 {
        self.tension() * lambda / (lambda + self.lambda_m)
    }
}

/// Front region of a large strip with delta surface growth and optional motility.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StripFront {
    bulk: BulkParams,
    dk_dx: f64,
    motility: Option<Motility>,
}

impl StripFront {
    /// Non-motile front: P_x = P_H(1 − e^{u/λ}), v = P_H·s·e^{u/λ}.
    pub fn non_motile(bulk: BulkParams, dk_dx: f64) -> Result<Self> {
        Ok(Self {
            bulk,
            dk_dx: finite("dk_dx", dk_dx)?,
            motility: None,
        })
    }

    /// Motile front.
    pub fn motile(bulk: BulkParams, dk_dx: f64, motility: Motility) -> Result<Self> {
        Ok(Self {
            bulk,
            dk_dx: finite("dk_dx", dk_dx)?,
            motility: Some(motility),
        })
    }

    /// Bulk parameters.
    pub fn bulk(&self) -> &BulkParams {
        &self.bulk
    }

    /// Surface growth Δk·Δx.
    pub fn dk_dx(&self) -> f64 {
        self.dk_dx
    }

    /// Motility, if any.
    pub fn motility(&self) -> Option<&Motility> {
        self.motility.as_ref()
    }

    /// T/(1 + λm/λ), 0 without motility.
    fn eff_tension(&self) -> f64 {
        self.motility
            .map_or(0.0, |m| m.effective_tension(self.bulk.lambda()))
    }

    /// D(u) = T·λ²/(λ² − λm²)·(e^{u/λm} − e^{u/λ}), smooth through λm = λ.
    fn motile_part(&self, u: f64) -> f64 {
        let Some(m) = self.motility else { return 0.0 };
        let (l, lm) = (self.bulk.lambda(), m.lambda_m());
        let t = m.tension();
        let z = u * (l - lm) / (l * lm);
        // Δ = (e^{u/λm} − e^{u/λ})/(λ − λm)
        let delta = if z.abs() <= 1.0 {
            (u / l).exp() * u / (l * lm) * expm1_over(z)
        } else {
            ((u / lm).exp() - (u / l).exp()) / (l - lm)
        };
        t * l * l / (l + lm) * delta
    }

    /// P_x at u = x − x0 (0 outside, u > 0).
    pub fn p_x(&self, u: f64) -> f64 {
        if u > 0.0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        self.bulk.p_h() * -(u / l).exp_m1() + self.motile_part(u)
    }

    /// Outward velocity v = (f_m − ∂u P_x)/(2ργ) at u ≤ 0 (0 outside). The front moves at
    /// v(0⁻) + Δk·Δx.
    pub fn v(&self, u: f64) -> f64 {
        if u > 0.0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        let el = (u / l).exp();
        // ∂u P_x = −P_H e^{u/λ}/λ + D/λm + F λ e^{u/λ}/(λ + λm)
        let dp = -self.bulk.p_h() * el / l
            + self.motility.map_or(0.0, |m| {
                self.motile_part(u) / m.lambda_m() + m.f() * l * el / (l + m.lambda_m())
            });
        let fm = self.motility.map_or(0.0, |m| m.force_density(u));
        (fm - dp) / self.bulk.friction_density()
    }

    /// dx0/dt = (P_H + T/(1 + λm/λ))·sqrt(κ/(4ργ)) + Δk·Δx.
    pub fn front_speed(&self) -> f64 {
        (self.bulk.p_h() + self.eff_tension()) * self.bulk.speed_scale() + self.dk_dx
    }

    /// P_H^C = −Δk·Δx·sqrt(4ργ/κ) − T/(1 + λm/λ).
    pub fn critical_pressure(&self) -> f64 {
        -self.dk_dx / self.bulk.speed_scale() - self.eff_tension()
    }

    /// Phase with the numbers it was decided from.
    pub fn classify(&self) -> PhaseDecision {
        classify(
            self.bulk.p_h(),
            self.critical_pressure(),
            self.front_speed(),
        )
    }
}

/// Δk·Δx from a measured expansion speed, with motility: inverts
/// v(x0) = (P_H + T/(1 + λm/λ))·s + Δk·Δx.
pub fn dk_dx_from_speed_motile(
    bulk: &BulkParams,
    motility: &Motility,
    v_front: f64,
) -> Result<f64> {
    finite("v_front", v_front)?;
    Ok(v_front - (bulk.p_h() + motility.effective_tension(bulk.lambda())) * bulk.speed_scale())
}
