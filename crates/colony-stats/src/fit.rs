//! Least-squares fits: straight lines (unweighted, or weighted with errors in y and x),
//! the slope of a correlated series with a block error, power-law exponents, and a
//! quadratic with the covariance of its coefficients.

use crate::Estimate;
use crate::series::block_means;
use serde::Serialize;

/// Straight line y = a + b·(x − x_ref) with the covariance of (a, b).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LineFit {
    /// Centre of the x values the fit is parametrised about (decorrelates a and b).
    pub x_ref: f64,
    pub a: f64,
    pub b: f64,
    /// NaN where no error can be estimated (unweighted fit of two points).
    pub var_a: f64,
    pub var_b: f64,
    pub cov_ab: f64,
    /// Weighted sum of squared residuals (the plain sum for an unweighted fit).
    pub chi2: f64,
    pub dof: usize,
    /// The covariance was multiplied by χ²/dof > 1 (the scatter exceeds the errors).
    pub scaled: bool,
}

impl LineFit {
    pub fn at(&self, x: f64) -> f64 {
        self.a + self.b * (x - self.x_ref)
    }

    /// The line at `x` with its error from the covariance.
    pub fn value_at(&self, x: f64) -> (f64, f64) {
        let u = x - self.x_ref;
        let var = self.var_a + u * u * self.var_b + 2.0 * u * self.cov_ab;
        (self.at(x), var.max(0.0).sqrt())
    }

    /// Intercept y(0) with its error.
    pub fn intercept(&self) -> Estimate {
        let (v, e) = self.value_at(0.0);
        Estimate::new(v, Some(e))
    }

    pub fn slope(&self) -> Estimate {
        Estimate::new(self.b, Some(self.var_b.sqrt()))
    }

    /// x where the line crosses zero and its error (delta method with the covariance).
    pub fn zero_crossing(&self) -> Option<(f64, f64)> {
        if self.b == 0.0 || !self.b.is_finite() {
            return None;
        }
        let u = -self.a / self.b;
        // ∂u/∂a = −1/b, ∂u/∂b = a/b²
        let (ga, gb) = (-1.0 / self.b, self.a / (self.b * self.b));
        let var = ga * ga * self.var_a + gb * gb * self.var_b + 2.0 * ga * gb * self.cov_ab;
        Some((self.x_ref + u, var.max(0.0).sqrt()))
    }
}

/// Ordinary least squares; errors from the residuals, s² = Σr²/(n − 2) (NaN for n = 2).
/// `None` when fewer than two points or x does not vary.
pub fn ols(x: &[f64], y: &[f64]) -> Option<LineFit> {
    let n = x.len();
    if n < 2 || y.len() != n {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let ssr: f64 = x
        .iter()
        .zip(y)
        .map(|(u, v)| (v - my - b * (u - mx)).powi(2))
        .sum();
    let s2 = if n > 2 {
        ssr / (n - 2) as f64
    } else {
        f64::NAN
    };
    Some(LineFit {
        x_ref: mx,
        a: my,
        b,
        var_a: s2 / n as f64,
        var_b: s2 / sxx,
        cov_ab: 0.0,
        chi2: ssr,
        dof: n - 2,
        scaled: false,
    })
}

/// Least-squares line y = a + b x; returns (b, a) or `None` when x does not vary.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    ols(x, y).map(|f| (f.b, f.at(0.0)))
}

/// Weighted fit with errors `sy` in y and `sx` in x (effective variance σ_y² + b²σ_x²,
/// iterated). The errors are taken as absolute unless the scatter exceeds them
/// (χ²/dof > 1), when the covariance is scaled by χ²/dof. Needs at least two points with
/// positive y errors and distinct x.
pub fn line_fit(x: &[f64], y: &[f64], sx: &[f64], sy: &[f64]) -> Option<LineFit> {
    let n = x.len();
    if n < 2 || y.len() != n || sx.len() != n || sy.len() != n {
        return None;
    }
    if sy.iter().any(|e| !(e.is_finite() && *e > 0.0)) {
        return None;
    }
    let x_ref = x.iter().sum::<f64>() / n as f64;
    let mut b = 0.0;
    let mut fit = None;
    // Without x errors the weights do not depend on b: one pass is exact.
    let passes = if sx.iter().all(|e| *e == 0.0) { 1 } else { 5 };
    for _ in 0..passes {
        let w: Vec<f64> = (0..n)
            .map(|i| 1.0 / (sy[i] * sy[i] + b * b * sx[i] * sx[i]))
            .collect();
        let (mut s, mut sxw, mut syw, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let u = x[i] - x_ref;
            s += w[i];
            sxw += w[i] * u;
            syw += w[i] * y[i];
            sxx += w[i] * u * u;
            sxy += w[i] * u * y[i];
        }
        let det = s * sxx - sxw * sxw;
        if det.is_nan() || det <= 0.0 {
            return None;
        }
        let bb = (s * sxy - sxw * syw) / det;
        let aa = (sxx * syw - sxw * sxy) / det;
        let chi2: f64 = (0..n)
            .map(|i| w[i] * (y[i] - aa - bb * (x[i] - x_ref)).powi(2))
            .sum();
        fit = Some(LineFit {
            x_ref,
            a: aa,
            b: bb,
            var_a: sxx / det,
            var_b: s / det,
            cov_ab: -sxw / det,
            chi2,
            dof: n - 2,
            scaled: false,
        });
        b = bb;
    }
    let mut f = fit?;
    if f.dof > 0 {
        let r = f.chi2 / f.dof as f64;
        if r > 1.0 {
            f.var_a *= r;
            f.var_b *= r;
            f.cov_ab *= r;
            f.scaled = true;
        }
    }
    Some(f)
}

/// Slope of y(x) by least squares over all points; its error from block averages: the
/// points are cut into `blocks` consecutive blocks, each replaced by its mean (x̄, ȳ), and
/// the standard error of the slope of a line through the block means is reported. Block
/// means are far less correlated than single samples, which the plain least-squares error
/// would treat as independent.
pub fn slope_with_block_error(x: &[f64], y: &[f64], blocks: usize) -> Option<Estimate> {
    let (b, _) = linear_fit(x, y)?;
    let n = x.len();
    let nb = blocks.min(n);
    if nb < 3 {
        return Some(
            Estimate::new(b, None)
                .counts(n, 0)
                .note(format!("{n} points: an error needs at least 3 blocks")),
        );
    }
    let (bx, by) = (block_means(x, nb), block_means(y, nb));
    let (error, used) = match ols(&bx, &by) {
        Some(f) => (Some(f.var_b.sqrt()), bx.len()),
        None => (None, 0),
    };
    Some(Estimate::new(b, error).counts(n, used))
}

/// Exponent of y ∝ x^a from the log-log slope; points with x or y ≤ 0 are left out.
pub fn power_law_exponent(x: &[f64], y: &[f64], blocks: usize) -> Option<Estimate> {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (a.ln(), b.ln()))
        .unzip();
    slope_with_block_error(&lx, &ly, blocks)
}

/// y = c0 + c1·x + c2·x² with the covariance of (c0, c1, c2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct QuadFit {
    pub c: [f64; 3],
    /// NaN where no error can be estimated (unweighted fit of three points).
    pub cov: [[f64; 3]; 3],
    pub chi2: f64,
    pub dof: usize,
    /// The covariance was multiplied by χ²/dof > 1 (the scatter exceeds the errors).
    pub scaled: bool,
}

impl QuadFit {
    pub fn at(&self, x: f64) -> f64 {
        self.c[0] + x * (self.c[1] + x * self.c[2])
    }

    /// Coefficient `i` (0: constant, 1: linear, 2: quadratic) with its error.
    pub fn coefficient(&self, i: usize) -> Estimate {
        Estimate::new(self.c[i], Some(self.cov[i][i].sqrt()))
    }

    /// The fitted curve at `x` with its error.
    pub fn value_at(&self, x: f64) -> (f64, f64) {
        let g = [1.0, x, x * x];
        let mut var = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                var += g[i] * self.cov[i][j] * g[j];
            }
        }
        (self.at(x), var.max(0.0).sqrt())
    }
}

/// Quadratic least squares. With `sy` the errors are absolute weights 1/σ² (the covariance
/// scaled by χ²/dof when that exceeds 1, as in [`line_fit`]); without, the errors come from
/// the residuals, s² = χ²/(n − 3). `None` below three distinct x or with a non-positive
/// error.
pub fn quadratic_fit(x: &[f64], y: &[f64], sy: Option<&[f64]>) -> Option<QuadFit> {
    let n = x.len();
    if y.len() != n || sy.is_some_and(|s| s.len() != n) {
        return None;
    }
    if sy.is_some_and(|s| s.iter().any(|e| !(e.is_finite() && *e > 0.0))) {
        return None;
    }
    let mut xs: Vec<f64> = x.to_vec();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 3 {
        return None;
    }
    // Centred, scaled u = (x − m)/h keeps the normal matrix well conditioned.
    let m = x.iter().sum::<f64>() / n as f64;
    let h = x.iter().map(|v| (v - m).abs()).fold(0.0, f64::max);
    let w = |i: usize| sy.map_or(1.0, |s| 1.0 / (s[i] * s[i]));
    let mut a = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for i in 0..n {
        let u = (x[i] - m) / h;
        let g = [1.0, u, u * u];
        for j in 0..3 {
            r[j] += w(i) * g[j] * y[i];
            for k in 0..3 {
                a[j][k] += w(i) * g[j] * g[k];
            }
        }
    }
    let inv = inverse3(&a)?;
    let d: Vec<f64> = (0..3)
        .map(|j| (0..3).map(|k| inv[j][k] * r[k]).sum())
        .collect();
    let chi2: f64 = (0..n)
        .map(|i| {
            let u = (x[i] - m) / h;
            w(i) * (y[i] - d[0] - d[1] * u - d[2] * u * u).powi(2)
        })
        .sum();
    let dof = n - 3;
    let (s2, scaled) = match sy {
        Some(_) if dof > 0 && chi2 / dof as f64 > 1.0 => (chi2 / dof as f64, true),
        Some(_) => (1.0, false),
        None if dof > 0 => (chi2 / dof as f64, false),
        None => (f64::NAN, false),
    };
    // Back to powers of x: c = T·d with u = (x − m)/h.
    let t = [
        [1.0, -m / h, m * m / (h * h)],
        [0.0, 1.0 / h, -2.0 * m / (h * h)],
        [0.0, 0.0, 1.0 / (h * h)],
    ];
    let mut c = [0.0; 3];
    let mut cov = [[0.0; 3]; 3];
    for i in 0..3 {
        c[i] = (0..3).map(|k| t[i][k] * d[k]).sum();
        for j in 0..3 {
            let mut s = 0.0;
            for k in 0..3 {
                for l in 0..3 {
                    s += t[i][k] * inv[k][l] * t[j][l];
                }
            }
            cov[i][j] = s2 * s;
        }
    }
    Some(QuadFit {
        c,
        cov,
        chi2,
        dof,
        scaled,
    })
}

/// Inverse of a 3×3 matrix by cofactors; `None` when singular.
fn inverse3(a: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cof = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]
    };
    let det: f64 = (0..3).map(|j| a[0][j] * cof(0, j)).sum();
    if !(det.is_finite() && det.abs() > 1e-300) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // inverse = adjugate / det, adjugate = transposed cofactors
            *v = cof(j, i) / det;
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn ols_by_hand() {
        // x̄ = 1.5, ȳ = 2.75, Sxx = 5, Sxy = 5.5: b = 1.1, a(0) = 1.1; residuals −0.1, 0.8,
        // −1.3, 0.6: SSR = 2.7, s² = 1.35, σ_b² = s²/Sxx = 0.27, σ_a(0)² = s²(1/n + x̄²/Sxx)
        // = 0.945.
        let f = ols(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 5.0]).unwrap();
        assert!(close(f.b, 1.1, 1e-14) && close(f.at(0.0), 1.1, 1e-14));
        assert!(close(f.chi2, 2.7, 1e-13) && f.dof == 2);
        assert!(close(f.var_b, 0.27, 1e-13));
        let i = f.intercept();
        assert!(close(i.value, 1.1, 1e-14) && close(i.error.unwrap(), 0.945f64.sqrt(), 1e-13));
        assert_eq!(
            linear_fit(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 5.0]).map(|t| t.0),
            Some(f.b)
        );
        assert!(linear_fit(&[1.0, 1.0], &[0.0, 1.0]).is_none());
        // Two points: a line, but no error.
        assert!(
            ols(&[0.0, 1.0], &[0.0, 2.0])
                .unwrap()
                .slope()
                .error
                .is_none()
        );
    }

    #[test]
    fn weighted_fit_errors_are_the_textbook_ones() {
        // Bevington: Δ = S·Sxx − Sx², b = (S·Sxy − Sx·Sy)/Δ, a = (Sxx·Sy − Sx·Sxy)/Δ,
        // σ_b² = S/Δ, σ_a² = Sxx/Δ (a at x = 0). χ²/dof < 1 here, so nothing is scaled.
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [1.0, 2.9, 5.2, 6.8, 9.1];
        let sy = [0.5, 0.5, 1.0, 1.0, 2.0];
        let f = line_fit(&x, &y, &[0.0; 5], &sy).unwrap();
        let w: Vec<f64> = sy.iter().map(|s| 1.0 / (s * s)).collect();
        let sum = |g: &dyn Fn(usize) -> f64| (0..5).map(|i| w[i] * g(i)).sum::<f64>();
        let (s, sx, sxx) = (sum(&|_| 1.0), sum(&|i| x[i]), sum(&|i| x[i] * x[i]));
        let (syv, sxy) = (sum(&|i| y[i]), sum(&|i| x[i] * y[i]));
        let det = s * sxx - sx * sx;
        let (b, a) = ((s * sxy - sx * syv) / det, (sxx * syv - sx * sxy) / det);
        assert!(!f.scaled && f.chi2 < f.dof as f64);
        assert!(close(f.b, b, 1e-12) && close(f.at(0.0), a, 1e-12));
        assert!(close(f.slope().error.unwrap(), (s / det).sqrt(), 1e-12));
        assert!(close(
            f.intercept().error.unwrap(),
            (sxx / det).sqrt(),
            1e-12
        ));
    }

    #[test]
    fn weighted_fit_recovers_slope_and_zero() {
        let x = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let y: Vec<f64> = x.iter().map(|v| 0.3 * (1.0 - v)).collect();
        let f = line_fit(&x, &y, &[0.0; 5], &[0.01; 5]).unwrap();
        assert!((f.b + 0.3).abs() < 1e-12);
        let (z, ze) = f.zero_crossing().unwrap();
        // ze² = σ_a²/b² + a²σ_b²/b⁴ with σ_a² = σ²/5, σ_b² = σ²/10.
        let expect = (1e-4f64 / 5.0 / 0.09 + 0.09 * 1e-4 / 10.0 / 0.0081).sqrt();
        assert!(
            (z - 1.0).abs() < 1e-12 && (ze - expect).abs() < 1e-12,
            "{z} {ze}"
        );
        assert!(!f.scaled);
        assert!(line_fit(&[1.0, 1.0], &[0.0, 1.0], &[0.0; 2], &[1.0; 2]).is_none());
        // Scatter beyond the errors scales the covariance.
        let g = line_fit(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0], &[0.0; 3], &[0.01; 3]).unwrap();
        assert!(g.scaled);
    }

    #[test]
    fn slopes_and_exponents() {
        let x: Vec<f64> = (1..=40).map(|i| i as f64).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| 3.0 * v + 1.0 + 0.1 * (v * 7.3).sin())
            .collect();
        let e = slope_with_block_error(&x, &y, 8).unwrap();
        assert!((e.value - 3.0).abs() < 0.01);
        assert!(e.error.unwrap() < 0.05);
        assert_eq!((e.points, e.blocks), (Some(40), Some(8)));
        let y2: Vec<f64> = x.iter().map(|v| 5.0 * v * v).collect();
        let a = power_law_exponent(&x, &y2, 8).unwrap();
        assert!((a.value - 2.0).abs() < 1e-12);
        let few = slope_with_block_error(&[0.0, 1.0], &[0.0, 1.0], 10).unwrap();
        assert!(few.error.is_none() && few.note.is_some());
    }

    #[test]
    fn quadratic_by_hand() {
        // Exact data: the coefficients come back.
        let x: Vec<f64> = (-2..=3).map(|i| 10.0 + i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 3.0 * v + 0.5 * v * v).collect();
        let f = quadratic_fit(&x, &y, None).unwrap();
        for (c, e) in f.c.iter().zip([2.0, -3.0, 0.5]) {
            assert!(close(*c, e, 1e-9), "{:?}", f.c);
        }
        // x = −1, 0, 1 with σ = 1: c0 = y(0), c1 = (y₁ − y₋₁)/2, c2 = (y₁ + y₋₁ − 2y₀)/2,
        // so σ²(c0) = 1, σ²(c1) = 1/2, σ²(c2) = 3/2, cov(c0, c2) = −1.
        let f = quadratic_fit(&[-1.0, 0.0, 1.0], &[1.0, 0.0, 3.0], Some(&[1.0; 3])).unwrap();
        assert!(
            close(f.c[0], 0.0, 1e-14) && close(f.c[1], 1.0, 1e-14) && close(f.c[2], 2.0, 1e-14)
        );
        assert!(close(f.cov[0][0], 1.0, 1e-12) && close(f.cov[1][1], 0.5, 1e-12));
        assert!(close(f.cov[2][2], 1.5, 1e-12) && close(f.cov[0][2], -1.0, 1e-12));
        assert!(close(f.cov[0][1], 0.0, 1e-12));
        assert!(close(f.coefficient(2).error.unwrap(), 1.5f64.sqrt(), 1e-12));
        // y(1) = c0 + c1 + c2 is the measured y₁: error 1.
        assert!(close(f.value_at(1.0).1, 1.0, 1e-12));
        // Unweighted with no degrees of freedom: no errors.
        let g = quadratic_fit(&[-1.0, 0.0, 1.0], &[1.0, 0.0, 3.0], None).unwrap();
        assert!(g.coefficient(0).error.is_none());
        assert!(quadratic_fit(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0], None).is_none());
    }
}
