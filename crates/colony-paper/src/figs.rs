//! The figures: parameter points at each scale, and how each is measured and judged.
//!
//! Every run sets only G*, ε*, v0* on the model preset its figure names: `fig1e` for
//! Fig. 1e (calibrated on that strip), `v0.3` for the others (calibrated on the non-motile
//! headline point and the Fig. 1c colony); the friction map runs on the default preset.
//! Strips start from a band at 0.45 cells/σ², below ρ_H ≈ 0.6 (a band at 0.6 starts at
//! P ≈ 100 ε/σ² with a hot tissue), and their profiles and fits leave out the start-up
//! transient: the first half of a test run, the first 1 (quick) or 2 (full) t·k_a.

use crate::data::{Est, Run};
use crate::error::{PaperError, Result};
use crate::figure::{Eval, Figure, Group, Pt, Scale};
use crate::fit;
use crate::late;
use crate::verdict::Target;
use colony_core::Preset;
use colony_plot::{
    CategoricalPlot, Category, Curve, LinePlot, LineStyle, Rgb, Series, contour, palette,
};
use colony_theory::{BulkParams, DEFAULT_DX, PiecewiseStrip, dk_from_speed_piecewise};

const WHY_V03: &str = "calibrated on the non-motile headline point (phase II, T1) and on the Fig. 1c colony staying cohesive (T3); the paper states no friction or cutoff for this figure";
const WHY_FIG1E: &str = "calibrated on this figure's own numbers (T2: the strip's expansion speed and retrograde flow), which the paper reached \"with the right parameters\"; no set that meets T1 and T3 meets them";

/// Steps per t·k_a with the defaults (Δt = 1e-3 τ, k_a = 0.01/τ).
const STEPS_PER_TKA: f64 = 1e5;

/// The figures with a `paper` scale: the 2D colonies at the paper's sizes.
pub const PAPER_SCALE: &[&str] = &["1ab", "1cd", "2a", "6"];

pub(crate) struct StripSize {
    pub ly: f64,
    pub width: f64,
    pub dur: f64,
    pub win0: f64,
    pub traj: u64,
    pub every: u64,
}

pub(crate) fn strip_size(s: Scale) -> StripSize {
    // The strips of Fig. 6 keep their quick size at paper scale: it is the colonies that
    // were too small.
    match s {
        Scale::Test => StripSize {
            ly: 10.0,
            width: 6.0,
            dur: 0.1,
            win0: 0.05,
            traj: 2000,
            every: 50,
        },
        Scale::Quick | Scale::Paper => StripSize {
            ly: 15.0,
            width: 40.0,
            dur: 3.0,
            win0: 1.0,
            traj: 20000,
            every: 200,
        },
        Scale::Full => StripSize {
            ly: 30.0,
            width: 80.0,
            dur: 10.0,
            win0: 2.0,
            traj: 50000,
            every: 200,
        },
    }
}

/// The strips whose phase a figure decides (Fig. 2b): long enough for the phase rule of
/// `colony analyze` (4 t·k_a, fit window at least 1 t·k_a) at quick scale, which the
/// 3 t·k_a of the profile strips is not.
fn phase_strip_size(s: Scale) -> StripSize {
    match s {
        Scale::Quick => StripSize {
            dur: 4.5,
            win0: 1.5,
            ..strip_size(s)
        },
        _ => strip_size(s),
    }
}

fn strip_group(name: &str, s: Scale, points: Vec<Pt>) -> Group {
    strip_group_sized(name, strip_size(s), points)
}

pub(crate) fn strip_group_sized(name: &str, z: StripSize, points: Vec<Pt>) -> Group {
    let cells = z.ly * z.width * 0.6;
    let base = format!(
        r#"[run]
duration = {dur}
seed = 1
max_cells = {maxc}
[model]
G = 16.4
epsilon = 2.0
v0 = 0.0
[geometry]
kind = "strip"
Ly = {ly}
[init]
kind = "band"
width = {w}
density = 0.45
[output]
trajectory_every = {traj}
timeseries_every = 200
[measure]
every = {every}
bin_width = 1.0
window = [{w0}, {dur}]
stress_assignment = "bond"
"#,
        dur = z.dur,
        // A scattering motile strip would grow to thousands of cells: stop it (status
        // max_cells) at 3× the band, which bounds the cost of every strip.
        maxc = (cells * 3.0).round().max(500.0),
        ly = z.ly,
        w = z.width,
        traj = z.traj,
        every = z.every,
        w0 = z.win0,
    );
    Group {
        name: name.into(),
        base,
        points,
        analysis: Vec::new(),
        // Strips grow; 1.5 × the initial cells on average.
        est_particle_steps: 2.0 * 1.5 * cells * z.dur * STEPS_PER_TKA,
    }
}

struct ColonySize {
    init: &'static str,
    dur: f64,
    window: [f64; 2],
    fit: [f64; 2],
    traj: u64,
    mean_cells: f64,
}

fn colony_size(s: Scale) -> ColonySize {
    match s {
        Scale::Test => ColonySize {
            init: "kind = \"disk\"\nradius = 3.0\ndensity = 0.45",
            dur: 0.1,
            window: [0.05, 0.1],
            fit: [0.05, 0.1],
            traj: 2000,
            mean_cells: 15.0,
        },
        Scale::Quick => ColonySize {
            init: "kind = \"single\"",
            dur: 16.0,
            window: [10.0, 16.0],
            fit: [6.0, 16.0],
            traj: 200000,
            mean_cells: 400.0,
        },
        // The paper's Fig. 1a (t·k_a = 25; Fig. 1c's snapshots stop at 23), with a frame per
        // t·k_a for the snapshots and the late window.
        Scale::Paper => ColonySize {
            init: "kind = \"single\"",
            dur: 25.0,
            window: [18.0, 25.0],
            fit: [10.0, 25.0],
            traj: 100000,
            mean_cells: 1500.0,
        },
        Scale::Full => ColonySize {
            init: "kind = \"single\"",
            dur: 25.0,
            window: [18.0, 25.0],
            fit: [10.0, 25.0],
            traj: 250000,
            mean_cells: 900.0,
        },
    }
}

fn colony_group(name: &str, s: Scale, points: Vec<Pt>) -> Group {
    let z = colony_size(s);
    let base = format!(
        r#"[run]
duration = {dur}
seed = 1
max_cells = {maxc}
[model]
G = 16.4
epsilon = 2.0
v0 = 0.0
[geometry]
kind = "colony"
[init]
{init}
[output]
trajectory_every = {traj}
timeseries_every = 1000
[measure]
every = {every}
bin_width = 1.0
window = [{w0}, {w1}]
fit_window = [{f0}, {f1}]
"#,
        dur = z.dur,
        // A scattering motile colony would grow without bound: stop it (status max_cells)
        // at about 4× the non-motile colony's final size.
        maxc = match s {
            Scale::Test => 500,
            Scale::Quick => 4000,
            // What 3 hours on 2 cores allow for the colonies that grow fastest (G* = 24,
            // the motile one): they stop there, the others reach t·k_a = 25.
            Scale::Paper => 5000,
            Scale::Full => 10000,
        },
        init = z.init,
        traj = z.traj,
        every = if s == Scale::Test { 50 } else { 500 },
        w0 = z.window[0],
        w1 = z.window[1],
        f0 = z.fit[0],
        f1 = z.fit[1],
    );
    Group {
        name: name.into(),
        base,
        points,
        analysis: Vec::new(),
        est_particle_steps: 2.0 * z.mean_cells * z.dur * STEPS_PER_TKA,
    }
}

/// Bulk measurements as sweep points: a 100-step run in the bulk box, then `colony bulk`
/// on its directory (into run/bulk/).
fn bulk_group(name: &str, s: Scale, points: Vec<Pt>, p_h_only: bool) -> Group {
    let (l, flags, ps) = match s {
        Scale::Test => (
            // The smallest box the cutoff allows with room to shrink; a run cut short by
            // the box limit leaves a partial (still reported) measurement.
            10.0,
            "--relax-max 0.3 --measure 0.16 --baro-relax 0.05 --baro-measure 0.16 --offsets -0.3,0.3",
            1.5e7,
        ),
        Scale::Quick | Scale::Paper => (
            20.0,
            "--relax-max 3 --measure 1 --baro-relax 0.3 --baro-measure 1 --offsets -0.5,0,0.5,1",
            4.5e8,
        ),
        Scale::Full => (30.0, "--offsets -0.5,0,0.5,1,1.5", 1.2e9),
    };
    let base = format!(
        r#"[run]
steps = 100
seed = 1
[model]
G = 16.4
epsilon = 2.0
v0 = 0.0
[geometry]
kind = "bulk"
Lx = {l}
Ly = {l}
[init]
kind = "fill"
density = 0.45
[output]
trajectory_every = 100
timeseries_every = 100
"#
    );
    let only = if p_h_only { " --p-h-only" } else { "" };
    Group {
        name: name.into(),
        base,
        points,
        analysis: vec![format!(
            "bulk --box {l} {flags}{only} --threads 1 --quiet --allow-partial"
        )],
        est_particle_steps: if p_h_only { ps / 3.0 } else { ps },
    }
}

fn pname(g: f64, eps: f64, v0: f64) -> String {
    format!("G{g}-eps{eps}-v{v0}")
}

fn pts(list: &[(f64, f64, f64)]) -> Vec<Pt> {
    list.iter()
        .map(|&(g, e, v)| Pt::gev(pname(g, e, v), g, e, v))
        .collect()
}

/// Bulk numbers of a bulk point, simulation units: P_H ± err, ρ_H, κ ± err, γ, k_a.
struct BulkNums {
    p_h: Est,
    rho: f64,
    kappa: Option<Est>,
    gamma: f64,
    k_a: f64,
}

fn bulk_nums(r: &Run) -> Result<BulkNums> {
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
    fn params(&self) -> Option<BulkParams> {
        BulkParams::new(self.p_h.0, self.rho, self.kappa?.0, self.gamma).ok()
    }
}

/// λ of the figure's bulk run at point `p`, where it has one that measured κ.
fn lambda_at(e: &Eval, p: &str) -> Option<f64> {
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
fn late_fits(e: &mut Eval, group: &str, p: &str) -> Result<late::GrowthFits> {
    let run = e.run(group, p)?;
    let lambda = lambda_at(e, p);
    let require_late = matches!(e.scale, Scale::Paper | Scale::Full);
    let f = late::growth_fits(&run, lambda, colony_size(e.scale).fit, require_late)?;
    e.note(late::describe(&f));
    e.fit_windows.push(f.window.clone());
    Ok(f)
}

fn mean_in(t: &[f64], v: &[f64], w: [f64; 2]) -> Option<f64> {
    let s: Vec<f64> = t
        .iter()
        .zip(v)
        .filter(|(t, v)| **t >= w[0] && **t <= w[1] && v.is_finite())
        .map(|(_, v)| *v)
        .collect();
    (!s.is_empty()).then(|| s.iter().sum::<f64>() / s.len() as f64)
}

/// Linear interpolation of (x, y) at `at`, x increasing; None outside.
fn interp(x: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let i = x.windows(2).position(|w| w[0] <= at && at <= w[1])?;
    let (x0, x1) = (x[i], x[i + 1]);
    let f = if x1 > x0 { (at - x0) / (x1 - x0) } else { 0.0 };
    Some(y[i] + f * (y[i + 1] - y[i]))
}

/// Mean half width of a strip from t·k_a = `win0` on (after its start-up transient).
fn mean_half_width(run: &Run, win0: f64) -> Result<Option<f64>> {
    let s = run.series()?;
    Ok(match (s.col("t"), s.col("half_width")) {
        (Some(t), Some(h)) => mean_in(&t, &h, [win0, f64::INFINITY]),
        _ => None,
    })
}

/// "the run ended (STATUS, t·k_a = T)", for notes on runs cut short.
fn how_it_ended(run: &Run) -> String {
    format!(
        "the run ended ({}, t·k_a = {:.2})",
        run.summary
            .get("status")
            .and_then(|s| s.as_str())
            .unwrap_or("?"),
        run.num("t_ka_final").unwrap_or(f64::NAN)
    )
}

fn xs(p: &[[f64; 3]]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        p.iter().map(|r| r[0]).collect(),
        p.iter().map(|r| r[1]).collect(),
        p.iter().map(|r| r[2]).collect(),
    )
}

fn gp(p: &Pt) -> f64 {
    p.get("model.G").unwrap_or(f64::NAN)
}
fn vp(p: &Pt) -> f64 {
    p.get("model.v0").unwrap_or(f64::NAN)
}

// ---------------------------------------------------------------- Fig. 3

fn fig3_groups(s: Scale) -> Vec<Group> {
    let g: &[f64] = match s {
        Scale::Test => &[16.4, 22.0],
        Scale::Quick | Scale::Paper => &[14.0, 16.4, 22.0],
        Scale::Full => &[12.0, 14.0, 16.4, 19.0, 22.0],
    };
    let p: Vec<(f64, f64, f64)> = g.iter().map(|&g| (g, 2.0, 0.0)).collect();
    vec![
        strip_group("strips", s, pts(&p)),
        bulk_group("bulk", s, pts(&p), false),
    ]
}

fn fig3_eval(e: &mut Eval) -> Result<()> {
    let points = e.group("strips")?.points.clone();
    let win0 = strip_size(e.scale).win0;
    let (mut p_plot, mut v_plot, mut f_plot) = (
        LinePlot::new("Fig. 3a: non-motile strips, pressure P_x (solid) and piecewise theory (dashed), shifted in x")
            .x_label("x + shift [σ]")
            .y_label("P_x [ε/σ²]")
            .hline(0.0, None),
        LinePlot::new("Fig. 3a: velocity v_x (dotted: measured, dashed: theory)")
            .x_label("x + shift [σ]")
            .y_label("v_x [σ·k_a]")
            .hline(0.0, None),
        LinePlot::new("Fig. 3b: pressure at the front (distance from the front, negative P_H)")
            .x_label("distance from the front [σ]")
            .y_label("P_x [ε/σ²]")
            .hline(0.0, None),
    );
    let mut shift = 0.0;
    let mut rows = Vec::new();
    let mut chi = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let g = gp(p);
        let col = palette(k);
        let run = e.run("strips", &p.name)?;
        let bulk = bulk_nums(&e.run("bulk", &p.name)?)?;
        let prof = run.profile("lab_P_x.csv")?;
        let vel = run.profile("lab_v_out.csv")?;
        let (x, v, err) = xs(&prof);
        let x0 = mean_half_width(&run, win0)?;
        let speed = run.estimate(&["speed", "value"])?;
        let strip_p = run.estimate(&["bulk_pressure"])?;
        let label = format!("G* = {g}");
        let sx: Vec<f64> = x.iter().map(|x| x + shift).collect();
        p_plot = p_plot.series(
            Series::new(label.clone(), sx.clone(), v.clone())
                .band(err.clone())
                .color(col),
        );
        // Lab v_out is outward; v_x = sign(x)·v_out.
        let (vx, vv, ve) = xs(&vel);
        let vxs: Vec<f64> = vx.iter().map(|x| x + shift).collect();
        let vsigned: Vec<f64> = vx.iter().zip(&vv).map(|(x, v)| v * x.signum()).collect();
        v_plot = v_plot.series(
            Series::new(label.clone(), vxs, vsigned)
                .band(ve)
                .style(LineStyle::Dotted)
                .color(col),
        );
        let front = run.profile("front_P_x.csv")?;
        let (fx, fv, fe) = xs(&front);
        if bulk.p_h.0 < 0.0 {
            f_plot = f_plot.series(
                Series::new(label.clone(), fx.clone(), fv)
                    .band(fe)
                    .color(col),
            );
        }
        // The piecewise theory from the independent bulk numbers and Δx* = 0.7.
        let theory_note: String;
        if let (Some(b), Some(x0), Some((sp, _))) = (bulk.params(), x0, speed) {
            let v_sim = sp * bulk.k_a;
            let dx = DEFAULT_DX.min(0.5 * x0);
            let th = dk_from_speed_piecewise(&b, dx, Some(x0), v_sim)
                .and_then(|dk| PiecewiseStrip::new(b, dk, dx, x0));
            match th {
                Ok(th) => {
                    let n = 200;
                    let tx: Vec<f64> = (0..=n)
                        .map(|i| -x0 + 2.0 * x0 * i as f64 / n as f64)
                        .collect();
                    let tp: Vec<f64> = tx.iter().map(|&x| th.p_x(x)).collect();
                    let tv: Vec<f64> = tx.iter().map(|&x| th.v(x) / bulk.k_a).collect();
                    let txs: Vec<f64> = tx.iter().map(|x| x + shift).collect();
                    p_plot = p_plot.series(
                        Series::new("", txs.clone(), tp)
                            .style(LineStyle::Dashed)
                            .color(col),
                    );
                    v_plot =
                        v_plot.series(Series::new("", txs, tv).style(LineStyle::Dashed).color(col));
                    if bulk.p_h.0 < 0.0 {
                        let d: Vec<f64> = (0..=n).map(|i| x0 * i as f64 / n as f64).collect();
                        let dp: Vec<f64> = d.iter().map(|&d| th.p_x(x0 - d)).collect();
                        f_plot = f_plot
                            .series(Series::new("", d, dp).style(LineStyle::Dashed).color(col));
                    }
                    // χ² per bin of the measured P_x about the theory, inside the strip.
                    let z: Vec<f64> = x
                        .iter()
                        .zip(&v)
                        .zip(&err)
                        .filter(|((x, _), e)| x.abs() < x0 && **e > 0.0)
                        .map(|((x, v), e)| ((v - th.p_x(*x)) / e).powi(2))
                        .collect();
                    if !z.is_empty() {
                        chi.push((g, z.iter().sum::<f64>() / z.len() as f64, z.len()));
                    }
                    theory_note = format!(
                        "Δk = {:.4} k_a, λ = {:.2} σ",
                        th.dk() / bulk.k_a,
                        b.lambda()
                    );
                }
                Err(err) => theory_note = format!("no theory: {err}"),
            }
        } else {
            theory_note = "no theory: bulk κ, the half width or the speed is missing".into();
        }
        e.note(format!(
            "G* = {g}: P_H = {:.3} ± {:.3} ε/σ², strip bulk P = {}, speed = {}, mean half width {} σ; {theory_note}",
            bulk.p_h.0,
            bulk.p_h.1,
            strip_p.map_or("—".into(), |(a, b)| format!("{a:.3} ± {b:.3}")),
            speed.map_or("—".into(), |(a, b)| format!("{a:.3} ± {b:.3} σ·k_a")),
            x0.map_or("—".into(), |x| format!("{x:.2}")),
        ));
        rows.push(vec![
            g,
            bulk.p_h.0,
            bulk.p_h.1,
            strip_p.map_or(f64::NAN, |x| x.0),
            strip_p.map_or(f64::NAN, |x| x.1),
            speed.map_or(f64::NAN, |x| x.0),
            speed.map_or(f64::NAN, |x| x.1),
            x0.unwrap_or(f64::NAN),
        ]);
        if (g - 16.4).abs() < 1e-9 {
            e.claim(
                "bulk_tension",
                "strip bulk P at G* = 16.4 [ε/σ²]",
                strip_p.map(|x| x.0),
                strip_p.map(|x| x.1),
                Target::Below(0.0),
            );
            let d = strip_p.map(|s| {
                (
                    s.0 - bulk.p_h.0,
                    (s.1 * s.1 + bulk.p_h.1 * bulk.p_h.1).sqrt(),
                )
            });
            e.claim(
                "bulk_is_P_H",
                "strip bulk P − bulk P_H at G* = 16.4 [ε/σ²]",
                d.map(|x| x.0),
                d.map(|x| x.1),
                Target::Equals {
                    value: 0.0,
                    tol: 0.2,
                    resolution: 0.5,
                },
            );
        }
        shift += 2.0 * x0.unwrap_or(10.0) + 8.0;
    }
    p_plot.save_png(e.plot_path("fig3a_pressure.png"))?;
    v_plot.save_png(e.plot_path("fig3a_velocity.png"))?;
    if f_plot
        .clone()
        .save_png(e.dir.join("fig3b_front.png"))
        .is_ok()
    {
        e.plots.push("fig3b_front.png".into());
    } else {
        e.note("Fig. 3b: no point with negative P_H to zoom on");
    }
    e.table(
        "fig3.csv",
        "G,P_H,P_H_err,strip_bulk_P,strip_bulk_P_err,speed,speed_err,half_width",
        &rows,
    )?;
    let n: usize = chi.iter().map(|c| c.2).sum();
    let mean = (n > 0).then(|| chi.iter().map(|c| c.1 * c.2 as f64).sum::<f64>() / n as f64);
    e.claim(
        "theory_profile",
        "χ² per bin of measured P_x about the piecewise theory",
        mean,
        // The spread of χ²/n itself when the theory holds: √(2/n).
        mean.map(|_| (2.0 / n.max(1) as f64).sqrt()),
        Target::Below(2.0),
    );
    Ok(())
}

// ---------------------------------------------------------------- Fig. 1a/b

fn fig1ab_groups(s: Scale) -> Vec<Group> {
    let p = [(16.4, 2.0, 0.0)];
    vec![
        colony_group("colony", s, pts(&p)),
        bulk_group("bulk", s, pts(&p), false),
    ]
}

/// Superimposed snapshots (at most 6 frames) and the radial stress profile of a colony.
fn colony_figures(e: &mut Eval, run: &Run, tag: &str, title: &str) -> Result<()> {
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

fn fig1ab_eval(e: &mut Eval) -> Result<()> {
    let p = e.group("colony")?.points[0].name.clone();
    let run = e.run("colony", &p)?;
    colony_figures(e, &run, "fig1ab", "Fig. 1a/b, ε* = 2, G* = 16.4, v0* = 0")?;
    let ph = run.phases()?;
    let bp = crate::data::est_at(&ph, &["bulk_pressure"]);
    e.claim(
        "centre_tension",
        "pressure of the centre [ε/σ²]",
        bp.map(|x| x.0),
        bp.map(|x| x.1),
        Target::Below(0.0),
    );
    let sp = late_fits(e, "colony", &p)?.speed;
    e.claim(
        "keeps_growing",
        "dr0/dt over the window [σ·k_a]",
        sp.map(|x| x.0),
        sp.map(|x| x.1),
        Target::Above(0.0),
    );
    let b = bulk_nums(&e.run("bulk", &p)?)?;
    let r0 = ph.pointer("/final/r0").and_then(|v| v.as_f64());
    let lam = b.params().map(|x| x.lambda());
    let ratio = r0.zip(lam).map(|(r, l)| r / l);
    let rel = b.kappa.map(|k| 0.5 * (k.1 / k.0).abs());
    e.claim(
        "radius_over_lambda",
        "final radius r0 / λ (λ from the bulk run)",
        ratio,
        ratio.zip(rel).map(|(r, q)| r * q),
        Target::Above(3.0),
    );
    e.note(format!(
        "phase: {} ({}); P_H = {:.3} ± {:.3} ε/σ², λ = {}",
        ph.pointer("/phase/phase")
            .and_then(|v| v.as_str())
            .unwrap_or("undecided"),
        ph.pointer("/phase/reason")
            .and_then(|v| v.as_str())
            .unwrap_or(""),
        b.p_h.0,
        b.p_h.1,
        lam.map_or("—".into(), |l| format!("{l:.2} σ"))
    ));
    Ok(())
}

// ---------------------------------------------------------------- Fig. 2a

fn fig2a_groups(s: Scale) -> Vec<Group> {
    let p: &[(f64, f64, f64)] = match s {
        Scale::Test => &[(12.0, 2.0, 0.0), (16.4, 2.0, 0.0), (20.0, 2.0, 0.0)],
        Scale::Quick => &[
            (12.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
        ],
        // Fig. 6's G* = 24 is run at this scale anyway (a shared run).
        Scale::Paper => &[
            (12.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (24.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
        ],
        Scale::Full => &[
            (10.0, 1.0, 0.0),
            (12.0, 2.0, 0.0),
            (14.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
            (12.0, 1.0, 40.0),
            (16.0, 1.0, 40.0),
        ],
    };
    let mut g = vec![colony_group("colonies", s, pts(p))];
    if s == Scale::Paper {
        // λ for the late window.
        g.push(bulk_group("bulk", s, pts(p), false));
    }
    g
}

fn fig2a_eval(e: &mut Eval) -> Result<()> {
    let points = e.group("colonies")?.points.clone();
    let mut series = Vec::new();
    for p in &points {
        let run = e.run("colonies", &p.name)?;
        let s = run.series()?;
        let (Some(t), Some(n)) = (s.col("t"), s.col("cells")) else {
            continue;
        };
        series.push((format!("G* = {}, v0* = {}", gp(p), vp(p)), t, n));
        let ph = run.phases()?;
        let phase = ph
            .pointer("/phase/phase")
            .and_then(|v| v.as_str())
            .unwrap_or("");
        let uncertain = ph
            .pointer("/phase/uncertain")
            .and_then(|v| v.as_bool())
            .unwrap_or(true);
        let grows = matches!(phase, "II" | "III") && !uncertain;
        e.note(format!(
            "G* = {}, v0* = {}: phase {}{}",
            gp(p),
            vp(p),
            if phase.is_empty() { "undecided" } else { phase },
            if uncertain { " (uncertain)" } else { "" },
        ));
        let f = late_fits(e, "colonies", &p.name)?;
        if grows || (gp(p) - 16.4).abs() < 1e-9 {
            // A log-log slope from t = 0 is not 2 at finite times even for a constant edge
            // speed (N = A(t − t0)² has the slope 2t/(t − t0)): the claim takes α with
            // the origin free, and the straightness of √N(t).
            let a = f.alpha_free.map(|a| a.0);
            e.claim(
                "N_t2",
                format!(
                    "exponent α of N = A(t − t0)^α (t0 free) over the window, G* = {}, v0* = {}",
                    gp(p),
                    vp(p)
                ),
                a.map(|x| x.0),
                a.map(|x| x.1),
                Target::Equals {
                    value: 2.0,
                    tol: 0.15,
                    resolution: 0.3,
                },
            );
            let b = f.sqrt_n.as_ref().map(|q| (q.bend.value, q.bend.err()));
            e.claim(
                "sqrtN_linear",
                format!(
                    "relative change of d√N/dt across the window, G* = {}, v0* = {}",
                    gp(p),
                    vp(p)
                ),
                b.map(|x| x.0),
                b.map(|x| x.1),
                Target::Equals {
                    value: 0.0,
                    tol: 0.1,
                    resolution: 0.2,
                },
            );
        }
    }
    if series.is_empty() {
        return Err(PaperError::fig(&e.fig, "no run has a time series"));
    }
    contour::growth_loglog("Fig. 2a: cells N(t) with the t² guide", &series)
        .save_png(e.plot_path("fig2a_n_of_t.png"))?;
    Ok(())
}

// ---------------------------------------------------------------- Fig. 2b

fn fig2b_grid(s: Scale) -> (Vec<f64>, Vec<f64>) {
    match s {
        Scale::Test => (vec![10.0, 18.0], vec![0.0, 50.0]),
        Scale::Quick | Scale::Paper => (vec![8.0, 12.0, 16.0, 20.0], vec![0.0, 40.0, 80.0]),
        Scale::Full => (
            vec![6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
            vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0],
        ),
    }
}

fn fig2b_groups(s: Scale) -> Vec<Group> {
    let (g, v) = fig2b_grid(s);
    let mut p = Vec::new();
    for &gi in &g {
        for &vi in &v {
            p.push((gi, 1.0, vi));
        }
    }
    vec![
        strip_group_sized("strips", phase_strip_size(s), pts(&p)),
        bulk_group("bulk", s, pts(&p), true),
    ]
}

fn fig2b_eval(e: &mut Eval) -> Result<()> {
    let (gs, vs) = fig2b_grid(e.scale);
    let points = e.group("strips")?.points.clone();
    let mut ph_grid = vec![vec![f64::NAN; gs.len()]; vs.len()];
    let mut v_grid = vec![vec![f64::NAN; gs.len()]; vs.len()];
    let labels = [
        "I finite",
        "II growing under tension",
        "III growing under pressure",
        "IV scattered",
        "uncertain or undecided",
    ];
    let mut cats: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); labels.len()];
    let (mut pos, mut pos_iii, mut ii_tension, mut decided) = (0usize, 0usize, 0usize, 0usize);
    let mut pos_iv = 0usize;
    let mut rows = Vec::new();
    for p in &points {
        let (g, v0) = (gp(p), vp(p));
        let (Some(i), Some(j)) = (
            gs.iter().position(|x| (x - g).abs() < 1e-9),
            vs.iter().position(|x| (x - v0).abs() < 1e-9),
        ) else {
            continue;
        };
        let run = e.run("strips", &p.name)?;
        let ph = run.phases()?;
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        ph_grid[j][i] = b.p_h.0;
        let sp = crate::data::est_at(&ph, &["speed", "value"]);
        v_grid[j][i] = sp.map_or(f64::NAN, |s| s.0);
        let phase = ph
            .pointer("/phase/phase")
            .and_then(|v| v.as_str())
            .unwrap_or("");
        let uncertain = ph
            .pointer("/phase/uncertain")
            .and_then(|v| v.as_bool())
            .unwrap_or(true);
        let k = match (phase, uncertain) {
            (_, true) | ("", _) => 4,
            ("I", _) => 0,
            ("II", _) => 1,
            ("III", _) => 2,
            _ => 3,
        };
        cats[k].0.push(g);
        cats[k].1.push(v0);
        if k < 4 {
            decided += 1;
            // Phase IV (scattered) is its own phase at any P_H: the claim is about
            // tissues that stay together.
            if b.p_h.0 > 2.0 * b.p_h.1 {
                if k == 3 {
                    pos_iv += 1;
                } else {
                    pos += 1;
                    pos_iii += usize::from(k == 2);
                }
            }
            if k == 1 && b.p_h.0 < -2.0 * b.p_h.1 {
                ii_tension += 1;
            }
        }
        rows.push(vec![g, v0, b.p_h.0, b.p_h.1, v_grid[j][i], k as f64]);
    }
    let colors = [
        Rgb(31, 119, 180),
        Rgb(214, 39, 40),
        Rgb(148, 103, 189),
        Rgb(44, 160, 44),
        Rgb(170, 170, 170),
    ];
    // Room above the grid for the legend, so it covers no point.
    let (g0, g1) = (gs[0], gs[gs.len() - 1]);
    let (v0lo, v0hi) = (vs[0], vs[vs.len() - 1]);
    let (pg, pv) = (0.08 * (g1 - g0).max(1.0), 0.08 * (v0hi - v0lo).max(1.0));
    let mut plot = CategoricalPlot::new("Fig. 2b: phases of growth at ε* = 1 (quasi-1d strips)")
        .labels("G*", "v0*")
        .view((g0 - pg, g1 + pg), (v0lo - pv, v0hi + 8.0 * pv))
        .marker(colony_plot::Marker::Pixels(9));
    for (k, (x, y)) in cats.into_iter().enumerate() {
        plot = plot.category_with(Category {
            label: labels[k].into(),
            color: Some(colors[k]),
            x,
            y,
        });
    }
    plot = plot
        .curve(Curve {
            label: "P_H = 0 (bulk runs)".into(),
            color: Rgb(31, 119, 180),
            dashed: false,
            lines: contour::marching_squares(&gs, &vs, &ph_grid, 0.0),
        })
        .curve(Curve {
            label: "P_H = P_H^C (theory: v(x0) = 0)".into(),
            color: Rgb(255, 127, 14),
            dashed: true,
            lines: contour::marching_squares(&gs, &vs, &v_grid, 0.0),
        });
    plot.save_png(e.plot_path("fig2b_phases.png"))?;
    e.table(
        "fig2b.csv",
        "G,v0,P_H,P_H_err,speed,phase_index(0=I..3=IV,4=uncertain)",
        &rows,
    )?;
    let z = phase_strip_size(e.scale);
    e.note(format!(
        "Phases from strips of {} t·k_a, fitted over t·k_a = {}–{}. A phase counts (not uncertain) \
         only from a run of at least 4 t·k_a whose fit window spans at least 1 t·k_a: a finite strip \
         settles to its steady width, and the tension of its bulk builds up, over a few cell \
         lifetimes 1/k_a, so a shorter run can show a finite strip still growing. A strip stopped \
         at run.max_cells (3× its initial cells) counts as growing (or scattered) when its fit \
         window spans at least 0.25 t·k_a: from a band of 40σ it has grown past 120σ, many screening \
         lengths λ (4.7σ at ε* = 2, G* = 16.4), beyond any finite steady width 2λ·atanh(P_H^C/P_H) off the critical line.",
        z.dur, z.win0, z.dur
    ));
    e.note("The critical line is where the theory's P_H^C equals P_H. With Δk·Δx taken from each strip's measured speed (as the paper does) v(x0) = (P_H − P_H^C)·s holds by construction, so that line is the contour of the measured front speed v(x0) = 0 drawn here; the bulk runs of this figure measure P_H only, not κ, so P_H^C is not computed point by point.");
    e.claim(
        "positive_grows",
        format!(
            "fraction of the decided cohesive (not IV) points with P_H > 0 (2σ) that grow under pressure (III); {pos_iv} decided point(s) with P_H > 0 scattered (IV)"
        ),
        (pos > 0).then(|| pos_iii as f64 / pos as f64),
        None,
        Target::Fraction { n: pos },
    );
    e.claim(
        "phase_II_exists",
        "decided points growing under tension (II with P_H < 0 at 2σ)",
        (decided > 0).then_some(ii_tension as f64),
        Some(0.0),
        Target::Above(0.5),
    );
    Ok(())
}

// ---------------------------------------------------------------- Fig. 6

fn fig6_points(s: Scale) -> Vec<(f64, f64, f64)> {
    match s {
        Scale::Test => vec![(16.4, 2.0, 0.0), (20.0, 2.0, 0.0)],
        // G* = 24 grows the fastest: its colony alone would cost about a core-hour.
        Scale::Quick => vec![(16.4, 2.0, 0.0), (20.0, 2.0, 0.0)],
        Scale::Paper => vec![
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (24.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
        ],
        Scale::Full => vec![
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (24.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
            (17.8, 2.0, 42.1),
        ],
    }
}

fn fig6_groups(s: Scale) -> Vec<Group> {
    let p = fig6_points(s);
    let mut g = vec![
        colony_group("colonies", s, pts(&p)),
        strip_group("strips", s, pts(&p)),
    ];
    if s == Scale::Paper {
        g.push(bulk_group("bulk", s, pts(&p), false));
    }
    g
}

fn fig6_eval(e: &mut Eval) -> Result<()> {
    let points = e.group("colonies")?.points.clone();
    let (mut sx, mut sxe, mut sy, mut sye) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut diffs = Vec::new();
    let mut nb_series = Vec::new();
    let mut rows = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let c = e.run("colonies", &p.name)?;
        let s = e.run("strips", &p.name)?;
        let f = late_fits(e, "colonies", &p.name)?;
        let dr = f.speed;
        let dx = s.estimate(&["speed", "value"])?;
        if let (Some(a), Some(b)) = (dx, dr) {
            sx.push(a.0);
            sxe.push(a.1);
            sy.push(b.0);
            sye.push(b.1);
            diffs.push((b.0 - a.0, (a.1 * a.1 + b.1 * b.1).sqrt()));
            rows.push(vec![gp(p), vp(p), a.0, a.1, b.0, b.1]);
        }
        let t = c.series()?;
        if let (Some(n), Some(nb)) = (t.col("cells"), t.col("boundary_cells")) {
            nb_series.push((format!("G* = {}, v0* = {}", gp(p), vp(p)), n, nb, k));
        }
        if vp(p) == 0.0 && (gp(p) - 16.4).abs() < 1e-9 {
            let b = f.beta;
            e.claim(
                "Nb_sqrtN",
                "exponent β of N_b ∝ N^β (outer edge, over the window), non-motile colony G* = 16.4",
                b.map(|x| x.0),
                b.map(|x| x.1),
                Target::Equals {
                    value: 0.5,
                    tol: 0.05,
                    resolution: 0.15,
                },
            );
        }
    }
    if !sx.is_empty() {
        let lo = sx.iter().chain(&sy).cloned().fold(f64::INFINITY, f64::min);
        let hi = sx
            .iter()
            .chain(&sy)
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.1 * (hi - lo).abs().max(0.1);
        let mut plot = LinePlot::new("Fig. 6a: 2D expansion speed dr0/dt against quasi-1d dx0/dt")
            .x_label("dx0/dt (strip) [σ·k_a]")
            .y_label("dr0/dt (colony) [σ·k_a]")
            .series(
                Series::new(
                    "dr0/dt = dx0/dt",
                    vec![lo - pad, hi + pad],
                    vec![lo - pad, hi + pad],
                )
                .style(LineStyle::Dashed)
                .color(Rgb(120, 120, 120)),
            );
        // Horizontal error bars as a second series on the same points would hide the
        // vertical ones; the strip errors are in fig6.csv.
        plot = plot.series(
            Series::new("runs (error: colony)", sx.clone(), sy.clone())
                .style(LineStyle::Points)
                .error_bars(sye.clone())
                .width(4),
        );
        plot.save_png(e.plot_path("fig6a_speeds.png"))?;
    }
    if !nb_series.is_empty() {
        let mut plot = LinePlot::new("Fig. 6b: boundary cells N_b against N, with N^½")
            .x_label("cells N")
            .y_label("boundary cells N_b")
            .log_x(true)
            .log_y(true);
        let mut nmax: f64 = 1.0;
        let mut nmin: f64 = f64::INFINITY;
        let mut anchor = None;
        for (label, n, nb, k) in &nb_series {
            plot = plot.series(
                Series::new(label.clone(), n.clone(), nb.clone())
                    .style(LineStyle::Points)
                    .color(palette(*k)),
            );
            for (a, b) in n.iter().zip(nb) {
                if *a > 0.0 && *b > 0.0 {
                    // Through the largest colony: the claim is about large N.
                    if *a >= nmax {
                        anchor = Some(b / a.sqrt());
                    }
                    nmax = nmax.max(*a);
                    nmin = nmin.min(*a);
                }
            }
        }
        if let Some(c) = anchor
            && nmax > nmin
        {
            let g: Vec<f64> = (0..=10)
                .map(|i| nmin * (nmax / nmin).powf(i as f64 / 10.0))
                .collect();
            let h: Vec<f64> = g.iter().map(|n| c * n.sqrt()).collect();
            plot = plot.series(
                Series::new("∝ N^½", g, h)
                    .style(LineStyle::Dashed)
                    .color(Rgb(90, 90, 90)),
            );
        }
        plot.save_png(e.plot_path("fig6b_boundary.png"))?;
    }
    e.table(
        "fig6.csv",
        "G,v0,dx0_dt,dx0_dt_err,dr0_dt,dr0_dt_err",
        &rows,
    )?;
    let m = fit::weighted_mean(&diffs);
    e.claim(
        "speeds_equal",
        "weighted mean of dr0/dt − dx0/dt [σ·k_a]",
        m.map(|x| x.0),
        m.map(|x| x.1),
        Target::Equals {
            value: 0.0,
            tol: 0.2,
            resolution: 0.5,
        },
    );
    Ok(())
}

// ---------------------------------------------------------------- the list

/// Every figure of the paper, implemented or not.
pub fn all() -> Vec<Figure> {
    vec![
        Figure {
            id: "1ab",
            title: "Fig. 1a/b: non-motile colony under tension",
            paper: "A non-motile colony (ε* = 2, G* = 16.4) grows indefinitely, roughly circular, with a tensile centre built up from the boundary.",
            claims: &[
                (
                    "centre_tension",
                    "the centre of the colony is under tension (P < 0)",
                ),
                ("keeps_growing", "it keeps growing: dr0/dt > 0"),
                (
                    "radius_over_lambda",
                    "it is grown to several screening lengths λ",
                ),
            ],
            groups: Some(fig1ab_groups),
            evaluate: Some(fig1ab_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "1cd",
            title: "Fig. 1c/d: motile colony with fingers",
            paper: "A motile colony (ε* = 2, G* = 15, v0* = 42.1) grows with finger-like protrusions and large tension inside.",
            claims: &[
                (
                    "motile_tension",
                    "the motile colony is under tension inside (P < 0)",
                ),
                (
                    "fingering",
                    "its boundary is fingered: rougher than the non-motile colony's",
                ),
            ],
            groups: Some(fig1cd_groups),
            evaluate: Some(fig1cd_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "1e",
            title: "Fig. 1e: motile strip in physical units",
            paper: "A motile strip (ε* = 2, G* = 17.8, v0* = 238.5) with σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J: motility 40 µm/h, largest retrograde flow 1 µm/h, expansion 0.1 µm/h.",
            claims: &[
                (
                    "speed_0.1",
                    "expansion speed about 0.1 µm/h (the paper's number, within a factor 1.5)",
                ),
                ("retrograde_1", "largest retrograde flow about 1 µm/h"),
            ],
            groups: Some(fig1e_groups),
            evaluate: Some(fig1e_eval),
            preset: Some((Preset::Fig1e, WHY_FIG1E)),
        },
        Figure {
            id: "2a",
            title: "Fig. 2a: N(t) of several colonies",
            paper: "Colonies that grow to infinite size have N ∝ t² asymptotically, motile or not; weak ones stop at a finite size.",
            claims: &[
                ("N_t2", "N ∝ t² for colonies that keep growing (α = 2)"),
                (
                    "sqrtN_linear",
                    "their edge moves at a constant speed: √N grows linearly in t",
                ),
            ],
            groups: Some(fig2a_groups),
            evaluate: Some(fig2a_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "2b",
            title: "Fig. 2b: phase diagram over G* and v0* at ε* = 1",
            paper: "Phases I–IV over (G*, v0*) with the P_H = 0 contour and the critical line P_H = P_H^C; between them colonies grow under tension.",
            claims: &[
                (
                    "positive_grows",
                    "P_H > 0 ⇒ infinite growth under pressure (phase III) of a tissue that stays together",
                ),
                (
                    "phase_II_exists",
                    "some colonies with P_H < 0 grow to infinite size (phase II)",
                ),
            ],
            groups: Some(fig2b_groups),
            evaluate: Some(fig2b_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "3",
            title: "Fig. 3: non-motile strips against the piecewise theory",
            paper: "Pressure builds up from the front to P_H exponentially; the piecewise theory with independently measured bulk parameters and Δx* = 0.7 matches without fitting.",
            claims: &[
                (
                    "bulk_tension",
                    "P_x → P_H < 0 in the bulk of a non-motile strip at ε* = 2, G* = 16.4",
                ),
                ("bulk_is_P_H", "the strip's bulk pressure is the bulk P_H"),
                (
                    "theory_profile",
                    "the piecewise theory matches the measured P_x (χ²/bin < 2)",
                ),
            ],
            groups: Some(fig3_groups),
            evaluate: Some(fig3_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "4",
            title: "Fig. 4: motile strips",
            paper: "Polarization peaks at the edge; pressure follows the motile theory; the tension T is quadratic in v0 and linear in G.",
            claims: &[
                (
                    "motile_theory_profile",
                    "P_x follows the motile theory (χ²/bin < 2)",
                ),
                ("T_quadratic_v0", "T quadratic in v0"),
                ("T_linear_G", "T linear in G"),
            ],
            groups: Some(fig4_groups),
            evaluate: Some(fig4_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "5",
            title: "Fig. 5: expansion speed and the largest tension against motility",
            paper: "The expansion speed is quadratic in v0 at G* = 11.4 and 8.6; the largest tension −P_H^C at which colonies grow rises with v0.",
            claims: &[
                (
                    "speed_quadratic_v0",
                    "the expansion speed is quadratic in v0 (χ²/dof < 2)",
                ),
                (
                    "speed_rises_v0",
                    "the speed rises with v0 (positive quadratic term)",
                ),
                (
                    "critical_tension_rises",
                    "the largest tension −P_H^C at which colonies grow rises with v0",
                ),
            ],
            groups: Some(fig5_groups),
            evaluate: Some(fig5_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "6",
            title: "Fig. 6: 2D colonies against quasi-1d strips",
            paper: "The 2D expansion speed dr0/dt equals the strip's dx0/dt; N_b ∝ N^½.",
            claims: &[
                ("speeds_equal", "dr0/dt ≈ dx0/dt"),
                ("Nb_sqrtN", "N_b ∝ N^½"),
            ],
            groups: Some(fig6_groups),
            evaluate: Some(fig6_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "supp",
            title: "Supplementary: P_H against v0, speed against G",
            paper: "P_H is nearly quadratic in v0; the expansion speed is linear in G.",
            claims: &[
                (
                    "speed_linear_G",
                    "the expansion speed is linear in G (χ²/dof < 2)",
                ),
                (
                    "P_H_quadratic_v0",
                    "P_H is nearly quadratic in v0 (χ²/dof < 2)",
                ),
            ],
            groups: Some(supp_groups),
            evaluate: Some(supp_eval),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "map",
            title: "Phase map over friction and motility: where the paper's points sit",
            paper: "The paper gives no substrate friction γ_b; its motile points (v0* = 42.1, 238.5 at ε* = 2; up to 100 at ε* = 1) hold together in its figures.",
            claims: &[],
            groups: Some(crate::map::groups),
            evaluate: Some(crate::map::evaluate),
            // The map sets γ_b* itself on the default preset (ELJ cut at R_PP).
            preset: None,
        },
    ]
}

// ---------------------------------------------------------------- 1-D sweeps (Fig. 5a, supplementary)

/// A fit's curve along the span of `x` with its legend label, for `sweep_1d`.
fn fit_line(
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
fn fit_curve(f: &fit::PolyFit, x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let fx: Vec<f64> = (0..=50).map(|i| lo + (hi - lo) * i as f64 / 50.0).collect();
    let fy = fx.iter().map(|&v| f.eval(v)).collect();
    (fx, fy)
}

/// Fits `degree` to (x, y ± e) and judges "the data follow it" by χ²/dof < 2 (error
/// √(2/dof)); returns the fit for the plot.
fn judge_fit(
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
fn speeds(e: &Eval, group: &str, pts: &[Pt]) -> Result<Vec<Option<Est>>> {
    pts.iter()
        .map(|p| e.run(group, &p.name)?.estimate(&["speed", "value"]))
        .collect()
}

fn fig5_v0(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![0.0, 30.0, 60.0, 90.0],
        Scale::Quick | Scale::Paper => vec![0.0, 20.0, 40.0, 60.0, 80.0],
        Scale::Full => vec![0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0],
    }
}

/// Fig. 5b: bulk P_H, ρ, κ of the G* = 11.4 strips (three v0 at test and quick, every v0 at
/// full); Fig. 4b's motile theory uses the same runs.
fn fig5_bulk_v0(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![0.0, 30.0, 60.0],
        Scale::Quick | Scale::Paper => vec![0.0, 40.0, 80.0],
        Scale::Full => fig5_v0(s),
    }
}

fn fig5_groups(s: Scale) -> Vec<Group> {
    let mut p = Vec::new();
    for g in [11.4, 8.6] {
        for &v in &fig5_v0(s) {
            p.push((g, 1.0, v));
        }
    }
    let b: Vec<(f64, f64, f64)> = fig5_bulk_v0(s).iter().map(|&v| (11.4, 1.0, v)).collect();
    vec![
        strip_group("strips", s, pts(&p)),
        bulk_group("bulk", s, pts(&b), false),
    ]
}

/// Fig. 5b: the largest tension at which a strip still grows, −P_H^C = v(x0)/s − P_H from
/// v(x0) = (P_H − P_H^C)·s (the motility's share of the speed is in P_H^C, as in MODEL.md's
/// motile strip), against v0, with the strips' phases.
fn fig5b(e: &mut Eval) -> Result<()> {
    let bulk_pts = e.group("bulk")?.points.clone();
    let (mut x, mut y, mut er) = (Vec::new(), Vec::new(), Vec::new());
    let (mut gx, mut gy, mut fxs, mut fys) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for p in &bulk_pts {
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        let strip = e.run("strips", &p.name)?;
        let sp = strip.estimate(&["speed", "value"])?;
        let (Some(bp), Some((v, ve))) = (b.params(), sp) else {
            continue;
        };
        let s_red = bp.speed_scale() / b.k_a;
        let crit = v / s_red - b.p_h.0;
        let rel_k = b.kappa.map_or(f64::NAN, |k| (k.1 / k.0).abs());
        // s ∝ √κ: its relative error is half κ's.
        let err =
            ((ve / s_red).powi(2) + (0.5 * rel_k * v / s_red).powi(2) + b.p_h.1.powi(2)).sqrt();
        x.push(vp(p));
        y.push(crit);
        er.push(err);
        rows.push(vec![vp(p), crit, err, b.p_h.0, b.p_h.1, v, ve]);
        let grows = v > 2.0 * ve;
        if grows {
            gx.push(vp(p));
            gy.push(-b.p_h.0);
        } else {
            fxs.push(vp(p));
            fys.push(-b.p_h.0);
        }
    }
    if x.is_empty() {
        e.note("Fig. 5b: no point has both κ and a speed");
        e.claim(
            "critical_tension_rises",
            "slope of −P_H^C against v0* at G* = 11.4 [ε/σ² per v0*]",
            None,
            None,
            Target::Above(0.0),
        );
        return Ok(());
    }
    let f = fit::poly(&x, &y, Some(&er), 1);
    let slope = f.as_ref().map(|f| (f.coef[1], f.err[1]));
    e.claim(
        "critical_tension_rises",
        "slope of −P_H^C against v0* at G* = 11.4 [ε/σ² per v0*]",
        slope.map(|s| s.0),
        slope.map(|s| s.1),
        Target::Above(0.0),
    );
    let mut plot = contour::sweep_1d(
        "Fig. 5b: largest tension −P_H^C at which strips grow, against v0* (G* = 11.4, ε* = 1)",
        "v0*",
        "tension [ε/σ²]",
        &[("−P_H^C = v(x0)/s − P_H".into(), x.clone(), y, er)],
        &[fit_line(f, &x, "linear fit")],
    );
    if !gx.is_empty() {
        plot = plot.series(
            Series::new("−P_H, growing", gx, gy)
                .style(LineStyle::Points)
                .width(5)
                .color(Rgb(214, 39, 40)),
        );
    }
    if !fxs.is_empty() {
        plot = plot.series(
            Series::new("−P_H, not growing", fxs, fys)
                .style(LineStyle::Points)
                .width(5)
                .color(Rgb(31, 119, 180)),
        );
    }
    plot.hline(0.0, None)
        .save_png(e.plot_path("fig5b_critical_tension.png"))?;
    e.table(
        "fig5b.csv",
        "v0,minus_P_H_C,err,P_H,P_H_err,speed,speed_err",
        &rows,
    )?;
    Ok(())
}

fn fig5_eval(e: &mut Eval) -> Result<()> {
    fig5b(e)?;
    let points = e.group("strips")?.points.clone();
    let mut data = Vec::new();
    let mut fits = Vec::new();
    let mut rows = Vec::new();
    for g in [11.4, 8.6] {
        let sel: Vec<Pt> = points
            .iter()
            .filter(|p| (gp(p) - g).abs() < 1e-9)
            .cloned()
            .collect();
        let sp = speeds(e, "strips", &sel)?;
        let (mut x, mut y, mut er) = (Vec::new(), Vec::new(), Vec::new());
        for (p, s) in sel.iter().zip(&sp) {
            if let Some((v, err)) = s {
                x.push(vp(p));
                y.push(*v);
                er.push(*err);
                rows.push(vec![g, vp(p), *v, *err]);
            }
        }
        let f = judge_fit(
            e,
            "speed_quadratic_v0",
            &format!("speed against v0* at G* = {g}"),
            &x,
            &y,
            &er,
            2,
        );
        let c2 = f.as_ref().map(|f| (f.coef[2], f.err[2]));
        e.claim(
            "speed_rises_v0",
            format!("quadratic coefficient of speed(v0*) at G* = {g}"),
            c2.map(|c| c.0),
            c2.map(|c| c.1),
            Target::Above(0.0),
        );
        fits.push(fit_line(f, &x, format!("quadratic fit, G* = {g}")));
        data.push((format!("G* = {g}"), x, y, er));
    }
    contour::sweep_1d(
        "Fig. 5a: expansion speed of motile strips against v0* (ε* = 1)",
        "v0*",
        "dx0/dt [σ·k_a]",
        &data,
        &fits,
    )
    .hline(0.0, None)
    .save_png(e.plot_path("fig5a_speed_v0.png"))?;
    e.table("fig5a.csv", "G,v0,speed,speed_err", &rows)?;
    Ok(())
}

fn supp_g(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![12.0, 16.4, 20.0],
        Scale::Quick | Scale::Paper => vec![12.0, 14.0, 16.4, 18.0, 20.0, 22.0],
        Scale::Full => vec![10.0, 12.0, 14.0, 16.4, 18.0, 20.0, 22.0, 24.0],
    }
}

fn supp_groups(s: Scale) -> Vec<Group> {
    let g: Vec<(f64, f64, f64)> = supp_g(s).iter().map(|&g| (g, 2.0, 0.0)).collect();
    let v: Vec<(f64, f64, f64)> = fig5_v0(s).iter().map(|&v| (16.4, 2.0, v)).collect();
    vec![
        strip_group("strips", s, pts(&g)),
        bulk_group("bulk", s, pts(&v), true),
    ]
}

fn supp_eval(e: &mut Eval) -> Result<()> {
    let gpts = e.group("strips")?.points.clone();
    let sp = speeds(e, "strips", &gpts)?;
    let (mut x, mut y, mut er) = (Vec::new(), Vec::new(), Vec::new());
    for (p, s) in gpts.iter().zip(&sp) {
        if let Some((v, err)) = s {
            x.push(gp(p));
            y.push(*v);
            er.push(*err);
        }
    }
    let f = judge_fit(
        e,
        "speed_linear_G",
        "strip speed against G*",
        &x,
        &y,
        &er,
        1,
    );
    let fit = fit_line(f, &x, "linear fit");
    let rows: Vec<Vec<f64>> = (0..x.len()).map(|i| vec![x[i], y[i], er[i]]).collect();
    contour::sweep_1d(
        "Supplementary: strip expansion speed against G* (ε* = 2, v0* = 0)",
        "G*",
        "dx0/dt [σ·k_a]",
        &[("strips".into(), x, y, er)],
        &[fit],
    )
    .hline(0.0, None)
    .save_png(e.plot_path("supp_speed_G.png"))?;
    e.table("supp_speed_G.csv", "G,speed,speed_err", &rows)?;

    let vpts = e.group("bulk")?.points.clone();
    let (mut x, mut y, mut er) = (Vec::new(), Vec::new(), Vec::new());
    for p in &vpts {
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        if b.p_h.0.is_finite() && b.p_h.1.is_finite() {
            x.push(vp(p));
            y.push(b.p_h.0);
            er.push(b.p_h.1);
        }
    }
    let f = judge_fit(
        e,
        "P_H_quadratic_v0",
        "bulk P_H against v0*",
        &x,
        &y,
        &er,
        2,
    );
    let fit = fit_line(f, &x, "quadratic fit");
    let rows: Vec<Vec<f64>> = (0..x.len()).map(|i| vec![x[i], y[i], er[i]]).collect();
    contour::sweep_1d(
        "Supplementary: homeostatic pressure P_H against v0* (ε* = 2, G* = 16.4)",
        "v0*",
        "P_H [ε/σ²]",
        &[("bulk runs".into(), x, y, er)],
        &[fit],
    )
    .hline(0.0, None)
    .save_png(e.plot_path("supp_P_H_v0.png"))?;
    e.table("supp_P_H_v0.csv", "v0,P_H,P_H_err", &rows)?;
    Ok(())
}

// ---------------------------------------------------------------- Fig. 1c/d and 1e

/// Boundary roughness of a frame: the outermost radius from the centre of mass in each of
/// M angular sectors (32, fewer for small colonies: at least 6 particles a sector), r(θ); returns (std r / mean r, amplitude of the largest angular
/// Fourier mode m ≥ 2 relative to the mean). A circle gives (≈ 0, ≈ 0), fingers raise both.
pub fn roughness(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let m_sec = (x.len() / 6).clamp(8, 32);
    if x.len() < 3 * m_sec {
        return None;
    }
    roughness_m(x, y, m_sec)
}

fn roughness_m(x: &[f64], y: &[f64], m_sec: usize) -> Option<(f64, f64)> {
    #[allow(non_snake_case)]
    let M = m_sec;
    let n = x.len() as f64;
    let (cx, cy) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let mut r = vec![0.0f64; M];
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - cx, b - cy);
        let th = dy.atan2(dx) + std::f64::consts::PI;
        let k = ((th / (2.0 * std::f64::consts::PI) * M as f64) as usize).min(M - 1);
        r[k] = r[k].max((dx * dx + dy * dy).sqrt());
    }
    if r.contains(&0.0) {
        return None;
    }
    let mean = r.iter().sum::<f64>() / M as f64;
    let sd = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / M as f64).sqrt();
    let mode = (2..=M / 2)
        .map(|m| {
            let (mut c, mut s) = (0.0, 0.0);
            for (k, v) in r.iter().enumerate() {
                let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / M as f64;
                c += v * (m as f64 * th).cos();
                s += v * (m as f64 * th).sin();
            }
            2.0 * (c * c + s * s).sqrt() / M as f64
        })
        .fold(0.0, f64::max);
    Some((sd / mean, mode / mean))
}

/// Mean ± standard error of the roughness over the last half of the frames.
fn late_roughness(run: &Run) -> Result<Option<Est>> {
    let frames = run.frames()?;
    let half = frames.len() / 2;
    let v: Vec<f64> = frames[half..]
        .iter()
        .filter_map(|f| roughness(&f.1, &f.2).map(|r| r.0))
        .collect();
    if v.len() < 2 {
        return Ok(v.first().map(|&x| (x, f64::NAN)));
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
    Ok(Some((m, sd / (v.len() as f64).sqrt())))
}

fn fig1cd_groups(s: Scale) -> Vec<Group> {
    // The non-motile colony of Fig. 1a (a shared run) is the reference for the roughness.
    let p = [(15.0, 2.0, 42.1), (16.4, 2.0, 0.0)];
    vec![colony_group("colonies", s, pts(&p))]
}

fn fig1cd_eval(e: &mut Eval) -> Result<()> {
    let motile = e.run("colonies", &pname(15.0, 2.0, 42.1))?;
    let still = e.run("colonies", &pname(16.4, 2.0, 0.0))?;
    colony_figures(
        e,
        &motile,
        "fig1cd",
        "Fig. 1c/d, ε* = 2, G* = 15, v0* = 42.1",
    )?;
    let ph = motile.phases()?;
    let bp = crate::data::est_at(&ph, &["bulk_pressure"]);
    e.claim(
        "motile_tension",
        "pressure of the centre of the motile colony [ε/σ²]",
        bp.map(|x| x.0),
        bp.map(|x| x.1),
        Target::Below(0.0),
    );
    let rm = late_roughness(&motile)?;
    let rs = late_roughness(&still)?;
    e.note(format!(
        "boundary roughness std(r)/mean(r) of the edge radius r(θ) over up to 32 angular sectors, second half of the frames: motile {}, non-motile {}",
        rm.map_or("—".into(), |r| format!("{:.3} ± {:.3}", r.0, r.1)),
        rs.map_or("—".into(), |r| format!("{:.3} ± {:.3}", r.0, r.1)),
    ));
    let d = rm
        .zip(rs)
        .map(|(a, b)| (a.0 - b.0, (a.1 * a.1 + b.1 * b.1).sqrt()));
    e.claim(
        "fingering",
        "boundary roughness, motile − non-motile colony",
        d.map(|x| x.0),
        d.map(|x| x.1),
        Target::Above(0.0),
    );
    // The roughness of every frame of both colonies, as a table.
    let mut rows = Vec::new();
    for (k, run) in [&motile, &still].into_iter().enumerate() {
        for f in run.frames()? {
            if let Some((r, m)) = roughness(&f.1, &f.2) {
                rows.push(vec![k as f64, f.0, f.1.len() as f64 / 2.0, r, m]);
            }
        }
    }
    e.table(
        "fig1cd_roughness.csv",
        "run(0=motile;1=non-motile),t_ka,cells,std_r_over_mean_r,largest_mode_m>=2_over_mean_r",
        &rows,
    )?;
    Ok(())
}

/// σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J (the paper's Fig. 1e).
const UM: f64 = 20.0;
const UM_PER_H: f64 = 20.0 / 120.0;
const MN_PER_M: f64 = 2e-12 / (20e-6 * 20e-6) * 1e3;

fn fig1e_groups(s: Scale) -> Vec<Group> {
    vec![strip_group("strip", s, pts(&[(17.8, 2.0, 238.5)]))]
}

fn fig1e_eval(e: &mut Eval) -> Result<()> {
    let run = e.run("strip", &pname(17.8, 2.0, 238.5))?;
    let ph = run.phases()?;
    let sp =
        crate::data::est_at(&ph, &["speed", "value"]).map(|(a, b)| (a * UM_PER_H, b * UM_PER_H));
    let rg = crate::data::est_at(&ph, &["retrograde", "value"])
        .map(|(a, b)| (a * UM_PER_H, b * UM_PER_H));
    let motility = 238.5 * UM_PER_H;
    e.note(format!(
        "units: σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J: σ·k_a = {UM_PER_H:.4} µm/h, ε/σ² = {MN_PER_M:.3} mN/m; motility v0 = {motility:.1} µm/h (paper: 40 µm/h)"
    ));
    e.note(format!(
        "phase: {}",
        ph.pointer("/phase/reason")
            .and_then(|v| v.as_str())
            .unwrap_or("undecided")
    ));
    e.claim(
        "speed_0.1",
        "expansion speed [µm/h]",
        sp.map(|x| x.0),
        sp.map(|x| x.1),
        Target::Equals {
            value: 0.1,
            tol: 0.05,
            resolution: 0.1,
        },
    );
    e.claim(
        "retrograde_1",
        "largest retrograde flow [µm/h]",
        rg.map(|x| x.0),
        rg.map(|x| x.1),
        Target::Equals {
            value: 1.0,
            tol: 0.5,
            resolution: 0.5,
        },
    );
    if !run.dir.join("analysis").join("front_P_x.csv").exists() {
        e.note(format!(
            "no profiles: {} before its measurement window",
            how_it_ended(&run)
        ));
        return Ok(());
    }
    let front = run.profile("front_P_x.csv")?;
    let vel = run.profile("front_v_out.csv")?;
    let (d, p, pe) = xs(&front);
    let (dv, v, ve) = xs(&vel);
    let scale = |a: &[f64], f: f64| a.iter().map(|x| x * f).collect::<Vec<f64>>();
    LinePlot::new("Fig. 1e: motile strip (ε* = 2, G* = 17.8, v0* = 238.5) in physical units")
        .x_label("distance from the front, positive inside [µm]")
        .y_label("normal stress −P_x [mN/m]")
        .series(
            Series::new("stress σ_xx = −P_x", scale(&d, UM), scale(&p, -MN_PER_M))
                .band(scale(&pe, MN_PER_M)),
        )
        .hline(0.0, None)
        .save_png(e.plot_path("fig1e_stress.png"))?;
    LinePlot::new("Fig. 1e: outward velocity of the motile strip in physical units")
        .x_label("distance from the front, positive inside [µm]")
        .y_label("outward velocity [µm/h]")
        .series(
            Series::new("v·n", scale(&dv, UM), scale(&v, UM_PER_H))
                .band(scale(&ve, UM_PER_H))
                .style(LineStyle::Dotted),
        )
        .hline(0.0, None)
        .save_png(e.plot_path("fig1e_velocity.png"))?;
    let rows: Vec<Vec<f64>> = front
        .iter()
        .map(|r| vec![r[0] * UM, -r[1] * MN_PER_M, r[2] * MN_PER_M])
        .collect();
    e.table(
        "fig1e_stress_physical.csv",
        "distance_um,sigma_xx_mN_per_m,error",
        &rows,
    )?;
    Ok(())
}

// ---------------------------------------------------------------- Fig. 4

/// v0* of the T(v0) sweep (Fig. 5a's, so the runs are shared) and G* of the T(G) sweep.
fn fig4_g(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![8.6, 11.4, 14.2],
        Scale::Quick | Scale::Paper => vec![8.6, 11.4, 14.2, 17.0],
        Scale::Full => vec![8.6, 10.0, 11.4, 12.8, 14.2, 15.6, 17.0],
    }
}

/// The v0* at which T(G) is taken: one of Fig. 5a's values at every scale.
fn fig4_v0_for_g(_: Scale) -> f64 {
    60.0
}

fn fig4_groups(s: Scale) -> Vec<Group> {
    let mut p: Vec<(f64, f64, f64)> = fig5_v0(s).iter().map(|&v| (11.4, 1.0, v)).collect();
    for g in fig4_g(s) {
        if (g - 11.4f64).abs() > 1e-9 {
            p.push((g, 1.0, fig4_v0_for_g(s)));
        }
    }
    // The motile theory of Fig. 4b needs the bulk numbers: Fig. 5b's bulk runs (shared).
    let b: Vec<(f64, f64, f64)> = fig5_bulk_v0(s).iter().map(|&v| (11.4, 1.0, v)).collect();
    vec![
        strip_group("strips", s, pts(&p)),
        bulk_group("bulk", s, pts(&b), false),
    ]
}

/// The motile-front theory (MODEL.md's motile strip) of one strip from its bulk run: F and
/// λm fitted to the measured polarization, Δk·Δx from the measured speed, P_x over the
/// distance d from the front. Returns (d, P_x, note).
fn motile_theory(strip: &Run, bulk: &Run, win0: f64) -> Result<(Vec<f64>, Vec<f64>, String)> {
    use colony_theory::predict::Profile;
    use colony_theory::{Geometry, MeasuredRun, MeasuredX0, TheoryRequest, predict};
    let bf: colony_theory::BulkFile = serde_json::from_value(bulk.bulk()?)
        .map_err(|e| PaperError::dir(&bulk.dir, format!("bulk.json: {e}")))?;
    let input = bf
        .theory_input()
        .map_err(|e| PaperError::dir(&bulk.dir, e))?;
    let k_a = input.k_a;
    // Strip profiles are over the distance d from the front (positive inside): u = −d.
    let front = |file: &str| -> Result<Profile> {
        let rows = strip.profile(file)?;
        let mut p = Profile::default();
        for r in rows.iter().rev() {
            p.u.push(-r[0]);
            p.value.push(r[1]);
            p.error.push(r[2]);
        }
        Ok(p)
    };
    let speed = strip
        .estimate(&["speed", "value"])?
        .map(|(v, e)| (v * k_a, e * k_a));
    let x0 = mean_half_width(strip, win0)?;
    let mut req = TheoryRequest::new(input, strip.name.clone());
    req.measured = Some(MeasuredRun {
        geometry: Geometry::Strip,
        speed,
        x0: x0.map(|value| MeasuredX0 {
            value,
            how: "mean half width after the start-up transient".into(),
        }),
        p_x: Some(front("front_P_x.csv")?),
        v: None,
        polarization: Some(front("front_polarization.csv")?),
    });
    let rep = predict(&req)?;
    let m = rep.motility.as_ref().ok_or_else(|| {
        PaperError::dir(
            &strip.dir,
            format!(
                "the polarization fit gave no motility: {}",
                rep.notes.join("; ")
            ),
        )
    })?;
    let t = &rep.tables.main;
    // Increasing d (the table runs from inside out to the front).
    let mut rows: Vec<(f64, f64)> = t
        .x_minus_x0
        .iter()
        .zip(&t.p_x)
        .map(|(u, p)| (-u, *p))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (d, px): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
    let note = format!(
        "F = {:.3} ± {:.3} ε/σ³, λm = {:.2} ± {:.2} σ, T = {:.3} ± {:.3} ε/σ² (polarization fit χ²/dof {:.2})",
        m.f.value,
        m.f.error.unwrap_or(f64::NAN),
        m.lambda_m.value,
        m.lambda_m.error.unwrap_or(f64::NAN),
        m.t.value,
        m.t.error.unwrap_or(f64::NAN),
        m.chi2_reduced
    );
    Ok((d, px, note))
}

fn fig4_eval(e: &mut Eval) -> Result<()> {
    let points = e.group("strips")?.points.clone();
    let vfix = fig4_v0_for_g(e.scale);
    let mut pol = LinePlot::new("Fig. 4a: polarization ⟨p·n⟩ against the distance from the front")
        .x_label("distance from the front, positive inside [σ]")
        .y_label("polarization ⟨p·n⟩");
    let mut pres = LinePlot::new(
        "Fig. 4b: pressure P_x of motile strips (solid) and the motile theory (dashed)",
    )
    .x_label("distance from the front, positive inside [σ]")
    .y_label("P_x [ε/σ²]")
    .hline(0.0, None);
    let win0 = strip_size(e.scale).win0;
    let bulk_names: Vec<String> = e
        .group("bulk")?
        .points
        .iter()
        .map(|p| p.name.clone())
        .collect();
    let mut chi = (0.0, 0usize);
    let (mut tv, mut tg) = (Vec::new(), Vec::new());
    let mut k = 0;
    for p in &points {
        let run = e.run("strips", &p.name)?;
        let t = run.estimate(&["tension_T"])?;
        let on_v = (gp(p) - 11.4).abs() < 1e-9;
        if on_v {
            if let Some(t) = t {
                tv.push((vp(p), t.0, t.1));
            }
            if vp(p) > 0.0 {
                let (x, y, er) = xs(&run.profile("front_polarization.csv")?);
                let c = palette(k);
                pol = pol.series(
                    Series::new(format!("v0* = {}", vp(p)), x, y)
                        .band(er)
                        .color(c),
                );
                let (x, y, er) = xs(&run.profile("front_P_x.csv")?);
                let depth = x.iter().copied().fold(0.0, f64::max);
                pres = pres.series(
                    Series::new(format!("v0* = {}", vp(p)), x.clone(), y.clone())
                        .band(er.clone())
                        .color(c),
                );
                if bulk_names.contains(&p.name) {
                    match motile_theory(&run, &e.run("bulk", &p.name)?, win0) {
                        Ok((d, px, note)) => {
                            // χ² per bin of the measured P_x about the theory (linear
                            // interpolation on its fine grid).
                            for ((xi, yi), ei) in x.iter().zip(&y).zip(&er) {
                                if let (true, Some(t)) = (*ei > 0.0, interp(&d, &px, *xi)) {
                                    chi.0 += ((yi - t) / ei).powi(2);
                                    chi.1 += 1;
                                }
                            }
                            // The theory only over the measured depth.
                            let (d, px): (Vec<f64>, Vec<f64>) =
                                d.into_iter().zip(px).filter(|(d, _)| *d <= depth).unzip();
                            pres = pres
                                .series(Series::new("", d, px).style(LineStyle::Dashed).color(c));
                            e.note(format!(
                                "Fig. 4b, v0* = {}: motile theory with {note}",
                                vp(p)
                            ));
                        }
                        Err(err) => {
                            e.note(format!("Fig. 4b, v0* = {}: no motile theory: {err}", vp(p)))
                        }
                    }
                }
                k += 1;
            }
        }
        if (vp(p) - vfix).abs() < 1e-9
            && let Some(t) = t
        {
            tg.push((gp(p), t.0, t.1));
        }
    }
    if k > 0 {
        pol.save_png(e.plot_path("fig4a_polarization.png"))?;
        pres.save_png(e.plot_path("fig4b_pressure.png"))?;
    }
    let mean = (chi.1 > 0).then(|| chi.0 / chi.1 as f64);
    e.claim(
        "motile_theory_profile",
        "χ² per bin of measured P_x about the motile theory (G* = 11.4, motile points with bulk runs)",
        mean,
        // The spread of χ²/n itself when the theory holds: √(2/n).
        mean.map(|_| (2.0 / chi.1.max(1) as f64).sqrt()),
        Target::Below(2.0),
    );
    // Friction and motility parts of the traction balance at the largest v0 whose strip
    // measured one (a scattering strip stopped at max_cells before its window has none).
    let balance = points
        .iter()
        .rev()
        .filter(|p| (gp(p) - 11.4).abs() < 1e-9)
        .find_map(|p| {
            let r = e.run("strips", &p.name).ok()?;
            let t = crate::data::Table::read(
                &r.dir.join("analysis").join("front_traction_balance.csv"),
            )
            .ok()?;
            t.col("virial")?
                .iter()
                .any(|x| x.is_finite())
                .then_some((vp(p), t))
        });
    if let Some((v0, tb)) = balance
        && let (Some(x), Some(vir), Some(fr), Some(mo)) = (
            tb.col("bin_centre"),
            tb.col("virial"),
            tb.col("friction"),
            tb.col("motility"),
        )
    {
        LinePlot::new(format!(
            "Fig. 4c: traction balance at G* = 11.4, v0* = {v0}: friction and motility parts"
        ))
        .x_label("distance from the front, positive inside [σ]")
        .y_label("[ε/σ²]")
        .series(Series::new("virial P_x", x.clone(), vir))
        .series(Series::new("friction part", x.clone(), fr).style(LineStyle::Dashed))
        .series(Series::new("motility part", x, mo).style(LineStyle::Dotted))
        .hline(0.0, None)
        .save_png(e.plot_path("fig4c_traction.png"))?;
    }
    let col = |v: &[(f64, f64, f64)], i: usize| {
        v.iter().map(|r| [r.0, r.1, r.2][i]).collect::<Vec<f64>>()
    };
    let (x, y, er) = (col(&tv, 0), col(&tv, 1), col(&tv, 2));
    let pos: Vec<(f64, f64)> = x
        .iter()
        .zip(&y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (*a, *b))
        .collect();
    let (px, py): (Vec<f64>, Vec<f64>) = pos.into_iter().unzip();
    let pl = if px.len() >= 3 {
        fit::power_law(&px, &py)
    } else {
        None
    };
    e.claim(
        "T_quadratic_v0",
        "exponent of T ∝ v0^p at G* = 11.4 (ε* = 1)",
        pl.map(|p| p.0),
        pl.map(|p| p.1),
        Target::Equals {
            value: 2.0,
            tol: 0.2,
            resolution: 0.4,
        },
    );
    let fq = fit::poly(&x, &y, Some(&er), 2);
    contour::sweep_1d(
        "Fig. 4d: motility tension T against v0* (G* = 11.4, ε* = 1)",
        "v0*",
        "T [ε/σ²]",
        &[("strips".into(), x.clone(), y.clone(), er.clone())],
        &[fit_line(fq, &x, "quadratic fit")],
    )
    .save_png(e.plot_path("fig4d_T_v0.png"))?;
    let (x, y, er) = (col(&tg, 0), col(&tg, 1), col(&tg, 2));
    let f = judge_fit(
        e,
        "T_linear_G",
        &format!("T against G* at v0* = {vfix}"),
        &x,
        &y,
        &er,
        1,
    );
    contour::sweep_1d(
        &format!("Fig. 4e: motility tension T against G* (v0* = {vfix}, ε* = 1)"),
        "G*",
        "T [ε/σ²]",
        &[("strips".into(), x.clone(), y.clone(), er.clone())],
        &[fit_line(f, &x, "linear fit")],
    )
    .save_png(e.plot_path("fig4e_T_G.png"))?;
    let mut rows: Vec<Vec<f64>> = tv.iter().map(|r| vec![11.4, r.0, r.1, r.2]).collect();
    rows.extend(tg.iter().map(|r| vec![r.0, vfix, r.1, r.2]));
    e.table("fig4_tension.csv", "G,v0,T,T_err", &rows)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &std::path::Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    /// Fig. 4b's motile theory from a strip's files and a bulk.json: the polarization's
    /// decay length is fitted back, and P_x comes out over increasing depth.
    #[test]
    fn the_motile_theory_reads_a_strip_and_its_bulk_numbers() {
        let t = tempfile::tempdir().unwrap();
        let (sd, bd) = (t.path().join("strip"), t.path().join("bulk"));
        write(&sd.join("summary.json"), "{}");
        write(&bd.join("summary.json"), "{}");
        write(
            &bd.join("bulk").join("bulk.json"),
            r#"{"theory_input": {"p_h": -1.0, "p_h_error": 0.05, "rho": 0.6, "rho_error": 0.003,
                "kappa": 0.0034, "kappa_error": 0.0004, "gamma": 22.36, "k_a": 0.01, "v0": 0.6}}"#,
        );
        let a = sd.join("analysis");
        let (mut pol, mut px) = (
            String::from("bin_centre,value,error\n"),
            String::from("bin_centre,value,error\n"),
        );
        for i in 0..40 {
            let d = 0.5 + i as f64;
            pol.push_str(&format!("{d},{},0.01\n", 0.4 * (-d / 5.0).exp()));
            px.push_str(&format!("{d},{},0.1\n", (-d / 4.7).exp() - 1.0));
        }
        write(&a.join("front_polarization.csv"), &pol);
        write(&a.join("front_P_x.csv"), &px);
        write(
            &a.join("phases.json"),
            r#"{"speed": {"value": {"value": 5.0, "error": 0.3}}}"#,
        );
        write(
            &a.join("series.csv"),
            "t,half_width\n0.5,30\n1.5,40\n2.5,50\n",
        );
        let (strip, bulk) = (Run::load("s", &sd).unwrap(), Run::load("b", &bd).unwrap());
        let (d, p, note) = motile_theory(&strip, &bulk, 1.0).unwrap();
        assert!(d.windows(2).all(|w| w[0] <= w[1]), "depth increasing");
        assert!(p.iter().all(|x| x.is_finite()) && p.len() > 10);
        // λm fitted back from the exp(−d/5) polarization.
        let lm: f64 = note
            .split("λm = ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap();
        assert!((lm - 5.0).abs() < 0.2, "{note}");
        // At the front P_x = 0, deep inside it tends to P_H (plus the motility tension).
        let front = interp(&d, &p, 0.0).unwrap();
        assert!(front.abs() < 1e-6, "{front}");
    }

    #[test]
    fn a_disk_is_smooth_and_fingers_are_rough() {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        let (mut fx, mut fy) = (Vec::new(), Vec::new());
        for i in 0..40 {
            for j in 0..40 {
                let (a, b) = (i as f64 - 19.5, j as f64 - 19.5);
                let r = (a * a + b * b).sqrt();
                let th = b.atan2(a);
                if r < 15.0 {
                    x.push(a);
                    y.push(b);
                }
                // Six fingers: the edge radius swings between 9 and 19.
                if r < 14.0 + 5.0 * (6.0 * th).cos() {
                    fx.push(a);
                    fy.push(b);
                }
            }
        }
        let (smooth, _) = roughness(&x, &y).unwrap();
        let (rough, mode) = roughness(&fx, &fy).unwrap();
        assert!(smooth < 0.05, "{smooth}");
        assert!(rough > 0.15 && mode > 0.2, "{rough} {mode}");
        assert!(roughness(&x[..10], &y[..10]).is_none());
    }
}
