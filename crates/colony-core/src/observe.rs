//! Scalar observables of the time series: kinetic temperature, virial pressure, extent.
//! Those that need the forces (virial, potential energy, force parts) are methods of
//! [`crate::Simulation`], computed by its backend.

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

pub fn add4(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

pub fn outer(r: [f64; 2], f: [f64; 2]) -> [f64; 4] {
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

/// The total virial from per-particle pair virials `w`; the kinetic part relative to
/// the mean velocity.
pub fn total_virial(st: &State, mass: f64, w: &[[f64; 4]]) -> Virial {
    let pair = chunked_sum(w.len(), |i| w[i]);
    let vm = mean_velocity(st);
    let vel = &st.particles.vel;
    let kinetic = chunked_sum(vel.len(), |i| {
        let u = [vel[i][0] - vm[0], vel[i][1] - vm[1]];
        let k = outer(u, u);
        [mass * k[0], mass * k[1], mass * k[2], mass * k[3]]
    });
    Virial { pair, kinetic }
}

/// The pair virial of given pair forces: Σ r ⊗ F, [xx, xy, yx, yy].
pub fn pair_virial(terms: impl Iterator<Item = ([f64; 2], [f64; 2])>) -> [f64; 4] {
    terms.fold([0.0; 4], |acc, (r, f)| add4(acc, outer(r, f)))
}

pub fn mean_velocity(state: &State) -> [f64; 2] {
    let vel = &state.particles.vel;
    let n = vel.len().max(1) as f64;
    let s = chunked_sum(vel.len(), |i| [vel[i][0], vel[i][1], 0.0, 0.0]);
    [s[0] / n, s[1] / n]
}

/// k_B T from the velocity fluctuations: Σ m |v − v̄|² / (2 (N − 1)) in 2D.
///
/// ```
/// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
/// sim.edit_state(|st| {
///     st.particles.vel[0] = [1.0, 0.0];
///     st.particles.vel[1] = [-1.0, 0.0];
/// })
/// .unwrap();
/// // Σ m |v − v̄|² / (2 (N − 1)) = 2 / 2.
/// assert_eq!(colony_core::observe::kinetic_temperature(sim.state(), 1.0), 1.0);
/// ```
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
