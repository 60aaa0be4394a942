//! Scalar observables of the timeseries: kinetic temperature, virial pressure, extent.

use crate::state::State;
use rayon::prelude::*;

/// Sums of r_ij^α F_ij^β over all pair forces and of m v^α v^β, as [xx, xy, yx, yy].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Virial {
    pub pair: [f64; 4],
    pub kinetic: [f64; 4],
}

impl Virial {
    /// P = (tr W + tr K) / (2A) in 2D.
    pub fn pressure(&self, area: f64) -> f64 {
        (self.pair[0] + self.pair[3] + self.kinetic[0] + self.kinetic[3]) / (2.0 * area)
    }
}

fn add4(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

fn outer(r: [f64; 2], f: [f64; 2]) -> [f64; 4] {
    [r[0] * f[0], r[0] * f[1], r[1] * f[0], r[1] * f[1]]
}

const CHUNK: usize = 4096;

/// Fixed-size chunks summed in order: the same bits on any number of threads.
fn chunked_sum<F: Fn(usize) -> [f64; 4] + Sync>(n: usize, f: F) -> [f64; 4] {
    let parts: Vec<[f64; 4]> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).fold([0.0; 4], |acc, k| add4(acc, f(k))))
        .collect();
    parts.into_iter().fold([0.0; 4], add4)
}

/// Total virial of the current forces; kinetic part relative to the mean velocity.
pub fn virial(sim: &crate::Simulation) -> Virial {
    let w = per_particle_virial(sim);
    let pair = chunked_sum(w.len(), |i| w[i]);
    let st = &sim.state;
    let vm = mean_velocity(st);
    let vel = &st.particles.vel;
    let mass = sim.params.mass;
    let kinetic = chunked_sum(vel.len(), |i| {
        let u = [vel[i][0] - vm[0], vel[i][1] - vm[1]];
        let k = outer(u, u);
        [mass * k[0], mass * k[1], mass * k[2], mass * k[3]]
    });
    Virial { pair, kinetic }
}

pub fn mean_velocity(state: &State) -> [f64; 2] {
    let vel = &state.particles.vel;
    let n = vel.len().max(1) as f64;
    let s = chunked_sum(vel.len(), |i| [vel[i][0], vel[i][1], 0.0, 0.0]);
    [s[0] / n, s[1] / n]
}

/// k_B T from the velocity fluctuations: Σ m |v − v̄|² / (2 (N − 1)) in 2D.
pub fn kinetic_temperature(state: &State, mass: f64) -> f64 {
    let n = state.particles.len();
    if n < 2 {
        return 0.0;
    }
    let vm = mean_velocity(state);
    let vel = &state.particles.vel;
    let s = chunked_sum(n, |i| {
        let u = [vel[i][0] - vm[0], vel[i][1] - vm[1]];
        [u[0] * u[0] + u[1] * u[1], 0.0, 0.0, 0.0]
    });
    mass * s[0] / (2.0 * (n as f64 - 1.0))
}

/// Size of the tissue: the box area (bulk), L_y·(x_max − x_min) (strip) or the disk of
/// the same radius of gyration, R = √2·R_g (colony); returns (extent, area).
pub fn extent(state: &State) -> (f64, f64) {
    let pos = &state.particles.pos;
    let n = pos.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    match state.sim_box.l {
        [Some(lx), Some(ly)] => (lx, lx * ly),
        [None, Some(ly)] => {
            let (lo, hi) = pos
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p[0]), b.max(p[0]))
                });
            let w = hi - lo + 1.0;
            (w, w * ly)
        }
        _ => {
            let c = pos
                .iter()
                .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
            let c = [c[0] / n as f64, c[1] / n as f64];
            let rg2 = pos
                .iter()
                .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
                .sum::<f64>()
                / n as f64;
            let r = (2.0 * rg2).sqrt() + 0.5;
            (r, std::f64::consts::PI * r * r)
        }
    }
}

/// Per-particle pair virial W_i = ½ Σ_j r_ij ⊗ F_ij as [xx, xy, yx, yy], over all pair
/// forces (ELJ, growth, pair dissipative and random) of the current state: F^C and F^R
/// at the positions, keyed by the state's step, F^D with its velocities — exactly the
/// forces the last step applied. A loaded state needs [`crate::Simulation::prepare`].
pub fn per_particle_virial(sim: &crate::Simulation) -> Vec<[f64; 4]> {
    let st = &sim.state;
    let k = sim.kernel();
    let view = crate::forces::PairView {
        pos: &st.particles.pos,
        vel: &st.particles.vel,
        ids: &st.particles.id,
        bx: &st.sim_box,
    };
    let cells = &st.cells;
    let buf = &sim.buf;
    let cell_of = &st.particles.cell;
    let pos = view.pos;
    let mut w: Vec<[f64; 4]> = (0..st.particles.len())
        .into_par_iter()
        .map(|i| {
            let c = cell_of[i] as usize;
            let (a, b) = (cells.a[c] as usize, cells.b[c] as usize);
            let r = st
                .sim_box
                .min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
            let f = [
                buf.cell_cr[c][0] + buf.cell_d[c][0],
                buf.cell_cr[c][1] + buf.cell_d[c][1],
            ];
            outer([0.5 * r[0], 0.5 * r[1]], f)
        })
        .collect();
    let sw = crate::forces::Shared::new(&mut w);
    let step = st.step;
    sim.nlist.for_each_group(|i, js, _, _| {
        for p in js {
            let j = p[1] as usize;
            if let Some(pf) = k.pair(&view, i, j, step, true) {
                let f = [pf.cr[0] + pf.d[0], pf.cr[1] + pf.d[1]];
                let h = outer([0.5 * pf.r[0], 0.5 * pf.r[1]], f);
                // SAFETY: for_each_group never runs two groups sharing a particle at once.
                unsafe {
                    let wi = sw.at(i);
                    *wi = add4(*wi, h);
                    let wj = sw.at(j);
                    *wj = add4(*wj, h);
                }
            }
        }
    });
    w
}
