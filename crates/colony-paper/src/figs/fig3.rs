//! Fig. 3: non-motile strips against the piecewise theory (pressure and velocity profiles,
//! the pressure at the front, χ² of the measured P_x about the theory).

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle, Series, palette};
use colony_theory::{DEFAULT_DX, PiecewiseStrip, dk_from_speed_piecewise};

pub(super) fn groups(s: Scale) -> Vec<Group> {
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

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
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
