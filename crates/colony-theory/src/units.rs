//! Units (MODEL.md §1).
//!
//! The library computes in whatever consistent units its inputs use; the project passes
//! *simulation units* (σ = ε = m = 1, time τ). Two conversions are provided:
//!
//! - [`ReducedScale`]: simulation ↔ the paper's reduced units (marked *), which use the cell
//!   turnover time 1/k_a as time unit: v* = v/(σk_a), t* = t·k_a, γ* = γ·k_a·σ²/ε,
//!   κ* = κ·ε/(σ²k_a); P* = P and G* = G since σ = ε = 1.
//! - [`PhysicalUnits`]: reduced → SI, given σ, 1/k_a and ε (and optionally a monolayer height
//!   for 3D stress).

use serde::{Deserialize, Serialize};

use crate::error::{Result, TheoryError, positive};

/// Simulation ↔ reduced units for a given apoptosis rate k_a (in 1/τ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReducedScale {
    k_a: f64,
}

impl ReducedScale {
    /// k_a finite and > 0 (default in MODEL.md: 0.01/τ).
    pub fn new(k_a: f64) -> Result<Self> {
        Ok(Self {
            k_a: positive("k_a", k_a, "apoptosis rate sets the reduced time unit")?,
        })
    }

    /// k_a in 1/τ.
    pub fn k_a(&self) -> f64 {
        self.k_a
    }

    /// v* = v/(σk_a).
    pub fn velocity_to_reduced(&self, v: f64) -> f64 {
        v / self.k_a
    }

    /// v = v*·σk_a.
    pub fn velocity_from_reduced(&self, v_star: f64) -> f64 {
        v_star * self.k_a
    }

    /// t* = t·k_a.
    pub fn time_to_reduced(&self, t: f64) -> f64 {
        t * self.k_a
    }

    /// t = t*/k_a.
    pub fn time_from_reduced(&self, t_star: f64) -> f64 {
        t_star / self.k_a
    }

    /// γ* = γ·k_a.
    pub fn friction_to_reduced(&self, gamma: f64) -> f64 {
        gamma * self.k_a
    }

    /// γ = γ*/k_a.
    pub fn friction_from_reduced(&self, gamma_star: f64) -> f64 {
        gamma_star / self.k_a
    }

    /// κ* = κ/k_a.
    pub fn kappa_to_reduced(&self, kappa: f64) -> f64 {
        kappa / self.k_a
    }

    /// κ = κ*·k_a.
    pub fn kappa_from_reduced(&self, kappa_star: f64) -> f64 {
        kappa_star * self.k_a
    }

    /// A rate (1/τ, e.g. Δk) in units of k_a.
    pub fn rate_to_reduced(&self, rate: f64) -> f64 {
        rate / self.k_a
    }
}

/// The physical scales of the reduced units: σ in m, 1/k_a in s, ε in J, and optionally the
/// monolayer height in m (to turn 2D stress into a 3D stress in Pa).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhysicalUnits {
    sigma_m: f64,
    inv_ka_s: f64,
    epsilon_j: f64,
    height_m: Option<f64>,
}

const HOUR: f64 = 3600.0;

impl PhysicalUnits {
    /// All scales finite and > 0.
    pub fn new(sigma_m: f64, inv_ka_s: f64, epsilon_j: f64, height_m: Option<f64>) -> Result<Self> {
        Ok(Self {
            sigma_m: positive("sigma_m", sigma_m, "particle diameter in metres")?,
            inv_ka_s: positive("inv_ka_s", inv_ka_s, "turnover time 1/k_a in seconds")?,
            epsilon_j: positive("epsilon_j", epsilon_j, "adhesion energy in joules")?,
            height_m: match height_m {
                Some(h) => Some(positive("height_m", h, "monolayer height in metres")?),
                None => None,
            },
        })
    }

    /// Parses `sigma=20um,inv_ka=120h,epsilon=2e-12J[,height=5um]` (lengths in m, mm, um
    /// or µm, nm; times in s, min, h, d; the energy in J). `what` names the spec in
    /// messages (e.g. the option it came from).
    pub fn parse(spec: &str, what: &str) -> Result<Self> {
        crate::physical_spec::PhysicalSpec::parse(spec, what)?.units(what)
    }

    /// The paper's match to an experiment: σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J.
    pub fn paper_experiment() -> Self {
        Self {
            sigma_m: 20e-6,
            inv_ka_s: 120.0 * HOUR,
            epsilon_j: 2e-12,
            height_m: None,
        }
    }

    /// Same scales with a monolayer height (m).
    pub fn with_height(self, height_m: f64) -> Result<Self> {
        Self::new(self.sigma_m, self.inv_ka_s, self.epsilon_j, Some(height_m))
    }

    /// σ in m.
    pub fn sigma_m(&self) -> f64 {
        self.sigma_m
    }

    /// 1/k_a in s.
    pub fn inv_ka_s(&self) -> f64 {
        self.inv_ka_s
    }

    /// ε in J.
    pub fn epsilon_j(&self) -> f64 {
        self.epsilon_j
    }

    /// Monolayer height in m, if set.
    pub fn height_m(&self) -> Option<f64> {
        self.height_m
    }

    /// Reduced velocity v* → m/s (unit σ·k_a).
    pub fn velocity_m_per_s(&self, v_star: f64) -> f64 {
        v_star * self.sigma_m / self.inv_ka_s
    }

    /// Reduced velocity v* → µm/h.
    pub fn velocity_um_per_h(&self, v_star: f64) -> f64 {
        self.velocity_m_per_s(v_star) * 1e6 * HOUR
    }

    /// Reduced time t* = t·k_a → s.
    pub fn time_s(&self, t_star: f64) -> f64 {
        t_star * self.inv_ka_s
    }

    /// Reduced time → h.
    pub fn time_h(&self, t_star: f64) -> f64 {
        self.time_s(t_star) / HOUR
    }

    /// Reduced length (in σ) → m.
    pub fn length_m(&self, l_star: f64) -> f64 {
        l_star * self.sigma_m
    }

    /// Reduced force G* → N (unit ε/σ).
    pub fn force_n(&self, f_star: f64) -> f64 {
        f_star * self.epsilon_j / self.sigma_m
    }

    /// Reduced 2D stress P* → N/m (unit ε/σ²).
    pub fn stress_2d_n_per_m(&self, p_star: f64) -> f64 {
        p_star * self.epsilon_j / (self.sigma_m * self.sigma_m)
    }

    /// Reduced 2D stress → 3D stress in Pa, dividing by the monolayer height; errors without one.
    pub fn stress_3d_pa(&self, p_star: f64) -> Result<f64> {
        let h = self.height_m.ok_or(TheoryError::MissingParameter {
            name: "height_m",
            reason: "a 3D stress needs the monolayer height; set it with with_height",
        })?;
        Ok(self.stress_2d_n_per_m(p_star) / h)
    }

    /// Reduced friction per particle γ* → N·s/m (unit ε/(σ²k_a)).
    pub fn friction_n_s_per_m(&self, gamma_star: f64) -> f64 {
        gamma_star * self.epsilon_j * self.inv_ka_s / (self.sigma_m * self.sigma_m)
    }

    /// Reduced growth response κ* → 1/(s·N/m) = m/(N·s) (unit σ²k_a/ε).
    pub fn kappa_m_per_n_s(&self, kappa_star: f64) -> f64 {
        kappa_star * self.sigma_m * self.sigma_m / (self.epsilon_j * self.inv_ka_s)
    }

    /// Reduced density ρ* (cells per σ²) → cells per m².
    pub fn density_per_m2(&self, rho_star: f64) -> f64 {
        rho_star / (self.sigma_m * self.sigma_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_scales_parse_with_units_and_exponents() {
        let p = PhysicalUnits::parse(
            "sigma=20um,inv_ka=120h,epsilon=2e-12J,height=5um",
            "--physical",
        )
        .unwrap();
        assert!((p.sigma_m() - 20e-6).abs() < 1e-18);
        assert!((p.inv_ka_s() - 432000.0).abs() < 1e-6);
        assert!((p.epsilon_j() - 2e-12).abs() < 1e-24);
        assert!((p.height_m().unwrap() - 5e-6).abs() < 1e-18);
        let e = PhysicalUnits::parse("sigma=20um,inv_ka=120h", "--physical").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--physical needs epsilon= (e.g. sigma=20um,inv_ka=120h,epsilon=2e-12J)"
        );
        let e =
            PhysicalUnits::parse("sigma=20parsec,inv_ka=1h,epsilon=1J", "--physical").unwrap_err();
        assert!(
            e.to_string()
                .contains("--physical sigma: unknown length unit"),
            "{e}"
        );
        let e = PhysicalUnits::parse("sigma=20um,inv_ka=1h,epsilon=-1J", "x").unwrap_err();
        assert!(e.to_string().contains("epsilon_j = -1"), "{e}");
        assert!(PhysicalUnits::parse("sigma:1m", "x").is_err());
        assert!(PhysicalUnits::parse("sigma=1e-x5m", "x").is_err());
    }

    #[test]
    fn the_same_scales_in_other_units_parse_to_the_same_value() {
        let paper = PhysicalUnits::paper_experiment();
        for spec in [
            "sigma=20um,inv_ka=120h,epsilon=2e-12J",
            "sigma=20µm,inv_ka=5d,epsilon=2e-12",
            "sigma=0.02mm, inv_ka=7200min, epsilon=2E-12J",
            "epsilon=2e-12J,inv_ka=432000s,sigma=2e4nm",
        ] {
            let p = PhysicalUnits::parse(spec, "x").unwrap();
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            assert!(rel(p.sigma_m(), paper.sigma_m()) < 1e-12, "{spec}");
            assert!(rel(p.inv_ka_s(), paper.inv_ka_s()) < 1e-12, "{spec}");
            assert!(rel(p.epsilon_j(), paper.epsilon_j()) < 1e-12, "{spec}");
        }
    }

    #[test]
    fn conversions_round_trip() {
        let r = ReducedScale::new(0.01).unwrap();
        for x in [-3.5, 0.0, 0.25, 7.0] {
            assert!((r.velocity_from_reduced(r.velocity_to_reduced(x)) - x).abs() < 1e-12);
            assert!((r.time_from_reduced(r.time_to_reduced(x)) - x).abs() < 1e-12);
            assert!((r.friction_from_reduced(r.friction_to_reduced(x)) - x).abs() < 1e-12);
            assert!((r.kappa_from_reduced(r.kappa_to_reduced(x)) - x).abs() < 1e-12);
        }
        // One σ·k_a at σ = 20 µm, 1/k_a = 120 h is 1/6 µm/h; 1/k_a is 120 h.
        let p = PhysicalUnits::paper_experiment();
        assert!((p.velocity_um_per_h(1.0) - 20.0 / 120.0).abs() < 1e-12);
        assert!((p.time_h(1.0) - 120.0).abs() < 1e-9);
        assert!((p.length_m(3.0) / p.sigma_m() - 3.0).abs() < 1e-12);
        assert!(ReducedScale::new(0.0).is_err());
    }
}
