//! Fig. 5: the expansion speed of motile strips against v0 (5a) and the largest tension
//! −P_H^C at which they grow (5b).

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Pt, Scale};
use crate::fit;
use crate::verdict::Target;
use colony_plot::{LineStyle, Rgb, Series, contour};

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

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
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
