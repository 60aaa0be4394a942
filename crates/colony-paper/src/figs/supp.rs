//! Supplementary: strip speed against G*, bulk P_H against v0*.

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use colony_plot::contour;

fn supp_g(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![12.0, 16.4, 20.0],
        Scale::Quick | Scale::Paper => vec![12.0, 14.0, 16.4, 18.0, 20.0, 22.0],
        Scale::Full => vec![10.0, 12.0, 14.0, 16.4, 18.0, 20.0, 22.0, 24.0],
    }
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let g: Vec<(f64, f64, f64)> = supp_g(s).iter().map(|&g| (g, 2.0, 0.0)).collect();
    let v: Vec<(f64, f64, f64)> = super::fig5::fig5_v0(s)
        .iter()
        .map(|&v| (16.4, 2.0, v))
        .collect();
    vec![
        strip_group("strips", s, pts(&g)),
        bulk_group("bulk", s, pts(&v), true),
    ]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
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
