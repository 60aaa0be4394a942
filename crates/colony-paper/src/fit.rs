//! Small least-squares fits for the claims: polynomials (weighted when errors are given)
//! and power laws in log-log, each with parameter errors.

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

/// Fits a polynomial of `degree`; `yerr` (same length, > 0) weights the points. Errors are
/// scaled by √(χ²/dof) when that exceeds 1 (scatter beyond the error bars), and always
/// without weights. None with fewer points than parameters + 1 or a singular system.
pub fn poly(x: &[f64], y: &[f64], yerr: Option<&[f64]>, degree: usize) -> Option<PolyFit> {
    let m = degree + 1;
    let pts: Vec<(f64, f64, f64)> = (0..x.len().min(y.len()))
        .map(|i| (x[i], y[i], yerr.map_or(1.0, |e| e[i])))
        .filter(|(a, b, e)| a.is_finite() && b.is_finite() && e.is_finite() && *e > 0.0)
        .collect();
    if pts.len() < m + 1 {
        return None;
    }
    let mut a = vec![vec![0.0; m]; m];
    let mut b = vec![0.0; m];
    for &(xi, yi, ei) in &pts {
        let w = 1.0 / (ei * ei);
        let pw: Vec<f64> = (0..m).map(|k| xi.powi(k as i32)).collect();
        for r in 0..m {
            b[r] += w * pw[r] * yi;
            for c in 0..m {
                a[r][c] += w * pw[r] * pw[c];
            }
        }
    }
    let inv = invert(&a)?;
    let coef: Vec<f64> = (0..m)
        .map(|r| (0..m).map(|c| inv[r][c] * b[c]).sum())
        .collect();
    let f = PolyFit {
        coef,
        err: Vec::new(),
        chi2_dof: 0.0,
    };
    let chi2: f64 = pts
        .iter()
        .map(|&(xi, yi, ei)| ((yi - f.eval(xi)) / ei).powi(2))
        .sum();
    let dof = (pts.len() - m) as f64;
    let chi2_dof = chi2 / dof;
    let scale = if yerr.is_none() {
        chi2_dof
    } else {
        chi2_dof.max(1.0)
    };
    let err = (0..m)
        .map(|k| (inv[k][k] * scale).max(0.0).sqrt())
        .collect();
    Some(PolyFit {
        coef: f.coef,
        err,
        chi2_dof,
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

/// Gauss–Jordan inverse of a small symmetric matrix; None when singular.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut row = r.clone();
            row.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        let scale = m.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        if m[p][c].abs() <= 1e-14 * scale.max(f64::MIN_POSITIVE) {
            return None;
        }
        m.swap(c, p);
        let d = m[c][c];
        for v in &mut m[c] {
            *v /= d;
        }
        let pivot = m[c].clone();
        for (r, row) in m.iter_mut().enumerate() {
            let f = row[c];
            if r != c && f != 0.0 {
                for (x, p) in row.iter_mut().zip(&pivot) {
                    *x -= f * p;
                }
            }
        }
    }
    Some(m.into_iter().map(|r| r[n..].to_vec()).collect())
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
