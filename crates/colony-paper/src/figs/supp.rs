//! Supplementary: strip speed against G*, bulk P_H against v0*.

use super::fig5::fig5_v0;
use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};

fn supp_g(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![12.0, 16.4, 20.0],
        Scale::Quick | Scale::Paper => vec![12.0, 14.0, 16.4, 18.0, 20.0, 22.0],
        Scale::Full => vec![10.0, 12.0, 14.0, 16.4, 18.0, 20.0, 22.0, 24.0],
    }
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    vec![
        strip_group("strips", s, along_g(&supp_g(s), 2.0, 0.0)),
        bulk_group("bulk", s, along_v0(16.4, 2.0, &fig5_v0(s)), true),
    ]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let gpts = e.group("strips")?.points.clone();
    let d = speeds(e, "strips", &gpts, gp)?;
    let claim = Some(("speed_linear_G", "strip speed against G*"));
    let f = Fitted::new(e, claim, "strips", d, 1, "linear fit");
    let out = SweepOut {
        title: "Supplementary: strip expansion speed against G* (ε* = 2, v0* = 0)",
        x_label: "G*",
        y_label: "dx0/dt [σ·k_a]",
        png: "supp_speed_G.png",
        csv: ("supp_speed_G.csv", "G,speed,speed_err"),
    };
    plot_and_table(e, out, f)?;

    let vpts = e.group("bulk")?.points.clone();
    let mut d = Xye::default();
    for p in &vpts {
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        if b.p_h.0.is_finite() && b.p_h.1.is_finite() {
            d.push(vp(p), b.p_h);
        }
    }
    let claim = Some(("P_H_quadratic_v0", "bulk P_H against v0*"));
    let f = Fitted::new(e, claim, "bulk runs", d, 2, "quadratic fit");
    let out = SweepOut {
        title: "Supplementary: homeostatic pressure P_H against v0* (ε* = 2, G* = 16.4)",
        x_label: "v0*",
        y_label: "P_H [ε/σ²]",
        png: "supp_P_H_v0.png",
        csv: ("supp_P_H_v0.csv", "v0,P_H,P_H_err"),
    };
    plot_and_table(e, out, f)
}
