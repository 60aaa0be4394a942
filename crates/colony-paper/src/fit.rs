//! The fits the claims use, on colony-stats' least squares: lines and quadratics
//! (weighted when errors are given) and power laws in log-log, with parameter errors.

/// Coefficients c[k] of Σ c_k x^k with standard errors.
#[derive(Clone, Debug, PartialEq)]
pub struct PolyFit {
    pub coef: Vec<f64>,
    pub err: Vec<f64>,
    /// χ² per degree of freedom (with unit weights when no errors were given).
    pub chi2_dof: f64,
}

impl PolyFit {
    pub fn eval(&self, x: f64) -> f64 {
        self.coef.iter().rev().fold(0.0, |acc, c| acc * x + c)
    }
}

/// Fits a line (`degree` 1) or a quadratic (2) with colony-stats' least squares;
/// `yerr` (same length, > 0) weights the points, whose errors are then scaled by
/// √(χ²/dof) when that exceeds 1; without it they come from the residuals. Points with a
/// non-finite value or error are left out. None with fewer points than parameters + 1, a
/// singular system or another degree.
pub fn poly(x: &[f64], y: &[f64], yerr: Option<&[f64]>, degree: usize) -> Option<PolyFit> {
    let m = degree + 1;
    let keep: Vec<usize> = (0..x.len().min(y.len()))
        .filter(|&i| {
            let e = yerr.map_or(1.0, |e| e[i]);
            x[i].is_finite() && y[i].is_finite() && e.is_finite() && e > 0.0
        })
        .collect();
    if keep.len() < m + 1 {
        return None;
    }
    let px: Vec<f64> = keep.iter().map(|&i| x[i]).collect();
    let py: Vec<f64> = keep.iter().map(|&i| y[i]).collect();
    let pe: Option<Vec<f64>> = yerr.map(|e| keep.iter().map(|&i| e[i]).collect());
    let err = |e: colony_stats::Estimate| e.error.unwrap_or(f64::NAN);
    let (coef, errs, chi2, dof) = match degree {
        1 => {
            let f = match &pe {
                Some(e) => colony_stats::fit::line_fit(&px, &py, &vec![0.0; px.len()], e)?,
                None => colony_stats::fit::ols(&px, &py)?,
            };
            let (i, s) = (f.intercept(), f.slope());
            (vec![i.value, s.value], vec![err(i), err(s)], f.chi2, f.dof)
        }
        2 => {
            let f = colony_stats::fit::quadratic_fit(&px, &py, pe.as_deref())?;
            let c: Vec<_> = (0..3).map(|k| f.coefficient(k)).collect();
            (
                c.iter().map(|e| e.value).collect(),
                c.into_iter().map(err).collect(),
                f.chi2,
                f.dof,
            )
        }
        _ => return None,
    };
    Some(PolyFit {
        coef,
        err: errs,
        chi2_dof: chi2 / dof as f64,
    })
}

/// y = A x^p fitted as a line in (ln x, ln y) over the positive points: (p, error of p).
pub fn power_law(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0 && a.is_finite() && b.is_finite())
        .map(|(a, b)| (a.ln(), b.ln()))
        .unzip();
    let f = poly(&lx, &ly, None, 1)?;
    Some((f.coef[1], f.err[1]))
}

/// Weighted mean of values with errors: (mean, error).
pub fn weighted_mean(v: &[(f64, f64)]) -> Option<(f64, f64)> {
    let (mut sw, mut s) = (0.0, 0.0);
    for &(x, e) in v {
        if x.is_finite() && e.is_finite() && e > 0.0 {
            sw += 1.0 / (e * e);
            s += x / (e * e);
        }
    }
    (sw > 0.0).then(|| (s / sw, sw.sqrt().recip()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_quadratic_and_power_law() {
        let x: Vec<f64> = (1..8).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| 1.0 + 2.0 * v + 0.5 * v * v).collect();
        let f = poly(&x, &y, None, 2).unwrap();
        for (c, want) in f.coef.iter().zip([1.0, 2.0, 0.5]) {
            assert!((c - want).abs() < 1e-9);
        }
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v * v).collect();
        let (p, e) = power_law(&x, &y).unwrap();
        assert!((p - 2.0).abs() < 1e-9 && e < 1e-6);
    }

    #[test]
    fn too_few_points_give_none() {
        assert!(poly(&[1.0, 2.0], &[1.0, 2.0], None, 1).is_none());
        assert!(weighted_mean(&[]).is_none());
    }
}
