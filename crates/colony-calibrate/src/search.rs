//! The search: the first-round grid, the loss of a measured point, surrogate-guided
//! proposals for the next round, and the parameter region compatible with the targets.

use crate::observe::Measured;
use crate::spec::{Goal, SearchParam, Target};
use crate::surrogate::Surface;
use colony_stats::ValueAndError;
use serde::{Deserialize, Serialize};

/// z of a measured value at or below zero under a factor goal (where its log scale ends),
/// growing with the distance below zero.
pub const Z_NONPOSITIVE: f64 = 3.0;
/// z of a phase goal that is not met.
pub const Z_PHASE: f64 = 2.0;

/// One parameter point of the search.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Candidate {
    pub id: usize,
    /// 0 for the grid, 1.. for refinement rounds.
    pub round: usize,
    /// Unit coordinates, one per searched parameter.
    pub u: Vec<f64>,
    /// Parameter values (what the runs use).
    pub values: Vec<f64>,
    /// Seeds run at this point.
    pub seeds: usize,
}

/// A target's result at one candidate, over its seeds.
#[derive(Clone, Debug, Serialize, Deserialize, Default)]
pub struct TargetResult {
    /// Mean over the seeds and its error.
    #[serde(flatten)]
    pub measured: ValueAndError,
    /// Phases of the seeds (phase goals).
    pub phases: Vec<String>,
    pub runs: usize,
    /// Why runs gave no value.
    pub missing: Vec<String>,
    /// NaN when the point is invalid.
    pub z: f64,
    /// Why this target could not be measured at this point (a run gave no value): the
    /// point is then invalid, has no loss and is never chosen.
    #[serde(default)]
    pub invalid: Option<String>,
}

impl TargetResult {
    pub fn valid(&self) -> bool {
        self.invalid.is_none()
    }
}

/// The grid of round 0: every combination of `grid` evenly spaced unit coordinates.
pub fn grid(params: &[SearchParam]) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new()];
    for p in params {
        let vals: Vec<f64> = if p.grid == 1 {
            vec![0.5]
        } else {
            (0..p.grid)
                .map(|i| i as f64 / (p.grid - 1) as f64)
                .collect()
        };
        out = out
            .into_iter()
            .flat_map(|u| {
                vals.iter().map(move |v| {
                    let mut w = u.clone();
                    w.push(*v);
                    w
                })
            })
            .collect();
    }
    out
}

/// Rounds to 4 significant digits, so that configs and names read well.
pub fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = v.abs().log10().floor() as i32 - 3;
    let f = 10f64.powi(-e);
    let r = (v * f).round() / f;
    // Through text, so that the value prints as written (0.03, not 0.030000000000000002).
    format!("{r:.*}", (-e).max(0) as usize).parse().unwrap_or(r)
}

/// How many tolerances a value lies from the goal (0 inside a range).
pub fn z_value(goal: &Goal, m: f64, e: f64) -> f64 {
    if !m.is_finite() {
        return f64::NAN;
    }
    match goal {
        Goal::Value { value, tolerance } => (m - value) / (tolerance * tolerance + e * e).sqrt(),
        Goal::Factor { value, factor } => {
            if m <= 0.0 {
                // Below zero the log scale ends: keep the loss growing with the distance.
                Z_NONPOSITIVE + (value - m) / value
            } else {
                let lf = factor.ln();
                (m / value).ln() / (lf * lf + (e / m).powi(2)).sqrt()
            }
        }
        Goal::Range { lo, hi, tolerance } => {
            let s = (tolerance * tolerance + e * e).sqrt();
            if m < *lo {
                (m - lo) / s
            } else if m > *hi {
                (m - hi) / s
            } else {
                0.0
            }
        }
        Goal::Phase { .. } => f64::NAN,
    }
}

/// Combines the seeds' measurements of one target at one candidate. A seed without a
/// value makes the target, and so the point, invalid: a missing value is never scored.
pub fn combine(target: &Target, runs: &[Result<Measured, String>]) -> TargetResult {
    let mut r = TargetResult {
        runs: runs.len(),
        z: f64::NAN,
        ..Default::default()
    };
    // A NaN value is no measurement either.
    let runs: Vec<Result<&Measured, String>> = runs
        .iter()
        .map(|x| match x {
            Ok(m) if m.phase.is_some() || m.value.is_finite() => Ok(m),
            Ok(m) => Err(format!("the measured value is {}", m.value)),
            Err(e) => Err(e.clone()),
        })
        .collect();
    let ok: Vec<&Measured> = runs
        .iter()
        .filter_map(|x| x.as_ref().ok().copied())
        .collect();
    r.missing = runs
        .iter()
        .filter_map(|x| x.as_ref().err().cloned())
        .collect();
    if runs.is_empty() {
        r.invalid = Some("no run".into());
        return r;
    }
    if let Some(first) = r.missing.first() {
        r.invalid = Some(format!(
            "{} of {} run(s) gave no value: {first}",
            r.missing.len(),
            runs.len()
        ));
        return r;
    }
    if let Goal::Phase { phases } = &target.goal {
        r.phases = ok.iter().filter_map(|m| m.phase.clone()).collect();
        let hits = r.phases.iter().filter(|p| phases.contains(p)).count();
        r.z = Z_PHASE * (1.0 - hits as f64 / runs.len() as f64);
        return r;
    }
    let n = ok.len() as f64;
    let mean = ok.iter().map(|m| m.value).sum::<f64>() / n;
    // The larger of the propagated error and the scatter between seeds.
    let prop = (ok.iter().map(|m| m.error * m.error).sum::<f64>()).sqrt() / n;
    let scatter = if ok.len() > 1 {
        (ok.iter().map(|m| (m.value - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
    } else {
        0.0
    };
    let err = prop.max(scatter);
    r.measured = ValueAndError::new(Some(mean), Some(err));
    r.z = z_value(&target.goal, mean, err);
    if !r.z.is_finite() {
        r.invalid = Some(format!("z = {} from value {mean} ± {err}", r.z));
    }
    r
}

/// Σ weight·z² over the targets; None for an invalid point (a target without a value).
pub fn loss(targets: &[Target], results: &[TargetResult]) -> Option<f64> {
    if results.iter().any(|r| !r.valid()) {
        return None;
    }
    Some(
        targets
            .iter()
            .zip(results)
            .map(|(t, r)| t.weight * r.z * r.z)
            .sum(),
    )
}

/// The first invalid target of a point, as `target NAME: why`.
pub fn invalid_reason(targets: &[Target], results: &[TargetResult]) -> Option<String> {
    targets.iter().zip(results).find_map(|(t, r)| {
        r.invalid
            .as_ref()
            .map(|w| format!("target {}: {w}", t.name))
    })
}

/// A point meets a target when |z| <= 1 (a phase goal: every seed in the phase).
pub fn meets(r: &TargetResult) -> bool {
    r.valid() && r.z.abs() <= 1.0
}

/// Deterministic low-discrepancy points in the unit cube (Halton, bases 2, 3, 5, ...).
pub fn halton(n: usize, dim: usize) -> Vec<Vec<f64>> {
    const PRIMES: [u64; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    (1..=n as u64)
        .map(|i| {
            (0..dim)
                .map(|d| {
                    let b = PRIMES[d % PRIMES.len()];
                    let (mut f, mut r, mut k) = (1.0, 0.0, i);
                    while k > 0 {
                        f /= b as f64;
                        r += f * (k % b) as f64;
                        k /= b;
                    }
                    r
                })
                .collect()
        })
        .collect()
}

/// Surfaces of every numeric target, fitted to the candidates that have a value.
pub struct Model {
    surfaces: Vec<Option<Surface>>,
    /// Phase targets: each candidate's unit coordinates and z, for a nearest-neighbour guess.
    phase_points: Vec<Vec<(Vec<f64>, f64)>>,
}

impl Model {
    /// Fits every target; with a `centre`, points are weighted by a Gaussian of `width` (unit
    /// coordinates) about it, so that the quadratic describes the neighbourhood of the
    /// best point rather than the whole range (a trust region).
    pub fn fit(
        targets: &[Target],
        cands: &[Candidate],
        results: &[Vec<TargetResult>],
        centre: Option<&[f64]>,
        width: f64,
    ) -> Model {
        let mut surfaces = Vec::new();
        let mut phase_points = Vec::new();
        for (ti, t) in targets.iter().enumerate() {
            let mut u = Vec::new();
            let mut y = Vec::new();
            let mut e = Vec::new();
            let mut pp = Vec::new();
            for (c, r) in cands.iter().zip(results) {
                let r = &r[ti];
                // A target without a value at a point has nothing to fit there.
                if !r.valid() {
                    continue;
                }
                if matches!(t.goal, Goal::Phase { .. }) {
                    pp.push((c.u.clone(), r.z));
                } else if let (Some(v), Some(err)) = (r.measured.value, r.measured.error) {
                    // A point's error grows away from the centre: exp(+d²/(4w²)) on the
                    // error is the Gaussian weight exp(−d²/(2w²)) on 1/error².
                    let grow = centre
                        .map(|m| (dist(m, &c.u).powi(2) / (4.0 * width * width)).exp())
                        .unwrap_or(1.0);
                    u.push(c.u.clone());
                    y.push(v);
                    e.push(err.max(1e-12) * grow);
                }
            }
            let floor = 0.1 * goal_scale(&t.goal, &y);
            surfaces.push(if matches!(t.goal, Goal::Phase { .. }) {
                None
            } else {
                Surface::fit(&u, &y, &e, floor)
            });
            phase_points.push(pp);
        }
        Model {
            surfaces,
            phase_points,
        }
    }

    /// Predicted loss at `u`; `optimistic` widens each tolerance by the prediction's
    /// uncertainty (explores where the surface is unsure).
    pub fn loss(&self, targets: &[Target], u: &[f64], optimistic: bool) -> f64 {
        let mut l = 0.0;
        for (ti, t) in targets.iter().enumerate() {
            let z = match (&t.goal, &self.surfaces[ti]) {
                (Goal::Phase { .. }, _) => nearest(&self.phase_points[ti], u).unwrap_or(0.0),
                (_, Some(s)) => {
                    let (m, sd) = s.predict(u);
                    // Mild optimism: part of the uncertainty widens the tolerance.
                    z_value(&t.goal, m, if optimistic { 0.3 * sd } else { 0.0 })
                }
                (_, None) => 0.0,
            };
            l += t.weight * z * z;
        }
        l
    }

    /// Predicted value and uncertainty of target `ti` at `u`.
    pub fn predict(&self, ti: usize, u: &[f64]) -> Option<(f64, f64)> {
        self.surfaces[ti].as_ref().map(|s| s.predict(u))
    }
}

fn nearest(points: &[(Vec<f64>, f64)], u: &[f64]) -> Option<f64> {
    points
        .iter()
        .min_by(|a, b| dist(&a.0, u).total_cmp(&dist(&b.0, u)))
        .map(|p| p.1)
}

pub fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A typical size of the goal, for the error floor of the fit.
fn goal_scale(g: &Goal, y: &[f64]) -> f64 {
    match g {
        Goal::Value { tolerance, .. } => *tolerance,
        Goal::Range { tolerance, .. } => *tolerance,
        Goal::Factor { value, factor } => value * (factor - 1.0),
        Goal::Phase { .. } => y.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-12),
    }
}

/// Unit-cube points the search looks at: a Halton set over the whole cube and a denser one
/// within `width` of `centre`.
pub fn probe_points(dim: usize, centre: Option<&[f64]>, width: f64) -> Vec<Vec<f64>> {
    // Once the trust region is smaller than the cube, only it is searched.
    let mut pts = if centre.is_none() || width >= 0.5 {
        halton(2048, dim)
    } else {
        Vec::new()
    };
    if let Some(c) = centre {
        for h in halton(2048, dim) {
            pts.push(
                h.iter()
                    .zip(c)
                    .map(|(x, c)| (c + 2.0 * width * (x - 0.5)).clamp(0.0, 1.0))
                    .collect(),
            );
        }
    }
    pts
}

/// Trust-region width (unit coordinates) of refinement round `round` (1, 2, ...).
pub fn trust_width(round: usize) -> f64 {
    (0.5 * 0.6f64.powi(round.saturating_sub(1) as i32)).max(0.12)
}

/// Up to `k` new points: the lowest optimistic predicted loss, each at least `min_dist`
/// from every evaluated and every chosen point.
pub fn propose(
    model: &Model,
    targets: &[Target],
    cands: &[Candidate],
    best: Option<&[f64]>,
    width: f64,
    k: usize,
    min_dist: f64,
) -> Vec<Vec<f64>> {
    let dim = cands.first().map(|c| c.u.len()).unwrap_or(1);
    let mut scored: Vec<(f64, Vec<f64>)> = probe_points(dim, best, width)
        .into_iter()
        .map(|u| (model.loss(targets, &u, true), u))
        .collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut chosen: Vec<Vec<f64>> = Vec::new();
    for (_, u) in scored {
        if chosen.len() >= k {
            break;
        }
        let far = cands.iter().all(|c| dist(&c.u, &u) >= min_dist)
            && chosen.iter().all(|c| dist(c, &u) >= min_dist);
        if far {
            chosen.push(u);
        }
    }
    chosen
}

/// The parameter box of the points whose predicted loss is within 1 of the best prediction
/// (a Δχ² = 1 region when the tolerances are errors), in unit coordinates per parameter.
pub fn compatible_region(
    model: &Model,
    targets: &[Target],
    dim: usize,
    best: &[f64],
    width: f64,
) -> Vec<(f64, f64)> {
    let pts = probe_points(dim, Some(best), width);
    let losses: Vec<f64> = pts.iter().map(|u| model.loss(targets, u, false)).collect();
    let lmin = losses.iter().copied().fold(f64::INFINITY, f64::min);
    let mut bx = (best.to_vec(), best.to_vec());
    for (u, l) in pts.iter().zip(&losses) {
        if *l <= lmin + 1.0 {
            for (d, x) in u.iter().enumerate() {
                bx.0[d] = bx.0[d].min(*x);
                bx.1[d] = bx.1[d].max(*x);
            }
        }
    }
    (0..dim).map(|d| (bx.0[d], bx.1[d])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_and_tidy() {
        let p = SearchParam {
            path: "model.gamma_b".into(),
            min: 0.01,
            max: 1.0,
            log: true,
            grid: 3,
            levels: Vec::new(),
        };
        let g = grid(&[p.clone(), p.clone()]);
        assert_eq!(g.len(), 9);
        assert_eq!(g[4], vec![0.5, 0.5]);
        assert!((p.value(0.5) - 0.1).abs() < 1e-12);
        assert_eq!(tidy(0.030000000000000002), 0.03);
        assert_eq!(tidy(1234.567), 1235.0);
        assert_eq!(tidy(0.000123456), 0.0001235);
    }

    #[test]
    fn z_of_each_goal() {
        let v = Goal::Value {
            value: 1.0,
            tolerance: 0.5,
        };
        assert_eq!(z_value(&v, 2.0, 0.0), 2.0);
        let f = Goal::Factor {
            value: 6.0,
            factor: 1.5,
        };
        assert!((z_value(&f, 9.0, 0.0) - 1.0).abs() < 1e-12);
        assert!((z_value(&f, 4.0, 0.0) + 1.0).abs() < 1e-12);
        assert!(z_value(&f, -1.0, 0.0) > Z_NONPOSITIVE);
        let r = Goal::Range {
            lo: 0.0,
            hi: 10.0,
            tolerance: 0.5,
        };
        assert_eq!(z_value(&r, 5.0, 0.0), 0.0);
        assert_eq!(z_value(&r, -1.0, 0.0), -2.0);
    }
    #[test]
    fn a_point_without_a_value_is_invalid_not_scored() {
        let t = Target {
            name: "t".into(),
            base: toml::Table::new(),
            observable: crate::spec::Observable::Diffusion,
            goal: Goal::Value {
                value: 1.0,
                tolerance: 0.5,
            },
            weight: 1.0,
        };
        let m = |v: f64| {
            Ok(Measured {
                value: v,
                error: 0.0,
                phase: None,
            })
        };
        let good = combine(&t, &[m(1.5), m(1.5)]);
        assert!(good.valid());
        assert_eq!(good.z, 1.0);
        assert_eq!(
            loss(std::slice::from_ref(&t), std::slice::from_ref(&good)),
            Some(1.0)
        );
        for runs in [
            vec![m(1.0), Err("c000-s1: run failed: blew up".to_string())],
            vec![m(f64::NAN)],
            vec![],
        ] {
            let r = combine(&t, &runs);
            assert!(!r.valid(), "{runs:?}");
            assert!(r.z.is_nan() && r.measured.value.is_none());
            assert!(!meets(&r));
            assert_eq!(
                loss(std::slice::from_ref(&t), std::slice::from_ref(&r)),
                None
            );
        }
        let r = combine(&t, &[m(1.0), Err("c000-s1: run failed: blew up".into())]);
        assert_eq!(
            invalid_reason(std::slice::from_ref(&t), std::slice::from_ref(&r)).unwrap(),
            "target t: 1 of 2 run(s) gave no value: c000-s1: run failed: blew up"
        );
    }
}
