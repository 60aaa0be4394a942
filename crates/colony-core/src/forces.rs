//! Forces of MODEL.md section 3. Pair forces are computed once per pair into per-pair
//! buffers and then gathered per particle in a fixed order, so the result does not
//! depend on the number of threads.

use crate::config::Params;
use crate::neighbor::NeighborList;
use crate::rng::{self, Purpose};
use crate::state::State;
use rayon::prelude::*;

/// Extended Lennard-Jones: LJ core, flat plateau of width σ̄, LJ tail shifted by σ̄.
pub mod elj {
    /// r_m = 2^(1/6) σ, the LJ minimum.
    pub const R_M: f64 = 1.122_462_048_309_373;

    #[inline]
    fn lj_force(s: f64, eps: f64) -> f64 {
        let s2 = 1.0 / (s * s);
        let s6 = s2 * s2 * s2;
        24.0 * eps * s6 * (2.0 * s6 - 1.0) / s
    }

    #[inline]
    fn lj_energy(s: f64, eps: f64) -> f64 {
        let s6 = 1.0 / (s * s).powi(3);
        4.0 * eps * (s6 * s6 - s6)
    }

    /// Force magnitude −dV/dr (positive = repulsive) at distance r.
    #[inline]
    pub fn force(r: f64, eps: f64, sigma_bar: f64) -> f64 {
        if r < R_M {
            lj_force(r, eps)
        } else if r < R_M + sigma_bar {
            0.0
        } else {
            lj_force(r - sigma_bar, eps)
        }
    }

    /// Potential V(r) (not shifted at the cutoff).
    pub fn energy(r: f64, eps: f64, sigma_bar: f64) -> f64 {
        if r < R_M {
            lj_energy(r, eps)
        } else if r < R_M + sigma_bar {
            -eps
        } else {
            lj_energy(r - sigma_bar, eps)
        }
    }

    /// d²V/dr², for the time-step check.
    pub fn curvature(r: f64, eps: f64, sigma_bar: f64) -> f64 {
        let s = if r < R_M { r } else { (r - sigma_bar).max(R_M) };
        4.0 * eps * (156.0 * s.powi(-14) - 42.0 * s.powi(-8))
    }
}

/// Per-pair and per-particle force buffers.
#[derive(Default, Clone)]
pub struct ForceBuffers {
    /// Conservative + random force of each listed pair, on its first particle.
    pub pair_cr: Vec<[f64; 2]>,
    /// Dissipative force of each listed pair, on its first particle.
    pub pair_d: Vec<[f64; 2]>,
    /// Within-cell force on particle a (growth + random) and dissipative.
    pub cell_cr: Vec<[f64; 2]>,
    pub cell_d: Vec<[f64; 2]>,
    /// Polarity unit vector per cell.
    pub cell_p: Vec<[f64; 2]>,
}

/// Constants of the pair kernels, precomputed once.
#[derive(Clone, Copy)]
pub struct Kernel {
    pub eps: f64,
    pub sigma_bar: f64,
    pub r_pp: f64,
    pub rpp2: f64,
    pub gamma_t: f64,
    pub gamma_c: f64,
    pub gamma_b: f64,
    /// sqrt(2 γ k_BT / Δt) amplitudes.
    pub amp_t: f64,
    pub amp_c: f64,
    pub amp_b: f64,
    pub g: f64,
    pub f_mot: f64,
    pub seed: u32,
}

impl Kernel {
    pub fn new(p: &Params) -> Self {
        let amp = |g: f64| (2.0 * g * p.kbt / p.dt).sqrt();
        Kernel {
            eps: p.epsilon,
            sigma_bar: p.sigma_bar,
            r_pp: p.r_pp,
            rpp2: p.r_pp * p.r_pp,
            gamma_t: p.gamma_t,
            gamma_c: p.gamma_c,
            gamma_b: p.gamma_b,
            amp_t: amp(p.gamma_t),
            amp_c: amp(p.gamma_c),
            amp_b: amp(p.gamma_b),
            g: if p.growth { p.g } else { 0.0 },
            f_mot: p.gamma_b * p.v0,
            seed: p.seed,
        }
    }
}

/// Which parts to (re)compute: step 3 of DPD-VV computes all, step 5 only dissipative.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    All,
    Dissipative,
}

const CHUNK: usize = 2048;

/// Computes per-particle forces `f_cr` and `f_d` of the state, random numbers keyed by `key_step`.
pub fn compute(state: &mut State, nl: &NeighborList, buf: &mut ForceBuffers, k: &Kernel, key_step: u64, pass: Pass) {
    let n_pairs = nl.pairs.len();
    buf.pair_cr.resize(n_pairs, [0.0; 2]);
    buf.pair_d.resize(n_pairs, [0.0; 2]);
    let nc = state.cells.len();
    buf.cell_cr.resize(nc, [0.0; 2]);
    buf.cell_d.resize(nc, [0.0; 2]);
    buf.cell_p.resize(nc, [0.0; 2]);
    let parts = &mut state.particles;
    let (pos, vel, ids, cell_of) = (&parts.pos, &parts.vel, &parts.id, &parts.cell);
    let (f_cr_out, f_d_out) = (&mut parts.f_cr, &mut parts.f_d);
    let bx = &state.sim_box;

    // Pairs between cells.
    let pairs = &nl.pairs;
    match pass {
        Pass::All => {
            buf.pair_cr
                .par_chunks_mut(CHUNK)
                .zip(buf.pair_d.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(c, (fcr, fd))| {
                    let base = c * CHUNK;
                    for (o, (cr, d)) in fcr.iter_mut().zip(fd.iter_mut()).enumerate() {
                        let [i, j] = pairs[base + o];
                        let (i, j) = (i as usize, j as usize);
                        let dr = bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
                        let r2 = dr[0] * dr[0] + dr[1] * dr[1];
                        if r2 >= k.rpp2 {
                            *cr = [0.0; 2];
                            *d = [0.0; 2];
                            continue;
                        }
                        let r = r2.sqrt();
                        let e = [dr[0] / r, dr[1] / r];
                        let w = 1.0 - r / k.r_pp;
                        let ev = e[0] * (vel[i][0] - vel[j][0]) + e[1] * (vel[i][1] - vel[j][1]);
                        let xi = rng::pair_normal(k.seed, key_step, ids[i], ids[j]);
                        let f = elj::force(r, k.eps, k.sigma_bar) + k.amp_t * w * xi;
                        *cr = [f * e[0], f * e[1]];
                        let fdm = -k.gamma_t * w * w * ev;
                        *d = [fdm * e[0], fdm * e[1]];
                    }
                });
        }
        Pass::Dissipative => {
            buf.pair_d.par_chunks_mut(CHUNK).enumerate().for_each(|(c, fd)| {
                let base = c * CHUNK;
                for (o, d) in fd.iter_mut().enumerate() {
                    let [i, j] = pairs[base + o];
                    let (i, j) = (i as usize, j as usize);
                    let dr = bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
                    let r2 = dr[0] * dr[0] + dr[1] * dr[1];
                    if r2 >= k.rpp2 {
                        *d = [0.0; 2];
                        continue;
                    }
                    let r = r2.sqrt();
                    let e = [dr[0] / r, dr[1] / r];
                    let w = 1.0 - r / k.r_pp;
                    let ev = e[0] * (vel[i][0] - vel[j][0]) + e[1] * (vel[i][1] - vel[j][1]);
                    let fdm = -k.gamma_t * w * w * ev;
                    *d = [fdm * e[0], fdm * e[1]];
                }
            });
        }
    }

    // Within cells: growth, dissipative (weight 1) and random, no cutoff.
    let cells = &state.cells;
    buf.cell_cr
        .par_iter_mut()
        .zip(buf.cell_d.par_iter_mut())
        .zip(buf.cell_p.par_iter_mut())
        .enumerate()
        .for_each(|(c, ((cr, d), p))| {
            let (a, b) = (cells.a[c] as usize, cells.b[c] as usize);
            let dr = bx.min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
            let r = (dr[0] * dr[0] + dr[1] * dr[1]).sqrt();
            let e = if r > 0.0 { [dr[0] / r, dr[1] / r] } else { [1.0, 0.0] };
            let ev = e[0] * (vel[a][0] - vel[b][0]) + e[1] * (vel[a][1] - vel[b][1]);
            let fdm = -k.gamma_c * ev;
            *d = [fdm * e[0], fdm * e[1]];
            if pass == Pass::All {
                let xi = rng::pair_normal_purpose(k.seed, key_step, Purpose::CellNoise, ids[a], ids[b]);
                let f = k.g + k.amp_c * xi;
                *cr = [f * e[0], f * e[1]];
                let th = cells.theta[c];
                *p = [th.cos(), th.sin()];
            }
        });

    // Gather per particle in a fixed order: own pairs, then transposed pairs, then cell.
    let (pair_cr, pair_d, cell_cr, cell_d, cell_p) =
        (&buf.pair_cr, &buf.pair_d, &buf.cell_cr, &buf.cell_d, &buf.cell_p);
    let is_a = |i: usize| cells.a[cell_of[i] as usize] as usize == i;
    let gather = |i: usize, src: &[[f64; 2]]| -> [f64; 2] {
        let mut f = [0.0; 2];
        for q in &src[nl.own_range(i)] {
            f[0] += q[0];
            f[1] += q[1];
        }
        for &kk in nl.trans(i) {
            let q = src[kk as usize];
            f[0] -= q[0];
            f[1] -= q[1];
        }
        f
    };
    if pass == Pass::All {
        f_cr_out.par_iter_mut().enumerate().for_each(|(i, out)| {
            let mut f = gather(i, pair_cr);
            let c = cell_of[i] as usize;
            let s = if is_a(i) { 1.0 } else { -1.0 };
            f[0] += s * cell_cr[c][0];
            f[1] += s * cell_cr[c][1];
            if k.amp_b > 0.0 {
                let xi = rng::particle_normal2(k.seed, key_step, ids[i]);
                f[0] += k.amp_b * xi[0];
                f[1] += k.amp_b * xi[1];
            }
            f[0] += k.f_mot * cell_p[c][0];
            f[1] += k.f_mot * cell_p[c][1];
            *out = f;
        });
    }
    f_d_out.par_iter_mut().enumerate().for_each(|(i, out)| {
        let mut f = gather(i, pair_d);
        let c = cell_of[i] as usize;
        let s = if is_a(i) { 1.0 } else { -1.0 };
        f[0] += s * cell_d[c][0] - k.gamma_b * vel[i][0];
        f[1] += s * cell_d[c][1] - k.gamma_b * vel[i][1];
        *out = f;
    });
}
