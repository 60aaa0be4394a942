//! Fig. 1e: the motile strip in physical units.

use super::pipeline::*;
use super::*;
use crate::data::{Est, est_at, text_at};
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle};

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
    let in_um_h = |v: Option<Est>| v.map(|(a, b)| (a * UM_PER_H, b * UM_PER_H));
    let sp = in_um_h(est_at(&ph, &["speed", "value"]));
    let rg = in_um_h(est_at(&ph, &["retrograde", "value"]));
    let motility = 238.5 * UM_PER_H;
    e.note(format!(
        "units: σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J: σ·k_a = {UM_PER_H:.4} µm/h, ε/σ² = {MN_PER_M:.3} mN/m; motility v0 = {motility:.1} µm/h (paper: 40 µm/h)"
    ));
    e.note(format!(
        "phase: {}",
        text_at(&ph, "/phase/reason", "undecided")
    ));
    e.claim_est(
        "speed_0.1",
        "expansion speed [µm/h]",
        sp,
        Target::equals(0.1, 0.05, 0.1),
    );
    e.claim_est(
        "retrograde_1",
        "largest retrograde flow [µm/h]",
        rg,
        Target::equals(1.0, 0.5, 0.5),
    );
    if !has_profiles(e, &run, "front_P_x.csv", "no profiles") {
        return Ok(());
    }
    let stress = Xye::of(&run.profile("front_P_x.csv")?).scale(UM, -MN_PER_M);
    let vel = Xye::of(&run.profile("front_v_out.csv")?).scale(UM, UM_PER_H);
    LinePlot::new("Fig. 1e: motile strip (ε* = 2, G* = 17.8, v0* = 238.5) in physical units")
        .x_label("distance from the front, positive inside [µm]")
        .y_label("normal stress −P_x [mN/m]")
        .series(stress.band("stress σ_xx = −P_x"))
        .hline(0.0, None)
        .save_png(e.plot_path("fig1e_stress.png"))?;
    LinePlot::new("Fig. 1e: outward velocity of the motile strip in physical units")
        .x_label("distance from the front, positive inside [µm]")
        .y_label("outward velocity [µm/h]")
        .series(vel.band("v·n").style(LineStyle::Dotted))
        .hline(0.0, None)
        .save_png(e.plot_path("fig1e_velocity.png"))?;
    e.table(
        "fig1e_stress_physical.csv",
        "distance_um,sigma_xx_mN_per_m,error",
        &stress.rows(),
    )?;
    Ok(())
}
