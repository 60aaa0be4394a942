//! Fig. 1e: the motile strip in physical units.

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle, Series};

/// σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J (the paper's Fig. 1e).
const UM: f64 = 20.0;
const UM_PER_H: f64 = 20.0 / 120.0;
const MN_PER_M: f64 = 2e-12 / (20e-6 * 20e-6) * 1e3;

pub(super) fn groups(s: Scale) -> Vec<Group> {
    vec![strip_group("strip", s, pts(&[(17.8, 2.0, 238.5)]))]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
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
