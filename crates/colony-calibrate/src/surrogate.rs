//! A noise-aware response surface: a weighted least-squares quadratic (linear when there are
//! too few points) in the unit coordinates of the searched parameters, with the covariance
//! of its coefficients so that each prediction carries an uncertainty.

/// A fitted surface y(u) ≈ Σ c_k φ_k(u).
#[derive(Clone, Debug)]
pub struct Surface {
    dim: usize,
    quadratic: bool,
    coef: Vec<f64>,
    /// Covariance of the coefficients, scaled by the reduced χ² when that exceeds 1
    /// (the scatter then is larger than the error bars say: model error or noise).
    cov: Vec<Vec<f64>>,
    pub chi2_per_dof: f64,
}

fn basis(u: &[f64], quadratic: bool) -> Vec<f64> {
    let mut b = vec![1.0];
    b.extend_from_slice(u);
    if quadratic {
        for i in 0..u.len() {
            for j in i..u.len() {
                b.push(u[i] * u[j]);
            }
        }
    }
    b
}

/// Number of coefficients of the quadratic surface in `dim` dimensions.
pub fn n_quadratic(dim: usize) -> usize {
    (dim + 1) * (dim + 2) / 2
}

impl Surface {
    /// Fits points `u` (unit coordinates) with values `y` and errors `e`; `floor` is added
    /// in quadrature to every error so that a point with a tiny error bar does not pin the fit.
    pub fn fit(u: &[Vec<f64>], y: &[f64], e: &[f64], floor: f64) -> Option<Surface> {
        let n = u.len();
        let dim = u.first()?.len();
        // Keep at least two spare points for the χ² before fitting curvature.
        let quadratic = n >= n_quadratic(dim) + 2;
        let p = if quadratic { n_quadratic(dim) } else { dim + 1 };
        if n < p.min(dim + 1) || n == 0 {
            return None;
        }
        let mut a = vec![vec![0.0; p]; p];
        let mut r = vec![0.0; p];
        for k in 0..n {
            let w = 1.0 / (e[k] * e[k] + floor * floor).max(1e-300);
            let b = basis(&u[k], quadratic);
            for i in 0..p {
                r[i] += w * b[i] * y[k];
                for j in 0..p {
                    a[i][j] += w * b[i] * b[j];
                }
            }
        }
        // A small ridge keeps the system solvable when points are few or collinear.
        let trace: f64 = (0..p).map(|i| a[i][i]).sum::<f64>() / p as f64;
        for (i, row) in a.iter_mut().enumerate() {
            row[i] += 1e-9 * trace.max(1e-300);
        }
        let inv = invert(&a)?;
        let coef: Vec<f64> = (0..p)
            .map(|i| (0..p).map(|j| inv[i][j] * r[j]).sum())
            .collect();
        let mut chi2 = 0.0;
        for k in 0..n {
            let b = basis(&u[k], quadratic);
            let f: f64 = b.iter().zip(&coef).map(|(x, c)| x * c).sum();
            chi2 += (y[k] - f).powi(2) / (e[k] * e[k] + floor * floor).max(1e-300);
        }
        let dof = n.saturating_sub(p);
        let chi2_per_dof = if dof > 0 { chi2 / dof as f64 } else { 1.0 };
        let s = chi2_per_dof.max(1.0);
        let cov = inv
            .into_iter()
            .map(|row| row.into_iter().map(|x| x * s).collect())
            .collect();
        Some(Surface {
            dim,
            quadratic,
            coef,
            cov,
            chi2_per_dof,
        })
    }

    /// Prediction and its standard deviation at `u`.
    pub fn predict(&self, u: &[f64]) -> (f64, f64) {
        debug_assert_eq!(u.len(), self.dim);
        let b = basis(u, self.quadratic);
        let m: f64 = b.iter().zip(&self.coef).map(|(x, c)| x * c).sum();
        let mut v = 0.0;
        for i in 0..b.len() {
            for j in 0..b.len() {
                v += b[i] * self.cov[i][j] * b[j];
            }
        }
        (m, v.max(0.0).sqrt())
    }

    pub fn is_quadratic(&self) -> bool {
        self.quadratic
    }
}

/// Inverse of a small symmetric positive matrix by Gauss–Jordan with partial pivoting.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut r = row.clone();
            r.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            r
        })
        .collect();
    for c in 0..n {
        let piv = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))?;
        if m[piv][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, piv);
        let d = m[c][c];
        for x in m[c].iter_mut() {
            *x /= d;
        }
        for r in 0..n {
            if r != c {
                let f = m[r][c];
                if f != 0.0 {
                    let pivot = m[c].clone();
                    for (x, p) in m[r].iter_mut().zip(&pivot) {
                        *x -= f * p;
                    }
                }
            }
        }
    }
    Some(m.into_iter().map(|r| r[n..].to_vec()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_quadratic_and_its_uncertainty_shrinks_with_points() {
        // y = 1 + 2u − 3u² + u·v on a 4×4 grid, exact.
        let mut u = Vec::new();
        let mut y = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                let (a, b) = (i as f64 / 3.0, j as f64 / 3.0);
                u.push(vec![a, b]);
                y.push(1.0 + 2.0 * a - 3.0 * a * a + a * b);
            }
        }
        let e = vec![0.1; y.len()];
        let s = Surface::fit(&u, &y, &e, 0.0).unwrap();
        assert!(s.is_quadratic());
        let (m, sd) = s.predict(&[0.5, 0.25]);
        assert!((m - (1.0 + 1.0 - 0.75 + 0.125)).abs() < 1e-6, "{m}");
        assert!(sd > 0.0 && sd < 0.1, "{sd}");
        // Two points only: a linear fit, still defined, with a larger uncertainty.
        let s2 = Surface::fit(&u[..3], &y[..3], &e[..3], 0.0).unwrap();
        assert!(!s2.is_quadratic());
        assert!(s2.predict(&[0.5, 0.25]).1 > sd);
    }
}
