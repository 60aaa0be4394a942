//! Traction balance (MODEL.md section 8): at steady state ∂σ + f_ext = 0 with σ = 0 at the
//! free edge, so the normal pressure at depth d is minus the integral of the outward
//! traction densities from the edge in. Strip (front profile): P_x(d) = −∫_edge^d
//! (f_fric + f_mot) dd′. Colony (radial profile): P_r(r) = −∫_r^edge [f_fric + f_mot +
//! (σ_rr − σ_θθ)/r′] dr′, the hoop term being the 2D analogue of the slab's zero. Each part
//! is integrated per block, so every part and the deviation from the virial P_x carry
//! block errors.

use crate::error::Result;
use crate::options::ProfileKind;
use crate::profile::{ProfileAcc, Quantity, Row, Sums, block_estimate, check_finite, derive};
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Clone, Debug, Serialize)]
pub struct Balance {
    pub kind: ProfileKind,
    /// Per part ("friction", "motility", "hoop", "sum", "virial", "deviation") the rows.
    pub parts: BTreeMap<String, Vec<Row>>,
    /// Motility tension T = ∫ f_mot (positive for outward-polarized edges).
    pub tension: Option<(f64, f64)>,
    /// Largest |virial − sum| over the compared bins, where, and its error there.
    pub max_deviation: Option<Deviation>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Deviation {
    pub value: f64,
    pub at: f64,
    pub error: f64,
    /// Largest |virial − sum| / error over the bins.
    pub max_sigma: f64,
    /// Mean of (deviation / error)² over the bins.
    pub chi2_per_bin: f64,
    pub bins: usize,
    /// Largest |virial P| over the compared bins, for scale.
    pub scale: f64,
}

/// Per-bin outward integrands and the virial normal pressure of one set of sums.
struct Integrand {
    fric: f64,
    mot: f64,
    /// Traction densities weighted by the part of the bin inward of each particle.
    fric_in: f64,
    mot_in: f64,
    hoop: f64,
    p1: f64,
}

fn integrand(acc: &ProfileAcc, k: i64, s: &Sums, samples: f64) -> Option<Integrand> {
    let a = acc.area(k);
    let c = &acc.consts;
    let fric = derive(Quantity::FFric, s, samples, a, c)?;
    let mot = derive(Quantity::FMot, s, samples, a, c)?;
    let p1 = derive(Quantity::P1, s, samples, a, c)?;
    let sa = samples * a;
    let hoop = if acc.kind == ProfileKind::Radial {
        let s11 = derive(Quantity::S11, s, samples, a, c)?;
        let s22 = derive(Quantity::S22, s, samples, a, c)?;
        (s11 - s22) / acc.centre(k)
    } else {
        0.0
    };
    Some(Integrand {
        fric,
        mot,
        fric_in: -c.gamma_b * s.v1_in / sa,
        mot_in: c.f_mot * s.p1_in / sa,
        hoop,
        p1,
    })
}

/// The parts for each bin for one set of sums (the window, or one block), as bin
/// averages, like the binned virial: the traction of the bins further out, plus that of
/// this bin's particles weighted by the part of the bin inward of them (the hoop term,
/// a field, by the midpoint rule). Returns per bin [friction, motility, hoop, sum,
/// virial, deviation] and T.
fn integrate(
    acc: &ProfileAcc,
    bins_outer_first: &[i64],
    sums: impl Fn(i64) -> Sums,
    samples: f64,
) -> Option<(Vec<[f64; 6]>, f64)> {
    let w = acc.width;
    let (mut cf, mut cm, mut ch) = (0.0, 0.0, 0.0);
    let mut out = Vec::with_capacity(bins_outer_first.len());
    for &k in bins_outer_first {
        let g = integrand(acc, k, &sums(k), samples)?;
        let pf = -(cf + w * g.fric_in);
        let pm = -(cm + w * g.mot_in);
        let ph = -(ch + 0.5 * w * g.hoop);
        cf += w * g.fric;
        cm += w * g.mot;
        ch += w * g.hoop;
        let sum = pf + pm + ph;
        out.push([pf, pm, ph, sum, g.p1, g.p1 - sum]);
    }
    Some((out, cm))
}

const PARTS: [&str; 6] = ["friction", "motility", "hoop", "sum", "virial", "deviation"];

/// Traction balance of a front or radial profile; `None` for the lab profile.
pub fn balance(acc: &ProfileAcc, bins: &[i64]) -> Result<Option<Balance>> {
    let mut order: Vec<i64> = bins.to_vec();
    match acc.kind {
        ProfileKind::Lab => return Ok(None),
        ProfileKind::Front => order.sort_unstable(),
        ProfileKind::Radial => order.sort_unstable_by(|a, b| b.cmp(a)),
    }
    // Fill gaps: a bin without particles still spans the integral (with zero traction).
    if let (Some(&a), Some(&b)) = (order.first(), order.last()) {
        order = if a <= b {
            (a..=b).collect()
        } else {
            (b..=a).rev().collect()
        };
    }
    let total = acc.total_samples();
    let Some((win, t_win)) = integrate(acc, &order, |k| acc.window_sums(k), total) else {
        return Ok(None);
    };
    let blocks: Vec<(Vec<[f64; 6]>, f64)> = (0..acc.n_blocks)
        .filter_map(|b| integrate(acc, &order, |k| acc.block_sums(k, b), acc.samples[b]))
        .collect();
    let mut parts: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    let reported: std::collections::HashSet<i64> = bins.iter().copied().collect();
    for (pi, name) in PARTS.iter().enumerate() {
        if *name == "hoop" && acc.kind != ProfileKind::Radial {
            continue;
        }
        let mut rows = Vec::new();
        for (bi, &k) in order.iter().enumerate() {
            if !reported.contains(&k) {
                continue;
            }
            let est = block_estimate(
                Some(win[bi][pi]),
                blocks.iter().map(|(v, _)| Some(v[bi][pi])),
            );
            if let Some((v, e, _)) = est {
                check_finite(name, acc.kind, acc.centre(k), v, e)?;
                rows.push(Row {
                    centre: acc.centre(k),
                    value: v,
                    error: e,
                    samples: acc.window_sums(k).occupied as u64,
                });
            }
        }
        rows.sort_by(|a, b| a.centre.total_cmp(&b.centre));
        parts.insert(name.to_string(), rows);
    }
    let tension =
        block_estimate(Some(t_win), blocks.iter().map(|(_, t)| Some(*t))).map(|(v, e, _)| (v, e));
    // Compare away from the colony centre, where the radial hoop term is singular.
    let compared: Vec<&Row> = parts["deviation"]
        .iter()
        .filter(|r| acc.kind != ProfileKind::Radial || r.centre >= 2.0 * acc.width)
        .collect();
    let scale = parts["virial"]
        .iter()
        .map(|r| r.value.abs())
        .fold(0.0, f64::max);
    let max_deviation = compared
        .iter()
        .max_by(|a, b| a.value.abs().total_cmp(&b.value.abs()))
        .map(|r| Deviation {
            value: r.value.abs(),
            at: r.centre,
            error: r.error,
            max_sigma: compared
                .iter()
                .map(|x| x.value.abs() / x.error.max(1e-300))
                .fold(0.0, f64::max),
            chi2_per_bin: compared
                .iter()
                .map(|x| (x.value / x.error.max(1e-300)).powi(2))
                .sum::<f64>()
                / compared.len() as f64,
            bins: compared.len(),
            scale,
        });
    Ok(Some(Balance {
        kind: acc.kind,
        parts,
        tension,
        max_deviation,
    }))
}
