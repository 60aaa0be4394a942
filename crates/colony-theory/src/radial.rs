//! 2D radial colony of radius R (MODEL.md §10 "2D radial"); derivation in THEORY.md.
//!
//! The strip closure σ_yy = −P_H is exactly a growth-induced shear viscosity η = 1/κ:
//! σ = −P·1 + 2η·D_dev with k = κ(P_H − P) reproduces σ_yy = −P_H in the strip. Carried to a
//! disk it gives the *consistent* radial model solved here ([`RadialColony`]):
//!
//! - v = (f_m − 2∂r P)/(2ργ),  (1/r)∂r(r v) = κ(P_H − P)  ⇒  ∇²P = (P − P_H)/λ² + (1/2r)∂r(r f_m)
//! - σ_rr = P_H − 2P − 2v/(κr),  σ_θθ = −P_H + 2v/(κr)  (→ −P_H for r ≫ λ: the paper's closure)
//! - regular at r = 0 (v = 0, σ_rr = σ_θθ = −P), free edge σ_rr(R) = 0,
//! - dr0/dt = v(R) + Δk·Δx.
//!
//! Non-motile closed form: P = P_H − (P_H/2)·I0(r/λ)/I1'(R/λ), dr0/dt = s·P_H·I1(R/λ)/I1'(R/λ)
//! + Δk·Δx → s·P_H + Δk·Δx (the strip) as R/λ → ∞.
//!
//! Imposing σ_θθ = −P_H literally everywhere over-determines the problem at r = 0 (pressure
//! and velocity cannot both be regular); [`FixedHoopDisk`] gives that solution with regular
//! pressure, which needs a point source of cells at the origin.

use serde::{Deserialize, Serialize};

use crate::bessel::{i0e, i1e};
use crate::error::{Result, TheoryError, finite, positive};
use crate::motile::Motility;
use crate::ode::rk4_step;
use crate::params::BulkParams;
use crate::table::ProfileTable;

/// Beyond this R/λ the regular bulk mode e^{R/λ} would overflow the shooting solver; such
/// colonies are quasi-1d to within e^{−600} anyway.
const MAX_R_OVER_LAMBDA: f64 = 600.0;

/// Steps next to r = 0 that are sub-divided, and into how many sub-steps.
const FINE_STEPS: usize = 16;
const FINE_SUB: usize = 256;

/// A disk-shaped colony of radius R with delta rim growth Δk·Δx and optional motility.
///
/// With motility the force density is F·[e^{(r−R)/λm} − e^{−(r+R)/λm}]: the paper's
/// exponential at the rim, made odd in r so the polarization vanishes at the centre (the
/// correction is e^{−2R/λm} small).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadialColony {
    bulk: BulkParams,
    dk_dx: f64,
    radius: f64,
    motility: Option<Motility>,
}

/// Profiles of a solved radial colony on a uniform grid r ∈ [0, R].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadialSolution {
    /// Radius R.
    pub radius: f64,
    /// Grid: first point 0, last R.
    pub r: Vec<f64>,
    /// Isotropic pressure P = −(σ_rr + σ_θθ)/2.
    pub p: Vec<f64>,
    /// Radial stress σ_rr (0 at R).
    pub sigma_rr: Vec<f64>,
    /// Hoop stress σ_θθ.
    pub sigma_tt: Vec<f64>,
    /// Radial velocity v_r.
    pub v: Vec<f64>,
    /// Bulk velocity at the rim, v(R⁻).
    pub edge_velocity: f64,
    /// dr0/dt = v(R⁻) + Δk·Δx.
    pub front_speed: f64,
}

impl RadialSolution {
    /// The profile in the front frame, x − x0 = r − R, with P_x = −σ_rr, for direct comparison
    /// with the strip (and the CSV writer).
    pub fn front_table(&self) -> ProfileTable {
        ProfileTable {
            x_minus_x0: self.r.iter().map(|r| r - self.radius).collect(),
            p_x: self.sigma_rr.iter().map(|s| -s).collect(),
            v: self.v.clone(),
        }
    }
}

impl RadialColony {
    /// Validates: Δk·Δx finite; R finite, > 0 and R/λ ≤ 600.
    pub fn new(
        bulk: BulkParams,
        dk_dx: f64,
        radius: f64,
        motility: Option<Motility>,
    ) -> Result<Self> {
        finite("dk_dx", dk_dx)?;
        positive("radius", radius, "colony radius")?;
        if radius / bulk.lambda() > MAX_R_OVER_LAMBDA {
            return Err(TheoryError::InvalidParameter {
                name: "radius",
                value: radius,
                reason: format!(
                    "R/λ = {} > {MAX_R_OVER_LAMBDA}: use the quasi-1d result (identical to e^(-600))",
                    radius / bulk.lambda()
                ),
            });
        }
        Ok(Self {
            bulk,
            dk_dx,
            radius,
            motility,
        })
    }

    /// Bulk parameters.
    pub fn bulk(&self) -> &BulkParams {
        &self.bulk
    }

    /// Radius R.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Motility force density at r (outward).
    pub fn force_density(&self, r: f64) -> f64 {
        self.motility.map_or(0.0, |m| {
            let (f, lm, rr) = (m.f(), m.lambda_m(), self.radius);
            f * (((r - rr) / lm).exp() - (-(r + rr) / lm).exp())
        })
    }

    /// Closed-form dr0/dt of the non-motile colony: s·P_H·I1(R/λ)/I1'(R/λ) + Δk·Δx.
    ///
    /// Errors for a motile colony (no closed form; use [`RadialColony::solve`]).
    pub fn front_speed_exact(&self) -> Result<f64> {
        self.require_non_motile()?;
        let z = self.radius / self.bulk.lambda();
        let ratio = i1e(z) / (i0e(z) - i1e(z) / z);
        Ok(self.bulk.speed_scale() * self.bulk.p_h() * ratio + self.dk_dx)
    }

    /// Closed-form (P, σ_rr, σ_θθ, v) at radius r of the non-motile colony.
    pub fn exact_at(&self, r: f64) -> Result<RadialPoint> {
        self.require_non_motile()?;
        if !(0.0..=self.radius).contains(&r) {
            return Err(TheoryError::InvalidParameter {
                name: "r",
                value: r,
                reason: format!("must lie in [0, R = {}]", self.radius),
            });
        }
        let b = &self.bulk;
        let l = b.lambda();
        let z = self.radius / l;
        let d = i0e(z) - i1e(z) / z; // e^{−z} I1'(z)
        let x = r / l;
        let scale = ((r - self.radius) / l).exp();
        let q = -0.5 * b.p_h() * i0e(x) * scale / d;
        let v = b.speed_scale() * b.p_h() * i1e(x) * scale / d;
        // v/r, finite at r = 0: I1(x)/x → 1/2.
        let v_over_r = if x > 1e-8 {
            v / r
        } else {
            b.speed_scale() * b.p_h() * 0.5 * scale / d / l
        };
        let p = b.p_h() + q;
        Ok(RadialPoint {
            p,
            sigma_rr: b.p_h() - 2.0 * p - 2.0 * v_over_r / b.kappa(),
            sigma_tt: -b.p_h() + 2.0 * v_over_r / b.kappa(),
            v,
        })
    }

    fn require_non_motile(&self) -> Result<()> {
        match self.motility {
            None => Ok(()),
            Some(m) => Err(TheoryError::InvalidParameter {
                name: "motility",
                value: m.f(),
                reason: "the closed form is non-motile; solve numerically".to_string(),
            }),
        }
    }

    /// Solves the boundary-value problem numerically on `n_out` ≥ 2 grid points (RK4 shooting
    /// with step ≤ min(λ, λm)/400; the problem is linear, so two shots are exact).
    pub fn solve(&self, n_out: usize) -> Result<RadialSolution> {
        self.solve_with(n_out, 400)
    }

    /// As [`RadialColony::solve`] with `steps_per_length` RK4 steps per min(λ, λm).
    pub fn solve_with(&self, n_out: usize, steps_per_length: usize) -> Result<RadialSolution> {
        if n_out < 2 {
            return Err(TheoryError::InvalidParameter {
                name: "n_out",
                value: n_out as f64,
                reason: "need at least the centre and the rim".to_string(),
            });
        }
        let b = self.bulk;
        let big_r = self.radius;
        let scale_len = self
            .motility
            .map_or(b.lambda(), |m| b.lambda().min(m.lambda_m()));
        let h_max = scale_len / steps_per_length.max(10) as f64;
        let intervals = n_out - 1;
        let per = ((big_r / intervals as f64) / h_max).ceil().max(1.0) as usize;
        let steps = intervals * per;
        let h = big_r / steps as f64;
        let (rg, kap) = (b.rho() * b.gamma(), b.kappa());

        // y = [q = P − P_H, w = r·v];  q' = f_m/2 − ργ·w/r,  w' = −κ·r·q.
        let rhs = |forced: bool| {
            move |r: f64, y: &[f64; 2]| {
                let w_over_r = if r > 0.0 { y[1] / r } else { 0.0 };
                let f = if forced { self.force_density(r) } else { 0.0 };
                [0.5 * f - rg * w_over_r, -kap * r * y[0]]
            }
        };
        let shoot = |forced: bool, y0: [f64; 2]| {
            let f = rhs(forced);
            let mut out = Vec::with_capacity(n_out);
            let mut y = y0;
            out.push(y);
            for i in 0..steps {
                let r = i as f64 * h;
                if i < FINE_STEPS {
                    // Near the regular singular point r = 0 the w/r term limits RK4's accuracy;
                    // sub-stepping the first few steps restores it at negligible cost.
                    let hs = h / FINE_SUB as f64;
                    for j in 0..FINE_SUB {
                        y = rk4_step(&f, r + j as f64 * hs, &y, hs);
                    }
                } else {
                    y = rk4_step(&f, r, &y, h);
                }
                if (i + 1) % per == 0 {
                    out.push(y);
                }
            }
            out
        };
        let hom = shoot(false, [1.0, 0.0]);
        let part = if self.motility.is_some() {
            shoot(true, [0.0, 0.0])
        } else {
            vec![[0.0, 0.0]; n_out]
        };
        // σ_rr(R) = −P_H − 2q(R) − 2w(R)/(κR²) = 0, linear in the homogeneous amplitude c.
        let bc = |y: &[f64; 2]| 2.0 * y[0] + 2.0 * y[1] / (kap * big_r * big_r);
        let (yh, yp) = (hom[intervals], part[intervals]);
        let c = -(b.p_h() + bc(&yp)) / bc(&yh);
        if !c.is_finite() {
            return Err(TheoryError::Numerical(format!(
                "shooting amplitude not finite (R/λ = {})",
                big_r / b.lambda()
            )));
        }
        let mut sol = RadialSolution {
            radius: big_r,
            r: Vec::with_capacity(n_out),
            p: Vec::with_capacity(n_out),
            sigma_rr: Vec::with_capacity(n_out),
            sigma_tt: Vec::with_capacity(n_out),
            v: Vec::with_capacity(n_out),
            edge_velocity: 0.0,
            front_speed: 0.0,
        };
        for i in 0..n_out {
            let r = if i == intervals {
                big_r
            } else {
                i as f64 * per as f64 * h
            };
            let q = part[i][0] + c * hom[i][0];
            let w = part[i][1] + c * hom[i][1];
            // v/r at the centre: w ≈ −κ q(0) r²/2.
            let (v, v_over_r) = if r > 0.0 {
                (w / r, w / (r * r))
            } else {
                (0.0, -0.5 * kap * q)
            };
            let p = b.p_h() + q;
            sol.r.push(r);
            sol.p.push(p);
            sol.sigma_rr.push(b.p_h() - 2.0 * p - 2.0 * v_over_r / kap);
            sol.sigma_tt.push(-b.p_h() + 2.0 * v_over_r / kap);
            sol.v.push(v);
        }
        sol.edge_velocity = sol.v[intervals];
        sol.front_speed = sol.edge_velocity + self.dk_dx;
        if sol.p.iter().chain(&sol.v).any(|x| !x.is_finite()) {
            return Err(TheoryError::Numerical(
                "non-finite value in the radial profile".to_string(),
            ));
        }
        Ok(sol)
    }
}

/// Stresses and velocity at one radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadialPoint {
    /// Isotropic pressure P.
    pub p: f64,
    /// σ_rr.
    pub sigma_rr: f64,
    /// σ_θθ.
    pub sigma_tt: f64,
    /// v_r.
    pub v: f64,
}

/// The paper's closure σ_θθ = −P_H imposed everywhere in a disk (non-motile), for comparison.
///
/// Then r(P_r − P_H) obeys W'' = W/λ²; regular pressure gives
/// P_r = P_H[1 − (R/r)·sinh(r/λ)/sinh(R/λ)] and v = s·P_H·(R/r)·cosh(r/λ)/sinh(R/λ), which is
/// singular at r = 0: a point source (P_H > 0) or sink (P_H < 0) of cells of strength
/// lim r·v = s·P_H·R/sinh(R/λ), exponentially small for R ≫ λ. dr0/dt = s·P_H·coth(R/λ) + Δk·Δx.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixedHoopDisk {
    bulk: BulkParams,
    dk_dx: f64,
    radius: f64,
}

impl FixedHoopDisk {
    /// Validates: Δk·Δx finite, R finite and > 0.
    pub fn new(bulk: BulkParams, dk_dx: f64, radius: f64) -> Result<Self> {
        Ok(Self {
            bulk,
            dk_dx: finite("dk_dx", dk_dx)?,
            radius: positive("radius", radius, "colony radius")?,
        })
    }

    /// (R/r)·sinh(r/λ)/sinh(R/λ) without overflow; its r → 0 limit is (R/λ)/sinh(R/λ).
    fn shape(&self, r: f64) -> f64 {
        let l = self.bulk.lambda();
        let (a, b) = (r / l, self.radius / l);
        let den = -(-2.0 * b).exp_m1();
        if a > 1e-8 {
            // (b/a)·sinh(a)/sinh(b) = (b/a)·e^{a−b}·(1 − e^{−2a})/(1 − e^{−2b})
            b / a * (a - b).exp() * -(-2.0 * a).exp_m1() / den
        } else {
            2.0 * b * (-b).exp() / den // b/sinh(b)
        }
    }

    /// P_r = −σ_rr at r ∈ [0, R] (0 outside).
    pub fn p_r(&self, r: f64) -> f64 {
        if r > self.radius || r < 0.0 {
            return 0.0;
        }
        self.bulk.p_h() * (1.0 - self.shape(r))
    }

    /// Hoop stress σ_θθ = −P_H (the closure).
    pub fn sigma_tt(&self) -> f64 {
        -self.bulk.p_h()
    }

    /// v(r) for 0 < r ≤ R; errors at r ≤ 0 where the closure puts a point source.
    pub fn v(&self, r: f64) -> Result<f64> {
        if !(r > 0.0 && r <= self.radius) {
            return Err(TheoryError::InvalidParameter {
                name: "r",
                value: r,
                reason: format!(
                    "must lie in (0, R = {}]: the fixed-hoop closure is singular at r = 0",
                    self.radius
                ),
            });
        }
        let l = self.bulk.lambda();
        // (R/r)·cosh(r/λ)/sinh(R/λ) = shape(r)·coth(r/λ)
        Ok(self.bulk.speed_scale() * self.bulk.p_h() * self.shape(r) / (r / l).tanh())
    }

    /// lim_{r→0} r·v = s·P_H·R/sinh(R/λ): the origin source strength per radian.
    pub fn origin_source(&self) -> f64 {
        self.bulk.speed_scale() * self.bulk.p_h() * self.bulk.lambda() * self.shape(0.0)
    }

    /// dr0/dt = s·P_H·coth(R/λ) + Δk·Δx.
    pub fn front_speed(&self) -> f64 {
        let l = self.bulk.lambda();
        self.bulk.speed_scale() * self.bulk.p_h() / (self.radius / l).tanh() + self.dk_dx
    }
}
