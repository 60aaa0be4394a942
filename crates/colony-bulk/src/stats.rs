//! Statistics of correlated time series: block-average errors (Flyvbjerg–Petersen),
//! the MSER truncation rule that detects the end of a relaxation, and a weighted straight-
//! line fit with errors in both coordinates.

use serde::Serialize;

/// Mean of a series with its standard error from block averaging.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BlockMean {
    pub mean: f64,
    /// `None` when the series is too short for any error estimate (fewer than 2 values).
    pub error: Option<f64>,
    /// Values averaged.
    pub n: usize,
    /// Blocks at the blocking level whose error was taken.
    pub blocks: usize,
}

/// Smallest number of blocks an error level may rest on: fewer gives a noisy error of the
/// error (relative error ≈ 1/sqrt(2(m − 1)) ≈ 27 % at m = 8).
pub const MIN_BLOCKS: usize = 8;

/// Mean with the Flyvbjerg–Petersen blocking error: pairs of neighbours are merged
/// repeatedly; the naive error rises while blocks are shorter than the correlation time
/// and levels off after. The largest error over the levels that keep at least
/// [`MIN_BLOCKS`] blocks is returned, a conservative reading of the plateau.
pub fn block_mean(x: &[f64]) -> BlockMean {
    let n = x.len();
    let mean = if n == 0 {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / n as f64
    };
    if n < 2 {
        return BlockMean {
            mean,
            error: None,
            n,
            blocks: n,
        };
    }
    let mut level: Vec<f64> = x.to_vec();
    let mut best = (naive_error(&level), level.len());
    while level.len() / 2 >= MIN_BLOCKS {
        level = level.chunks_exact(2).map(|c| 0.5 * (c[0] + c[1])).collect();
        let e = naive_error(&level);
        if e > best.0 {
            best = (e, level.len());
        }
    }
    BlockMean {
        mean,
        error: Some(best.0),
        n,
        blocks: best.1,
    }
}

/// Standard error of the mean treating values as independent.
fn naive_error(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

/// Ratio estimator Σ num / Σ den with a blocking error: the residuals num_i − r·den_i are
/// block-averaged, and their mean error divided by the mean denominator.
pub fn ratio_mean(num: &[f64], den: &[f64]) -> BlockMean {
    let sd: f64 = den.iter().sum();
    let r = num.iter().sum::<f64>() / sd;
    let res: Vec<f64> = num.iter().zip(den).map(|(a, b)| a - r * b).collect();
    let b = block_mean(&res);
    let dbar = sd / den.len().max(1) as f64;
    BlockMean {
        mean: r,
        error: b.error.map(|e| e / dbar),
        n: b.n,
        blocks: b.blocks,
    }
}

/// MSER truncation (White 1997): the start `d` of the steady part of a series of block
/// means minimises Σ_{i ≥ d}(y_i − ȳ_d)² / (n − d)², the squared standard error of the
/// mean of what is kept. `d` is searched in `0..=d_max`; `at_limit` says the minimum sits on
/// `d_max` (or there is no room, d_max = 0), i.e. the series may still drift there and the
/// run is not yet shown to be relaxed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Truncation {
    pub d: usize,
    pub at_limit: bool,
}

pub fn mser(y: &[f64], d_max: usize) -> Truncation {
    let n = y.len();
    let d_max = d_max.min(n.saturating_sub(2));
    // Suffix sums make every candidate O(1).
    let mut s1 = vec![0.0; n + 1];
    let mut s2 = vec![0.0; n + 1];
    for i in (0..n).rev() {
        s1[i] = s1[i + 1] + y[i];
        s2[i] = s2[i + 1] + y[i] * y[i];
    }
    let mut best = (f64::INFINITY, 0);
    for d in 0..=d_max {
        let m = (n - d) as f64;
        let sse = (s2[d] - s1[d] * s1[d] / m).max(0.0);
        let stat = sse / (m * m);
        if stat < best.0 {
            best = (stat, d);
        }
    }
    // With no room to truncate (d_max = 0) nothing shows the series is steady yet.
    Truncation {
        d: best.1,
        at_limit: best.1 == d_max,
    }
}

/// Slope of y against x (ordinary least squares) with its standard error from the
/// residuals; used to check a steady window for drift.
pub fn drift(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let b = x
        .iter()
        .zip(y)
        .map(|(a, c)| (a - mx) * (c - my))
        .sum::<f64>()
        / sxx;
    let a = my - b * mx;
    let ssr: f64 = x.iter().zip(y).map(|(u, v)| (v - a - b * u).powi(2)).sum();
    Some((b, (ssr / (n as f64 - 2.0) / sxx).sqrt()))
}

/// Straight line y = a + b·(x − x_ref) fitted with weights from errors in y and x
/// (effective variance σ_y² + b²σ_x², iterated).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LineFit {
    /// Centre of the x values the fit is parametrised about (decorrelates a and b).
    pub x_ref: f64,
    pub a: f64,
    pub b: f64,
    pub var_a: f64,
    pub var_b: f64,
    pub cov_ab: f64,
    pub chi2: f64,
    pub dof: usize,
    /// The covariance was multiplied by χ²/dof > 1 (the scatter exceeds the errors).
    pub scaled: bool,
}

impl LineFit {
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

    pub fn at(&self, x: f64) -> f64 {
        self.a + self.b * (x - self.x_ref)
    }
}

/// Weighted fit; needs at least two points with positive y errors and distinct x.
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
    for _ in 0..5 {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic AR(1) series with correlation time ≈ 1/(1 − φ).
    fn ar1(n: usize, phi: f64, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let mut next = || {
            // xorshift64*, then Box–Muller
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            (s.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                let (u1, u2) = (next().max(1e-300), next());
                let g = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                x = phi * x + g;
                x
            })
            .collect()
    }

    #[test]
    fn blocking_error_sees_correlations() {
        let x = ar1(1 << 14, 0.9, 7);
        let b = block_mean(&x);
        let naive = naive_error(&x);
        // For AR(1) the true error is naive·sqrt((1+φ)/(1−φ)) ≈ 4.36·naive.
        let ratio = b.error.unwrap() / naive;
        assert!(ratio > 3.3 && ratio < 5.5, "ratio {ratio}");
        assert!(b.blocks >= MIN_BLOCKS);
        assert!(block_mean(&[1.0]).error.is_none());
    }

    #[test]
    fn mser_finds_the_end_of_a_transient() {
        let mut y: Vec<f64> = (0..40).map(|i| 10.0 * (-(i as f64) / 6.0).exp()).collect();
        let noise = ar1(200, 0.0, 3);
        for (i, v) in y.iter_mut().enumerate() {
            *v += 0.1 * noise[i];
        }
        y.extend(noise[40..].iter().map(|v| 0.1 * v));
        let t = mser(&y, 100);
        assert!(t.d >= 15 && t.d <= 45, "d = {}", t.d);
        assert!(!t.at_limit);
        // A series that only drifts: the minimum sits at the limit.
        let ramp: Vec<f64> = (0..100).map(|i| -(i as f64)).collect();
        assert!(mser(&ramp, 50).at_limit);
    }

    #[test]
    fn line_fit_recovers_slope_and_zero() {
        let x = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let y: Vec<f64> = x.iter().map(|v| 0.3 * (1.0 - v)).collect();
        let f = line_fit(&x, &y, &[0.0; 5], &[0.01; 5]).unwrap();
        assert!((f.b + 0.3).abs() < 1e-12);
        let (z, ze) = f.zero_crossing().unwrap();
        // Errors follow the given σ_y: ze² = σ_a²/b² + a²σ_b²/b⁴ with σ_a² = σ²/5, σ_b² = σ²/10.
        let expect = (1e-4f64 / 5.0 / 0.09 + 0.09 * 1e-4 / 10.0 / 0.0081).sqrt();
        assert!(
            (z - 1.0).abs() < 1e-12 && (ze - expect).abs() < 1e-12,
            "{z} {ze}"
        );
        assert!(!f.scaled);
        assert!(line_fit(&[1.0, 1.0], &[0.0, 1.0], &[0.0; 2], &[1.0; 2]).is_none());
    }

    #[test]
    fn ratio_error_is_finite() {
        let num: Vec<f64> = (0..64)
            .map(|i| if i % 3 == 0 { 2.0 } else { 1.0 })
            .collect();
        let den = vec![10.0; 64];
        let r = ratio_mean(&num, &den);
        assert!((r.mean - num.iter().sum::<f64>() / 640.0).abs() < 1e-12);
        assert!(r.error.unwrap() > 0.0);
    }
}
