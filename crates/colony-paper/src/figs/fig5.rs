//! Fig. 5: the expansion speed of motile strips against v0 (5a) and the largest tension
//! −P_H^C at which they grow (5b).

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Pt, Scale};
use crate::verdict::Target;
use colony_plot::{LineStyle, Rgb, Series};

pub(super) fn fig5_v0(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![0.0, 30.0, 60.0, 90.0],
        Scale::Quick | Scale::Paper => vec![0.0, 20.0, 40.0, 60.0, 80.0],
        Scale::Full => vec![0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0],
    }
}

/// Fig. 5b: bulk P_H, ρ, κ of the G* = 11.4 strips (three v0 at test and quick, every v0 at
/// full); Fig. 4b's motile theory uses the same runs.
pub(super) fn fig5_bulk_v0(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![0.0, 30.0, 60.0],
        Scale::Quick | Scale::Paper => vec![0.0, 40.0, 80.0],
        Scale::Full => fig5_v0(s),
    }
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let v0s = fig5_v0(s);
    let mut p = along_v0(11.4, 1.0, &v0s);
    p.extend(along_v0(8.6, 1.0, &v0s));
    strips_and_bulk(s, p, along_v0(11.4, 1.0, &fig5_bulk_v0(s)), false)
}

/// Fig. 5b: the largest tension at which a strip still grows, −P_H^C = v(x0)/s − P_H from
/// v(x0) = (P_H − P_H^C)·s (the motility's share of the speed is in P_H^C, as in MODEL.md's
/// motile strip), against v0, with the strips' phases.
fn fig5b(e: &mut Eval) -> Result<()> {
    let bulk_pts = e.group("bulk")?.points.clone();
    let mut crit = Xye::default();
    // −P_H of the strips that grow and of those that do not.
    let (mut grow, mut stay) = (Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for p in &bulk_pts {
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        let strip = e.run("strips", &p.name)?;
        let sp = strip.estimate(&["speed", "value"])?;
        let (Some(bp), Some((v, ve))) = (b.params(), sp) else {
            continue;
        };
        let s_red = bp.speed_scale() / b.k_a;
        let c = v / s_red - b.p_h.0;
        let rel_k = b.kappa.map_or(f64::NAN, |k| (k.1 / k.0).abs());
        // s ∝ √κ: its relative error is half κ's.
        let err =
            ((ve / s_red).powi(2) + (0.5 * rel_k * v / s_red).powi(2) + b.p_h.1.powi(2)).sqrt();
        crit.push(vp(p), (c, err));
        rows.push(vec![vp(p), c, err, b.p_h.0, b.p_h.1, v, ve]);
        let side = if v > 2.0 * ve { &mut grow } else { &mut stay };
        side.push((vp(p), -b.p_h.0));
    }
    let what = "slope of −P_H^C against v0* at G* = 11.4 [ε/σ² per v0*]";
    if crit.x.is_empty() {
        e.note("Fig. 5b: no point has both κ and a speed");
        e.claim_est("critical_tension_rises", what, None, Target::Above(0.0));
        return Ok(());
    }
    let f = Fitted::new(e, None, "−P_H^C = v(x0)/s − P_H", crit, 1, "linear fit");
    e.claim_est(
        "critical_tension_rises",
        what,
        f.coef(1),
        Target::Above(0.0),
    );
    let mut plot = sweep_plot(
        "Fig. 5b: largest tension −P_H^C at which strips grow, against v0* (G* = 11.4, ε* = 1)",
        "v0*",
        "tension [ε/σ²]",
        &[f],
    );
    for (label, pts, color) in [
        ("−P_H, growing", grow, Rgb(214, 39, 40)),
        ("−P_H, not growing", stay, Rgb(31, 119, 180)),
    ] {
        if !pts.is_empty() {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            plot = plot.series(
                Series::new(label, x, y)
                    .style(LineStyle::Points)
                    .width(5)
                    .color(color),
            );
        }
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

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    fig5b(e)?;
    let points = e.group("strips")?.points.clone();
    let mut sets = Vec::new();
    let mut rows = Vec::new();
    for g in [11.4, 8.6] {
        let sel: Vec<Pt> = points.iter().filter(|p| is(gp(p), g)).cloned().collect();
        let d = speeds(e, "strips", &sel, vp)?;
        rows.extend(d.rows().into_iter().map(|r| [vec![g], r].concat()));
        let what = format!("speed against v0* at G* = {g}");
        let label = format!("G* = {g}");
        let fit_label = format!("quadratic fit, G* = {g}");
        let f = Fitted::new(
            e,
            Some(("speed_quadratic_v0", &what)),
            label,
            d,
            2,
            fit_label,
        );
        e.claim_est(
            "speed_rises_v0",
            format!("quadratic coefficient of speed(v0*) at G* = {g}"),
            f.coef(2),
            Target::Above(0.0),
        );
        sets.push(f);
    }
    sweep_plot(
        "Fig. 5a: expansion speed of motile strips against v0* (ε* = 1)",
        "v0*",
        "dx0/dt [σ·k_a]",
        &sets,
    )
    .hline(0.0, None)
    .save_png(e.plot_path("fig5a_speed_v0.png"))?;
    e.table("fig5a.csv", "G,v0,speed,speed_err", &rows)?;
    Ok(())
}
