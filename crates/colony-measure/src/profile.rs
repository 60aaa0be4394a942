//! Binned profiles averaged over a time window, with errors from block averages.
//!
//! Each sample adds, per bin, raw sums (particles, pair virial and kinetic stress in the
//! bin's frame, outward velocity and polarization, events) into the block the sample's
//! step falls in. Every reported value is a ratio of window sums; its error is the
//! standard error over the values of the blocks. Extensive quantities (stress, density,
//! traction) are per geometric bin area and per sample, so they are time averages at a
//! fixed coordinate and sum exactly: the bin stresses times their areas add up to the
//! total virial, and the traction integrals are linear in the same sums.

use crate::error::{MeasureError, Result};
use crate::options::{KineticReference, ProfileKind, StressAssignment};
use crate::sample::Sample;
use serde::Serialize;
use std::collections::BTreeMap;

/// Where a sample's bins are: the frame each profile is measured in.
#[derive(Clone, Copy, Debug)]
pub enum BinFrame {
    /// Slabs along x. `centre`: strip centre between the fronts (outward = away from it);
    /// `None` in a periodic box (outward = +x). `origin`: x of bin 0's lower edge.
    Lab { centre: Option<f64>, origin: f64 },
    /// Distance from the nearest strip front (positive inside).
    Front { left: f64, right: f64 },
    /// Distance from the centre of mass.
    Radial { com: [f64; 2] },
}

impl BinFrame {
    /// Bin coordinate and the outward unit vector e1 at `p`.
    #[inline]
    pub fn locate(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        match *self {
            BinFrame::Lab { centre, origin } => {
                let s = match centre {
                    Some(c) if p[0] < c => -1.0,
                    _ => 1.0,
                };
                (p[0] - origin, [s, 0.0])
            }
            BinFrame::Front { left, right } => {
                if p[0] >= 0.5 * (left + right) {
                    (right - p[0], [1.0, 0.0])
                } else {
                    (p[0] - left, [-1.0, 0.0])
                }
            }
            BinFrame::Radial { com } => {
                let d = [p[0] - com[0], p[1] - com[1]];
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let e = if r > 1e-12 {
                    [d[0] / r, d[1] / r]
                } else {
                    [1.0, 0.0]
                };
                (r, e)
            }
        }
    }
}

impl BinFrame {
    /// Cuts the segment from `p` to `p + r` into pieces on which the bin coordinate is
    /// linear and the frame is fixed; calls `f(c0, c1, fraction, e1)` for each. Radial
    /// coordinates are not linear along a segment, so the segment is sampled in `m` parts.
    pub fn pieces(
        &self,
        p: [f64; 2],
        r: [f64; 2],
        m: usize,
        mut f: impl FnMut(f64, f64, f64, [f64; 2]),
    ) {
        let split = |c: f64, f: &mut dyn FnMut(f64, f64)| {
            // Parameter t in (0, 1) where x(t) = c, if the segment crosses it.
            let t = if r[0] != 0.0 { (c - p[0]) / r[0] } else { -1.0 };
            if t > 0.0 && t < 1.0 {
                f(0.0, t);
                f(t, 1.0);
            } else {
                f(0.0, 1.0);
            }
        };
        match *self {
            BinFrame::Lab { centre, origin } => {
                let c = centre.unwrap_or(f64::NEG_INFINITY);
                split(c, &mut |t0, t1| {
                    let xm = p[0] + 0.5 * (t0 + t1) * r[0];
                    let s = if centre.is_some() && xm < c {
                        -1.0
                    } else {
                        1.0
                    };
                    f(
                        p[0] + t0 * r[0] - origin,
                        p[0] + t1 * r[0] - origin,
                        t1 - t0,
                        [s, 0.0],
                    );
                });
            }
            BinFrame::Front { left, right } => {
                let c = 0.5 * (left + right);
                split(c, &mut |t0, t1| {
                    let (x0, x1) = (p[0] + t0 * r[0], p[0] + t1 * r[0]);
                    if 0.5 * (x0 + x1) >= c {
                        f(right - x0, right - x1, t1 - t0, [1.0, 0.0]);
                    } else {
                        f(x0 - left, x1 - left, t1 - t0, [-1.0, 0.0]);
                    }
                });
            }
            BinFrame::Radial { .. } => {
                let m = m.max(1);
                for k in 0..m {
                    let t = (k as f64 + 0.5) / m as f64;
                    let (c, e) = self.locate([p[0] + t * r[0], p[1] + t * r[1]]);
                    f(c, c, 1.0 / m as f64, e);
                }
            }
        }
    }
}

/// Spreads weight 1 over the bins of width `w` that the coordinate range [c0, c1] covers,
/// in proportion to the overlap.
fn spread(c0: f64, c1: f64, w: f64, mut g: impl FnMut(i64, f64)) {
    let (lo, hi) = (c0.min(c1), c0.max(c1));
    let (k0, k1) = ((lo / w).floor() as i64, (hi / w).floor() as i64);
    if k0 == k1 || hi - lo < 1e-12 * w {
        g(k0, 1.0);
        return;
    }
    for k in k0..=k1 {
        let ov = hi.min((k + 1) as f64 * w) - lo.max(k as f64 * w);
        if ov > 0.0 {
            g(k, ov / (hi - lo));
        }
    }
}

/// Events between the previous sample and this one, located in this sample's frame.
#[derive(Clone, Debug, Default)]
pub struct Events {
    /// Time since the previous sample (τ).
    pub dt: f64,
    /// Positions of divisions (centre of the daughters present now).
    pub divisions: Vec<[f64; 2]>,
    /// Positions of apoptoses (where the cell was at the previous sample).
    pub apoptoses: Vec<[f64; 2]>,
}

/// Raw sums of one bin over the samples of one block.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums {
    /// Particles.
    pub n: f64,
    /// Pair virial in the bin frame (e1 = outward, e2 = e1 turned by +90°).
    pub w11: f64,
    pub w22: f64,
    pub w12: f64,
    /// Kinetic part m(v − ū)⊗(v − ū) in the bin frame.
    pub k11: f64,
    pub k22: f64,
    pub k12: f64,
    /// Outward velocity and polarization p·e1, summed over particles.
    pub v1: f64,
    pub p1: f64,
    /// The same weighted by the fraction of the bin that lies inward of the particle:
    /// what the bin average of a traction integral from the edge needs.
    pub v1_in: f64,
    pub p1_in: f64,
    pub divisions: f64,
    pub apoptoses: f64,
    /// Cells × time (τ) exposed to events, for the rates.
    pub cells_dt: f64,
    /// Samples in which the bin held a particle.
    pub occupied: f64,
}

impl Sums {
    fn add(&mut self, o: &Sums) {
        self.n += o.n;
        self.w11 += o.w11;
        self.w22 += o.w22;
        self.w12 += o.w12;
        self.k11 += o.k11;
        self.k22 += o.k22;
        self.k12 += o.k12;
        self.v1 += o.v1;
        self.p1 += o.p1;
        self.v1_in += o.v1_in;
        self.p1_in += o.p1_in;
        self.divisions += o.divisions;
        self.apoptoses += o.apoptoses;
        self.cells_dt += o.cells_dt;
        self.occupied += o.occupied;
    }
}

/// Per-sample scratch bins over a contiguous index range that grows as needed (a sample's
/// bins are contiguous, and a vector is much faster than a map in this inner loop).
#[derive(Default)]
struct Dense {
    lo: i64,
    v: Vec<Scratch>,
}

impl Dense {
    #[inline]
    fn at(&mut self, k: i64) -> &mut Scratch {
        if self.v.is_empty() {
            self.lo = k;
        }
        if k < self.lo {
            let add = (self.lo - k) as usize;
            self.v
                .splice(0..0, std::iter::repeat_n(Scratch::default(), add));
            self.lo = k;
        }
        let i = (k - self.lo) as usize;
        if i >= self.v.len() {
            self.v.resize(i + 1, Scratch::default());
        }
        let t = &mut self.v[i];
        t.touched = true;
        t
    }

    fn iter(&self) -> impl Iterator<Item = (i64, &Scratch)> {
        self.v
            .iter()
            .enumerate()
            .map(|(i, t)| (self.lo + i as i64, t))
    }
}

/// Per-sample scratch of one bin, before the kinetic part is taken about the bin mean.
#[derive(Clone, Copy, Default)]
struct Scratch {
    touched: bool,
    n: f64,
    w: [f64; 3],
    u: [f64; 2],
    uu: [f64; 3],
    v1: f64,
    p1: f64,
    v1_in: f64,
    p1_in: f64,
    div: f64,
    apo: f64,
}

/// A profile quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Quantity {
    /// Cell density (cells per area).
    Rho,
    /// σ_11 (σ_xx, σ_rr), σ_22 (σ_yy, σ_θθ) and the shear σ_12 in the bin frame.
    S11,
    S22,
    S12,
    /// P = −(σ_11 + σ_22)/2.
    P,
    /// P_1 = −σ_11 (P_x, P_r).
    P1,
    /// Outward velocity ⟨v·e1⟩.
    V1,
    /// Polarization ⟨p·e1⟩.
    Pol,
    /// Division and apoptosis rates per cell.
    Div,
    Apo,
    /// Friction traction density −γ_b ⟨v·e1⟩ ρ_particles and motility traction density
    /// γ_b v0 ⟨p·e1⟩ ρ_particles (force per area, outward).
    FFric,
    FMot,
}

pub const QUANTITIES: [Quantity; 12] = [
    Quantity::Rho,
    Quantity::S11,
    Quantity::S22,
    Quantity::S12,
    Quantity::P,
    Quantity::P1,
    Quantity::V1,
    Quantity::Pol,
    Quantity::Div,
    Quantity::Apo,
    Quantity::FFric,
    Quantity::FMot,
];

/// Physical constants the derived quantities need (simulation units).
#[derive(Clone, Copy, Debug)]
pub struct Consts {
    pub mass: f64,
    pub gamma_b: f64,
    /// Motility force on each particle, F^M (Params::f_mot).
    pub f_mot: f64,
}

/// Value of a quantity from sums over `samples` samples of a bin of `area`; `None` where
/// undefined (no particle for an average over particles, no exposure for a rate).
pub fn derive(q: Quantity, s: &Sums, samples: f64, area: f64, c: &Consts) -> Option<f64> {
    if samples <= 0.0 {
        return None;
    }
    let sa = samples * area;
    let per_particle = |x: f64| (s.n > 0.0).then(|| x / s.n);
    let rate = |x: f64| (s.cells_dt > 0.0).then(|| x / s.cells_dt);
    match q {
        Quantity::Rho => Some(0.5 * s.n / sa),
        Quantity::S11 => Some(-(s.w11 + s.k11) / sa),
        Quantity::S22 => Some(-(s.w22 + s.k22) / sa),
        Quantity::S12 => Some(-(s.w12 + s.k12) / sa),
        Quantity::P => Some(0.5 * (s.w11 + s.k11 + s.w22 + s.k22) / sa),
        Quantity::P1 => Some((s.w11 + s.k11) / sa),
        Quantity::V1 => per_particle(s.v1),
        Quantity::Pol => per_particle(s.p1),
        Quantity::Div => rate(s.divisions),
        Quantity::Apo => rate(s.apoptoses),
        Quantity::FFric => Some(-c.gamma_b * s.v1 / sa),
        Quantity::FMot => Some(c.f_mot * s.p1 / sa),
    }
}

/// Accumulates one profile kind.
#[derive(Clone, Debug)]
pub struct ProfileAcc {
    pub kind: ProfileKind,
    /// Bin width (σ); in a periodic box adjusted so whole bins tile it.
    pub width: f64,
    /// Strip width L_y (lab and front) or box L_y.
    pub ly: f64,
    pub n_blocks: usize,
    /// Per bin index: sums per block.
    pub bins: BTreeMap<i64, Vec<Sums>>,
    /// Samples per block.
    pub samples: Vec<f64>,
    /// Front profile: the smallest half width seen (bins deeper than it are partial).
    pub depth_min: f64,
    /// Sum over samples of the edge coordinate (front: half width; radial: √2·R_g).
    pub edge_sum: f64,
    pub kinetic: KineticReference,
    pub assignment: StressAssignment,
    /// Number of bins of a periodic lab profile (bin indices wrap), else `None`.
    pub wrap_bins: Option<i64>,
    pub consts: Consts,
}

impl ProfileAcc {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kind: ProfileKind,
        width: f64,
        ly: f64,
        n_blocks: usize,
        kinetic: KineticReference,
        assignment: StressAssignment,
        wrap_bins: Option<i64>,
        consts: Consts,
    ) -> Self {
        ProfileAcc {
            kind,
            width,
            ly,
            n_blocks,
            bins: BTreeMap::new(),
            samples: vec![0.0; n_blocks],
            depth_min: f64::INFINITY,
            edge_sum: 0.0,
            kinetic,
            assignment,
            wrap_bins,
            consts,
        }
    }

    /// Geometric area of bin k.
    pub fn area(&self, k: i64) -> f64 {
        let w = self.width;
        match self.kind {
            ProfileKind::Lab => w * self.ly,
            ProfileKind::Front => 2.0 * w * self.ly,
            ProfileKind::Radial => {
                let (a, b) = (k as f64 * w, (k + 1) as f64 * w);
                std::f64::consts::PI * (b * b - a.max(0.0).powi(2))
            }
        }
    }

    pub fn centre(&self, k: i64) -> f64 {
        (k as f64 + 0.5) * self.width
    }

    pub fn total_samples(&self) -> f64 {
        self.samples.iter().sum()
    }

    /// Adds one sample (with its virial) to `block`. `edge`: the sample's half width
    /// (front) or edge radius (radial).
    pub fn add(
        &mut self,
        block: usize,
        s: &Sample,
        frame: &BinFrame,
        events: Option<&Events>,
        edge: f64,
    ) -> Result<()> {
        let Some(vir) = s.virial.as_ref() else {
            return Err(MeasureError::Input(
                "a profile sample carries no virial".into(),
            ));
        };
        let w = self.width;
        let wrap = self.wrap_bins;
        let fix = move |k: i64| wrap.map_or(k, |n| k.rem_euclid(n));
        let bin_of = |c: f64| fix((c / w).floor() as i64);
        let vref = match self.kinetic {
            KineticReference::Bin => [0.0, 0.0],
            KineticReference::Global => s.mean_velocity(),
        };
        let bond = self.assignment == StressAssignment::Bond;
        // A blown-up or stray particle must not make the scratch bins explode.
        let (lo, hi) = s
            .pos
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                let c = frame.locate(*p).0;
                (a.min(c), b.max(c))
            });
        if !(lo.is_finite() && hi.is_finite()) || (hi - lo) / w > 1e6 {
            return Err(MeasureError::NonFinite(format!(
                "step {}: the {} profile's particles span {lo}..{hi} σ, over a million bins of {w} σ",
                s.step,
                self.kind.name()
            )));
        }
        let mut tmp = Dense::default();
        for (i, &wv) in vir.iter().enumerate() {
            let (coord, e1) = frame.locate(s.pos[i]);
            let e2 = [-e1[1], e1[0]];
            let t = tmp.at(bin_of(coord));
            if !bond {
                // e·W·f for W = [xx, xy, yx, yy].
                let proj = |a: [f64; 2], b: [f64; 2]| {
                    a[0] * (wv[0] * b[0] + wv[1] * b[1]) + a[1] * (wv[2] * b[0] + wv[3] * b[1])
                };
                t.w[0] += proj(e1, e1);
                t.w[1] += proj(e2, e2);
                t.w[2] += 0.5 * (proj(e1, e2) + proj(e2, e1));
            }
            t.n += 1.0;
            let v = s.vel[i];
            let u = [v[0] - vref[0], v[1] - vref[1]];
            let u1 = u[0] * e1[0] + u[1] * e1[1];
            let u2 = u[0] * e2[0] + u[1] * e2[1];
            t.u[0] += u1;
            t.u[1] += u2;
            t.uu[0] += u1 * u1;
            t.uu[1] += u2 * u2;
            t.uu[2] += u1 * u2;
            let v1 = v[0] * e1[0] + v[1] * e1[1];
            let th = s.theta[s.cell_of[i] as usize];
            let p1 = th.cos() * e1[0] + th.sin() * e1[1];
            // Inward is +coordinate for the front profile, −coordinate for annuli.
            let frac = coord / w - (coord / w).floor();
            let inward = if self.kind == ProfileKind::Radial {
                frac
            } else {
                1.0 - frac
            };
            t.v1 += v1;
            t.p1 += p1;
            t.v1_in += inward * v1;
            t.p1_in += inward * p1;
        }
        if bond {
            let Some(pairs) = s.pairs.as_ref() else {
                return Err(MeasureError::Input(
                    "the bond stress assignment needs the pair forces of the sample".into(),
                ));
            };
            for pt in pairs {
                let pj = s.pos[pt.j as usize];
                let (r, f) = (pt.r, pt.f);
                let len = (r[0] * r[0] + r[1] * r[1]).sqrt();
                let m = ((4.0 * len / w).ceil() as usize).max(2);
                frame.pieces(pj, r, m, |c0, c1, frac, e1| {
                    let e2 = [-e1[1], e1[0]];
                    let (r1, r2) = (r[0] * e1[0] + r[1] * e1[1], r[0] * e2[0] + r[1] * e2[1]);
                    let (f1, f2) = (f[0] * e1[0] + f[1] * e1[1], f[0] * e2[0] + f[1] * e2[1]);
                    let o = [r1 * f1, r2 * f2, 0.5 * (r1 * f2 + r2 * f1)];
                    spread(c0, c1, w, |k, g| {
                        let t = tmp.at(fix(k));
                        let a = frac * g;
                        t.w[0] += a * o[0];
                        t.w[1] += a * o[1];
                        t.w[2] += a * o[2];
                    });
                });
            }
        }
        if let Some(ev) = events {
            for p in &ev.divisions {
                tmp.at(bin_of(frame.locate(*p).0)).div += 1.0;
            }
            for p in &ev.apoptoses {
                tmp.at(bin_of(frame.locate(*p).0)).apo += 1.0;
            }
        }
        let m = self.consts.mass;
        let nb = self.n_blocks;
        for (k, t) in tmp.iter() {
            if !t.touched {
                continue;
            }
            let local = self.kinetic == KineticReference::Bin && t.n > 0.0;
            let (c1, c2) = if local {
                (t.u[0] / t.n, t.u[1] / t.n)
            } else {
                (0.0, 0.0)
            };
            let sums = Sums {
                n: t.n,
                w11: t.w[0],
                w22: t.w[1],
                w12: t.w[2],
                k11: m * (t.uu[0] - t.n * c1 * c1),
                k22: m * (t.uu[1] - t.n * c2 * c2),
                k12: m * (t.uu[2] - t.n * c1 * c2),
                v1: t.v1,
                p1: t.p1,
                v1_in: t.v1_in,
                p1_in: t.p1_in,
                divisions: t.div,
                apoptoses: t.apo,
                cells_dt: events.map_or(0.0, |e| 0.5 * t.n * e.dt),
                occupied: if t.n > 0.0 { 1.0 } else { 0.0 },
            };
            self.bins
                .entry(k)
                .or_insert_with(|| vec![Sums::default(); nb])[block]
                .add(&sums);
        }
        self.samples[block] += 1.0;
        self.edge_sum += edge;
        if self.kind == ProfileKind::Front {
            self.depth_min = self.depth_min.min(edge);
        }
        Ok(())
    }
}

/// One row of a profile table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub centre: f64,
    pub value: f64,
    pub error: f64,
    /// Samples in which the bin held a particle.
    pub samples: u64,
}

/// A finished profile: per quantity the rows that could be given an error.
#[derive(Clone, Debug, Serialize)]
pub struct Profile {
    pub kind: ProfileKind,
    pub width: f64,
    pub samples: u64,
    pub blocks: usize,
    /// Bin indices reported, in increasing order.
    pub bins: Vec<i64>,
    pub quantities: BTreeMap<String, Vec<Row>>,
    /// Rows left out because fewer than two blocks had a value (edge bins, rare events).
    pub rows_left_out: BTreeMap<String, usize>,
    /// Mean edge coordinate over the window (front: half width; radial: edge radius).
    pub edge_mean: f64,
}

pub fn quantity_name(kind: ProfileKind, q: Quantity) -> &'static str {
    let radial = kind == ProfileKind::Radial;
    match q {
        Quantity::Rho => "rho",
        Quantity::S11 => {
            if radial {
                "sigma_rr"
            } else {
                "sigma_xx"
            }
        }
        Quantity::S22 => {
            if radial {
                "sigma_tt"
            } else {
                "sigma_yy"
            }
        }
        Quantity::S12 => {
            if radial {
                "sigma_rt"
            } else {
                "sigma_xy_out"
            }
        }
        Quantity::P => "P",
        Quantity::P1 => {
            if radial {
                "P_r"
            } else {
                "P_x"
            }
        }
        Quantity::V1 => {
            if radial {
                "v_r"
            } else {
                "v_out"
            }
        }
        Quantity::Pol => "polarization",
        Quantity::Div => "division_rate",
        Quantity::Apo => "apoptosis_rate",
        Quantity::FFric => "f_friction",
        Quantity::FMot => "f_motility",
    }
}

/// Window value and block error of per-block values `f(block)`; `None` with fewer than
/// two defined blocks.
pub fn block_estimate(
    total: Option<f64>,
    per_block: impl Iterator<Item = Option<f64>>,
) -> Option<(f64, f64, usize)> {
    let v: Vec<f64> = per_block.flatten().collect();
    let total = total?;
    if v.len() < 2 {
        return None;
    }
    let (_, e) = crate::stats::mean_err(&v)?;
    Some((total, e?, v.len()))
}

impl ProfileAcc {
    /// Bins that are reported: held a particle in the window, and (front) lie within the
    /// smallest half width. Bins inside the tissue that never held a particle are an error.
    pub fn reported_bins(&self) -> Result<Vec<i64>> {
        let total = self.total_samples();
        if total < 1.0 {
            return Err(MeasureError::TooFewSamples(format!(
                "the {} profile got no sample in its window",
                self.kind.name()
            )));
        }
        let occ = |k: i64| {
            self.bins
                .get(&k)
                .map_or(0.0, |v| v.iter().map(|s| s.occupied).sum::<f64>())
        };
        let mut ks: Vec<i64> = self
            .bins
            .keys()
            .copied()
            .filter(|&k| occ(k) > 0.0)
            .collect();
        if self.kind == ProfileKind::Front {
            let lim = self.depth_min;
            ks.retain(|&k| (k + 1) as f64 * self.width <= lim + 1e-9);
            if ks.is_empty() {
                return Err(MeasureError::EmptyBins(format!(
                    "the front profile has no bin of width {} σ within the strip's smallest half width {lim:.3} σ",
                    self.width
                )));
            }
        }
        // Inside the tissue = between the outermost bins held at least half as often as the
        // most often held one (bins narrower than the particle spacing are rarely held at all).
        let most = ks.iter().map(|&k| occ(k)).fold(0.0, f64::max);
        let core: Vec<i64> = ks
            .iter()
            .copied()
            .filter(|&k| occ(k) >= 0.5 * most)
            .collect();
        if let (Some(&lo), Some(&hi)) = (core.first(), core.last()) {
            for k in lo..=hi {
                if occ(k) == 0.0 {
                    return Err(MeasureError::EmptyBins(format!(
                        "the {} profile's bin at {:.3} σ (width {} σ) never held a particle although bins on both sides did: \
                         choose a larger measure.bin_width (about the particle spacing, 1 σ, or more)",
                        self.kind.name(),
                        self.centre(k),
                        self.width
                    )));
                }
            }
        }
        Ok(ks)
    }

    /// Window sums of bin k, and its per-block sums.
    pub fn window_sums(&self, k: i64) -> Sums {
        let mut t = Sums::default();
        if let Some(v) = self.bins.get(&k) {
            for s in v {
                t.add(s);
            }
        }
        t
    }

    pub fn block_sums(&self, k: i64, b: usize) -> Sums {
        self.bins.get(&k).map_or_else(Sums::default, |v| v[b])
    }

    /// The profile table of every quantity.
    pub fn finish(&self) -> Result<Profile> {
        let bins = self.reported_bins()?;
        let total = self.total_samples();
        let c = &self.consts;
        let mut quantities = BTreeMap::new();
        let mut left_out = BTreeMap::new();
        for q in QUANTITIES {
            let name = quantity_name(self.kind, q).to_string();
            let mut rows = Vec::new();
            let mut lost = 0;
            for &k in &bins {
                let a = self.area(k);
                let ws = self.window_sums(k);
                let tv = derive(q, &ws, total, a, c);
                let blocks = (0..self.n_blocks)
                    .map(|b| derive(q, &self.block_sums(k, b), self.samples[b], a, c));
                match block_estimate(tv, blocks) {
                    Some((v, e, _)) => {
                        check_finite(&name, self.kind, self.centre(k), v, e)?;
                        rows.push(Row {
                            centre: self.centre(k),
                            value: v,
                            error: e,
                            samples: ws.occupied as u64,
                        });
                    }
                    None => lost += 1,
                }
            }
            if lost > 0 {
                left_out.insert(name.clone(), lost);
            }
            quantities.insert(name, rows);
        }
        Ok(Profile {
            kind: self.kind,
            width: self.width,
            samples: total as u64,
            blocks: self.samples.iter().filter(|&&s| s > 0.0).count(),
            bins,
            quantities,
            rows_left_out: left_out,
            edge_mean: self.edge_sum / total,
        })
    }
}

pub fn check_finite(name: &str, kind: ProfileKind, at: f64, v: f64, e: f64) -> Result<()> {
    if v.is_finite() && e.is_finite() {
        Ok(())
    } else {
        Err(MeasureError::NonFinite(format!(
            "{} profile, {name} at {at:.3} σ: value {v}, error {e} (did the run blow up?)",
            kind.name()
        )))
    }
}
