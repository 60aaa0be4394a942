//! The result of a screening: `screen.csv` (one row per design point), `screen-ranking.csv`
//! (each knob's statistics per target), `screen.json` (both, with the spec's design), and
//! `plots/screen-prcc.png` and `plots/screen-TARGET.png`. The tables are written before the
//! plots, and a plot that cannot be drawn is reported, not fatal.

use crate::driver::State;
use crate::error::{CalError, Result};
use crate::report::{BLUE, error_bars, num, phase_number, readable, short, value_label};
use crate::screen::{self, KnobStat, T_SIGNIFICANT, TargetStats};
use crate::search::TargetResult;
use crate::spec::{CalSpec, Observable, SearchParam, Target};
use colony_plot::{Legend, LinePlot, LineStyle, Rgb, Series, palette};
use colony_sweep::collect::csv_field;
use colony_sweep::point::write_atomic;
use serde::Serialize;
use std::path::{Path, PathBuf};

pub const SCREEN_CSV: &str = "screen.csv";
pub const RANKING_CSV: &str = "screen-ranking.csv";
pub const SCREEN_JSON: &str = "screen.json";
pub const PRCC_PLOT: &str = "screen-prcc.png";

/// One knob's statistics for one target, the knob named by its path.
pub type KnobRow = KnobStat<String>;

#[derive(Clone, Debug, Serialize)]
pub struct TargetRanking {
    pub name: String,
    pub observable: String,
    /// Points with a value (the statistics' n).
    pub n: usize,
    /// Design points without a value: (candidate id, why).
    pub missing: Vec<(usize, String)>,
    /// By rank (largest |PRCC| first).
    pub knobs: Vec<KnobRow>,
    /// Why the statistics are missing, when they are.
    pub note: Option<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ScreenReport {
    pub name: String,
    pub points: usize,
    pub seed: u64,
    pub knobs: Vec<String>,
    pub targets: Vec<TargetRanking>,
    pub plots: Vec<PathBuf>,
    /// Plots that could not be drawn, and why (the tables are written regardless).
    pub plot_errors: Vec<String>,
}

/// A target's measured value at one point for the statistics (a phase as 1–4), or why
/// there is none.
fn measured(t: &Target, r: &TargetResult) -> std::result::Result<f64, String> {
    if let Some(why) = &r.invalid {
        return Err(why.clone());
    }
    let v = match t.observable {
        Observable::Phase => r.phases.first().map(|p| phase_number(p)),
        _ => r.measured.value,
    };
    match v {
        Some(v) if v.is_finite() => Ok(v),
        _ if !r.missing.is_empty() => Err(r.missing.join("; ")),
        _ => Err("no value".into()),
    }
}

/// Knob values of each design point as the statistics use them (a level as its index).
fn knob_matrix(st: &State) -> Vec<Vec<f64>> {
    st.candidates.iter().map(|c| c.values.clone()).collect()
}

pub fn write(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    out: &Path,
) -> Result<ScreenReport> {
    let x = knob_matrix(st);
    let mut stats = Vec::new();
    let mut targets = Vec::new();
    for (ti, t) in spec.targets.iter().enumerate() {
        let vals: Vec<std::result::Result<f64, String>> =
            res.iter().map(|r| measured(t, &r[ti])).collect();
        let y: Vec<Option<f64>> = vals.iter().map(|v| v.as_ref().ok().copied()).collect();
        let s = screen::analyse(&x, &y);
        let missing = st
            .candidates
            .iter()
            .zip(&vals)
            .filter_map(|(c, v)| v.as_ref().err().map(|e| (c.id, e.clone())))
            .collect();
        targets.push(TargetRanking {
            name: t.name.clone(),
            observable: t.observable.describe(),
            n: s.n,
            missing,
            knobs: s
                .order()
                .into_iter()
                .map(|j| s.knobs[j].with_knob(spec.params[j].path.clone()))
                .collect(),
            note: note(&s),
        });
        stats.push(s);
    }
    let mut rep = ScreenReport {
        name: spec.name.clone(),
        points: st.candidates.len(),
        seed: spec.screen.as_ref().map_or(0, |s| s.seed),
        knobs: spec.params.iter().map(|p| p.path.clone()).collect(),
        targets,
        plots: Vec::new(),
        plot_errors: Vec::new(),
    };
    write_atomic(&out.join(SCREEN_CSV), points_csv(spec, st, res).as_bytes())?;
    write_atomic(&out.join(RANKING_CSV), ranking_csv(&rep).as_bytes())?;
    write_json(spec, st, res, &rep, out)?;

    let dir = out.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| CalError::io(&dir, e))?;
    let f = dir.join(PRCC_PLOT);
    match prcc_plot(spec, &stats, &rep).and_then(|p| save(&p, &f)) {
        Ok(()) => rep.plots.push(f),
        Err(e) => rep.plot_errors.push(format!("{PRCC_PLOT}: {e}")),
    }
    for (ti, t) in spec.targets.iter().enumerate() {
        let name = format!("screen-{}.png", t.name);
        let f = dir.join(&name);
        match target_plot(spec, st, res, ti, &stats[ti]).and_then(|p| save(&p, &f)) {
            Ok(()) => rep.plots.push(f),
            Err(e) => rep.plot_errors.push(format!("{name}: {e}")),
        }
    }
    write_json(spec, st, res, &rep, out)?;
    Ok(rep)
}

fn note(s: &TargetStats) -> Option<String> {
    let k = s.knobs.len();
    if s.n == 0 {
        Some("no point has a value".into())
    } else if s.knobs.iter().all(|x| x.spearman.is_none()) {
        Some("the target has the same value at every point: no knob changes it".into())
    } else if s.n <= k + 1 {
        Some(format!(
            "{} point(s) with a value: a PRCC over {k} knobs needs at least {}",
            s.n,
            k + 2
        ))
    } else if s.n < k + 11 {
        // Fewer than 10 degrees of freedom: chance alone gives large |PRCC|.
        Some(format!(
            "{} points with a value for {k} knobs leave {} degree(s) of freedom: rough statistics; about {} points make them reliable",
            s.n,
            s.n - k - 1,
            k + 11
        ))
    } else {
        None
    }
}

fn save(p: &LinePlot, f: &Path) -> std::result::Result<(), String> {
    p.save_png(f).map(|_| ()).map_err(|e| e.to_string())
}

fn points_csv(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>]) -> String {
    let mut s = String::from("id");
    for p in &spec.params {
        s.push_str(&format!(",{}", csv_field(&p.path)));
    }
    for t in &spec.targets {
        s.push_str(&format!(",{0}.value,{0}.error,{0}.missing", t.name));
    }
    s.push('\n');
    for (c, r) in st.candidates.iter().zip(res) {
        s.push_str(&c.id.to_string());
        for (p, &v) in spec.params.iter().zip(&c.values) {
            s.push_str(&format!(",{}", csv_field(&p.label(v))));
        }
        for (t, x) in spec.targets.iter().zip(r) {
            match measured(t, x) {
                Ok(v) => {
                    let e = if matches!(t.observable, Observable::Phase) {
                        None
                    } else {
                        x.measured.error
                    };
                    s.push_str(&format!(",{v},{},", num(e)));
                }
                Err(why) => s.push_str(&format!(",,,{}", csv_field(&why))),
            }
        }
        s.push('\n');
    }
    s
}

fn ranking_csv(rep: &ScreenReport) -> String {
    let mut s = String::from("target,knob,spearman,prcc,t,significant,rank,n\n");
    for t in &rep.targets {
        for k in &t.knobs {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                t.name,
                csv_field(&k.knob),
                num(k.spearman),
                num(k.prcc),
                num(k.t),
                k.significant,
                k.rank,
                t.n
            ));
        }
    }
    s
}

fn write_json(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    rep: &ScreenReport,
    out: &Path,
) -> Result<()> {
    let points: Vec<serde_json::Value> = st
        .candidates
        .iter()
        .zip(res)
        .map(|(c, r)| {
            let values: serde_json::Map<String, serde_json::Value> = spec
                .params
                .iter()
                .zip(&c.values)
                .map(|(p, &v)| (p.path.clone(), json_value(p, v)))
                .collect();
            let targets: Vec<serde_json::Value> = spec
                .targets
                .iter()
                .zip(r)
                .map(|(t, x)| match measured(t, x) {
                    Ok(v) => {
                        serde_json::json!({"name": t.name, "value": v, "error": x.measured.error})
                    }
                    Err(why) => serde_json::json!({"name": t.name, "value": null, "missing": why}),
                })
                .collect();
            serde_json::json!({"id": c.id, "u": c.u, "values": values, "targets": targets})
        })
        .collect();
    let json = serde_json::json!({
        "format": "colony-screen/1",
        "version": env!("CARGO_PKG_VERSION"),
        "spec": spec.source,
        "name": spec.name,
        "design": spec.screen.as_ref().map_or("lhs", |s| s.design.as_str()),
        "points": rep.points,
        "seed": rep.seed,
        "parameters": spec.params,
        "design_points": points,
        "ranking": rep.targets,
        "plots": rep.plots,
        "plot_errors": rep.plot_errors,
        "meaning": {
            "spearman": "rank correlation of the knob's value with the target's over the points where the target has a value",
            "prcc": "partial rank correlation: ranks of the knob and of the target with the other knobs' ranks regressed out (least squares), correlated",
            "t": "prcc·sqrt((n − 2 − (k − 1))/(1 − prcc²)) with n points and k knobs",
            "significant": format!("|t| > {T_SIGNIFICANT}"),
            "rank": "1 = largest |prcc| for the target",
            "categorical": "a knob with `values` enters as the index 0..k−1 of its value",
            "phase": "a phase target's value is its phase as a number, I = 1 ... IV = 4",
            "missing": "why a point has no value for a target; such points are left out of that target's statistics",
        },
    });
    crate::report::write_json(out, SCREEN_JSON, &json)
}

fn json_value(p: &SearchParam, v: f64) -> serde_json::Value {
    match p.config_value(v) {
        toml::Value::String(s) => serde_json::Value::String(s),
        toml::Value::Boolean(b) => serde_json::Value::Bool(b),
        _ => serde_json::json!(v),
    }
}

/// Twenty distinguishable colours (the palette's ten, then lighter twins), so that up to
/// twenty knobs get a colour each.
fn knob_color(j: usize) -> Rgb {
    let Rgb(r, g, b) = palette(j % 10);
    if (j / 10).is_multiple_of(2) {
        Rgb(r, g, b)
    } else {
        let light = |c: u8| c + (255 - c) / 2;
        Rgb(light(r), light(g), light(b))
    }
}

/// |PRCC| as grouped bars: targets along x, one coloured bar per knob in each group; the
/// legend names each knob with its signed PRCC per target.
fn prcc_plot(
    spec: &CalSpec,
    stats: &[TargetStats],
    rep: &ScreenReport,
) -> std::result::Result<LinePlot, String> {
    let k = spec.params.len();
    let nt = spec.targets.len();
    let slot = 0.8 / k as f64;
    // Bars fill about 70% of their slot on the default 900 px wide plot.
    let bar_px = ((1080.0 * slot / (nt as f64 + 0.2)) * 0.7).clamp(2.0, 40.0) as u32;
    let targets = spec
        .targets
        .iter()
        .enumerate()
        .map(|(i, t)| format!("{} {}", i + 1, t.name))
        .collect::<Vec<_>>()
        .join(", ");
    let height = (620 + 60 * k as u32).min(1600);
    // Legend rows are about 36 px; the plotting area is the image less about 520 px of
    // title, labels and margins.
    let (legend_px, plot_px) = (36.0 * k as f64 + 40.0, (height as f64 - 520.0).max(200.0));
    // The title names the targets (it wraps; an axis label would be clipped), and the
    // y range leaves room above |PRCC| = 1 for the legend, so it covers no bar.
    let mut plot = LinePlot::new(format!(
        "|PRCC| of each knob per target ({targets}); {} points; bars above the dashed line have |t| > {T_SIGNIFICANT}; the legend gives the signed PRCC per target",
        rep.points
    ))
    .x_label("target (numbered as in the title)")
    .y_label("|PRCC|")
    .x_range(0.5, nt as f64 + 0.5)
    .y_range(0.0, 1.12 / (1.0 - legend_px / plot_px).max(0.2))
    .size(1200, height)
    .legend(Legend::UpperLeft);
    for (j, p) in spec.params.iter().enumerate() {
        let values: Vec<String> = stats
            .iter()
            .map(|s| s.knobs[j].prcc.map_or("n/a".into(), |r| format!("{r:+.2}")))
            .collect();
        // Signed PRCC per target, in the order of the targets' numbers.
        let label = format!("{}: {}", short(&p.path), values.join("  "));
        let x = |ti: usize| ti as f64 + 1.0 - 0.4 + slot * (j as f64 + 0.5);
        // The legend entry is a zero-length line under the first bar, so that its glyph
        // keeps a legend row's height however wide the bars are.
        plot = plot.series(
            Series::new(label, vec![x(0), x(0)], vec![0.0, 0.0])
                .color(knob_color(j))
                .width(10),
        );
        for (ti, s) in stats.iter().enumerate() {
            let h = s.knobs[j].prcc.map_or(0.0, f64::abs);
            plot = plot.series(
                Series::new("", vec![x(ti), x(ti)], vec![0.0, h])
                    .color(knob_color(j))
                    .width(bar_px),
            );
        }
    }
    let mut seen = Vec::new();
    for s in stats {
        let df = s.n as f64 - 2.0 - (k as f64 - 1.0);
        if df >= 1.0 && !seen.contains(&s.n) {
            seen.push(s.n);
            plot = plot.hline(
                T_SIGNIFICANT / (df + T_SIGNIFICANT * T_SIGNIFICANT).sqrt(),
                None,
            );
        }
    }
    Ok(plot)
}

/// The target against its top-ranked knob, one marker per design point with a value.
fn target_plot(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    ti: usize,
    s: &TargetStats,
) -> std::result::Result<LinePlot, String> {
    let t = &spec.targets[ti];
    let j = *s.order().first().ok_or("no searched parameter")?;
    let p = &spec.params[j];
    let (mut xs, mut ys, mut es) = (Vec::new(), Vec::new(), Vec::new());
    for (c, r) in st.candidates.iter().zip(res) {
        if let Ok(v) = measured(t, &r[ti]) {
            xs.push(c.values[j]);
            ys.push(v);
            es.push(r[ti].measured.error.unwrap_or(0.0));
        }
    }
    if xs.is_empty() {
        return Err(format!("target `{}` has a value at no point", t.name));
    }
    let kn = &s.knobs[j];
    let f = |x: Option<f64>| x.map_or("n/a".into(), |v| format!("{v:+.2}"));
    let missing = st.candidates.len() - xs.len();
    let x_label = if p.is_categorical() {
        let levels: Vec<String> = (0..p.levels.len())
            .map(|i| format!("{i} = {}", p.label(i as f64)))
            .collect();
        format!("{} ({})", readable(&p.path), levels.join(", "))
    } else {
        readable(&p.path)
    };
    let mut plot = LinePlot::new(format!(
        "{}: {} against {} {} (PRCC {}, Spearman {}, n = {}{})",
        t.name,
        readable(&t.observable.describe()),
        if kn.prcc.is_some() || kn.spearman.is_some() {
            "its top knob"
        } else {
            "knob"
        },
        short(&p.path),
        f(kn.prcc),
        f(kn.spearman),
        s.n,
        if missing > 0 {
            format!("; {missing} point(s) without a value")
        } else {
            String::new()
        }
    ))
    .x_label(x_label)
    .y_label(value_label(t))
    .log_x(p.log)
    .legend(Legend::Hidden);
    if p.is_categorical() {
        plot = plot.x_range(-0.5, p.max + 0.5);
    }
    if t.observable != Observable::Phase {
        plot = error_bars(
            plot,
            xs.iter().zip(&ys).zip(&es).map(|((&x, &y), &e)| (x, y, e)),
            BLUE,
        );
    }
    Ok(plot.series(
        Series::new("design points", xs, ys)
            .style(LineStyle::Points)
            .width(4)
            .color(BLUE),
    ))
}
