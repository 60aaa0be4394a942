//! The growth fits of a 2D colony over its late window: from the first time its outer
//! radius r0 reaches 3λ and stays there (λ the hydrodynamic length of the bulk run at the
//! same parameters) to the end of the run. Before that the colony is still leaving its
//! start-up, and a fit from there measures the start-up.
//!
//! Without λ (a figure with no bulk run at that scale) the window is the run's configured
//! fit window, and the record says so.

use crate::data::{Est, Run};
use crate::error::Result;
use colony_stats::{
    SqrtLinearity, power_law_exponent, power_law_free_origin, slope_with_block_error,
    sqrt_linearity,
};
use serde::{Deserialize, Serialize};

/// r0 ≥ this many λ opens the late window.
pub const LATE_R0_OVER_LAMBDA: f64 = 3.0;
/// Blocks for the fits' errors (as the measurements' default).
const BLOCKS: usize = 10;
/// The shortest late window that is fitted, in t·k_a; a shorter one gives no fits.
pub const MIN_WINDOW_TKA: f64 = 1.0;

/// The window a run's growth fits used, as written into figure.json.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitWindow {
    pub run: String,
    /// [start, end] in t·k_a; `None` when no window could be fitted.
    pub t_ka: Option<[f64; 2]>,
    /// How the window was chosen, in words.
    pub rule: String,
    /// Samples of the time series inside it.
    pub points: usize,
}

/// The late-window fits of one colony.
#[derive(Clone, Debug)]
pub struct GrowthFits {
    pub window: FitWindow,
    /// dr0/dt [σ·k_a].
    pub speed: Option<Est>,
    /// The plain log-log slope of N(t) (time origin at the run's start).
    pub alpha_loglog: Option<Est>,
    /// α of N = A(t − t0)^α with t0 free, and t0.
    pub alpha_free: Option<(Est, f64)>,
    pub sqrt_n: Option<SqrtLinearity>,
    /// β of N_b ∝ N^β, N_b the cells of the outer edge.
    pub beta: Option<Est>,
}

fn est(e: &colony_stats::Estimate) -> Est {
    (e.value, e.error.unwrap_or(f64::NAN))
}

/// The late window of `run`: r0 ≥ 3λ from the first time it holds until the end.
pub fn late_window(t: &[f64], r0: &[f64], lambda: f64) -> Option<[f64; 2]> {
    let thr = LATE_R0_OVER_LAMBDA * lambda;
    let last = *t.last()?;
    // The last sample below the threshold ends the start-up.
    let start = match r0
        .iter()
        .rposition(|r| r.partial_cmp(&thr).is_none_or(|o| o.is_lt()))
    {
        None => *t.first()?,
        Some(i) if i + 1 < t.len() => t[i + 1],
        Some(_) => return None,
    };
    (last - start >= MIN_WINDOW_TKA).then_some([start, last])
}

/// The growth fits of a colony run over its late window (λ given) or its configured fit
/// window (`fallback`, t·k_a). With `require_late` (the paper's sizes) a colony that never
/// reached 3λ gets no fits; without it (the smaller scales) it is fitted over `fallback`,
/// and the rule says so.
pub fn growth_fits(
    run: &Run,
    lambda: Option<f64>,
    fallback: [f64; 2],
    require_late: bool,
) -> Result<GrowthFits> {
    let s = run.series()?;
    let col = |c: &str| s.col(c).unwrap_or_default();
    let (t, n, r0, nb) = (col("t"), col("cells"), col("r0"), col("boundary_cells"));
    let (win, rule) = match lambda.filter(|l| l.is_finite() && *l > 0.0) {
        Some(l) => {
            let rule = format!(
                "late window: r0 ≥ {LATE_R0_OVER_LAMBDA}λ = {:.1}σ (λ = {l:.2}σ from the bulk run) to the end",
                LATE_R0_OVER_LAMBDA * l
            );
            match late_window(&t, &r0, l) {
                Some(w) => (Some(w), rule),
                None if !require_late => (
                    Some(fallback),
                    format!(
                        "the run's configured fit window: no late window at this scale (final r0 = {:.2}λ)",
                        r0.last().copied().unwrap_or(f64::NAN) / l
                    ),
                ),
                None => (None, rule),
            }
        }
        None => (
            Some(fallback),
            "the run's configured fit window (no bulk run gives λ at this scale)".to_string(),
        ),
    };
    let inside: Vec<usize> = match win {
        Some([a, b]) => (0..t.len())
            .filter(|&i| t[i] >= a - 1e-9 && t[i] <= b + 1e-9 && n[i] > 0.0)
            .collect(),
        None => Vec::new(),
    };
    let pick = |v: &[f64]| -> Vec<f64> { inside.iter().map(|&i| v[i]).collect() };
    let (tw, nw, rw, bw) = (pick(&t), pick(&n), pick(&r0), pick(&nb));
    let window = FitWindow {
        run: run.name.clone(),
        t_ka: win.filter(|_| !inside.is_empty()),
        rule: match win {
            Some(_) => rule,
            None => format!(
                "{rule}: r0 never stayed above it for {MIN_WINDOW_TKA} t·k_a (final r0 = {:.1}σ)",
                r0.last().copied().unwrap_or(f64::NAN)
            ),
        },
        points: inside.len(),
    };
    if inside.len() < 4 {
        return Ok(GrowthFits {
            window,
            speed: None,
            alpha_loglog: None,
            alpha_free: None,
            sqrt_n: None,
            beta: None,
        });
    }
    Ok(GrowthFits {
        window,
        speed: slope_with_block_error(&tw, &rw, BLOCKS).map(|e| est(&e)),
        alpha_loglog: power_law_exponent(&tw, &nw, BLOCKS).map(|e| est(&e)),
        alpha_free: power_law_free_origin(&tw, &nw, BLOCKS).map(|f| (est(&f.alpha), f.t0)),
        sqrt_n: sqrt_linearity(&tw, &nw, BLOCKS),
        beta: power_law_exponent(&nw, &bw, BLOCKS).map(|e| est(&e)),
    })
}

/// A line for the report: the window and every fit over it.
pub fn describe(g: &GrowthFits) -> String {
    let f = |e: Option<Est>| e.map_or("—".to_string(), |(v, e)| format!("{v:.3} ± {e:.3}"));
    let w = g.window.t_ka.map_or("no window".to_string(), |[a, b]| {
        format!("t·k_a ∈ [{a:.2}, {b:.2}] ({} samples)", g.window.points)
    });
    format!(
        "{}: {w}, {}; dr0/dt = {} σ·k_a; α (log-log from t = 0) = {}; α (origin free) = {}{}; \
         d√N/dt = {}, bend of √N = {}; β = {}",
        g.window.run,
        g.window.rule,
        f(g.speed),
        f(g.alpha_loglog),
        f(g.alpha_free.map(|a| a.0)),
        g.alpha_free
            .map_or(String::new(), |a| format!(" with t0 = {:.2}", a.1)),
        f(g.sqrt_n.as_ref().map(|s| est(&s.slope))),
        f(g.sqrt_n.as_ref().map(|s| est(&s.bend))),
        f(g.beta),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_opens_after_the_last_dip_below_three_lambda() {
        let t: Vec<f64> = (0..=20).map(|i| i as f64).collect();
        let mut r0: Vec<f64> = t.iter().map(|x| 1.5 * x).collect();
        // A dip at t = 12 (a hole opening at the edge) moves the start past it.
        r0[12] = 8.0;
        assert_eq!(late_window(&t, &r0, 3.0), Some([13.0, 20.0]));
        r0[12] = 18.0;
        // 3λ = 9: first above at t = 6.
        assert_eq!(late_window(&t, &r0, 3.0), Some([6.0, 20.0]));
        // Never far enough, or too late to fit.
        assert_eq!(late_window(&t, &r0, 20.0), None);
        assert_eq!(late_window(&t, &r0, 9.9), None);
        // NaN radii count as below.
        r0[19] = f64::NAN;
        assert_eq!(late_window(&t, &r0, 3.0), None);
    }
}
