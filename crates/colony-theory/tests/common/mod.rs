//! Independent numerical solutions used to check the closed forms.
#![allow(dead_code)]

use colony_theory::BulkParams;
use colony_theory::ode::rk4_path;

/// A point of a numerical strip solution.
#[derive(Debug, Clone, Copy)]
pub struct Pt {
    pub x: f64,
    pub p: f64,
    pub v: f64,
}

/// Source terms on one segment [start, end]: (motility force density f_m(x), extra growth g(x)).
pub type Source<'a> = &'a dyn Fn(f64) -> (f64, f64);

/// Solves the strip equations on [0, x0]
///   P' = −2ργ v + f_m(x),   v' = (κ/2)(P_H − P) + g(x),
/// with v(0) = 0 (symmetry) and P(x0) = 0 (free edge), by RK4 shooting. The problem is linear:
/// run A starts at (P_H, 0) with all sources, run B is the homogeneous solution from (1, 0);
/// P = A + δ·B with δ fixing P(x0) = 0. Segments end at the given x (last one at x0) so that
/// steps never straddle a jump of the sources.
pub fn shoot_strip(bulk: &BulkParams, segments: &[(f64, Source)], h_max: f64) -> Vec<Pt> {
    let (two_rg, half_k, p_h) = (bulk.friction_density(), 0.5 * bulk.kappa(), bulk.p_h());
    let run = |with_sources: bool, y0: [f64; 2]| {
        let mut pts: Vec<(f64, [f64; 2])> = vec![(0.0, y0)];
        let mut start = 0.0;
        for (end, src) in segments {
            let y = pts.last().unwrap().1;
            let steps = ((end - start) / h_max).ceil().max(1.0) as usize;
            let path = rk4_path(
                |x, y: &[f64; 2]| {
                    if with_sources {
                        let (f, g) = src(x);
                        [-two_rg * y[1] + f, half_k * (p_h - y[0]) + g]
                    } else {
                        [-two_rg * y[1], -half_k * y[0]]
                    }
                },
                start,
                y,
                *end,
                steps,
            );
            pts.extend_from_slice(&path[1..]);
            start = *end;
        }
        pts
    };
    let a = run(true, [p_h, 0.0]);
    let b = run(false, [1.0, 0.0]);
    let delta = -a.last().unwrap().1[0] / b.last().unwrap().1[0];
    a.iter()
        .zip(&b)
        .map(|((x, ya), (_, yb))| Pt {
            x: *x,
            p: ya[0] + delta * yb[0],
            v: ya[1] + delta * yb[1],
        })
        .collect()
}

/// No sources.
pub fn none(_: f64) -> (f64, f64) {
    (0.0, 0.0)
}

/// max |a − b| / scale.
pub fn max_rel(pairs: impl Iterator<Item = (f64, f64)>, scale: f64) -> f64 {
    pairs
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max)
}

/// Simulation-like bulk numbers (λ ≈ 2.2σ).
pub fn bulk(p_h: f64) -> BulkParams {
    BulkParams::new(p_h, 1.1, 0.2, 1.0).unwrap()
}
