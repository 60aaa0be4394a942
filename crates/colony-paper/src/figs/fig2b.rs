//! Fig. 2b: the phase diagram over G* and v0* at ε* = 1, from quasi-1d strips and bulk P_H.

use super::pipeline::*;
use super::*;
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;
use colony_plot::{Curve, Rgb, contour};

/// The strips whose phase a figure decides (Fig. 2b): long enough for the phase rule of
/// `colony analyze` (4 t·k_a, fit window at least 1 t·k_a) at quick scale, which the
/// 3 t·k_a of the profile strips is not.
fn phase_strip_size(s: Scale) -> StripSize {
    match s {
        Scale::Quick => StripSize::new(15.0, 40.0, 4.5, 1.5, 20000, 200),
        _ => strip_size(s),
    }
}

fn fig2b_grid(s: Scale) -> (Vec<f64>, Vec<f64>) {
    match s {
        Scale::Test => (vec![10.0, 18.0], vec![0.0, 50.0]),
        Scale::Quick | Scale::Paper => (vec![8.0, 12.0, 16.0, 20.0], vec![0.0, 40.0, 80.0]),
        Scale::Full => (
            vec![6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
            vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0],
        ),
    }
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let (g, v) = fig2b_grid(s);
    let p: Vec<_> = g
        .iter()
        .flat_map(|&g| v.iter().map(move |&v| (g, 1.0, v)))
        .collect();
    vec![
        strip_group_sized("strips", phase_strip_size(s), pts(&p)),
        bulk_group("bulk", s, pts(&p), true),
    ]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let (gs, vs) = fig2b_grid(e.rec.scale);
    let points = e.group("strips")?.points.clone();
    let mut ph_grid = vec![vec![f64::NAN; gs.len()]; vs.len()];
    let mut v_grid = vec![vec![f64::NAN; gs.len()]; vs.len()];
    let labels = [
        "I finite",
        "II growing under tension",
        "III growing under pressure",
        "IV scattered",
        "uncertain or undecided",
    ];
    let mut cats: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); labels.len()];
    let (mut pos, mut pos_iii, mut ii_tension, mut decided) = (0usize, 0usize, 0usize, 0usize);
    let mut pos_iv = 0usize;
    let mut rows = Vec::new();
    for p in &points {
        let (g, v0) = (gp(p), vp(p));
        let (Some(i), Some(j)) = (
            gs.iter().position(|&x| is(x, g)),
            vs.iter().position(|&x| is(x, v0)),
        ) else {
            continue;
        };
        let run = e.run("strips", &p.name)?;
        let ph = run.phases()?;
        let b = bulk_nums(&e.run("bulk", &p.name)?)?;
        ph_grid[j][i] = b.p_h.0;
        v_grid[j][i] = crate::data::est_at(&ph, &["speed", "value"]).map_or(f64::NAN, |s| s.0);
        let k = crate::data::phase_index(&ph).unwrap_or(4);
        cats[k].0.push(g);
        cats[k].1.push(v0);
        if k < 4 {
            decided += 1;
            // Phase IV (scattered) is its own phase at any P_H: the claim is about
            // tissues that stay together.
            if b.p_h.0 > 2.0 * b.p_h.1 {
                if k == 3 {
                    pos_iv += 1;
                } else {
                    pos += 1;
                    pos_iii += usize::from(k == 2);
                }
            }
            if k == 1 && b.p_h.0 < -2.0 * b.p_h.1 {
                ii_tension += 1;
            }
        }
        rows.push(vec![g, v0, b.p_h.0, b.p_h.1, v_grid[j][i], k as f64]);
    }
    // Room above the grid for the legend, so it covers no point.
    let (g0, g1) = (gs[0], gs[gs.len() - 1]);
    let (v0lo, v0hi) = (vs[0], vs[vs.len() - 1]);
    let (pg, pv) = (0.08 * (g1 - g0).max(1.0), 0.08 * (v0hi - v0lo).max(1.0));
    let mut plot = phase_plot(
        "Fig. 2b: phases of growth at ε* = 1 (quasi-1d strips)",
        ("G*", "v0*"),
        ((g0 - pg, g1 + pg), (v0lo - pv, v0hi + 8.0 * pv)),
        cats,
        &labels,
    );
    plot = plot
        .curve(Curve {
            label: "P_H = 0 (bulk runs)".into(),
            color: Rgb(31, 119, 180),
            dashed: false,
            lines: contour::marching_squares(&gs, &vs, &ph_grid, 0.0),
        })
        .curve(Curve {
            label: "P_H = P_H^C (theory: v(x0) = 0)".into(),
            color: Rgb(255, 127, 14),
            dashed: true,
            lines: contour::marching_squares(&gs, &vs, &v_grid, 0.0),
        });
    plot.save_png(e.plot_path("fig2b_phases.png"))?;
    e.table(
        "fig2b.csv",
        "G,v0,P_H,P_H_err,speed,phase_index(0=I..3=IV,4=uncertain)",
        &rows,
    )?;
    let z = phase_strip_size(e.rec.scale);
    e.note(format!(
        "Phases from strips of {} t·k_a, fitted over t·k_a = {}–{}. A phase counts (not uncertain) \
         only from a run of at least 4 t·k_a whose fit window spans at least 1 t·k_a: a finite strip \
         settles to its steady width, and the tension of its bulk builds up, over a few cell \
         lifetimes 1/k_a, so a shorter run can show a finite strip still growing. A strip stopped \
         at run.max_cells (3× its initial cells) counts as growing (or scattered) when its fit \
         window spans at least 0.25 t·k_a: from a band of 40σ it has grown past 120σ, many screening \
         lengths λ (4.7σ at ε* = 2, G* = 16.4), beyond any finite steady width 2λ·atanh(P_H^C/P_H) off the critical line.",
        z.dur, z.win0, z.dur
    ));
    e.note("The critical line is where the theory's P_H^C equals P_H. With Δk·Δx taken from each strip's measured speed (as the paper does) v(x0) = (P_H − P_H^C)·s holds by construction, so that line is the contour of the measured front speed v(x0) = 0 drawn here; the bulk runs of this figure measure P_H only, not κ, so P_H^C is not computed point by point.");
    e.claim(
        "positive_grows",
        format!(
            "fraction of the decided cohesive (not IV) points with P_H > 0 (2σ) that grow under pressure (III); {pos_iv} decided point(s) with P_H > 0 scattered (IV)"
        ),
        (pos > 0).then(|| pos_iii as f64 / pos as f64),
        None,
        Target::Fraction { n: pos },
    );
    e.claim(
        "phase_II_exists",
        "decided points growing under tension (II with P_H < 0 at 2σ)",
        (decided > 0).then_some(ii_tension as f64),
        Some(0.0),
        Target::Above(0.5),
    );
    Ok(())
}
