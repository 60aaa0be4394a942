//! What the figures share after their runs are done: reading bulk numbers, growth fits and
//! profiles, and the sweep → fit → plot → table steps.

use super::*;
use crate::data::{Est, Run};
use crate::error::Result;
use crate::figure::{Eval, Pt, Scale};
use crate::fit;
use crate::late;
use crate::verdict::Target;
use colony_plot::{CategoricalPlot, Category, LinePlot, LineStyle, Rgb, Series, contour};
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
    let require_late = matches!(e.rec.scale, Scale::Paper | Scale::Full);
    let f = late::growth_fits(&run, lambda, colony_size(e.rec.scale).fit, require_late)?;
    e.note(late::describe(&f));
    e.rec.fit_windows.push(f.window.clone());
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

pub(super) fn gp(p: &Pt) -> f64 {
    p.get("model.G").unwrap_or(f64::NAN)
}
pub(super) fn vp(p: &Pt) -> f64 {
    p.get("model.v0").unwrap_or(f64::NAN)
}

/// "G* = …, v0* = …" of a point, for labels and claims.
pub(super) fn gv(p: &Pt) -> String {
    format!("G* = {}, v0* = {}", gp(p), vp(p))
}

/// Whether `a` is `b` up to round-off (the G* and v0* of the points are written as given).
pub(super) fn is(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// "value ± error" with three decimals and a unit, or "—".
pub(super) fn pm(v: Option<Est>, unit: &str) -> String {
    v.map_or("—".into(), |(a, b)| format!("{a:.3} ± {b:.3}{unit}"))
}

/// The difference a − b of two estimates, errors added in quadrature.
pub(super) fn diff(a: Est, b: Est) -> Est {
    (a.0 - b.0, (a.1 * a.1 + b.1 * b.1).sqrt())
}

/// An estimate, or NaN ± NaN for a table.
pub(super) fn or_nan(v: Option<Est>) -> Est {
    v.unwrap_or((f64::NAN, f64::NAN))
}

/// Judges claim `id`, "the theory matches the measured profiles", on the mean χ² per bin
/// over `n` bins: below 2, with the spread of χ²/n itself when the theory holds, √(2/n).
pub(super) fn claim_chi2(e: &mut Eval, id: &str, quantity: &str, mean: Option<f64>, n: usize) {
    let spread = mean.map(|_| (2.0 / n.max(1) as f64).sqrt());
    e.claim(id, quantity, mean, spread, Target::Below(2.0));
}

/// Points x, y ± err: a profile's bins, or the measured values of a sweep.
#[derive(Clone, Debug, Default)]
pub(super) struct Xye {
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) err: Vec<f64>,
}

impl Xye {
    /// A profile's rows (bin centre, value, error).
    pub(super) fn of(rows: &[[f64; 3]]) -> Xye {
        let mut d = Xye::default();
        for r in rows {
            d.push(r[0], (r[1], r[2]));
        }
        d
    }
    pub(super) fn push(&mut self, x: f64, (y, err): Est) {
        self.x.push(x);
        self.y.push(y);
        self.err.push(err);
    }
    /// The table rows (x, y, err).
    pub(super) fn rows(&self) -> Vec<Vec<f64>> {
        (0..self.x.len())
            .map(|i| vec![self.x[i], self.y[i], self.err[i]])
            .collect()
    }
    /// x moved by `dx`.
    pub(super) fn shift(&self, dx: f64) -> Xye {
        Xye {
            x: self.x.iter().map(|x| x + dx).collect(),
            ..self.clone()
        }
    }
    /// x scaled by `fx`, y by `fy` and the errors by |fy| (a change of units).
    pub(super) fn scale(&self, fx: f64, fy: f64) -> Xye {
        Xye {
            x: self.x.iter().map(|x| x * fx).collect(),
            y: self.y.iter().map(|y| y * fy).collect(),
            err: self.err.iter().map(|e| e * fy.abs()).collect(),
        }
    }
    /// A line with its error band.
    pub(super) fn band(&self, label: impl Into<String>) -> Series {
        Series::new(label, self.x.clone(), self.y.clone()).band(self.err.clone())
    }
}

/// The colours of the phases I–IV, uncertain, runaway and no result (Fig. 2b and the map).
pub(crate) const PHASE_COLORS: [Rgb; 7] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(44, 160, 44),
    Rgb(170, 170, 170),
    Rgb(255, 187, 120),
    Rgb(0, 0, 0),
];

/// Points by phase (category `k` labelled `labels[k]`, coloured [`PHASE_COLORS`]`[k]`) over
/// `view`, one square marker each.
pub(crate) fn phase_plot(
    title: impl Into<String>,
    axes: (&str, &str),
    view: ((f64, f64), (f64, f64)),
    cats: Vec<(Vec<f64>, Vec<f64>)>,
    labels: &[&str],
) -> CategoricalPlot {
    let mut plot = CategoricalPlot::new(title)
        .labels(axes.0, axes.1)
        .view(view.0, view.1)
        .marker(colony_plot::Marker::Pixels(9));
    for (k, (x, y)) in cats.into_iter().enumerate() {
        plot = plot.category_with(Category {
            label: labels[k].into(),
            color: Some(PHASE_COLORS[k]),
            x,
            y,
        });
    }
    plot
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
    if !has_profiles(
        e,
        run,
        "radial_P_r.csv",
        &format!("{title}: no stress profile"),
    ) {
        return Ok(());
    }
    let pr = Xye::of(&run.profile("radial_P_r.csv")?);
    let pp = Xye::of(&run.profile("radial_P.csv")?);
    LinePlot::new(format!(
        "{title}: radial stress profile over the measurement window"
    ))
    .x_label("r [σ]")
    .y_label("stress [ε/σ²]")
    .series(pr.band("P_r = −σ_rr"))
    .series(pp.band("P = −(σ_rr + σ_θθ)/2").style(LineStyle::Dashed))
    .hline(0.0, None)
    .save_png(e.plot_path(&format!("{tag}_stress.png")))?;
    Ok(())
}

/// Whether `run` wrote the profile `file`; if not, notes "`what`: the run ended (…) before
/// its measurement window".
pub(super) fn has_profiles(e: &mut Eval, run: &Run, file: &str, what: &str) -> bool {
    let there = run.dir.join("analysis").join(file).exists();
    if !there {
        e.note(format!(
            "{what}: {} before its measurement window",
            how_it_ended(run)
        ));
    }
    there
}

/// A measured sweep with its polynomial fit, for [`sweep_plot`].
pub(super) struct Fitted {
    pub(super) label: String,
    pub(super) data: Xye,
    pub(super) fit: Option<fit::PolyFit>,
    pub(super) fit_label: String,
}

impl Fitted {
    /// Fits `degree` to `data`; with `claim` = (id, what), judges that the data follow it.
    pub(super) fn new(
        e: &mut Eval,
        claim: Option<(&str, &str)>,
        label: impl Into<String>,
        data: Xye,
        degree: usize,
        fit_label: impl Into<String>,
    ) -> Fitted {
        let fit = match claim {
            Some((id, what)) => judge_fit(e, id, what, &data, degree),
            None => fit::poly(&data.x, &data.y, Some(&data.err), degree),
        };
        Fitted {
            label: label.into(),
            data,
            fit,
            fit_label: fit_label.into(),
        }
    }
    /// The fit's coefficient `k` ± error.
    pub(super) fn coef(&self, k: usize) -> Option<Est> {
        self.fit.as_ref().map(|f| (f.coef[k], f.err[k]))
    }
}

/// Measured sweeps as points with error bars, each with its fit (dashed) along its span.
pub(super) fn sweep_plot(title: &str, x_label: &str, y_label: &str, sets: &[Fitted]) -> LinePlot {
    let data: Vec<_> = sets
        .iter()
        .map(|s| {
            let d = &s.data;
            (s.label.clone(), d.x.clone(), d.y.clone(), d.err.clone())
        })
        .collect();
    let fits: Vec<_> = sets
        .iter()
        .map(|s| {
            s.fit.as_ref().map(|f| {
                let (fx, fy) = fit_curve(f, &s.data.x);
                (s.fit_label.clone(), fx, fy)
            })
        })
        .collect();
    contour::sweep_1d(title, x_label, y_label, &data, &fits)
}

/// The title, axis labels and files of a sweep's figure.
pub(super) struct SweepOut<'a> {
    pub(super) title: &'a str,
    pub(super) x_label: &'a str,
    pub(super) y_label: &'a str,
    pub(super) png: &'a str,
    /// The table's file and header (x, y, error).
    pub(super) csv: (&'a str, &'a str),
}

/// One fitted sweep drawn over the zero line into `out.png`, and its table (x, y, err).
pub(super) fn plot_and_table(e: &mut Eval, out: SweepOut, f: Fitted) -> Result<()> {
    let rows = f.data.rows();
    sweep_plot(out.title, out.x_label, out.y_label, &[f])
        .hline(0.0, None)
        .save_png(e.plot_path(out.png))?;
    e.table(out.csv.0, out.csv.1, &rows)
}

/// Values of a polynomial fit along the span of `x`, for a plot.
fn fit_curve(f: &fit::PolyFit, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let fx: Vec<f64> = (0..=50).map(|i| lo + (hi - lo) * i as f64 / 50.0).collect();
    let fy = fx.iter().map(|&v| f.eval(v)).collect();
    (fx, fy)
}

/// Fits `degree` to the data and judges "the data follow it" by χ²/dof < 2 (error
/// √(2/dof)); returns the fit for the plot.
fn judge_fit(
    e: &mut Eval,
    claim: &str,
    what: &str,
    d: &Xye,
    degree: usize,
) -> Option<fit::PolyFit> {
    let f = fit::poly(&d.x, &d.y, Some(&d.err), degree);
    let dof = d.x.len().saturating_sub(degree + 1);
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

/// The speeds ± errors of the strips `pts` of `group` against `x` of each, leaving out the
/// strips that measured none.
pub(super) fn speeds(e: &Eval, group: &str, pts: &[Pt], x: fn(&Pt) -> f64) -> Result<Xye> {
    let mut d = Xye::default();
    for p in pts {
        if let Some(s) = e.run(group, &p.name)?.estimate(&["speed", "value"])? {
            d.push(x(p), s);
        }
    }
    Ok(d)
}
