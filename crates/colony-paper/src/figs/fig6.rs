//! Fig. 6: 2D colonies against quasi-1d strips (dr0/dt against dx0/dt, N_b against N).

use super::pipeline::*;
use super::*;
use crate::data::Est;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::fit;
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle, Rgb, Series, palette};

fn fig6_points(s: Scale) -> Vec<(f64, f64, f64)> {
    // G* = 24 grows the fastest: its colony alone would cost about a core-hour.
    let mut p = vec![(16.4, 2.0, 0.0), (20.0, 2.0, 0.0)];
    if matches!(s, Scale::Paper | Scale::Full) {
        p.extend([(24.0, 2.0, 0.0), (15.0, 2.0, 42.1)]);
    }
    if s == Scale::Full {
        p.push((17.8, 2.0, 42.1));
    }
    p
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let p = fig6_points(s);
    let mut g = vec![
        colony_group("colonies", s, pts(&p)),
        strip_group("strips", s, pts(&p)),
    ];
    if s == Scale::Paper {
        g.push(bulk_group("bulk", s, pts(&p), false));
    }
    g
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let points = e.group("colonies")?.points.clone();
    // (dx0/dt of the strip, dr0/dt of the colony) of each point that has both.
    let mut both: Vec<(Est, Est)> = Vec::new();
    let mut diffs = Vec::new();
    let mut nb_series = Vec::new();
    let mut rows = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let c = e.run("colonies", &p.name)?;
        let s = e.run("strips", &p.name)?;
        let f = late_fits(e, "colonies", &p.name)?;
        let dr = f.speed;
        let dx = s.estimate(&["speed", "value"])?;
        if let (Some(a), Some(b)) = (dx, dr) {
            both.push((a, b));
            diffs.push(diff(b, a));
            rows.push(vec![gp(p), vp(p), a.0, a.1, b.0, b.1]);
        }
        let t = c.series()?;
        if let (Some(n), Some(nb)) = (t.col("cells"), t.col("boundary_cells")) {
            nb_series.push((gv(p), n, nb, k));
        }
        if vp(p) == 0.0 && is(gp(p), 16.4) {
            e.claim_est(
                "Nb_sqrtN",
                "exponent β of N_b ∝ N^β (outer edge, over the window), non-motile colony G* = 16.4",
                f.beta,
                Target::equals(0.5, 0.05, 0.15),
            );
        }
    }
    if !both.is_empty() {
        let sx: Vec<f64> = both.iter().map(|b| b.0.0).collect();
        let sy: Vec<f64> = both.iter().map(|b| b.1.0).collect();
        let sye: Vec<f64> = both.iter().map(|b| b.1.1).collect();
        let lo = sx.iter().chain(&sy).cloned().fold(f64::INFINITY, f64::min);
        let hi = sx
            .iter()
            .chain(&sy)
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.1 * (hi - lo).abs().max(0.1);
        let mut plot = LinePlot::new("Fig. 6a: 2D expansion speed dr0/dt against quasi-1d dx0/dt")
            .x_label("dx0/dt (strip) [σ·k_a]")
            .y_label("dr0/dt (colony) [σ·k_a]")
            .series(
                Series::new(
                    "dr0/dt = dx0/dt",
                    vec![lo - pad, hi + pad],
                    vec![lo - pad, hi + pad],
                )
                .style(LineStyle::Dashed)
                .color(Rgb(120, 120, 120)),
            );
        // Horizontal error bars as a second series on the same points would hide the
        // vertical ones; the strip errors are in fig6.csv.
        plot = plot.series(
            Series::new("runs (error: colony)", sx, sy)
                .style(LineStyle::Points)
                .error_bars(sye)
                .width(4),
        );
        plot.save_png(e.plot_path("fig6a_speeds.png"))?;
    }
    if !nb_series.is_empty() {
        let mut plot = LinePlot::new("Fig. 6b: boundary cells N_b against N, with N^½")
            .x_label("cells N")
            .y_label("boundary cells N_b")
            .log_x(true)
            .log_y(true);
        let mut nmax: f64 = 1.0;
        let mut nmin: f64 = f64::INFINITY;
        let mut anchor = None;
        for (label, n, nb, k) in &nb_series {
            plot = plot.series(
                Series::new(label.clone(), n.clone(), nb.clone())
                    .style(LineStyle::Points)
                    .color(palette(*k)),
            );
            for (a, b) in n.iter().zip(nb) {
                if *a > 0.0 && *b > 0.0 {
                    // Through the largest colony: the claim is about large N.
                    if *a >= nmax {
                        anchor = Some(b / a.sqrt());
                    }
                    nmax = nmax.max(*a);
                    nmin = nmin.min(*a);
                }
            }
        }
        if let Some(c) = anchor
            && nmax > nmin
        {
            let g: Vec<f64> = (0..=10)
                .map(|i| nmin * (nmax / nmin).powf(i as f64 / 10.0))
                .collect();
            let h: Vec<f64> = g.iter().map(|n| c * n.sqrt()).collect();
            plot = plot.series(
                Series::new("∝ N^½", g, h)
                    .style(LineStyle::Dashed)
                    .color(Rgb(90, 90, 90)),
            );
        }
        plot.save_png(e.plot_path("fig6b_boundary.png"))?;
    }
    e.table(
        "fig6.csv",
        "G,v0,dx0_dt,dx0_dt_err,dr0_dt,dr0_dt_err",
        &rows,
    )?;
    let m = fit::weighted_mean(&diffs);
    e.claim_est(
        "speeds_equal",
        "weighted mean of dr0/dt − dx0/dt [σ·k_a]",
        m,
        Target::equals(0.0, 0.2, 0.5),
    );
    Ok(())
}
