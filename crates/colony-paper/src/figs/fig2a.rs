//! Fig. 2a: N(t) of several colonies, with the claims N ∝ t² and √N linear in t.

use super::pipeline::*;
use super::*;
use crate::error::{PaperError, Result};
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::contour;

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let p: &[(f64, f64, f64)] = match s {
        Scale::Test => &[(12.0, 2.0, 0.0), (16.4, 2.0, 0.0), (20.0, 2.0, 0.0)],
        Scale::Quick => &[
            (12.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
        ],
        // Fig. 6's G* = 24 is run at this scale anyway (a shared run).
        Scale::Paper => &[
            (12.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (24.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
        ],
        Scale::Full => &[
            (10.0, 1.0, 0.0),
            (12.0, 2.0, 0.0),
            (14.0, 2.0, 0.0),
            (16.4, 2.0, 0.0),
            (20.0, 2.0, 0.0),
            (15.0, 2.0, 42.1),
            (12.0, 1.0, 40.0),
            (16.0, 1.0, 40.0),
        ],
    };
    let mut g = vec![colony_group("colonies", s, pts(p))];
    if s == Scale::Paper {
        // λ for the late window.
        g.push(bulk_group("bulk", s, pts(p), false));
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
        series.push((format!("G* = {}, v0* = {}", gp(p), vp(p)), t, n));
        let ph = run.phases()?;
        let phase = ph
            .pointer("/phase/phase")
            .and_then(|v| v.as_str())
            .unwrap_or("");
        let uncertain = ph
            .pointer("/phase/uncertain")
            .and_then(|v| v.as_bool())
            .unwrap_or(true);
        let grows = matches!(phase, "II" | "III") && !uncertain;
        e.note(format!(
            "G* = {}, v0* = {}: phase {}{}",
            gp(p),
            vp(p),
            if phase.is_empty() { "undecided" } else { phase },
            if uncertain { " (uncertain)" } else { "" },
        ));
        let f = late_fits(e, "colonies", &p.name)?;
        if grows || (gp(p) - 16.4).abs() < 1e-9 {
            // A log-log slope from t = 0 is not 2 at finite times even for a constant edge
            // speed (N = A(t − t0)² has the slope 2t/(t − t0)): the claim takes α with
            // the origin free, and the straightness of √N(t).
            let a = f.alpha_free.map(|a| a.0);
            e.claim(
                "N_t2",
                format!(
                    "exponent α of N = A(t − t0)^α (t0 free) over the window, G* = {}, v0* = {}",
                    gp(p),
                    vp(p)
                ),
                a.map(|x| x.0),
                a.map(|x| x.1),
                Target::Equals {
                    value: 2.0,
                    tol: 0.15,
                    resolution: 0.3,
                },
            );
            let b = f.sqrt_n.as_ref().map(|q| (q.bend.value, q.bend.err()));
            e.claim(
                "sqrtN_linear",
                format!(
                    "relative change of d√N/dt across the window, G* = {}, v0* = {}",
                    gp(p),
                    vp(p)
                ),
                b.map(|x| x.0),
                b.map(|x| x.1),
                Target::Equals {
                    value: 0.0,
                    tol: 0.1,
                    resolution: 0.2,
                },
            );
        }
    }
    if series.is_empty() {
        return Err(PaperError::fig(&e.fig, "no run has a time series"));
    }
    contour::growth_loglog("Fig. 2a: cells N(t) with the t² guide", &series)
        .save_png(e.plot_path("fig2a_n_of_t.png"))?;
    Ok(())
}
