//! Bulk tissue parameters and the two scales the theory is built from.

use serde::{Deserialize, Serialize};

use crate::error::{Result, TheoryError, finite, positive};

/// Bulk tissue properties measured in periodic bulk runs (MODEL.md §9).
///
/// - `p_h`: homeostatic pressure P_H (2D stress, ε/σ²); any sign: negative means a tensile
///   tissue whose bulk shrinks at zero pressure.
/// - `rho`: cell density ρ (cells/σ²), > 0.
/// - `kappa`: growth response κ in k = κ(P_H − P) (σ²/(ε·τ)), > 0.
/// - `gamma`: background friction per *particle* γ = γ_b (ε·τ/σ²); a cell has two particles,
///   hence the friction force density 2ργv.
///
/// Construction validates, so every `BulkParams` value is usable and the derived scales are
/// finite and positive. Units: any consistent set; the project uses simulation units
/// (σ = ε = m = 1, time τ), see [`crate::units`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BulkParamsRaw", into = "BulkParamsRaw")]
pub struct BulkParams {
    p_h: f64,
    rho: f64,
    kappa: f64,
    gamma: f64,
}

/// Unvalidated mirror used for (de)serialisation.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct BulkParamsRaw {
    p_h: f64,
    rho: f64,
    kappa: f64,
    gamma: f64,
}

impl TryFrom<BulkParamsRaw> for BulkParams {
    type Error = TheoryError;
    fn try_from(r: BulkParamsRaw) -> Result<Self> {
        BulkParams::new(r.p_h, r.rho, r.kappa, r.gamma)
    }
}

impl From<BulkParams> for BulkParamsRaw {
    fn from(b: BulkParams) -> Self {
        Self {
            p_h: b.p_h,
            rho: b.rho,
            kappa: b.kappa,
            gamma: b.gamma,
        }
    }
}

impl BulkParams {
    /// Validates and builds: P_H finite; ρ, κ, γ finite and > 0.
    pub fn new(p_h: f64, rho: f64, kappa: f64, gamma: f64) -> Result<Self> {
        Ok(Self {
            p_h: finite("p_h", p_h)?,
            rho: positive("rho", rho, "cell density")?,
            kappa: positive(
                "kappa",
                kappa,
                "growth response: growth must fall with pressure, κ ≤ 0 has no screening length",
            )?,
            gamma: positive("gamma", gamma, "friction per particle with the substrate")?,
        })
    }

    /// Same tissue with another homeostatic pressure (e.g. a motile P_H(v0)).
    pub fn with_p_h(self, p_h: f64) -> Result<Self> {
        Self::new(p_h, self.rho, self.kappa, self.gamma)
    }

    /// Homeostatic pressure P_H.
    pub fn p_h(&self) -> f64 {
        self.p_h
    }

    /// Cell density ρ.
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// Growth response κ.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Friction per particle γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Screening length λ = (ρκγ)^(−1/2): pressure relaxes to P_H over λ from a free edge.
    pub fn lambda(&self) -> f64 {
        (self.rho * self.kappa * self.gamma).sqrt().recip()
    }

    /// Speed scale s = sqrt(κ/(4ργ)) = κλ/2 = 1/(2ργλ): v(x0) = P_H·s + Δk·Δx.
    pub fn speed_scale(&self) -> f64 {
        (self.kappa / (4.0 * self.rho * self.gamma)).sqrt()
    }

    /// Friction coefficient per area, 2ργ (two particles per cell).
    pub fn friction_density(&self) -> f64 {
        2.0 * self.rho * self.gamma
    }

    /// Motility force density 2ργ·v0·⟨p·outward⟩ from a measured polarization ⟨cos θ⟩.
    pub fn motility_force_density(&self, v0: f64, polarization: f64) -> f64 {
        self.friction_density() * v0 * polarization
    }
}

/// Converts a per-cell extra surface growth Δk·Δx to Δk for a layer of width Δx.
///
/// The paper estimates Δx* = 0.7σ ([`DEFAULT_DX`]).
pub fn dk_from_dk_dx(dk_dx: f64, dx: f64) -> Result<f64> {
    finite("dk_dx", dk_dx)?;
    positive("dx", dx, "growth-layer width")?;
    Ok(dk_dx / dx)
}

/// The paper's estimate of the growth-layer width, Δx* = 0.7 (σ).
pub const DEFAULT_DX: f64 = 0.7;
