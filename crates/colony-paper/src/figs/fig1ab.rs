//! Fig. 1a/b: the non-motile colony under tension (snapshots, radial stress, growth).

use super::pipeline::*;
use super::*;
use crate::data::{est_at, text_at};
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let p = [(16.4, 2.0, 0.0)];
    vec![
        colony_group("colony", s, pts(&p)),
        bulk_group("bulk", s, pts(&p), false),
    ]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let p = e.group("colony")?.points[0].name.clone();
    let run = e.run("colony", &p)?;
    colony_figures(e, &run, "fig1ab", "Fig. 1a/b, ε* = 2, G* = 16.4, v0* = 0")?;
    let ph = run.phases()?;
    e.claim_est(
        "centre_tension",
        "pressure of the centre [ε/σ²]",
        est_at(&ph, &["bulk_pressure"]),
        Target::Below(0.0),
    );
    let sp = late_fits(e, "colony", &p)?.speed;
    e.claim_est(
        "keeps_growing",
        "dr0/dt over the window [σ·k_a]",
        sp,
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
        text_at(&ph, "/phase/phase", "undecided"),
        text_at(&ph, "/phase/reason", ""),
        b.p_h.0,
        b.p_h.1,
        lam.map_or("—".into(), |l| format!("{l:.2} σ"))
    ));
    Ok(())
}
