//! Non-motile quasi-1d strip (MODEL.md §10): the delta surface-growth form with its exact
//! cosh profile, and the piecewise form with a growth layer of width Δx.
//!
//! Lab frame: the strip is centred at x = 0 with fronts at ±x0; profiles are even in x
//! (pressure) or odd (velocity). Outside the colony (|x| > x0) there are no cells: pressure and
//! velocity evaluate to 0. For the front frame u = x − x0 see [`crate::FrontProfile`].
//!
//! Equations: k = (κ/2)(P_H − P_x) (+ surface growth), ∂x v = k, ∂x σ_xx = 2ργv with
//! P_x = −σ_xx; hence ∂x² P_x = (P_x − P_H)/λ² and v = −∂x P_x/(2ργ).

use serde::{Deserialize, Serialize};

use crate::error::{Result, TheoryError, finite, positive};
use crate::ode::{cosh_ratio, sinh_cosh_ratio};
use crate::params::BulkParams;
use crate::phase::{Phase, PhaseDecision, classify};

/// Critical homeostatic pressure of a large non-motile colony, P_H^C = −Δk·Δx·sqrt(4ργ/κ).
pub fn critical_pressure(bulk: &BulkParams, dk_dx: f64) -> f64 {
    -dk_dx / bulk.speed_scale()
}

/// Expansion speed of a large (x0 ≫ λ) non-motile colony, v(x0) = P_H·sqrt(κ/(4ργ)) + Δk·Δx.
pub fn front_speed(bulk: &BulkParams, dk_dx: f64) -> f64 {
    bulk.p_h() * bulk.speed_scale() + dk_dx
}

/// Phase of a non-motile strip (delta surface growth), with the numbers behind it.
pub fn classify_strip(bulk: &BulkParams, dk_dx: f64) -> PhaseDecision {
    classify(
        bulk.p_h(),
        critical_pressure(bulk, dk_dx),
        front_speed(bulk, dk_dx),
    )
}

/// Steady full width 2x0 = 2λ·atanh(P_H^C/P_H) of a phase-I strip (delta form).
///
/// Errors in phase II/III (the colony grows without bound), and when there is no surface
/// growth to balance bulk death (Δk·Δx ≤ 0 with P_H < 0: the colony shrinks to nothing).
pub fn steady_size(bulk: &BulkParams, dk_dx: f64) -> Result<f64> {
    finite("dk_dx", dk_dx)?;
    let p_h = bulk.p_h();
    let p_h_c = critical_pressure(bulk, dk_dx);
    let d = classify_strip(bulk, dk_dx);
    let no = |reason: &str| TheoryError::NoFiniteSize {
        phase: d.phase,
        p_h,
        p_h_c,
        reason: reason.to_string(),
    };
    match d.phase {
        Phase::II => return Err(no("it grows without bound under tension (P_H^C < P_H ≤ 0)")),
        Phase::III => return Err(no("it grows without bound under pressure (P_H > 0)")),
        Phase::I => {}
    }
    if p_h >= 0.0 || dk_dx <= 0.0 {
        return Err(no(
            "without positive surface growth nothing balances bulk death: the colony shrinks to zero",
        ));
    }
    let r = p_h_c / p_h;
    if r >= 1.0 {
        return Err(no("P_H = P_H^C: the steady size is infinite (marginal)"));
    }
    Ok(2.0 * bulk.lambda() * r.atanh())
}

/// Δk·Δx from a measured expansion speed of a large colony: inverts v(x0) = P_H·s + Δk·Δx.
pub fn dk_dx_from_speed(bulk: &BulkParams, v_front: f64) -> Result<f64> {
    finite("v_front", v_front)?;
    Ok(v_front - bulk.p_h() * bulk.speed_scale())
}

/// Non-motile strip of finite half-width x0 with delta surface growth (exact cosh solution).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DeltaStrip {
    bulk: BulkParams,
    dk_dx: f64,
    x0: f64,
}

impl DeltaStrip {
    /// Validates: Δk·Δx finite, x0 finite and > 0.
    pub fn new(bulk: BulkParams, dk_dx: f64, x0: f64) -> Result<Self> {
        Ok(Self {
            bulk,
            dk_dx: finite("dk_dx", dk_dx)?,
            x0: positive("x0", x0, "half-width of the strip")?,
        })
    }

    /// Bulk parameters.
    pub fn bulk(&self) -> &BulkParams {
        &self.bulk
    }

    /// Half-width x0.
    pub fn x0(&self) -> f64 {
        self.x0
    }

    /// Surface growth Δk·Δx.
    pub fn dk_dx(&self) -> f64 {
        self.dk_dx
    }

    /// P_x(x) = P_H[1 − cosh(x/λ)/cosh(x0/λ)] for |x| ≤ x0, 0 outside.
    pub fn p_x(&self, x: f64) -> f64 {
        if x.abs() > self.x0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        self.bulk.p_h() * (1.0 - cosh_ratio(x / l, self.x0 / l))
    }

    /// v(x) = P_H·s·sinh(x/λ)/cosh(x0/λ) for |x| < x0 (from ∂x v = k, v(0) = 0), 0 outside.
    ///
    /// The front itself moves faster by Δk·Δx: the delta growth is a jump in v at x0.
    pub fn v(&self, x: f64) -> f64 {
        if x.abs() > self.x0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        self.bulk.p_h() * self.bulk.speed_scale() * sinh_cosh_ratio(x / l, self.x0 / l)
    }

    /// dx0/dt = P_H·s·tanh(x0/λ) + Δk·Δx.
    pub fn front_speed(&self) -> f64 {
        let l = self.bulk.lambda();
        self.bulk.p_h() * self.bulk.speed_scale() * (self.x0 / l).tanh() + self.dk_dx
    }
}

/// Non-motile strip with surface growth Δk spread over a layer of width Δx at each front
/// (MODEL.md §10 "piecewise"); velocity is continuous.
///
/// With a = x0 − Δx: bulk P = P_H + A·cosh(x/λ); layer
/// P = P_H + 2Δk/κ + B·cosh((x−a)/λ) + C·sinh((x−a)/λ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PiecewiseStrip {
    bulk: BulkParams,
    dk: f64,
    dx: f64,
    x0: f64,
}

/// Layers much wider than λ are outside the model's intent and overflow cosh(Δx/λ).
const MAX_DX_OVER_LAMBDA: f64 = 300.0;

impl PiecewiseStrip {
    /// Validates: Δk finite; 0 < Δx ≤ x0; Δx/λ ≤ 300.
    pub fn new(bulk: BulkParams, dk: f64, dx: f64, x0: f64) -> Result<Self> {
        finite("dk", dk)?;
        positive("dx", dx, "growth-layer width")?;
        positive("x0", x0, "half-width of the strip")?;
        if dx > x0 {
            return Err(TheoryError::InvalidParameter {
                name: "dx",
                value: dx,
                reason: format!("growth layer wider than the half-width x0 = {x0}"),
            });
        }
        if dx / bulk.lambda() > MAX_DX_OVER_LAMBDA {
            return Err(TheoryError::InvalidParameter {
                name: "dx",
                value: dx,
                reason: format!(
                    "Δx/λ = {} > {MAX_DX_OVER_LAMBDA}: the layer is meant to be thin",
                    dx / bulk.lambda()
                ),
            });
        }
        Ok(Self { bulk, dk, dx, x0 })
    }

    /// Builds from the integrated surface growth Δk·Δx (Δk = Δk·Δx / Δx).
    pub fn from_dk_dx(bulk: BulkParams, dk_dx: f64, dx: f64, x0: f64) -> Result<Self> {
        let dk = crate::params::dk_from_dk_dx(dk_dx, dx)?;
        Self::new(bulk, dk, dx, x0)
    }

    /// Bulk parameters.
    pub fn bulk(&self) -> &BulkParams {
        &self.bulk
    }

    /// Extra growth rate Δk in the layer.
    pub fn dk(&self) -> f64 {
        self.dk
    }

    /// Layer width Δx.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Half-width x0.
    pub fn x0(&self) -> f64 {
        self.x0
    }

    /// Inner edge of the layer, a = x0 − Δx.
    pub fn a(&self) -> f64 {
        self.x0 - self.dx
    }

    /// 2Δk/κ, the pressure shift that the extra growth corresponds to.
    fn shift(&self) -> f64 {
        2.0 * self.dk / self.bulk.kappa()
    }

    /// M = P_H − (2Δk/κ)(cosh(Δx/λ) − 1), so that A = −M/cosh(x0/λ).
    fn m(&self) -> f64 {
        let l = self.bulk.lambda();
        let c1 = 2.0 * (0.5 * self.dx / l).sinh().powi(2); // cosh − 1 without cancellation
        self.bulk.p_h() - self.shift() * c1
    }

    /// MODEL.md's constants (A, B, C). A = −M/cosh(x0/λ) underflows to 0 for x0/λ ≳ 700;
    /// B and C are computed without overflow.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        let l = self.bulk.lambda();
        let m = self.m();
        let a = -m / (self.x0 / l).cosh();
        let b = -m * cosh_ratio(self.a() / l, self.x0 / l) - self.shift();
        let c = -m * sinh_cosh_ratio(self.a() / l, self.x0 / l);
        (a, b, c)
    }

    /// P_x(x), continuous with continuous derivative at |x| = a; 0 outside the colony.
    pub fn p_x(&self, x: f64) -> f64 {
        let ax = x.abs();
        if ax > self.x0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        if ax <= self.a() {
            self.bulk.p_h() - self.m() * cosh_ratio(ax / l, self.x0 / l)
        } else {
            let (_, b, c) = self.coefficients();
            let xi = (ax - self.a()) / l;
            self.bulk.p_h() + self.shift() + b * xi.cosh() + c * xi.sinh()
        }
    }

    /// v(x) = −∂x P_x/(2ργ), odd in x, continuous; at |x| = x0 it equals the front speed.
    pub fn v(&self, x: f64) -> f64 {
        let ax = x.abs();
        if ax > self.x0 {
            return 0.0;
        }
        let l = self.bulk.lambda();
        let s = self.bulk.speed_scale();
        let mag = if ax <= self.a() {
            s * self.m() * sinh_cosh_ratio(ax / l, self.x0 / l)
        } else {
            let (_, b, c) = self.coefficients();
            let xi = (ax - self.a()) / l;
            -s * (b * xi.sinh() + c * xi.cosh())
        };
        if x < 0.0 { -mag } else { mag }
    }

    /// v(x0) = s·{[P_H − (2Δk/κ)(cosh(Δx/λ) − 1)]·tanh(x0/λ) + (2Δk/κ)·sinh(Δx/λ)}.
    pub fn front_speed(&self) -> f64 {
        let l = self.bulk.lambda();
        self.bulk.speed_scale()
            * (self.m() * (self.x0 / l).tanh() + self.shift() * (self.dx / l).sinh())
    }

    /// Critical P_H for unbounded growth (x0 → ∞): −(2Δk/κ)(1 − e^{−Δx/λ}).
    ///
    /// Tends to the delta form −Δk·Δx·sqrt(4ργ/κ) as Δx/λ → 0.
    pub fn critical_pressure(&self) -> f64 {
        critical_pressure_piecewise(&self.bulk, self.dk, self.dx)
    }
}

/// Critical P_H of the piecewise form for a large colony: −(2Δk/κ)(1 − e^{−Δx/λ}).
pub fn critical_pressure_piecewise(bulk: &BulkParams, dk: f64, dx: f64) -> f64 {
    -2.0 * dk / bulk.kappa() * (-(-dx / bulk.lambda()).exp_m1())
}

/// Steady half-width x0 of the piecewise form (v(x0) = 0), for phase I.
///
/// tanh(x0/λ) = −(2Δk/κ)·sinh(Δx/λ)/[P_H − (2Δk/κ)(cosh(Δx/λ) − 1)]; errors when that has no
/// solution with x0 ≥ Δx.
pub fn steady_half_width_piecewise(bulk: &BulkParams, dk: f64, dx: f64) -> Result<f64> {
    finite("dk", dk)?;
    positive("dx", dx, "growth-layer width")?;
    let l = bulk.lambda();
    let p_h = bulk.p_h();
    let p_h_c = critical_pressure_piecewise(bulk, dk, dx);
    let shift = 2.0 * dk / bulk.kappa();
    let m = p_h - shift * 2.0 * (0.5 * dx / l).sinh().powi(2);
    let d = classify(
        p_h,
        p_h_c,
        bulk.speed_scale() * (m + shift * (dx / l).sinh()),
    );
    let no = |reason: String| TheoryError::NoFiniteSize {
        phase: d.phase,
        p_h,
        p_h_c,
        reason,
    };
    if d.phase != Phase::I {
        return Err(no("the colony grows without bound".to_string()));
    }
    let t = -shift * (dx / l).sinh() / m;
    if !(t > 0.0 && t < 1.0) {
        return Err(no(format!(
            "tanh(x0/λ) would be {t}: no steady state (the colony shrinks to zero or is marginal)"
        )));
    }
    let x0 = l * t.atanh();
    if x0 < dx {
        return Err(no(format!(
            "the steady half-width {x0} is thinner than the growth layer Δx = {dx}"
        )));
    }
    Ok(x0)
}

/// Δk from a measured front speed with the piecewise form (v(x0) is linear in Δk).
///
/// `x0 = None` means a large colony (tanh(x0/λ) = 1). The paper uses Δx* = 0.7.
pub fn dk_from_speed_piecewise(
    bulk: &BulkParams,
    dx: f64,
    x0: Option<f64>,
    v_front: f64,
) -> Result<f64> {
    finite("v_front", v_front)?;
    positive("dx", dx, "growth-layer width")?;
    let l = bulk.lambda();
    let th = match x0 {
        Some(x0) => (positive("x0", x0, "half-width of the strip")? / l).tanh(),
        None => 1.0,
    };
    let d = dx / l;
    // sinh(d) − (cosh(d) − 1)·tanh ≥ 1 − e^{−d} > 0: always invertible.
    let denom = 2.0 / bulk.kappa() * (d.sinh() - 2.0 * (0.5 * d).sinh().powi(2) * th);
    Ok((v_front / bulk.speed_scale() - bulk.p_h() * th) / denom)
}

/// Δk·Δx from a measured front speed of a strip of finite half-width x0 (delta form).
pub fn dk_dx_from_speed_finite(bulk: &BulkParams, x0: f64, v_front: f64) -> Result<f64> {
    finite("v_front", v_front)?;
    positive("x0", x0, "half-width of the strip")?;
    Ok(v_front - bulk.p_h() * bulk.speed_scale() * (x0 / bulk.lambda()).tanh())
}
