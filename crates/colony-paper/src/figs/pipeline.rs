//! What the figures share after their runs are done: reading bulk numbers, growth fits and
//! profiles, and the sweep → fit → plot → table steps.

use super::*;
use crate::data::{Est, Run};
use crate::error::Result;
use crate::figure::{Eval, Pt, Scale};
use crate::fit;
use crate::late;
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle, Series, contour};
use colony_theory::BulkParams;

/// Bulk numbers of a bulk point, simulation units: P_H ± err, ρ_H, κ ± err, γ, k_a.
pub(super) struct BulkNums {
    pub(super) p_h: Est,
    pub(super) rho: f64,
    pub(super) kappa: Option<Est>,
    pub(super) gamma: f64,
    pub(super) k_a: f64,
}

pub(super) fn bulk_nums(r: &Run) -> Result<BulkNums> {
    let b = r.bulk()?;
    let n = |p: &str| b.pointer(p).and_then(|v| v.as_f64());
    let p_h = (
        n("/homeostatic/p_h/value").unwrap_or(f64::NAN),
        n("/homeostatic/p_h/error").unwrap_or(f64::NAN),
    );
    let rho = n("/homeostatic/rho_h/value").unwrap_or(f64::NAN);
    let kappa =
        n("/theory_input/kappa").map(|k| (k, n("/theory_input/kappa_error").unwrap_or(f64::NAN)));
    let gamma = n("/params_simulation_units/gamma_b")
        .or_else(|| n("/theory_input/gamma"))
        .or_else(|| {
            r.summary
                .pointer("/params/gamma_b")
                .and_then(|v| v.as_f64())
        })
        .unwrap_or(f64::NAN);
    let k_a = n("/theory_input/k_a").unwrap_or(0.01);
    Ok(BulkNums {
        p_h,
        rho,
        kappa,
        gamma,
        k_a,
    })
}

impl BulkNums {
    pub(super) fn params(&self) -> Option<BulkParams> {
        BulkParams::new(self.p_h.0, self.rho, self.kappa?.0, self.gamma).ok()
    }
}

/// λ of the figure's bulk run at point `p`, where it has one that measured κ.
pub(super) fn lambda_at(e: &Eval, p: &str) -> Option<f64> {
    let g = e.group("bulk").ok()?;
    if !g.points.iter().any(|q| q.name == p) {
        return None;
    }
    let b = bulk_nums(&e.run("bulk", p).ok()?).ok()?;
    b.params().map(|x| x.lambda())
}

/// The growth fits of a colony point over its late window (r0 ≥ 3λ, λ from the figure's
/// bulk run at that point) or, without λ (or, below the paper's sizes, without a late
/// window), over the run's fit window; the window goes into figure.json and a line with
/// every fit into the notes.
pub(super) fn late_fits(e: &mut Eval, group: &str, p: &str) -> Result<late::GrowthFits> {
    let run = e.run(group, p)?;
    let lambda = lambda_at(e, p);
    let require_late = matches!(e.scale, Scale::Paper | Scale::Full);
    let f = late::growth_fits(&run, lambda, colony_size(e.scale).fit, require_late)?;
    e.note(late::describe(&f));
    e.fit_windows.push(f.window.clone());
    Ok(f)
}

pub(super) fn mean_in(t: &[f64], v: &[f64], w: [f64; 2]) -> Option<f64> {
    let s: Vec<f64> = t
        .iter()
        .zip(v)
        .filter(|(t, v)| **t >= w[0] && **t <= w[1] && v.is_finite())
        .map(|(_, v)| *v)
        .collect();
    (!s.is_empty()).then(|| s.iter().sum::<f64>() / s.len() as f64)
}

/// Linear interpolation of (x, y) at `at`, x increasing; None outside.
pub(super) fn interp(x: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let i = x.windows(2).position(|w| w[0] <= at && at <= w[1])?;
    let (x0, x1) = (x[i], x[i + 1]);
    let f = if x1 > x0 { (at - x0) / (x1 - x0) } else { 0.0 };
    Some(y[i] + f * (y[i + 1] - y[i]))
}

/// Mean half width of a strip from t·k_a = `win0` on (after its start-up transient).
pub(super) fn mean_half_width(run: &Run, win0: f64) -> Result<Option<f64>> {
    let s = run.series()?;
    Ok(match (s.col("t"), s.col("half_width")) {
        (Some(t), Some(h)) => mean_in(&t, &h, [win0, f64::INFINITY]),
        _ => None,
    })
}

/// "the run ended (STATUS, t·k_a = T)", for notes on runs cut short.
pub(super) fn how_it_ended(run: &Run) -> String {
    format!(
        "the run ended ({}, t·k_a = {:.2})",
        run.summary
            .get("status")
            .and_then(|s| s.as_str())
            .unwrap_or("?"),
        run.num("t_ka_final").unwrap_or(f64::NAN)
    )
}

pub(super) fn xs(p: &[[f64; 3]]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        p.iter().map(|r| r[0]).collect(),
        p.iter().map(|r| r[1]).collect(),
        p.iter().map(|r| r[2]).collect(),
    )
}

pub(super) fn gp(p: &Pt) -> f64 {
    p.get("model.G").unwrap_or(f64::NAN)
}
pub(super) fn vp(p: &Pt) -> f64 {
    p.get("model.v0").unwrap_or(f64::NAN)
}

/// Superimposed snapshots (at most 6 frames) and the radial stress profile of a colony.
pub(super) fn colony_figures(e: &mut Eval, run: &Run, tag: &str, title: &str) -> Result<()> {
    let frames = run.frames()?;
    let n = frames.len();
    let pick: Vec<usize> = if n <= 6 {
        (0..n).collect()
    } else {
        (0..6).map(|k| (k * (n - 1)) / 5).collect()
    };
    let sel: Vec<(f64, Vec<f64>, Vec<f64>)> = pick
        .into_iter()
        .map(|i| frames[i].clone())
        .filter(|f| !f.1.is_empty())
        .collect();
    if !sel.is_empty() {
        contour::superimposed_snapshots(
            &format!("{title}: snapshots coloured by time"),
            "t·k_a",
            &sel,
        )
        .save_png(e.plot_path(&format!("{tag}_snapshots.png")))?;
    }
    if !run.dir.join("analysis").join("radial_P_r.csv").exists() {
        e.note(format!(
            "{title}: no stress profile: {} before its measurement window",
            how_it_ended(run)
        ));
        return Ok(());
    }
    let pr = run.profile("radial_P_r.csv")?;
    let pp = run.profile("radial_P.csv")?;
    let (x, v, err) = xs(&pr);
    let (x2, v2, e2) = xs(&pp);
    LinePlot::new(format!(
        "{title}: radial stress profile over the measurement window"
    ))
    .x_label("r [σ]")
    .y_label("stress [ε/σ²]")
    .series(Series::new("P_r = −σ_rr", x, v).band(err))
    .series(
        Series::new("P = −(σ_rr + σ_θθ)/2", x2, v2)
            .band(e2)
            .style(LineStyle::Dashed),
    )
    .hline(0.0, None)
    .save_png(e.plot_path(&format!("{tag}_stress.png")))?;
    Ok(())
}

/// A fit's curve along the span of `x` with its legend label, for `sweep_1d`.
pub(super) fn fit_line(
    f: Option<fit::PolyFit>,
    x: &[f64],
    label: impl Into<String>,
) -> Option<(String, Vec<f64>, Vec<f64>)> {
    f.map(|f| {
        let (fx, fy) = fit_curve(&f, x);
        (label.into(), fx, fy)
    })
}

/// Values of a polynomial fit along the span of `x`, for a plot.
pub(super) fn fit_curve(f: &fit::PolyFit, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let fx: Vec<f64> = (0..=50).map(|i| lo + (hi - lo) * i as f64 / 50.0).collect();
    let fy = fx.iter().map(|&v| f.eval(v)).collect();
    (fx, fy)
}

/// Fits `degree` to (x, y ± e) and judges "the data follow it" by χ²/dof < 2 (error
/// √(2/dof)); returns the fit for the plot.
pub(super) fn judge_fit(
    e: &mut Eval,
    claim: &str,
    what: &str,
    x: &[f64],
    y: &[f64],
    err: &[f64],
    degree: usize,
) -> Option<fit::PolyFit> {
    let f = fit::poly(x, y, Some(err), degree);
    let dof = x.len().saturating_sub(degree + 1);
    e.claim(
        claim,
        format!("χ²/dof of a degree-{degree} fit of {what} ({dof} dof)"),
        f.as_ref().map(|f| f.chi2_dof),
        f.as_ref().map(|_| (2.0 / dof.max(1) as f64).sqrt()),
        Target::Below(2.0),
    );
    if let Some(f) = &f {
        let c: Vec<String> = f
            .coef
            .iter()
            .zip(&f.err)
            .enumerate()
            .map(|(k, (c, s))| format!("c{k} = {c:.4} ± {s:.4}"))
            .collect();
        e.note(format!("{what}: fit {}", c.join(", ")));
    }
    f
}

/// Speeds ± errors of the strips of a group, in point order.
pub(super) fn speeds(e: &Eval, group: &str, pts: &[Pt]) -> Result<Vec<Option<Est>>> {
    pts.iter()
        .map(|p| e.run(group, &p.name)?.estimate(&["speed", "value"]))
        .collect()
}
