//! The result of a calibration: `calibration.json`, `points.csv` and one plot per target
//! and searched parameter.

use crate::driver::State;
use crate::error::{CalError, Result};
use crate::search::{self, Model, TargetResult};
use crate::spec::{CalSpec, Goal, Observable, Target};
use colony_plot::{Legend, LinePlot, LineStyle, Rgb, Series};
use colony_stats::ValueAndError;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub const RESULT: &str = "calibration.json";
pub const POINTS: &str = "points.csv";

#[derive(Clone, Debug, Serialize)]
pub struct ParamResult {
    pub path: String,
    pub value: f64,
    /// Values compatible with the targets by the surrogate (predicted loss within 1 of
    /// its minimum), clipped to the searched range.
    pub compatible: [f64; 2],
    pub searched: [f64; 2],
    pub log: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct TargetReport {
    pub name: String,
    pub observable: String,
    pub goal: Goal,
    /// Mean over the seeds and its error.
    #[serde(flatten)]
    pub measured: ValueAndError,
    pub phases: Vec<String>,
    pub runs: usize,
    pub z: f64,
    pub met: bool,
    /// Change of the predicted observable across each searched range, at the best point.
    pub sensitivity: Vec<(String, Option<f64>)>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub name: String,
    pub best_candidate: usize,
    pub loss: f64,
    pub all_met: bool,
    pub parameters: Vec<ParamResult>,
    pub targets: Vec<TargetReport>,
    pub candidates: usize,
    pub runs: usize,
    pub cpu_s: f64,
    pub plots: Vec<PathBuf>,
    /// Points without a value for some target (never chosen), with the first reason.
    pub invalid: Vec<(usize, String)>,
    /// Plots that could not be drawn, and why (the result files are written regardless).
    pub plot_errors: Vec<String>,
}

pub fn write(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    model: &Model,
    out: &Path,
) -> Result<Report> {
    let b = crate::driver::best(spec, st, res)
        .ok_or_else(|| CalError::dir(out, "no candidate was evaluated"))?;
    let c = &st.candidates[b];
    let dim = spec.params.len();
    let width = search::trust_width(st.rounds + 1);
    let region = search::compatible_region(model, &spec.targets, dim, &c.u, width);
    let parameters: Vec<ParamResult> = spec
        .params
        .iter()
        .zip(&region)
        .zip(&c.values)
        .map(|((p, (lo, hi)), &v)| ParamResult {
            path: p.path.clone(),
            value: v,
            compatible: [search::tidy(p.value(*lo)), search::tidy(p.value(*hi))],
            searched: [p.min, p.max],
            log: p.log,
        })
        .collect();
    let mut targets = Vec::new();
    for (ti, t) in spec.targets.iter().enumerate() {
        let r = &res[b][ti];
        let sensitivity = spec
            .params
            .iter()
            .enumerate()
            .map(|(d, p)| {
                let mut lo = c.u.clone();
                let mut hi = c.u.clone();
                lo[d] = (lo[d] - 0.1).max(0.0);
                hi[d] = (hi[d] + 0.1).min(1.0);
                let s = match (model.predict(ti, &lo), model.predict(ti, &hi)) {
                    (Some(a), Some(z)) if hi[d] > lo[d] => Some((z.0 - a.0) / (hi[d] - lo[d])),
                    _ => None,
                };
                (p.path.clone(), s)
            })
            .collect();
        targets.push(TargetReport {
            name: t.name.clone(),
            observable: t.observable.describe(),
            goal: t.goal.clone(),
            measured: r.measured,
            phases: r.phases.clone(),
            runs: r.runs,
            z: r.z,
            met: search::meets(r),
            sensitivity,
        });
    }
    let n_dirs = (0..spec.targets.len())
        .map(|i| crate::driver::run_dir_name(spec, i))
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let runs = st.candidates.iter().map(|c| c.seeds).sum::<usize>() * n_dirs;
    let cpu_s = cpu_seconds(spec, out);
    let invalid = st
        .candidates
        .iter()
        .zip(res)
        .filter_map(|(c, r)| search::invalid_reason(&spec.targets, r).map(|w| (c.id, w)))
        .collect();
    let mut rep = Report {
        name: spec.name.clone(),
        best_candidate: c.id,
        loss: search::loss(&spec.targets, &res[b])
            .ok_or_else(|| CalError::dir(out, "the best point is invalid"))?,
        all_met: targets.iter().all(|t| t.met),
        parameters,
        targets,
        candidates: st.candidates.len(),
        runs,
        cpu_s,
        plots: Vec::new(),
        invalid,
        plot_errors: Vec::new(),
    };
    // The results first: a plot that fails must never cost them.
    write_result(spec, st, res, &rep, out)?;
    let (files, errors) = plots(spec, st, res, b, out);
    rep.plots = files;
    rep.plot_errors = errors;
    if !rep.plots.is_empty() {
        write_result(spec, st, res, &rep, out)?;
    }
    Ok(rep)
}

/// The per-point part of the result: calibration.json's `points` and points.csv.
fn points_json(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>]) -> Vec<serde_json::Value> {
    st.candidates
        .iter()
        .zip(res)
        .map(|(c, r)| {
            serde_json::json!({
                "id": c.id, "round": c.round, "seeds": c.seeds,
                "parameters": spec.params.iter().zip(&c.values).map(|(p, v)| (p.path.clone(), *v)).collect::<std::collections::BTreeMap<_, _>>(),
                "loss": search::loss(&spec.targets, r),
                "invalid": search::invalid_reason(&spec.targets, r),
                "targets": spec.targets.iter().zip(r).map(|(t, x)| serde_json::json!({
                    "name": t.name, "value": x.measured.value, "error": x.measured.error, "phases": x.phases,
                    "z": x.z.is_finite().then_some(x.z), "met": search::meets(x), "missing": x.missing,
                    "invalid": x.invalid,
                })).collect::<Vec<_>>(),
            })
        })
        .collect()
}

/// Writes points.csv alone: every point with its values or why it has none (for a
/// calibration that stops because no point is valid).
pub fn write_points(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    out: &Path,
) -> Result<()> {
    colony_sweep::point::write_atomic(&out.join(POINTS), points_csv(spec, st, res).as_bytes())?;
    Ok(())
}

fn write_result(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    rep: &Report,
    out: &Path,
) -> Result<()> {
    let points = points_json(spec, st, res);
    let json = serde_json::json!({
        "format": "colony-calibration/1",
        "version": env!("CARGO_PKG_VERSION"),
        "spec": spec.source,
        "refine": spec.refine,
        "result": rep,
        "meaning": {
            "z": "distance from the goal in tolerances (measurement error added in quadrature); a target is met when |z| <= 1",
            "loss": "Σ weight·z² over the targets",
            "invalid": "a point where some target has no value (a run failed or measured nothing): it has no loss and is never the best point",
            "compatible": "range of each parameter over which the surrogate predicts a loss within 1 of its minimum",
            "sensitivity": "change of the predicted observable per full searched range of each parameter, at the best point",
        },
        "points": points,
    });
    write_json(out, RESULT, &json)?;
    write_points(spec, st, res, out)
}

fn points_csv(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>]) -> String {
    let mut s = String::from("id,round,seeds");
    for p in &spec.params {
        s.push_str(&format!(",{}", p.path));
    }
    for t in &spec.targets {
        s.push_str(&format!(",{0}.value,{0}.error,{0}.z", t.name));
    }
    s.push_str(",loss,invalid\n");
    for (c, r) in st.candidates.iter().zip(res) {
        s.push_str(&format!("{},{},{}", c.id, c.round, c.seeds));
        for v in &c.values {
            s.push_str(&format!(",{v}"));
        }
        for x in r {
            let v = if x.phases.is_empty() {
                num(x.measured.value)
            } else {
                x.phases.join("/")
            };
            let z = if x.z.is_finite() {
                x.z.to_string()
            } else {
                String::new()
            };
            s.push_str(&format!(",{v},{},{z}", num(x.measured.error)));
        }
        let why = search::invalid_reason(&spec.targets, r).unwrap_or_default();
        s.push_str(&format!(
            ",{},{}\n",
            num(search::loss(&spec.targets, r)),
            colony_sweep::collect::csv_field(&why)
        ));
    }
    s
}

fn cpu_seconds(spec: &CalSpec, out: &Path) -> f64 {
    let mut total = 0.0;
    let dirs: std::collections::BTreeSet<String> = (0..spec.targets.len())
        .map(|i| crate::driver::run_dir_name(spec, i))
        .collect();
    for name in dirs {
        let dir = out.join(crate::driver::TARGETS_DIR).join(name);
        if let Ok(tab) = colony_sweep::collect(&dir) {
            for r in 0..tab.rows.len() {
                total += tab.get_f64(r, "cpu_s").unwrap_or(0.0);
            }
        }
    }
    total
}

fn plots(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    best: usize,
    out: &Path,
) -> (Vec<PathBuf>, Vec<String>) {
    let dir = out.join("plots");
    let mut files = Vec::new();
    let mut errors = Vec::new();
    if let Err(e) = std::fs::create_dir_all(&dir) {
        errors.push(CalError::io(&dir, e).to_string());
        return (files, errors);
    }
    for (ti, t) in spec.targets.iter().enumerate() {
        for (d, p) in spec.params.iter().enumerate() {
            let mut pts: Vec<(f64, f64, f64, bool)> = st
                .candidates
                .iter()
                .zip(res)
                .enumerate()
                .filter_map(|(i, (c, r))| {
                    let r = &r[ti];
                    let y = match &t.goal {
                        // Phases as their number, I = 1 ... IV = 4.
                        Goal::Phase { .. } => r.phases.first().map(|s| phase_number(s))?,
                        _ => r.measured.value?,
                    };
                    Some((c.values[d], y, r.measured.error.unwrap_or(0.0), i == best))
                })
                // Only drawable points (a NaN would stop the whole plot).
                .filter(|q| q.0.is_finite() && q.1.is_finite() && q.2.is_finite())
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut plot = LinePlot::new(format!(
                "{}: {} against {}",
                t.name,
                readable(&t.observable.describe()),
                readable(&p.path)
            ))
            .x_label(readable(&p.path))
            .y_label(value_label(t))
            .log_x(p.log)
            .legend(Legend::Hidden);
            let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().map(|q| (q.0, q.1)).unzip();
            plot = plot.series(
                Series::new("evaluated points", x, y)
                    .style(LineStyle::Points)
                    .width(4)
                    .color(BLUE),
            );
            plot = error_bars(plot, pts.iter().map(|q| (q.0, q.1, q.2)), BLUE);
            if let Some(q) = pts.iter().find(|q| q.3) {
                plot = plot.series(
                    Series::new("best", vec![q.0], vec![q.1])
                        .style(LineStyle::Points)
                        .width(7)
                        .color(Rgb(214, 39, 40)),
                );
            }
            plot = match &t.goal {
                Goal::Value { value, tolerance } => plot
                    .hline(*value, None)
                    .hline(value - tolerance, None)
                    .hline(value + tolerance, None),
                Goal::Factor { value, factor } => plot
                    .hline(*value, None)
                    .hline(value / factor, None)
                    .hline(value * factor, None),
                Goal::Range { lo, hi, .. } => {
                    let span = pts.iter().map(|q| q.1.abs()).fold(0.0, f64::max).max(1.0) * 10.0;
                    let mut p = plot;
                    if lo.abs() < span {
                        p = p.hline(*lo, None);
                    }
                    if hi.abs() < span {
                        p = p.hline(*hi, None);
                    }
                    p
                }
                Goal::Phase { phases } => {
                    let mut p = plot;
                    for ph in phases {
                        p = p.hline(phase_number(ph), None);
                    }
                    p
                }
            };
            let f = dir.join(format!("{}__{}.png", t.name, short(&p.path)));
            match plot.save_png(&f) {
                Ok(_) => files.push(f),
                Err(e) => errors.push(format!("{}: {e}", f.display())),
            }
        }
    }
    (files, errors)
}

/// The points' colour on the plots.
pub(crate) const BLUE: Rgb = Rgb(31, 119, 180);

/// Vertical error bars at (x, y ± e), one series each; a zero error draws none.
pub(crate) fn error_bars(
    mut plot: LinePlot,
    pts: impl IntoIterator<Item = (f64, f64, f64)>,
    color: Rgb,
) -> LinePlot {
    for (x, y, e) in pts {
        if e > 0.0 {
            plot = plot.series(
                Series::new("", vec![x, x], vec![y - e, y + e])
                    .color(color)
                    .width(1),
            );
        }
    }
    plot
}

/// A parameter's name on a plot and in file names: its last path component.
pub(crate) fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}

/// The y-axis label of a target's values (phases as their numbers).
pub(crate) fn value_label(t: &Target) -> String {
    if t.observable == Observable::Phase {
        "phase (1 = I ... 4 = IV)".to_string()
    } else {
        readable(&t.observable.describe())
    }
}

/// A number as a CSV cell: empty when there is none.
pub(crate) fn num(x: Option<f64>) -> String {
    x.map(|v| format!("{v}")).unwrap_or_default()
}

/// Writes `value` as pretty JSON to `out/name`, atomically.
pub(crate) fn write_json(out: &Path, name: &str, value: &impl Serialize) -> Result<()> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| CalError::dir(out, e.to_string()))?;
    colony_sweep::point::write_atomic(&out.join(name), text.as_bytes())?;
    Ok(())
}

/// An axis label for a parameter path or a measured quantity: its symbol and unit where
/// known, the path itself otherwise.
pub(crate) fn readable(path: &str) -> String {
    let known = match path {
        "model.G" => "G*",
        "model.epsilon" => "ε*",
        "model.v0" => "v0*",
        "model.gamma_b" => "substrate friction γ_b*",
        "model.gamma_c" => "DPD friction between cells γ_c*",
        "model.gamma_t" => "DPD friction within cells γ_t*",
        "model.kBT" => "k_BT [ε]",
        "model.R_PP" => "cutoff R_PP [σ]",
        "model.r_c" => "r_c [σ]",
        "phases.speed.value.value" => "expansion speed [σ·k_a]",
        "phases.bulk_pressure.value" => "bulk pressure [ε/σ²]",
        "phases.alpha.value.value" => "α of N ∝ t^α",
        "phases.retrograde.value.value" => "largest retrograde flow [σ·k_a]",
        _ => return path.to_string(),
    };
    known.to_string()
}

pub(crate) fn phase_number(s: &str) -> f64 {
    match s {
        "I" => 1.0,
        "II" => 2.0,
        "III" => 3.0,
        "IV" => 4.0,
        _ => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_target_report_keeps_its_json_keys() {
        let t = TargetReport {
            name: "speed".into(),
            observable: "expansion speed".into(),
            goal: Goal::Value {
                value: 1.0,
                tolerance: 0.5,
            },
            measured: ValueAndError::new(Some(1.25), None),
            phases: vec!["II".into()],
            runs: 2,
            z: 0.5,
            met: true,
            sensitivity: vec![("model.G".into(), None)],
        };
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"name":"speed","observable":"expansion speed","goal":{"kind":"value","value":1.0,"tolerance":0.5},"value":1.25,"error":null,"phases":["II"],"runs":2,"z":0.5,"met":true,"sensitivity":[["model.G",null]]}"#
        );
    }
}
