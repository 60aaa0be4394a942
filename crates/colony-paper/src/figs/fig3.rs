//! Fig. 3: non-motile strips against the piecewise theory (pressure and velocity profiles,
//! the pressure at the front, χ² of the measured P_x about the theory).

use super::pipeline::*;
use super::*;
use crate::data::Est;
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
    strips_and_bulk(s, along_g(g, 2.0, 0.0), along_g(g, 2.0, 0.0), false)
}

/// The piecewise theory of a strip from the independent bulk numbers and Δx* = 0.7, with
/// its half width x0 and λ; or why there is none.
fn theory(
    bulk: &BulkNums,
    x0: Option<f64>,
    speed: Option<Est>,
) -> std::result::Result<(PiecewiseStrip, f64, f64), String> {
    let (Some(b), Some(x0), Some((sp, _))) = (bulk.params(), x0, speed) else {
        return Err("no theory: bulk κ, the half width or the speed is missing".into());
    };
    let dx = DEFAULT_DX.min(0.5 * x0);
    dk_from_speed_piecewise(&b, dx, Some(x0), sp * bulk.k_a)
        .and_then(|dk| PiecewiseStrip::new(b, dk, dx, x0))
        .map(|th| (th, x0, b.lambda()))
        .map_err(|err| format!("no theory: {err}"))
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let points = e.group("strips")?.points.clone();
    let win0 = strip_size(e.rec.scale).win0;
    let plot =
        |title: &str, x: &str, y: &str| LinePlot::new(title).x_label(x).y_label(y).hline(0.0, None);
    let mut p_plot = plot(
        "Fig. 3a: non-motile strips, pressure P_x (solid) and piecewise theory (dashed), shifted in x",
        "x + shift [σ]",
        "P_x [ε/σ²]",
    );
    let mut v_plot = plot(
        "Fig. 3a: velocity v_x (dotted: measured, dashed: theory)",
        "x + shift [σ]",
        "v_x [σ·k_a]",
    );
    let mut f_plot = plot(
        "Fig. 3b: pressure at the front (distance from the front, negative P_H)",
        "distance from the front [σ]",
        "P_x [ε/σ²]",
    );
    let mut shift = 0.0;
    let mut rows = Vec::new();
    let mut chi = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let g = gp(p);
        let col = palette(k);
        let run = e.run("strips", &p.name)?;
        let bulk = bulk_nums(&e.run("bulk", &p.name)?)?;
        let prof = Xye::of(&run.profile("lab_P_x.csv")?);
        let vel = Xye::of(&run.profile("lab_v_out.csv")?);
        let x0 = mean_half_width(&run, win0)?;
        let speed = run.estimate(&["speed", "value"])?;
        let strip_p = run.estimate(&["bulk_pressure"])?;
        let label = format!("G* = {g}");
        p_plot = p_plot.series(prof.shift(shift).band(label.clone()).color(col));
        // Lab v_out is outward; v_x = sign(x)·v_out.
        let vx = Xye {
            y: vel
                .x
                .iter()
                .zip(&vel.y)
                .map(|(x, v)| v * x.signum())
                .collect(),
            ..vel.shift(shift)
        };
        v_plot = v_plot.series(vx.band(label.clone()).style(LineStyle::Dotted).color(col));
        let front = Xye::of(&run.profile("front_P_x.csv")?);
        let tension = bulk.p_h.0 < 0.0;
        if tension {
            f_plot = f_plot.series(front.band(label.clone()).color(col));
        }
        let theory_note = match theory(&bulk, x0, speed) {
            Ok((th, x0, lambda)) => {
                let dashed = |x: Vec<f64>, y: Vec<f64>| {
                    Series::new("", x, y).style(LineStyle::Dashed).color(col)
                };
                let n = 200;
                let tx: Vec<f64> = (0..=n)
                    .map(|i| -x0 + 2.0 * x0 * i as f64 / n as f64)
                    .collect();
                let tp: Vec<f64> = tx.iter().map(|&x| th.p_x(x)).collect();
                let tv: Vec<f64> = tx.iter().map(|&x| th.v(x) / bulk.k_a).collect();
                let txs: Vec<f64> = tx.iter().map(|x| x + shift).collect();
                p_plot = p_plot.series(dashed(txs.clone(), tp));
                v_plot = v_plot.series(dashed(txs, tv));
                if tension {
                    let d: Vec<f64> = (0..=n).map(|i| x0 * i as f64 / n as f64).collect();
                    let dp: Vec<f64> = d.iter().map(|&d| th.p_x(x0 - d)).collect();
                    f_plot = f_plot.series(dashed(d, dp));
                }
                // χ² per bin of the measured P_x about the theory, inside the strip.
                let z: Vec<f64> = (0..prof.x.len())
                    .filter(|&i| prof.x[i].abs() < x0 && prof.err[i] > 0.0)
                    .map(|i| ((prof.y[i] - th.p_x(prof.x[i])) / prof.err[i]).powi(2))
                    .collect();
                if !z.is_empty() {
                    chi.push((g, z.iter().sum::<f64>() / z.len() as f64, z.len()));
                }
                format!("Δk = {:.4} k_a, λ = {lambda:.2} σ", th.dk() / bulk.k_a)
            }
            Err(why) => why,
        };
        e.note(format!(
            "G* = {g}: P_H = {}, strip bulk P = {}, speed = {}, mean half width {} σ; {theory_note}",
            pm(Some(bulk.p_h), " ε/σ²"),
            pm(strip_p, ""),
            pm(speed, " σ·k_a"),
            x0.map_or("—".into(), |x| format!("{x:.2}")),
        ));
        let (sp, spe) = or_nan(strip_p);
        let (v, ve) = or_nan(speed);
        let hw = x0.unwrap_or(f64::NAN);
        rows.push(vec![g, bulk.p_h.0, bulk.p_h.1, sp, spe, v, ve, hw]);
        if is(g, 16.4) {
            e.claim_est(
                "bulk_tension",
                "strip bulk P at G* = 16.4 [ε/σ²]",
                strip_p,
                Target::Below(0.0),
            );
            e.claim_est(
                "bulk_is_P_H",
                "strip bulk P − bulk P_H at G* = 16.4 [ε/σ²]",
                strip_p.map(|s| diff(s, bulk.p_h)),
                Target::equals(0.0, 0.2, 0.5),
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
        e.rec.plots.push("fig3b_front.png".into());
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
    claim_chi2(
        e,
        "theory_profile",
        "χ² per bin of measured P_x about the piecewise theory",
        mean,
        n,
    );
    Ok(())
}
