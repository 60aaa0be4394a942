//! Fit of the motility force density near the front, f(u) = F·e^{u/λm} (u = x − x0 ≤ 0),
//! giving F, λm and the motility tension T = F·λm with errors.
//!
//! Method: variable projection. For fixed k = 1/λm the best F is linear least squares, so the
//! residual is a 1D function of ln k; a log-spaced scan finds the basin and golden-section
//! search polishes it. Errors come from the Gauss–Newton covariance at the optimum (scaled by
//! the reduced χ² when no per-point errors are given).

use serde::{Deserialize, Serialize};

use crate::error::{Result, TheoryError, positive};
use crate::motile::Motility;
use crate::params::BulkParams;

/// Result of [`fit_front_exponential`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExpFit {
    /// Amplitude F at the front.
    pub f: f64,
    /// Standard error of F.
    pub f_err: f64,
    /// Decay length λm.
    pub lambda_m: f64,
    /// Standard error of λm.
    pub lambda_m_err: f64,
    /// Motility tension T = F·λm.
    pub tension: f64,
    /// Standard error of T (with the F–λm covariance).
    pub tension_err: f64,
    /// Points used (finite, inside the window).
    pub n_used: usize,
    /// Points dropped because a value or its error was non-finite (or the error ≤ 0).
    pub n_nonfinite: usize,
    /// χ²/(n − 2), with the given errors or unit weights.
    pub chi2_reduced: f64,
}

impl ExpFit {
    /// The fitted force density as a [`Motility`] for the theory.
    pub fn motility(&self) -> Result<Motility> {
        Motility::new(self.f, self.lambda_m)
    }
}

/// Fits f = F·e^{u/λm} to points with −depth ≤ u ≤ 0.
///
/// `err`: optional per-point standard errors (weights 1/err²; errors then taken as absolute).
pub fn fit_front_exponential(
    u: &[f64],
    f: &[f64],
    err: Option<&[f64]>,
    depth: f64,
) -> Result<ExpFit> {
    if u.len() != f.len() {
        return Err(TheoryError::LengthMismatch {
            what: "fit data",
            detail: format!("u has {}, f has {}", u.len(), f.len()),
        });
    }
    if let Some(e) = err
        && e.len() != u.len()
    {
        return Err(TheoryError::LengthMismatch {
            what: "fit errors",
            detail: format!("u has {}, err has {}", u.len(), e.len()),
        });
    }
    positive("depth", depth, "fit window into the colony")?;
    let mut pts = Vec::with_capacity(u.len());
    let mut n_nonfinite = 0;
    for i in 0..u.len() {
        let e = err.map_or(1.0, |e| e[i]);
        if !(u[i].is_finite() && f[i].is_finite() && e.is_finite() && e > 0.0) {
            n_nonfinite += 1;
            continue;
        }
        if u[i] <= 0.0 && u[i] >= -depth {
            pts.push((u[i], f[i], 1.0 / (e * e)));
        }
    }
    let n = pts.len();
    if n < 3 {
        return Err(TheoryError::Fit(format!(
            "need ≥ 3 finite points in −{depth} ≤ x − x0 ≤ 0, have {n} ({n_nonfinite} non-finite dropped)"
        )));
    }
    let (umin, umax) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let span = umax - umin;
    if span <= 0.0 {
        return Err(TheoryError::Fit(
            "all points at the same position".to_string(),
        ));
    }
    let amp = |k: f64| {
        let (mut num, mut den) = (0.0, 0.0);
        for &(x, y, w) in &pts {
            let e = (k * x).exp();
            num += w * y * e;
            den += w * e * e;
        }
        num / den
    };
    let resid = |k: f64| {
        let a = amp(k);
        pts.iter()
            .map(|&(x, y, w)| w * (y - a * (k * x).exp()).powi(2))
            .sum::<f64>()
    };
    // Scan ln k over decay lengths from 100·span down to span/1000.
    let (lo, hi) = ((0.01 / span).ln(), (1000.0 / span).ln());
    let m = 240;
    let grid: Vec<f64> = (0..=m)
        .map(|i| lo + (hi - lo) * i as f64 / m as f64)
        .collect();
    let vals: Vec<f64> = grid.iter().map(|&g| resid(g.exp())).collect();
    let ibest = (0..=m)
        .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
        .expect("non-empty grid");
    if ibest == 0 || ibest == m {
        return Err(TheoryError::Fit(format!(
            "no decay length resolved: best λm at the edge of [{:.3e}, {:.3e}] (profile flat, \
             growing into the bulk, or steeper than the sampling)",
            span / 1000.0,
            span * 100.0
        )));
    }
    // Golden-section on [grid[i−1], grid[i+1]].
    let (mut a, mut b) = (grid[ibest - 1], grid[ibest + 1]);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (resid(c.exp()), resid(d.exp()));
    for _ in 0..200 {
        if (b - a).abs() < 1e-13 {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = resid(c.exp());
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = resid(d.exp());
        }
    }
    let k = (0.5 * (a + b)).exp();
    let f_amp = amp(k);
    let chi2 = resid(k);
    let dof = (n - 2) as f64;
    let chi2_reduced = chi2 / dof;
    // Normal matrix for (F, k): J = [e^{ku}, F·u·e^{ku}].
    let (mut n11, mut n12, mut n22) = (0.0, 0.0, 0.0);
    for &(x, _, w) in &pts {
        let e = (k * x).exp();
        let (j1, j2) = (e, f_amp * x * e);
        n11 += w * j1 * j1;
        n12 += w * j1 * j2;
        n22 += w * j2 * j2;
    }
    let det = n11 * n22 - n12 * n12;
    if !(det.is_finite() && det > 0.0) {
        return Err(TheoryError::Fit(
            "singular normal matrix (F ≈ 0 or degenerate positions)".to_string(),
        ));
    }
    let s2 = if err.is_some() { 1.0 } else { chi2_reduced };
    let (vf, vk, cfk) = (s2 * n22 / det, s2 * n11 / det, -s2 * n12 / det);
    let lambda_m = 1.0 / k;
    let var_t = vf / (k * k) + f_amp * f_amp * vk / k.powi(4) - 2.0 * f_amp * cfk / k.powi(3);
    Ok(ExpFit {
        f: f_amp,
        f_err: vf.sqrt(),
        lambda_m,
        lambda_m_err: vk.sqrt() / (k * k),
        tension: f_amp * lambda_m,
        tension_err: var_t.max(0.0).sqrt(),
        n_used: n,
        n_nonfinite,
        chi2_reduced,
    })
}

/// Fits a measured polarization profile ⟨p·outward⟩(u), converting it to the force density
/// 2ργ·v0·⟨cos θ⟩ first (errors scale the same way).
pub fn fit_polarization_profile(
    bulk: &BulkParams,
    v0: f64,
    u: &[f64],
    polarization: &[f64],
    err: Option<&[f64]>,
    depth: f64,
) -> Result<ExpFit> {
    crate::error::finite("v0", v0)?;
    let c = bulk.friction_density() * v0;
    if c == 0.0 {
        return Err(TheoryError::InvalidParameter {
            name: "v0",
            value: v0,
            reason: "no motility: the force density is identically 0".to_string(),
        });
    }
    let f: Vec<f64> = polarization.iter().map(|p| c * p).collect();
    let e: Option<Vec<f64>> = err.map(|e| e.iter().map(|x| (c * x).abs()).collect());
    fit_front_exponential(u, &f, e.as_deref(), depth)
}
