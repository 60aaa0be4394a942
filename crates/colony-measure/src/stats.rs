//! Least-squares fits and block-average errors.

use serde::Serialize;

/// A value with its error; `error` is `None` when too few points or blocks exist to
/// estimate one (written as null with a note, never as NaN).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub error: Option<f64>,
    /// Points the value was computed from.
    pub points: usize,
    /// Blocks the error was computed from.
    pub blocks: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// Mean and standard error of the mean; error needs at least two values.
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

/// Least-squares line y = a + b x; returns (b, a) or `None` when x does not vary.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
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
    Some((b, my - b * mx))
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
    let mut note = None;
    let mut error = None;
    let mut used = 0;
    if nb >= 3 {
        let mut bx = Vec::with_capacity(nb);
        let mut by = Vec::with_capacity(nb);
        for k in 0..nb {
            let (s, e) = (k * n / nb, (k + 1) * n / nb);
            if e > s {
                let m = (e - s) as f64;
                bx.push(x[s..e].iter().sum::<f64>() / m);
                by.push(y[s..e].iter().sum::<f64>() / m);
            }
        }
        if let Some((bb, ba)) = linear_fit(&bx, &by) {
            let k = bx.len() as f64;
            let mx = bx.iter().sum::<f64>() / k;
            let sxx: f64 = bx.iter().map(|v| (v - mx).powi(2)).sum();
            let ssr: f64 = bx
                .iter()
                .zip(&by)
                .map(|(xv, yv)| (yv - ba - bb * xv).powi(2))
                .sum();
            error = Some((ssr / (k - 2.0) / sxx).sqrt());
            used = bx.len();
        }
    } else {
        note = Some(format!("{n} points: an error needs at least 3 blocks"));
    }
    Some(Estimate {
        value: b,
        error,
        points: n,
        blocks: used,
        note,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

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
        let y2: Vec<f64> = x.iter().map(|v| 5.0 * v * v).collect();
        let a = power_law_exponent(&x, &y2, 8).unwrap();
        assert!((a.value - 2.0).abs() < 1e-12);
        assert!(linear_fit(&[1.0, 1.0], &[0.0, 1.0]).is_none());
        let few = slope_with_block_error(&[0.0, 1.0], &[0.0, 1.0], 10).unwrap();
        assert!(few.error.is_none() && few.note.is_some());
    }
}
