//! Growth laws of a colony's cell count N(t) over a finite window.
//!
//! "N ∝ t² asymptotically" says that the edge moves at a constant speed. A log-log slope
//! from t = 0 cannot show that at finite times: N = A·(t − t0)² has the local slope
//! 2t/(t − t0), which is not 2 unless t0 = 0. So the exponent is fitted with the time
//! origin free ([`power_law_free_origin`]), and the constant edge speed is tested directly
//! by the linearity of √N in t ([`sqrt_linearity`]).
//!
//! Errors come from a jackknife over consecutive blocks: each block of the window is left
//! out in turn and the fit repeated, which respects the correlation of neighbouring
//! samples as the block means of [`crate::slope_with_block_error`] do.

use crate::Estimate;
use crate::fit::{linear_fit, quadratic_fit};
use serde::Serialize;

/// N = A·(t − t0)^α fitted to a window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FreeOriginFit {
    pub alpha: Estimate,
    /// The fitted time origin, in the units of t.
    pub t0: f64,
    /// The fit hit the lower end of the allowed origins (t0 ≥ t_first − 10·window): the
    /// data grow faster than any power law with a nearby origin.
    pub t0_at_bound: bool,
}

/// √N = a + b·t over a window, and how far it bends.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SqrtLinearity {
    /// d√N/dt of the straight line.
    pub slope: Estimate,
    /// Relative change of d√N/dt across the window, from a quadratic fit:
    /// 2·c2·T / (c1 + 2·c2·t_mid), T the window's length. 0 for a constant edge speed.
    pub bend: Estimate,
    /// Root-mean-square residual of the straight line over the range of √N it spans.
    pub rms_residual_rel: f64,
}

fn loglog_sse(t: &[f64], n: &[f64], t0: f64) -> Option<(f64, f64)> {
    let lx: Vec<f64> = t.iter().map(|x| (x - t0).ln()).collect();
    let ly: Vec<f64> = n.iter().map(|y| y.ln()).collect();
    let (b, a) = linear_fit(&lx, &ly)?;
    let sse = lx
        .iter()
        .zip(&ly)
        .map(|(x, y)| (y - b * x - a).powi(2))
        .sum();
    Some((b, sse))
}

/// (α, t0, at the bound) minimising the squared log residuals; no error.
fn free_origin_point(t: &[f64], n: &[f64]) -> Option<(f64, f64, bool)> {
    let (t_first, t_last) = (t.first()?, t.last()?);
    let span = t_last - t_first;
    if t.len() < 4 || span <= 0.0 || n.iter().any(|v| *v <= 0.0) {
        return None;
    }
    // The origin lies before the first sample; search d = t_first − t0 on a log grid over
    // [1e-3, 10]·span, then refine the best bracket by golden sections.
    let (lo, hi) = ((1e-3 * span).ln(), (10.0 * span).ln());
    let f = |u: f64| loglog_sse(t, n, t_first - u.exp()).map(|(_, s)| s);
    let grid = 120;
    let us: Vec<f64> = (0..=grid)
        .map(|i| lo + (hi - lo) * i as f64 / grid as f64)
        .collect();
    let vals: Vec<f64> = us.iter().map(|u| f(*u).unwrap_or(f64::INFINITY)).collect();
    let k = (0..vals.len()).min_by(|a, b| vals[*a].total_cmp(&vals[*b]))?;
    if !vals[k].is_finite() {
        return None;
    }
    let (mut a, mut b) = (us[k.saturating_sub(1)], us[(k + 1).min(grid)]);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c).unwrap_or(f64::INFINITY) < f(d).unwrap_or(f64::INFINITY) {
            b = d;
        } else {
            a = c;
        }
    }
    let u = 0.5 * (a + b);
    let t0 = t_first - u.exp();
    let (alpha, _) = loglog_sse(t, n, t0)?;
    Some((alpha, t0, k == grid))
}

/// A fit of one number to (x, y).
type FitFn = dyn Fn(&[f64], &[f64]) -> Option<f64>;

/// Leave-one-block-out jackknife of `est` over `blocks` consecutive blocks: (value on all
/// points, standard error, blocks used). The error is `None` below 3 usable blocks.
fn block_jackknife(
    x: &[f64],
    y: &[f64],
    blocks: usize,
    est: &FitFn,
) -> Option<(f64, Option<f64>, usize)> {
    let all = est(x, y)?;
    let n = x.len();
    let nb = blocks.min(n / 4);
    if nb < 3 {
        return Some((all, None, 0));
    }
    let mut reps = Vec::with_capacity(nb);
    for b in 0..nb {
        let (i0, i1) = (b * n / nb, (b + 1) * n / nb);
        let keep = |i: &usize| *i < i0 || *i >= i1;
        let xs: Vec<f64> = (0..n).filter(keep).map(|i| x[i]).collect();
        let ys: Vec<f64> = (0..n).filter(keep).map(|i| y[i]).collect();
        if let Some(v) = est(&xs, &ys) {
            reps.push(v);
        }
    }
    let m = reps.len();
    if m < 3 {
        return Some((all, None, 0));
    }
    let mean = reps.iter().sum::<f64>() / m as f64;
    let var = (m - 1) as f64 / m as f64 * reps.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
    Some((all, Some(var.sqrt()), m))
}

/// The exponent α of N = A·(t − t0)^α with the origin t0 free (t0 before the first sample),
/// by least squares in log N; its error from a block jackknife. Points with N ≤ 0 are
/// left out.
pub fn power_law_free_origin(t: &[f64], n: &[f64], blocks: usize) -> Option<FreeOriginFit> {
    let (t, n): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(n)
        .filter(|(_, y)| **y > 0.0)
        .map(|(a, b)| (*a, *b))
        .unzip();
    let (alpha, t0, at_bound) = free_origin_point(&t, &n)?;
    let (_, err, used) =
        block_jackknife(&t, &n, blocks, &|x, y| free_origin_point(x, y).map(|p| p.0))?;
    let mut e = Estimate::new(alpha, err).counts(t.len(), used);
    if at_bound {
        e = e.note("the time origin sits at the search's bound: faster than a power law");
    }
    Some(FreeOriginFit {
        alpha: e,
        t0,
        t0_at_bound: at_bound,
    })
}

fn bend_of(t: &[f64], s: &[f64]) -> Option<f64> {
    let q = quadratic_fit(t, s, None)?;
    let (t_first, t_last) = (*t.first()?, *t.last()?);
    let mid = 0.5 * (t_first + t_last);
    let slope_mid = q.c[1] + 2.0 * q.c[2] * mid;
    (slope_mid != 0.0).then(|| 2.0 * q.c[2] * (t_last - t_first) / slope_mid)
}

/// How straight √N(t) is over the window: the slope of a line through √N, the relative
/// change of the slope across the window (from a quadratic), and the line's residual.
pub fn sqrt_linearity(t: &[f64], n: &[f64], blocks: usize) -> Option<SqrtLinearity> {
    let s: Vec<f64> = n.iter().map(|v| v.max(0.0).sqrt()).collect();
    if t.len() < 4 {
        return None;
    }
    let (bend, bend_err, used) = block_jackknife(t, &s, blocks, &|x, y| bend_of(x, y))?;
    let (b, a) = linear_fit(t, &s)?;
    let rms = (t
        .iter()
        .zip(&s)
        .map(|(x, y)| (y - a - b * x).powi(2))
        .sum::<f64>()
        / t.len() as f64)
        .sqrt();
    let range = s.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - s.iter().cloned().fold(f64::INFINITY, f64::min);
    Some(SqrtLinearity {
        slope: crate::slope_with_block_error(t, &s, blocks)?,
        bend: Estimate::new(bend, bend_err).counts(t.len(), used),
        rms_residual_rel: if range > 0.0 { rms / range } else { f64::NAN },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic "noise" of a few per cent, so the fits have something to average.
    fn wobble(i: usize) -> f64 {
        1.0 + 0.02 * ((i as f64 * 1.7).sin() + 0.5 * (i as f64 * 0.37).cos())
    }

    #[test]
    fn free_origin_recovers_alpha_and_t0_where_loglog_does_not() {
        // N = 5·(t − 3)², t in [10, 25]: the plain log-log slope is well above 2.
        let t: Vec<f64> = (0..300).map(|i| 10.0 + 15.0 * i as f64 / 299.0).collect();
        let n: Vec<f64> = t.iter().map(|x| 5.0 * (x - 3.0).powi(2)).collect();
        let plain = crate::power_law_exponent(&t, &n, 10).unwrap().value;
        assert!(plain > 2.2, "plain slope {plain}");
        let f = power_law_free_origin(&t, &n, 10).unwrap();
        assert!((f.alpha.value - 2.0).abs() < 1e-4, "α = {}", f.alpha.value);
        assert!((f.t0 - 3.0).abs() < 1e-2, "t0 = {}", f.t0);
        assert!(!f.t0_at_bound);
        // Exact data: the jackknife error is tiny but present.
        assert!(f.alpha.error.unwrap() < 1e-3);
    }

    #[test]
    fn free_origin_error_covers_the_truth_with_noise() {
        let t: Vec<f64> = (0..400).map(|i| 8.0 + 17.0 * i as f64 / 399.0).collect();
        let n: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, x)| 3.0 * (x + 1.0).powf(1.5) * wobble(i))
            .collect();
        let f = power_law_free_origin(&t, &n, 10).unwrap();
        let e = f.alpha.error.unwrap();
        assert!(e > 0.0 && e < 0.5, "error {e}");
        assert!(
            (f.alpha.value - 1.5).abs() < 3.0 * e + 0.05,
            "α = {} ± {e}",
            f.alpha.value
        );
    }

    #[test]
    fn exponential_growth_is_flagged_at_the_bound() {
        let t: Vec<f64> = (0..200).map(|i| 5.0 + 10.0 * i as f64 / 199.0).collect();
        let n: Vec<f64> = t.iter().map(|x| (0.8 * x).exp()).collect();
        let f = power_law_free_origin(&t, &n, 10).unwrap();
        assert!(f.t0_at_bound, "t0 = {}", f.t0);
        assert!(f.alpha.value > 5.0);
    }

    #[test]
    fn sqrt_n_of_a_constant_edge_speed_is_straight() {
        // N = π(r0 + v t)² / a: √N is exactly linear, whatever the origin.
        let t: Vec<f64> = (0..300).map(|i| 10.0 + 15.0 * i as f64 / 299.0).collect();
        let n: Vec<f64> = t.iter().map(|x| 3.0 * (2.0 + 1.5 * x).powi(2)).collect();
        let s = sqrt_linearity(&t, &n, 10).unwrap();
        assert!((s.slope.value - 1.5 * 3f64.sqrt()).abs() < 1e-9);
        assert!(s.bend.value.abs() < 1e-9, "bend {}", s.bend.value);
        assert!(s.rms_residual_rel < 1e-12);
    }

    #[test]
    fn sqrt_n_of_a_faster_law_bends_by_the_expected_amount() {
        // N = t³: √N = t^1.5, slope ∝ t^0.5, relative change over [10, 25] ≈
        // (√25 − √10)/√17.5 = 0.44 (the quadratic's estimate is close to it).
        let t: Vec<f64> = (0..300).map(|i| 10.0 + 15.0 * i as f64 / 299.0).collect();
        let n: Vec<f64> = t.iter().map(|x| x.powi(3)).collect();
        let s = sqrt_linearity(&t, &n, 10).unwrap();
        assert!((s.bend.value - 0.44).abs() < 0.03, "bend {}", s.bend.value);
        assert!(s.rms_residual_rel > 1e-3);
    }

    #[test]
    fn too_few_points_give_no_fit_or_no_error() {
        assert!(power_law_free_origin(&[1.0, 2.0, 3.0], &[1.0, 4.0, 9.0], 5).is_none());
        let t: Vec<f64> = (0..8).map(|i| 1.0 + i as f64).collect();
        let n: Vec<f64> = t.iter().map(|x| x * x).collect();
        let f = power_law_free_origin(&t, &n, 10).unwrap();
        assert!(f.alpha.error.is_none());
    }
}
