//! Means of series: standard errors, block means, the Flyvbjerg–Petersen blocking error of
//! a correlated series, ratio estimators and the MSER rule that finds the end of a
//! relaxation.

use serde::Serialize;

/// Mean and standard error of the mean; the error needs at least two values.
pub fn mean_err(v: &[f64]) -> Option<(f64, Option<f64>)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return Some((m, None));
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    Some((m, Some((var / n).sqrt())))
}

/// Means of `blocks` consecutive blocks of (nearly) equal length; fewer when `v` is shorter.
pub fn block_means(v: &[f64], blocks: usize) -> Vec<f64> {
    let n = v.len();
    let nb = blocks.min(n);
    (0..nb)
        .map(|k| {
            let (a, b) = (k * n / nb, (k + 1) * n / nb);
            v[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Mean of all values with the standard error of the mean of `blocks` block means (block
/// means are far less correlated than single samples). `None` below two blocks' error.
pub fn block_error(v: &[f64], blocks: usize) -> Option<(f64, Option<f64>)> {
    let (m, _) = mean_err(v)?;
    let e = mean_err(&block_means(v, blocks)).and_then(|(_, e)| e);
    Some((m, e))
}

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

/// Standard error of the mean treating values as independent (n ≥ 2).
fn naive_error(x: &[f64]) -> f64 {
    mean_err(x).and_then(|(_, e)| e).unwrap_or(f64::NAN)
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic AR(1) series with correlation time ≈ 1/(1 − φ).
    pub(crate) fn ar1(n: usize, phi: f64, seed: u64) -> Vec<f64> {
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
    fn mean_and_block_errors_by_hand() {
        // mean 2.5, sample variance 5/3, error sqrt(5/12).
        let (m, e) = mean_err(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert!((m - 2.5).abs() < 1e-15 && (e.unwrap() - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert_eq!(mean_err(&[7.0]), Some((7.0, None)));
        assert!(mean_err(&[]).is_none());
        let v = [1.0, 3.0, 5.0, 7.0, 9.0, 11.0];
        assert_eq!(block_means(&v, 3), vec![2.0, 6.0, 10.0]);
        // Block means 2, 6, 10: variance 16, error sqrt(16/3).
        let (m, e) = block_error(&v, 3).unwrap();
        assert!((m - 6.0).abs() < 1e-15 && (e.unwrap() - (16.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!(block_error(&v, 1).unwrap().1.is_none());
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
