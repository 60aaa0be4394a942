//! Every force of the current step split into its parts, for measurements: the pair
//! terms (between cells and within cells) and the per-particle terms. They are computed
//! by the same functions as the drivers use, with the same counter-based keys, so they
//! add up to the forces the step applied (to rounding: the drivers sum the parts in
//! another order).

use super::{Kernel, PairView, ParticleCtx, growth, motility, substrate};
use crate::neighbor::NeighborList;
use crate::rng::{self, Purpose};
use crate::state::State;
use rayon::prelude::*;
use serde::Serialize;

/// Which interaction a pair term is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PairKind {
    /// ELJ and DPD between particles of different cells.
    Adhesion,
    /// Growth and DPD between the two particles of one cell.
    Cell,
}

/// One pair force: `r` = r_i − r_j (minimum image), forces on i (j gets the opposite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairTerm {
    pub i: u32,
    pub j: u32,
    pub kind: PairKind,
    pub r: [f64; 2],
    /// F^C: ELJ (and the added pair potentials) between cells, the growth force G
    /// within one.
    pub conservative: [f64; 2],
    /// F^D at the current velocities.
    pub dissipative: [f64; 2],
    /// F^R of this step's keys.
    pub random: [f64; 2],
}

impl PairTerm {
    pub fn total(&self) -> [f64; 2] {
        let (c, d, r) = (self.conservative, self.dissipative, self.random);
        [c[0] + d[0] + r[0], c[1] + d[1] + r[1]]
    }
    /// The force with or without its random part.
    pub fn force(&self, noise: bool) -> [f64; 2] {
        if noise {
            self.total()
        } else {
            let (c, d) = (self.conservative, self.dissipative);
            [c[0] + d[0], c[1] + d[1]]
        }
    }
}

/// The forces on one particle that are not pair forces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParticleTerm {
    /// −γ_b v.
    pub friction: [f64; 2],
    /// Substrate noise √(2γ_b k_BT/Δt) ξ.
    pub noise: [f64; 2],
    /// γ_b v0 p of its cell.
    pub motility: [f64; 2],
    /// Terms added with [`crate::Simulation::add_particle_force`].
    pub extra: [f64; 2],
}

fn along(m: f64, e: [f64; 2]) -> [f64; 2] {
    [m * e[0], m * e[1]]
}

/// All pair terms: between cells in neighbour-list order, then one per cell.
pub(crate) fn pair_terms(st: &State, nl: &NeighborList, k: &Kernel) -> Vec<PairTerm> {
    let view = PairView::of(st);
    let step = st.step;
    let mut terms: Vec<PairTerm> = nl
        .stripes
        .par_iter()
        .flat_map_iter(|stripe| {
            stripe.iter().filter_map(move |&[i, j]| {
                let pf = k.pair(&view, i as usize, j as usize, step)?;
                Some(PairTerm {
                    i,
                    j,
                    kind: PairKind::Adhesion,
                    r: pf.r,
                    conservative: pf.conservative,
                    dissipative: pf.d,
                    random: pf.random,
                })
            })
        })
        .collect();
    let cells = &st.cells;
    let (pos, vel, ids) = (view.pos, view.vel, view.ids);
    terms.par_extend((0..cells.len()).into_par_iter().map(|c| {
        let (a, b) = (cells.a[c] as usize, cells.b[c] as usize);
        let r = st
            .sim_box
            .min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
        let (_, e) = growth::axis(r);
        let dv = [vel[a][0] - vel[b][0], vel[a][1] - vel[b][1]];
        let xi = rng::pair_normal_purpose(k.seed, step, Purpose::CellNoise, ids[a], ids[b]);
        PairTerm {
            i: a as u32,
            j: b as u32,
            kind: PairKind::Cell,
            r,
            conservative: along(k.g, e),
            dissipative: along(growth::dissipative(k, e, dv), e),
            random: along(growth::random(k, xi), e),
        }
    }));
    terms
}

/// The per-particle terms, in storage order.
pub(crate) fn particle_terms(st: &State, k: &Kernel) -> Vec<ParticleTerm> {
    let p = &st.particles;
    let step = st.step;
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let c = p.cell[i] as usize;
            let theta = st.cells.theta[c];
            let noise = if substrate::has_noise(k) {
                substrate::noise(k, rng::particle_normal2(k.seed, step, p.id[i]))
            } else {
                [0.0; 2]
            };
            let mut extra = [0.0; 2];
            let ctx = ParticleCtx {
                id: p.id[i],
                pos: p.pos[i],
                theta,
                step,
            };
            for t in &k.extra {
                let x = t.force(&ctx);
                extra[0] += x[0];
                extra[1] += x[1];
            }
            ParticleTerm {
                friction: substrate::friction(k, p.vel[i]),
                noise,
                motility: motility::force(k, motility::polarity(k, theta)),
                extra,
            }
        })
        .collect()
}

/// Total potential energy of the conservative terms: ELJ and the added pair potentials
/// over pairs within R_PP (not shifted at the cutoff), −G r per cell, and the added
/// particle terms that have one.
pub(crate) fn potential_energy(st: &State, nl: &NeighborList, k: &Kernel) -> f64 {
    let pos = &st.particles.pos;
    let bx = &st.sim_box;
    let pair: f64 = nl
        .stripes
        .par_iter()
        .map(|stripe| {
            stripe
                .iter()
                .map(|&[i, j]| {
                    let (i, j) = (i as usize, j as usize);
                    let d = bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
                    let r2 = d[0] * d[0] + d[1] * d[1];
                    if r2 >= k.rpp2 {
                        return 0.0;
                    }
                    let r = r2.sqrt();
                    let elj = if r2 < k.relj2 {
                        super::elj::energy(r, k.eps, k.sigma_bar)
                    } else {
                        0.0
                    };
                    k.pair_added.iter().fold(elj, |u, t| u + t.energy(r))
                })
                .sum::<f64>()
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    let cells = &st.cells;
    let cell: f64 = (0..cells.len())
        .map(|c| {
            let (a, b) = (cells.a[c] as usize, cells.b[c] as usize);
            let d = bx.min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
            growth::energy(k.g, (d[0] * d[0] + d[1] * d[1]).sqrt())
        })
        .sum();
    let extra: f64 = if k.extra.is_empty() {
        0.0
    } else {
        let p = &st.particles;
        (0..p.len())
            .map(|i| {
                let ctx = ParticleCtx {
                    id: p.id[i],
                    pos: p.pos[i],
                    theta: cells.theta[p.cell[i] as usize],
                    step: st.step,
                };
                k.extra.iter().filter_map(|t| t.energy(&ctx)).sum::<f64>()
            })
            .sum()
    };
    pair + cell + extra
}

/// F^D of step 5 from the cached q equals −γ_t w² (e·v) e.
#[cfg(test)]
mod tests {
    use super::super::dpd;

    #[test]
    fn cached_q_gives_the_dissipative_force() {
        let p = crate::Config::default().params().unwrap();
        let k = super::Kernel::new(&p, super::super::Isa::Reference);
        let dr = [0.7, -0.4];
        let dv = [0.3, 0.9];
        let g = dpd::geometry(&k, dr, dr[0] * dr[0] + dr[1] * dr[1]);
        let m = dpd::magnitudes(&k, &g, dv);
        let f = dpd::dissipative_from_q(dpd::q(&k, g.w, g.e), dv);
        for a in 0..2 {
            assert!((f[a] - m.dissipative * g.e[a]).abs() < 1e-14, "{f:?}");
        }
    }
}
