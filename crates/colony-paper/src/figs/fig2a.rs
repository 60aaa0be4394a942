//! Fig. 2a: N(t) of several colonies, with the claims N ∝ t² and √N linear in t.

use super::pipeline::*;
use super::*;
use crate::data::phase_of;
use crate::error::{PaperError, Result};
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::contour;

pub(super) fn groups(s: Scale) -> Vec<Group> {
    const NON_MOTILE: [(f64, f64, f64); 3] = [(12.0, 2.0, 0.0), (16.4, 2.0, 0.0), (20.0, 2.0, 0.0)];
    const MOTILE: (f64, f64, f64) = (15.0, 2.0, 42.1);
    let p: Vec<(f64, f64, f64)> = match s {
        Scale::Test => NON_MOTILE.to_vec(),
        Scale::Quick => [&NON_MOTILE[..], &[MOTILE]].concat(),
        // Fig. 6's G* = 24 is run at this scale anyway (a shared run).
        Scale::Paper => [&NON_MOTILE[..], &[(24.0, 2.0, 0.0), MOTILE]].concat(),
        Scale::Full => vec![
            (10.0, 1.0, 0.0),
            (12.0, 2.0, 0.0),
            (14.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            MOTILE,
            (12.0, 1.0, 40.0),
            (16.0, 1.0, 40.0),
        ],
    };
    let mut g = vec![colony_group("colonies", s, pts(&p))];
    if s == Scale::Paper {
        // λ for the late window.
        g.push(bulk_group("bulk", s, pts(&p), false));
    }
    g
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let points = e.group("colonies")?.points.clone();
    let mut series = Vec::new();
    for p in &points {
        let run = e.run("colonies", &p.name)?;
        let s = run.series()?;
        let (Some(t), Some(n)) = (s.col("t"), s.col("cells")) else {
            continue;
        };
        series.push((gv(p), t, n));
        let ph = run.phases()?;
        let (phase, uncertain) = phase_of(&ph);
        let grows = matches!(phase, "II" | "III") && !uncertain;
        e.note(format!(
            "{}: phase {}{}",
            gv(p),
            if phase.is_empty() { "undecided" } else { phase },
            if uncertain { " (uncertain)" } else { "" },
        ));
        let f = late_fits(e, "colonies", &p.name)?;
        if grows || is(gp(p), 16.4) {
            // A log-log slope from t = 0 is not 2 at finite times even for a constant edge
            // speed (N = A(t − t0)² has the slope 2t/(t − t0)): the claim takes α with
            // the origin free, and the straightness of √N(t).
            e.claim_est(
                "N_t2",
                format!(
                    "exponent α of N = A(t − t0)^α (t0 free) over the window, {}",
                    gv(p)
                ),
                f.alpha_free.map(|a| a.0),
                Target::equals(2.0, 0.15, 0.3),
            );
            e.claim_est(
                "sqrtN_linear",
                format!("relative change of d√N/dt across the window, {}", gv(p)),
                f.sqrt_n.as_ref().map(|q| (q.bend.value, q.bend.err())),
                Target::equals(0.0, 0.1, 0.2),
            );
        }
    }
    if series.is_empty() {
        return Err(PaperError::fig(&e.rec.id, "no run has a time series"));
    }
    contour::growth_loglog("Fig. 2a: cells N(t) with the t² guide", &series)
        .save_png(e.plot_path("fig2a_n_of_t.png"))?;
    Ok(())
}
