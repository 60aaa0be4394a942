//! Screening: a Latin hypercube design over the searched parameters and, per target, the
//! Spearman and partial rank correlation (PRCC) of each knob with the measured value.
//!
//! Pure functions; the driver runs the design and `screen_report` writes the tables.

use crate::spec::SearchParam;
use serde::Serialize;

/// |t| above this flags a knob as significant (about p < 0.05 for moderate n).
pub const T_SIGNIFICANT: f64 = 2.0;

/// SplitMix64: a small, well-mixed deterministic generator; the design only needs
/// reproducibility from its seed, not cryptographic quality.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }
}

/// A Latin hypercube of `n` points in the unit cube of `dim` dimensions: along each
/// dimension every one of the n strata [i/n, (i+1)/n) holds exactly one point, placed at
/// random inside it. Rows are points.
pub fn latin_hypercube(n: usize, dim: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64::new(seed);
    let mut pts = vec![vec![0.0; dim]; n];
    for d in 0..dim {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.below(i + 1));
        }
        for (row, &s) in pts.iter_mut().zip(&perm) {
            // Kept off the stratum's edges so that rounding never moves a point across one.
            let r = 0.001 + 0.998 * rng.unit();
            row[d] = (s as f64 + r) / n as f64;
        }
    }
    pts
}

/// The stratum (0..n) of unit coordinate `u` in an n-point hypercube.
pub fn stratum(u: f64, n: usize) -> usize {
    ((u * n as f64) as usize).min(n.saturating_sub(1))
}

/// The screening design in unit coordinates of the parameters. A categorical parameter of
/// k values gets level ⌊s·k/n⌋ of its stratum s, so each value is used ⌊n/k⌋ or ⌈n/k⌉ times;
/// its unit coordinate is level/(k−1).
pub fn design(params: &[SearchParam], n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut pts = latin_hypercube(n, params.len(), seed);
    for row in &mut pts {
        for (u, p) in row.iter_mut().zip(params) {
            let k = p.levels.len();
            if k >= 2 {
                let level = stratum(*u, n) * k / n;
                *u = level as f64 / (k - 1) as f64;
            }
        }
    }
    pts
}

/// Values this close (relative) are ties: the same measurement summed in another order
/// differs in its last bits, and that must not look like an effect.
const TIE: f64 = 1e-9;

/// Ranks 1..n, ties (equal to [`TIE`]) sharing their average rank.
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && tie(x[idx[j + 1]], x[idx[i]]) {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            r[k] = avg;
        }
        i = j + 1;
    }
    r
}

fn tie(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= TIE * a.abs().max(b.abs())
}

/// Pearson correlation; `None` when either side does not vary.
pub fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len() as f64;
    if a.len() < 2 || a.len() != b.len() {
        return None;
    }
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    let scale = (saa * sbb).sqrt();
    // Residuals of a perfect fit are rounding noise, not variation.
    if scale.is_nan() || scale <= 1e-12 * (1.0 + saa.max(sbb)) {
        return None;
    }
    Some((sab / scale).clamp(-1.0, 1.0))
}

/// Spearman rank correlation.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    pearson(&ranks(x), &ranks(y))
}

/// `y` minus its least-squares fit on an intercept and the `columns` (modified
/// Gram–Schmidt; columns that add nothing new are skipped, so collinear knobs are fine).
pub fn residuals(y: &[f64], columns: &[Vec<f64>]) -> Vec<f64> {
    let n = y.len();
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let ones = vec![1.0; n];
    for c in std::iter::once(&ones).chain(columns) {
        let mut v = c.clone();
        for q in &basis {
            let d = dot(q, &v);
            v.iter_mut().zip(q).for_each(|(x, qi)| *x -= d * qi);
        }
        let norm = dot(&v, &v).sqrt();
        if norm > 1e-9 * dot(c, c).sqrt().max(1.0) {
            basis.push(v.iter().map(|x| x / norm).collect());
        }
    }
    let mut r = y.to_vec();
    for q in &basis {
        let d = dot(q, &r);
        r.iter_mut().zip(q).for_each(|(x, qi)| *x -= d * qi);
    }
    r
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Partial rank correlation of knob `j` with `y`: all knobs and y rank-transformed, the
/// other knobs' ranks regressed out of both, the residuals correlated. `knobs[i]` is the
/// column of knob i.
pub fn prcc(knobs: &[Vec<f64>], y: &[f64], j: usize) -> Option<f64> {
    let rk: Vec<Vec<f64>> = knobs.iter().map(|c| ranks(c)).collect();
    let others: Vec<Vec<f64>> = (0..rk.len())
        .filter(|&i| i != j)
        .map(|i| rk[i].clone())
        .collect();
    let rx = residuals(&rk[j], &others);
    let ry = residuals(&ranks(y), &others);
    pearson(&rx, &ry)
}

/// t of a (partial) correlation r over n points with `controlled` variables regressed out:
/// r·sqrt((n − 2 − controlled)/(1 − r²)); `None` without degrees of freedom left.
pub fn t_stat(r: f64, n: usize, controlled: usize) -> Option<f64> {
    let df = n as f64 - 2.0 - controlled as f64;
    if df < 1.0 {
        return None;
    }
    Some(r * (df / (1.0 - r * r).max(1e-300)).sqrt())
}

/// One knob's effect on one target.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct KnobStat<K = usize> {
    /// The knob: its index among the spec's parameters (its path in the report's rows).
    pub knob: K,
    pub spearman: Option<f64>,
    pub prcc: Option<f64>,
    /// t of the PRCC, the other knobs counted as controlled.
    pub t: Option<f64>,
    /// |t| > [`T_SIGNIFICANT`].
    pub significant: bool,
    /// 1 = largest |PRCC| for this target.
    pub rank: usize,
}

/// A target's screening statistics over the points where it has a value.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TargetStats {
    /// Points with a value (the statistics' n).
    pub n: usize,
    /// In knob order.
    pub knobs: Vec<KnobStat>,
}

impl<K> KnobStat<K> {
    /// The same statistics with the knob named by `knob`.
    pub fn with_knob<L>(&self, knob: L) -> KnobStat<L> {
        KnobStat {
            knob,
            spearman: self.spearman,
            prcc: self.prcc,
            t: self.t,
            significant: self.significant,
            rank: self.rank,
        }
    }
}

impl TargetStats {
    /// Knob indices by rank.
    pub fn order(&self) -> Vec<usize> {
        let mut o: Vec<usize> = (0..self.knobs.len()).collect();
        o.sort_by_key(|&i| self.knobs[i].rank);
        o
    }
}

/// Statistics of each knob for one target. `x[p]` are the knob values of point p (a
/// categorical knob as its level index), `y[p]` its measured value; points without a value
/// are left out.
pub fn analyse(x: &[Vec<f64>], y: &[Option<f64>]) -> TargetStats {
    let k = x.first().map_or(0, Vec::len);
    let keep: Vec<usize> = (0..x.len().min(y.len()))
        .filter(|&p| y[p].is_some_and(f64::is_finite))
        .collect();
    let yv: Vec<f64> = keep.iter().filter_map(|&p| y[p]).collect();
    let cols: Vec<Vec<f64>> = (0..k)
        .map(|j| keep.iter().map(|&p| x[p][j]).collect())
        .collect();
    let n = keep.len();
    let mut knobs: Vec<KnobStat> = (0..k)
        .map(|j| {
            let s = spearman(&cols[j], &yv);
            // Regressing out k − 1 knobs and an intercept needs more points than that.
            let r = if n > k + 1 { prcc(&cols, &yv, j) } else { None };
            let t = r.and_then(|r| t_stat(r, n, k - 1));
            KnobStat {
                knob: j,
                spearman: s,
                prcc: r,
                t,
                significant: t.is_some_and(|t| t.abs() > T_SIGNIFICANT),
                rank: 0,
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..k).collect();
    // By |PRCC|; knobs without one after, by |Spearman|.
    let key = |s: &KnobStat| (s.prcc.map(f64::abs), s.spearman.map_or(-1.0, f64::abs));
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(&knobs[a]), key(&knobs[b]));
        let pa = ka.0.unwrap_or(-1.0);
        let pb = kb.0.unwrap_or(-1.0);
        pb.total_cmp(&pa)
            .then(kb.1.total_cmp(&ka.1))
            .then(a.cmp(&b))
    });
    for (r, &i) in order.iter().enumerate() {
        knobs[i].rank = r + 1;
    }
    TargetStats { n, knobs }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(path: &str, levels: &[&str]) -> SearchParam {
        SearchParam {
            path: path.into(),
            min: 0.0,
            max: if levels.is_empty() {
                1.0
            } else {
                (levels.len() - 1) as f64
            },
            log: false,
            grid: 3,
            levels: levels
                .iter()
                .map(|s| toml::Value::String(s.to_string()))
                .collect(),
        }
    }

    #[test]
    fn lhs_has_one_point_per_stratum_and_follows_its_seed() {
        for &(n, dim) in &[(4, 1), (7, 3), (30, 5), (100, 2)] {
            let d = latin_hypercube(n, dim, 11);
            assert_eq!(d.len(), n);
            for j in 0..dim {
                let mut seen = vec![0; n];
                for row in &d {
                    assert!((0.0..1.0).contains(&row[j]));
                    seen[stratum(row[j], n)] += 1;
                }
                assert!(seen.iter().all(|&c| c == 1), "n {n} dim {j}: {seen:?}");
            }
        }
        assert_eq!(latin_hypercube(20, 4, 3), latin_hypercube(20, 4, 3));
        assert_ne!(latin_hypercube(20, 4, 3), latin_hypercube(20, 4, 4));
    }

    #[test]
    fn categorical_knobs_are_stratified() {
        let ps = [param("model.a", &[]), param("model.b", &["x", "y", "z"])];
        for n in [4, 9, 10, 24] {
            let d = design(&ps, n, 5);
            let mut count = [0usize; 3];
            for row in &d {
                let level = (row[1] * 2.0).round() as usize;
                assert!((row[1] * 2.0 - level as f64).abs() < 1e-12);
                count[level] += 1;
            }
            assert!(
                count.iter().all(|&c| c == n / 3 || c == n.div_ceil(3)),
                "{n}: {count:?}"
            );
        }
    }

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 2.0]), vec![3.0, 1.0, 2.0]);
        assert_eq!(ranks(&[1.0, 0.0, 1.0, 0.0]), vec![3.5, 1.5, 3.5, 1.5]);
        // Rounding differences are ties.
        let a = 0.1546475172541279;
        assert_eq!(ranks(&[a, 0.15464751725412793, 0.2]), vec![1.5, 1.5, 3.0]);
    }

    #[test]
    fn spearman_of_monotone_and_constant() {
        let x = [0.1, 0.5, 0.2, 0.9];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.exp()).collect();
        assert!((spearman(&x, &y).unwrap() - 1.0).abs() < 1e-12);
        let z: Vec<f64> = x.iter().map(|v| -v * v * v).collect();
        assert!((spearman(&x, &z).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(spearman(&x, &[1.0; 4]), None);
    }

    #[test]
    fn residuals_remove_the_linear_part() {
        let c = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        let y: Vec<f64> = c.iter().map(|v| 2.0 * v + 1.0).collect();
        assert!(
            residuals(&y, &[c.clone(), c.clone()])
                .iter()
                .all(|r| r.abs() < 1e-9)
        );
    }

    /// y = 3·x1 − 2·x3² + small noise over a 30-point hypercube in 5 knobs: x1 and x3 lead,
    /// the three knobs y does not depend on are not significant. (|t| > 2 is a 5% test: about
    /// one design in ten gives one of three unrelated knobs |t| > 2 by chance; this seed's
    /// largest is 0.8.)
    #[test]
    fn prcc_finds_the_knobs_a_known_function_depends_on() {
        let x = latin_hypercube(30, 5, 2);
        let y: Vec<Option<f64>> = x
            .iter()
            .enumerate()
            .map(|(i, u)| Some(3.0 * u[0] - 2.0 * u[2] * u[2] + 0.05 * (i as f64 * 1.7).sin()))
            .collect();
        let st = analyse(&x, &y);
        assert_eq!(st.n, 30);
        let order = st.order();
        let top: std::collections::BTreeSet<usize> = order[..2].iter().copied().collect();
        assert_eq!(top, [0, 2].into(), "{st:#?}");
        assert!(st.knobs[0].prcc.unwrap() > 0.9, "{st:#?}");
        assert!(st.knobs[2].prcc.unwrap() < -0.9, "{st:#?}");
        assert!(st.knobs[0].significant && st.knobs[2].significant);
        for j in [1, 3, 4] {
            assert!(!st.knobs[j].significant, "knob {j}: {:?}", st.knobs[j]);
        }
    }

    #[test]
    fn missing_values_are_left_out() {
        let x = latin_hypercube(12, 2, 2);
        let mut y: Vec<Option<f64>> = x.iter().map(|u| Some(u[0])).collect();
        y[3] = None;
        y[5] = Some(f64::NAN);
        let st = analyse(&x, &y);
        assert_eq!(st.n, 10);
        assert_eq!(st.knobs[0].rank, 1);
        assert!((st.knobs[0].spearman.unwrap() - 1.0).abs() < 1e-12);
        // Too few points for a PRCC: no statistic, not significant.
        let st = analyse(&x[..3], &y[..3]);
        assert_eq!(st.n, 3);
        assert!(st.knobs.iter().all(|k| k.prcc.is_none() && !k.significant));
    }

    #[test]
    fn t_needs_degrees_of_freedom() {
        assert_eq!(t_stat(0.5, 4, 2), None);
        let t = t_stat(0.5, 30, 4).unwrap();
        assert!((t - 0.5 * (24.0f64 / 0.75).sqrt()).abs() < 1e-12);
    }
}
