//! Outputs of a bulk measurement: `bulk.json` (every number with its error and unit,
//! every parameter, seed, version, cost), the block time series as CSV, the k(P) plot,
//! and for several points a table, a summary (where P_H changes sign, P_H(v0)) and a
//! P_H plot.

use crate::error::{BulkError, Result};
use crate::measure::{PointResult, Quantity, RunStatus, U_P};
use crate::options::BulkOptions;
use crate::runner::Cost;
use crate::stats;
use colony_plot::{Legend, LinePlot, LineStyle, RefLine, Rgb, Series, palette};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub const BULK_JSON: &str = "bulk.json";
pub const FIXED_AREA_CSV: &str = "fixed_area_series.csv";
pub const GROWTH_CSV: &str = "growth_series.csv";
pub const K_PLOT: &str = "k_vs_p.png";
pub const TABLE_CSV: &str = "bulk_table.csv";
pub const SUMMARY_JSON: &str = "bulk_summary.json";
pub const P_H_PLOT: &str = "p_h.png";

/// What the whole command cost and how it was run.
#[derive(Clone, Debug, Serialize)]
pub struct Invocation {
    pub command: String,
    pub threads: usize,
    pub wall_s: f64,
}

fn write(path: &Path, data: &[u8]) -> Result<()> {
    colony_core::run::write_atomic(path, data).map_err(|e| match e {
        colony_core::ColonyError::Io { source, .. } => BulkError::io(path, source),
        other => BulkError::Core(other),
    })
}

fn units_doc() -> serde_json::Value {
    serde_json::json!({
        "simulation": "σ = 1 (particle diameter), ε = 1 (reference adhesion), m = 1, τ = σ·sqrt(m/ε)",
        "reduced": "lengths σ, time t·k_a, energies ε: κ* = κ/k_a, v* = v/(σ·k_a), γ* = γ·k_a; P* = P, ρ* = ρ",
        "times": "run windows are in reduced time t·k_a from the start of each run",
        "k": "net growth rate per cell, 1/τ (divide by k_a for reduced)",
    })
}

/// Relative precision of the headline numbers, as a one-line statement.
fn precision(p: &PointResult) -> serde_json::Value {
    let rel = |q: Option<&Quantity>| q.and_then(|q| q.error.map(|e| e / q.value.abs()));
    serde_json::json!({
        "p_h_abs_error": p.homeostatic.p_h.as_ref().and_then(|q| q.error),
        "rho_h_rel_error": rel(p.homeostatic.rho_h.as_ref()),
        "kappa_rel_error": rel(p.fit.as_ref().map(|f| &f.kappa)),
        "lambda_rel_error": rel(p.derived.as_ref().map(|d| &d.lambda)),
        "p_h_zero_crossing_abs_error": p.fit.as_ref().and_then(|f| f.p_h.error),
    })
}

pub fn point_json(p: &PointResult, o: &BulkOptions, inv: &Invocation) -> serde_json::Value {
    let mut v = serde_json::to_value(p).unwrap_or(serde_json::Value::Null);
    if let Some(m) = v.as_object_mut() {
        m.insert(
            "colony_bulk_version".into(),
            env!("CARGO_PKG_VERSION").into(),
        );
        m.insert("colony_core_version".into(), colony_core::VERSION.into());
        m.insert(
            "options".into(),
            serde_json::to_value(o).unwrap_or_default(),
        );
        m.insert("units".into(), units_doc());
        m.insert("precision".into(), precision(p));
        m.insert(
            "invocation".into(),
            serde_json::to_value(inv).unwrap_or_default(),
        );
        m.insert(
            "cost_summary".into(),
            serde_json::Value::String(cost_line(&p.cost)),
        );
        m.insert(
            "estimator".into(),
            serde_json::Value::String(match o.estimator {
                crate::options::Estimator::Divisions => "k = D/∫N dt − (1 − e^{−k_a Δt})/Δt: divisions counted, apoptosis at its exact expected rate".into(),
                crate::options::Estimator::Counted => "k = (D − A)/∫N dt".into(),
            }),
        );
    }
    v
}

pub fn cost_line(c: &Cost) -> String {
    format!(
        "{:.3e} particle-steps in {} steps, {:.1} s of run wall time ({:.2e} particle-steps/s)",
        c.particle_steps,
        c.steps,
        c.wall_s,
        c.rate()
    )
}

fn series_csv(blocks: &[crate::runner::Block], run: Option<usize>, out: &mut String) {
    for b in blocks {
        if let Some(r) = run {
            let _ = write!(out, "{r},");
        }
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            b.step,
            b.t_ka,
            b.pressure,
            b.cells_mean,
            b.cells_end,
            b.area_mean,
            b.density(),
            b.divisions,
            b.apoptoses,
            b.void_fraction
        );
    }
}

const SERIES_HEADER: &str =
    "step,t_ka,pressure,cells_mean,cells_end,area_mean,density,divisions,apoptoses,void_fraction";

/// Writes one point's files into `dir`; returns their paths. The plot is skipped (with a
/// warning in the returned list) when nothing was measured to draw.
pub fn write_point(
    dir: &Path,
    p: &PointResult,
    o: &BulkOptions,
    inv: &Invocation,
) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let mut out = Outputs::new(dir)?;
    let mut s = format!("{SERIES_HEADER}\n");
    series_csv(&p.homeostatic.blocks, None, &mut s);
    out.file(FIXED_AREA_CSV, s.as_bytes())?;
    if !p.growth.is_empty() {
        let mut s = format!("run,{SERIES_HEADER}\n");
        for g in &p.growth {
            series_csv(&g.blocks, Some(g.index), &mut s);
        }
        out.file(GROWTH_CSV, s.as_bytes())?;
    }
    // Without growth runs (p_h_only, or skipped) the reason is already in `problems`.
    let skipped = (!p.growth.is_empty()).then_some("k(P) plot skipped: no growth run measured k");
    out.plot(K_PLOT, |path| k_plot(p, path), skipped);
    let mut doc = point_json(p, o, inv);
    let names: Vec<String> = out.names().chain([BULK_JSON.to_string()]).collect();
    doc["files"] = serde_json::json!(names);
    out.json(BULK_JSON, &doc)?;
    Ok(out.done())
}

/// The files one command writes into a directory, and notes on the plots it skipped.
struct Outputs<'a> {
    dir: &'a Path,
    files: Vec<PathBuf>,
    notes: Vec<String>,
}

impl<'a> Outputs<'a> {
    fn new(dir: &'a Path) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| BulkError::io(dir, e))?;
        Ok(Outputs {
            dir,
            files: Vec::new(),
            notes: Vec::new(),
        })
    }

    fn file(&mut self, name: &str, data: &[u8]) -> Result<()> {
        let path = self.dir.join(name);
        write(&path, data)?;
        self.files.push(path);
        Ok(())
    }

    fn json(&mut self, name: &str, doc: &serde_json::Value) -> Result<()> {
        self.file(name, &serde_json::to_vec_pretty(doc).unwrap_or_default())
    }

    /// Draws a plot with `draw` (false: nothing to draw, noted as `skipped` when given); a
    /// plot that fails is a note, never an error, so that it costs no table.
    fn plot(
        &mut self,
        name: &str,
        draw: impl FnOnce(&Path) -> Result<bool>,
        skipped: Option<&str>,
    ) {
        let path = self.dir.join(name);
        match draw(&path) {
            Ok(true) => self.files.push(path),
            Ok(false) => self.notes.extend(skipped.map(String::from)),
            Err(e) => self.notes.push(e.to_string()),
        }
    }

    /// The names of the files written so far.
    fn names(&self) -> impl Iterator<Item = String> + '_ {
        self.files
            .iter()
            .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
    }

    fn done(self) -> (Vec<PathBuf>, Vec<String>) {
        (self.files, self.notes)
    }
}

fn fmt_q(q: &Quantity) -> String {
    match q.error {
        Some(e) => format!("{:.3} ± {:.3}", q.value, e),
        None => format!("{:.3}", q.value),
    }
}

/// k/k_a against P: growth runs with error bars, the fit (dashed), both P_H estimates.
fn k_plot(p: &PointResult, path: &Path) -> Result<bool> {
    let k_a = p.config.model.k_a;
    let pts: Vec<(f64, f64, f64, f64, bool)> = p
        .growth
        .iter()
        .filter_map(|g| {
            let (pr, k) = (g.pressure.as_ref()?, g.k.as_ref()?);
            Some((
                pr.value,
                pr.error.unwrap_or(0.0),
                k.value / k_a,
                k.error.unwrap_or(0.0) / k_a,
                g.used_in_fit,
            ))
        })
        .collect();
    if pts.is_empty() {
        return Ok(false);
    }
    let mut plot = LinePlot::new(format!("net growth rate against pressure — {}", p.label))
        .x_label("P [ε/σ²] (measured mean virial pressure)")
        .y_label("k / k_a")
        .legend(Legend::Best)
        .size(1000, 700)
        .hline(0.0, None);
    let black = Rgb(20, 20, 20);
    for (used, label, color) in [
        (true, "barostat runs", black),
        (false, "failed runs (partial, not fitted)", palette(3)),
    ] {
        let set: Vec<_> = pts.iter().filter(|t| t.4 == used).collect();
        if !set.is_empty() {
            plot = plot.series(
                Series::new(
                    label,
                    set.iter().map(|t| t.0).collect::<Vec<_>>(),
                    set.iter().map(|t| t.2).collect::<Vec<_>>(),
                )
                .style(LineStyle::Points)
                .color(color)
                .width(5),
            );
        }
    }
    // Error bars in k and P as short line segments.
    for t in &pts {
        let c = if t.4 { black } else { palette(3) };
        plot = plot
            .series(Series::new("", vec![t.0, t.0], vec![t.2 - t.3, t.2 + t.3]).color(c))
            .series(Series::new("", vec![t.0 - t.1, t.0 + t.1], vec![t.2, t.2]).color(c));
    }
    let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, t| {
        (a.0.min(t.0), a.1.max(t.0))
    });
    let pad = 0.15 * (hi - lo).max(0.5);
    if let Some(f) = &p.fit {
        let xs = vec![lo - pad, hi + pad];
        let ys: Vec<f64> = xs.iter().map(|&x| f.line.at(x) / k_a).collect();
        plot = plot.series(
            Series::new(
                format!("fit k = κ(P_H − P), κ* = {}", fmt_q(&f.kappa_reduced)),
                xs,
                ys,
            )
            .style(LineStyle::Dashed)
            .color(palette(0)),
        );
        plot = plot.ref_line(
            RefLine {
                value: f.p_h.value,
                label: Some(format!("P_H zero crossing {}", fmt_q(&f.p_h))),
                color: palette(0),
            },
            false,
        );
    }
    if let Some(ph) = &p.homeostatic.p_h {
        plot = plot.ref_line(
            RefLine {
                value: ph.value,
                label: Some(format!("P_H fixed area {}", fmt_q(ph))),
                color: palette(1),
            },
            false,
        );
    }
    plot.save_png(path).map_err(|e| BulkError::Plot {
        path: path.display().to_string(),
        source: e,
    })?;
    Ok(true)
}

/// Where P_H crosses zero along one parameter, by linear interpolation between the
/// bracketing points (error propagated from their P_H errors).
#[derive(Clone, Debug, Serialize)]
pub struct SignChange {
    pub parameter: &'static str,
    /// The other parameters held fixed.
    pub at: serde_json::Value,
    pub between: [f64; 2],
    pub value: f64,
    pub error: Option<f64>,
}

/// P_H = a + b·v0² over the v0 values of one (G, ε).
#[derive(Clone, Debug, Serialize)]
pub struct QuadraticV0 {
    pub at: serde_json::Value,
    pub p_h_at_v0_zero: Quantity,
    /// b in P_H = a + b·v0² (v0 in the config's units).
    pub b: Quantity,
    pub chi2: f64,
    pub dof: usize,
}

fn model_value(p: &PointResult, which: &str) -> f64 {
    let m = &p.config.model;
    match which {
        "G" => m.g,
        "epsilon" => m.epsilon,
        _ => m.v0,
    }
}

/// Points sharing the parameters `K`: (value of the varied parameter, P_H).
type Group<'a, K> = (K, Vec<(f64, &'a Quantity)>);
/// One plotted curve: legend and (x, P_H, error) points.
type Curve = (String, Vec<(f64, f64, f64)>);

fn sign_changes(points: &[PointResult]) -> Vec<SignChange> {
    let mut out = Vec::new();
    for axis in ["G", "epsilon", "v0"] {
        let others: Vec<&str> = ["G", "epsilon", "v0"]
            .into_iter()
            .filter(|a| *a != axis)
            .collect();
        let mut groups: Vec<Group<'_, Vec<f64>>> = Vec::new();
        for p in points {
            let Some(ph) = &p.homeostatic.p_h else {
                continue;
            };
            let key: Vec<f64> = others.iter().map(|o| model_value(p, o)).collect();
            let x = model_value(p, axis);
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => g.1.push((x, ph)),
                None => groups.push((key, vec![(x, ph)])),
            }
        }
        for (key, mut pts) in groups {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in pts.windows(2) {
                let ((x1, q1), (x2, q2)) = (w[0], w[1]);
                if x1 == x2 || q1.value.signum() == q2.value.signum() || q1.value == q2.value {
                    continue;
                }
                let (p1, p2) = (q1.value, q2.value);
                let z = x1 - p1 * (x2 - x1) / (p2 - p1);
                // ∂z/∂p1 = −(x2 − x1)p2/(p2 − p1)², ∂z/∂p2 = (x2 − x1)p1/(p2 − p1)²
                let d = (x2 - x1) / (p2 - p1).powi(2);
                let err = match (q1.error, q2.error) {
                    (Some(e1), Some(e2)) => {
                        Some(((d * p2 * e1).powi(2) + (d * p1 * e2).powi(2)).sqrt())
                    }
                    _ => None,
                };
                let mut at = serde_json::Map::new();
                for (o, v) in others.iter().zip(&key) {
                    at.insert((*o).to_string(), (*v).into());
                }
                out.push(SignChange {
                    parameter: axis,
                    at: at.into(),
                    between: [x1, x2],
                    value: z,
                    error: err,
                });
            }
        }
    }
    out
}

fn quadratic_v0(points: &[PointResult]) -> Vec<QuadraticV0> {
    let mut groups: Vec<Group<'_, [f64; 2]>> = Vec::new();
    for p in points {
        let Some(ph) = &p.homeostatic.p_h else {
            continue;
        };
        let key = [p.config.model.g, p.config.model.epsilon];
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push((p.config.model.v0, ph)),
            None => groups.push((key, vec![(p.config.model.v0, ph)])),
        }
    }
    groups
        .into_iter()
        .filter(|g| {
            let mut v: Vec<f64> = g.1.iter().map(|t| t.0).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v.len() >= 3
        })
        .filter_map(|(key, pts)| {
            let x: Vec<f64> = pts.iter().map(|t| t.0 * t.0).collect();
            let y: Vec<f64> = pts.iter().map(|t| t.1.value).collect();
            let sy: Vec<f64> = pts.iter().map(|t| t.1.error.unwrap_or(1.0)).collect();
            let f = stats::line_fit(&x, &y, &vec![0.0; x.len()], &sy)?;
            Some(QuadraticV0 {
                at: serde_json::json!({"G": key[0], "epsilon": key[1]}),
                p_h_at_v0_zero: f.intercept().unit(U_P),
                b: f.slope().unit("ε/σ² per (v0 unit)²"),
                chi2: f.chi2,
                dof: f.dof,
            })
        })
        .collect()
}

fn cell(q: Option<&Quantity>) -> String {
    match q {
        Some(q) => format!(
            "{},{}",
            q.value,
            q.error.map_or(String::new(), |e| e.to_string())
        ),
        None => ",".into(),
    }
}

/// Table header of [`table_csv`].
pub const TABLE_HEADER: &str = "label,G,epsilon,v0,units,status,P_H,P_H_err,P_H_fit,P_H_fit_err,rho_H,rho_H_err,kappa,kappa_err,kappa_star,kappa_star_err,lambda,lambda_err,cells,particle_steps,steps,run_wall_s";

pub fn table_csv(points: &[PointResult]) -> String {
    let mut s = format!("{TABLE_HEADER}\n");
    for p in points {
        let m = &p.config.model;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{:.0},{},{:.1}",
            p.label,
            m.g,
            m.epsilon,
            m.v0,
            serde_json::to_value(m.units)
                .ok()
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_default(),
            p.status,
            cell(p.homeostatic.p_h.as_ref()),
            cell(p.fit.as_ref().map(|f| &f.p_h)),
            cell(p.homeostatic.rho_h.as_ref()),
            cell(p.fit.as_ref().map(|f| &f.kappa)),
            cell(p.fit.as_ref().map(|f| &f.kappa_reduced)),
            cell(p.derived.as_ref().map(|d| &d.lambda)),
            p.homeostatic.cells.as_ref().map_or(f64::NAN, |q| q.value),
            p.cost.particle_steps,
            p.cost.steps,
            p.cost.wall_s
        );
    }
    s
}

/// Writes the table, the summary and the P_H plot of several points.
pub fn write_summary(
    dir: &Path,
    points: &[PointResult],
    o: &BulkOptions,
    inv: &Invocation,
) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let mut out = Outputs::new(dir)?;
    out.file(TABLE_CSV, table_csv(points).as_bytes())?;
    out.plot(
        P_H_PLOT,
        |path| p_h_plot(points, path),
        Some("P_H plot skipped: fewer than two measured P_H along G or v0"),
    );
    let mut total = Cost::default();
    for p in points {
        total.add(&p.cost);
    }
    let doc = serde_json::json!({
        "colony_bulk_version": env!("CARGO_PKG_VERSION"),
        "colony_core_version": colony_core::VERSION,
        "invocation": inv,
        "options": o,
        "units": units_doc(),
        "points": points.iter().map(|p| serde_json::json!({
            "label": p.label,
            "dir": p.label,
            "status": p.status,
            "G": p.config.model.g, "epsilon": p.config.model.epsilon, "v0": p.config.model.v0,
            "p_h": p.homeostatic.p_h, "p_h_zero_crossing": p.fit.as_ref().map(|f| &f.p_h),
            "rho_h": p.homeostatic.rho_h, "kappa": p.fit.as_ref().map(|f| &f.kappa),
            "kappa_reduced": p.fit.as_ref().map(|f| &f.kappa_reduced),
            "lambda": p.derived.as_ref().map(|d| &d.lambda),
            "problems": p.problems, "warnings": p.warnings,
            "cost": p.cost,
        })).collect::<Vec<_>>(),
        "p_h_sign_changes": sign_changes(points),
        "p_h_quadratic_in_v0": quadratic_v0(points),
        "cost_total": total,
        "cost_summary": cost_line(&total),
        "files": [TABLE_CSV, P_H_PLOT, SUMMARY_JSON],
    });
    out.json(SUMMARY_JSON, &doc)?;
    Ok(out.done())
}

/// P_H against G (one curve per ε and v0), or against v0 when only v0 varies.
fn p_h_plot(points: &[PointResult], path: &Path) -> Result<bool> {
    let distinct = |f: &dyn Fn(&PointResult) -> f64| {
        let mut v: Vec<f64> = points.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.len()
    };
    let along_g = distinct(&|p| p.config.model.g) >= 2;
    let along_v0 = distinct(&|p| p.config.model.v0) >= 2;
    if !along_g && !along_v0 {
        return Ok(false);
    }
    // The points' G and v0 are in the config's units (reduced G* = Gσ/ε by default).
    let reduced = points
        .first()
        .is_none_or(|p| p.config.model.units == colony_core::config::Units::Reduced);
    let (axis, xl) = match (along_g, reduced) {
        (true, true) => ("G", "G* = Gσ/ε"),
        (true, false) => ("G", "G [ε/σ, simulation units]"),
        (false, true) => ("v0", "v0* = v0/(σ·k_a)"),
        (false, false) => ("v0", "v0 [σ/τ, simulation units]"),
    };
    let mut groups: Vec<Curve> = Vec::new();
    for p in points {
        let Some(ph) = &p.homeostatic.p_h else {
            continue;
        };
        let m = &p.config.model;
        let key = if along_g {
            format!("ε = {}, v0 = {}", m.epsilon, m.v0)
        } else {
            format!("G = {}, ε = {}", m.g, m.epsilon)
        };
        let x = model_value(p, axis);
        let e = ph.error.unwrap_or(0.0);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push((x, ph.value, e)),
            None => groups.push((key, vec![(x, ph.value, e)])),
        }
    }
    let mut plot = LinePlot::new("homeostatic pressure (fixed-area runs)")
        .x_label(xl)
        .y_label("P_H [ε/σ²]")
        .legend(Legend::Best)
        .size(1000, 700)
        .hline(0.0, None);
    for (i, (key, mut pts)) in groups.into_iter().enumerate() {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let c = palette(i);
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().map(|t| (t.0, t.1)).unzip();
        plot = plot
            .series(
                Series::new(key, x.clone(), y.clone())
                    .band(pts.iter().map(|t| t.2).collect::<Vec<_>>())
                    .color(c),
            )
            .series(
                Series::new("", x, y)
                    .style(LineStyle::Points)
                    .color(c)
                    .width(4),
            );
    }
    plot.save_png(path).map_err(|e| BulkError::Plot {
        path: path.display().to_string(),
        source: e,
    })?;
    Ok(true)
}

/// One line per point for a terminal: the headline numbers.
pub fn headline(p: &PointResult) -> String {
    let q = |q: Option<&Quantity>| q.map_or("—".to_string(), fmt_q);
    let h = &p.homeostatic;
    let mut s = format!(
        "{}: P_H = {} (fixed area), {} (k = 0); ρ_H = {}; κ* = {}; λ = {} σ [{}]",
        p.label,
        q(h.p_h.as_ref()),
        q(p.fit.as_ref().map(|f| &f.p_h)),
        q(h.rho_h.as_ref()),
        q(p.fit.as_ref().map(|f| &f.kappa_reduced)),
        q(p.derived.as_ref().map(|d| &d.lambda)),
        p.status
    );
    let failed = p
        .growth
        .iter()
        .filter(|g| g.status == RunStatus::Failed)
        .count();
    if failed > 0 {
        let _ = write!(s, "; {failed} growth run(s) failed");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_keep_drawn_plots_and_note_skipped_and_failed_ones() {
        // Stand-ins for a plot function: one draws, one fails.
        let draws = |p: &Path| {
            std::fs::write(p, b"png")
                .map(|_| true)
                .map_err(|e| BulkError::io(p, e))
        };
        let fails = |p: &Path| Err(BulkError::io(p, std::io::ErrorKind::Other.into()));
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("point");
        let mut out = Outputs::new(&dir).unwrap();
        out.file("a.csv", b"x\n1\n").unwrap();
        out.plot("drawn.png", draws, None);
        out.plot("empty.png", |_| Ok(false), Some("empty plot skipped"));
        out.plot("quiet.png", |_| Ok(false), None);
        out.plot("broken.png", fails, None);
        out.json("doc.json", &serde_json::json!({"k": 1})).unwrap();
        let names: Vec<String> = out.names().collect();
        assert_eq!(names, ["a.csv", "drawn.png", "doc.json"]);
        let (files, notes) = out.done();
        assert!(files.iter().all(|f| f.starts_with(&dir) && f.is_file()));
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert_eq!(notes[0], "empty plot skipped");
        assert!(notes[1].contains("broken.png"), "{}", notes[1]);
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("doc.json")).unwrap()).unwrap();
        assert_eq!(doc["k"], 1);
    }
}
