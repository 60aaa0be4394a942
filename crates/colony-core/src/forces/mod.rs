//! Forces of MODEL.md section 3. Pair forces are computed once per pair into per-pair
//! buffers and then gathered per particle in a fixed order, so the result does not
//! depend on the number of threads.

use crate::PAR_MIN;
use crate::config::Params;
use crate::geometry::SimBox;
use crate::neighbor::{NeighborList, for_each_group as nl_for_each_group, for_each_stripe};
use crate::rng::{self, Purpose};
use crate::state::State;
use rayon::prelude::*;

mod batch;
pub use batch::Isa;

/// Extended Lennard-Jones: LJ core, flat plateau of width σ̄, LJ tail shifted by σ̄.
pub mod elj {
    /// r_m = 2^(1/6) σ, the LJ minimum.
    pub const R_M: f64 = 1.122_462_048_309_373;

    /// LJ force magnitude from 1/s (one division fewer when 1/r is known).
    #[inline]
    fn lj_force_inv(inv_s: f64, eps: f64) -> f64 {
        let s2 = inv_s * inv_s;
        let s6 = s2 * s2 * s2;
        24.0 * eps * s6 * (2.0 * s6 - 1.0) * inv_s
    }

    #[inline]
    fn lj_energy(s: f64, eps: f64) -> f64 {
        let s6 = 1.0 / (s * s).powi(3);
        4.0 * eps * (s6 * s6 - s6)
    }

    /// Force magnitude −dV/dr (positive = repulsive) at distance r.
    #[inline]
    pub fn force(r: f64, eps: f64, sigma_bar: f64) -> f64 {
        force_inv(r, 1.0 / r, eps, sigma_bar)
    }

    /// [`force`] given 1/r as well. Selects instead of branches: r is random from pair
    /// to pair, so branches would mispredict.
    #[inline]
    pub fn force_inv(r: f64, inv_r: f64, eps: f64, sigma_bar: f64) -> f64 {
        let tail = r >= R_M + sigma_bar;
        let inv_t = 1.0 / (r - sigma_bar);
        let f = lj_force_inv(if tail { inv_t } else { inv_r }, eps);
        if r < R_M || tail { f } else { 0.0 }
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

/// Per-cell force buffers (the within-cell pair and the polarity).
#[derive(Default, Clone)]
pub struct ForceBuffers {
    /// Within-cell force on particle a: growth + random, and dissipative.
    pub cell_cr: Vec<[f64; 2]>,
    pub cell_d: Vec<[f64; 2]>,
    /// Polarity unit vector per cell.
    pub cell_p: Vec<[f64; 2]>,
}

/// Constants of the pair kernels, precomputed once.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub eps: f64,
    pub sigma_bar: f64,
    pub r_pp: f64,
    pub rpp2: f64,
    pub inv_rpp: f64,
    pub gamma_t: f64,
    pub sqrt_gamma_t: f64,
    pub gamma_c: f64,
    pub gamma_b: f64,
    /// sqrt(2 γ k_BT / Δt) amplitudes.
    pub amp_t: f64,
    pub amp_c: f64,
    pub amp_b: f64,
    pub g: f64,
    pub f_mot: f64,
    pub seed: u32,
    /// Build of the batched pair pass (speed only: every build gives the same bits).
    pub isa: Isa,
}

impl Kernel {
    pub fn new(p: &Params) -> Self {
        let amp = |g: f64| (2.0 * g * p.kbt / p.dt).sqrt();
        Kernel {
            eps: p.epsilon,
            sigma_bar: p.sigma_bar,
            r_pp: p.r_pp,
            rpp2: p.r_pp * p.r_pp,
            inv_rpp: 1.0 / p.r_pp,
            gamma_t: p.gamma_t,
            sqrt_gamma_t: p.gamma_t.sqrt(),
            gamma_c: p.gamma_c,
            gamma_b: p.gamma_b,
            amp_t: amp(p.gamma_t),
            amp_c: amp(p.gamma_c),
            amp_b: amp(p.gamma_b),
            g: if p.growth { p.g } else { 0.0 },
            f_mot: p.gamma_b * p.v0,
            seed: p.seed,
            isa: Isa::detect(),
        }
    }
}

/// Which parts to (re)compute: step 3 of DPD-VV computes all, step 5 only dissipative;
/// after events, `Dirty` recomputes all forces of the particles the events touched.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    All,
    Dissipative,
    Dirty,
}

/// Read-only view of what the pair kernels need.
#[derive(Clone, Copy)]
pub struct PairView<'a> {
    pub pos: &'a [[f64; 2]],
    pub vel: &'a [[f64; 2]],
    pub ids: &'a [u64],
    pub bx: &'a SimBox,
}

/// A pair between two cells: separation r_ij and the forces on i.
pub struct PairForce {
    pub r: [f64; 2],
    pub cr: [f64; 2],
    pub d: [f64; 2],
    /// q = √γ_t·w·e: F^D = −(q·v_ij) q with other velocities (DPD-VV step 5).
    pub q: [f64; 2],
    /// The random part of `cr`, sqrt(2γ_t k_BT/Δt)·w·ξ_ij·e, for measurements that
    /// leave the noise out (zero with `all = false`).
    pub random: [f64; 2],
}

impl Kernel {
    /// ELJ + pair DPD on i from j; `None` beyond R_PP. With `all = false` only F^D.
    #[inline(always)]
    pub fn pair(
        &self,
        v: &PairView,
        i: usize,
        j: usize,
        key_step: u64,
        all: bool,
    ) -> Option<PairForce> {
        let (pos, vel) = (v.pos, v.vel);
        let dr =
            v.bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
        let r2 = dr[0] * dr[0] + dr[1] * dr[1];
        if r2 >= self.rpp2 {
            return None;
        }
        let r = r2.sqrt();
        let inv_r = 1.0 / r;
        let e = [dr[0] * inv_r, dr[1] * inv_r];
        let w = 1.0 - r * self.inv_rpp;
        let ev = e[0] * (vel[i][0] - vel[j][0]) + e[1] * (vel[i][1] - vel[j][1]);
        let c = self.gamma_t * w * w;
        let fdm = -c * ev;
        let (cr, random) = if all {
            let xi = rng::pair_normal(self.seed, key_step, v.ids[i], v.ids[j]);
            let fr = self.amp_t * w * xi;
            let f = elj::force_inv(r, inv_r, self.eps, self.sigma_bar) + fr;
            ([f * e[0], f * e[1]], [fr * e[0], fr * e[1]])
        } else {
            ([0.0; 2], [0.0; 2])
        };
        Some(PairForce {
            r: dr,
            cr,
            random,
            d: [fdm * e[0], fdm * e[1]],
            q: [self.sqrt_gamma_t * w * e[0], self.sqrt_gamma_t * w * e[1]],
        })
    }
}

/// Shared mutable access to per-particle arrays for the striped pair loop, which
/// guarantees that concurrent pairs never touch the same particle.
#[derive(Clone, Copy)]
pub struct Shared<T>(*mut T);
unsafe impl<T: Send> Send for Shared<T> {}
unsafe impl<T: Send> Sync for Shared<T> {}
impl<T> Shared<T> {
    pub fn new(s: &mut [T]) -> Self {
        Shared(s.as_mut_ptr())
    }
    /// # Safety
    /// `i` must be in bounds and no other thread may access element `i` meanwhile.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn at(&self, i: usize) -> &mut T {
        unsafe { &mut *self.0.add(i) }
    }
}

/// Within-cell pair (growth, dissipative with weight 1, random), no cutoff: force on a.
/// `xi` draws the pair's number (only with `all`).
#[inline(always)]
fn cell_pair(
    k: &Kernel,
    v: &PairView,
    a: usize,
    b: usize,
    all: bool,
    xi: impl FnOnce() -> f64,
) -> ([f64; 2], [f64; 2]) {
    let (pos, vel) = (v.pos, v.vel);
    let dr =
        v.bx.min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
    let r = (dr[0] * dr[0] + dr[1] * dr[1]).sqrt();
    let e = if r > 0.0 {
        [dr[0] / r, dr[1] / r]
    } else {
        [1.0, 0.0]
    };
    let ev = e[0] * (vel[a][0] - vel[b][0]) + e[1] * (vel[a][1] - vel[b][1]);
    let fdm = -k.gamma_c * ev;
    let cr = if all {
        let f = k.g + k.amp_c * xi();
        [f * e[0], f * e[1]]
    } else {
        [0.0; 2]
    };
    (cr, [fdm * e[0], fdm * e[1]])
}

/// The polarity unit vector, or zero without motility (it only enters as γ_b v0 p, and
/// sin/cos of every cell is a few percent of a step).
#[inline(always)]
fn polarity(k: &Kernel, theta: f64) -> [f64; 2] {
    if k.f_mot != 0.0 {
        let (s, c) = theta.sin_cos();
        [c, s]
    } else {
        [0.0; 2]
    }
}

/// Per-particle terms of particle i of cell c: its share of the cell pair, substrate
/// friction and (with `all`) substrate noise from `xi` and motility. Returns (F^CR, F^D).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn own_terms(
    k: &Kernel,
    v: &PairView,
    i: usize,
    sign: f64,
    cell: ([f64; 2], [f64; 2], [f64; 2]),
    all: bool,
    xi: impl FnOnce() -> [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let (cell_cr, cell_d, cell_p) = cell;
    let d = [
        sign * cell_d[0] - k.gamma_b * v.vel[i][0],
        sign * cell_d[1] - k.gamma_b * v.vel[i][1],
    ];
    let mut f = [0.0; 2];
    if all {
        f = [sign * cell_cr[0], sign * cell_cr[1]];
        if k.amp_b > 0.0 {
            let xi = xi();
            f[0] += k.amp_b * xi[0];
            f[1] += k.amp_b * xi[1];
        }
        f[0] += k.f_mot * cell_p[0];
        f[1] += k.f_mot * cell_p[1];
    }
    (f, d)
}

/// Computes per-particle forces `f_cr` (Pass::All) and `f_d`, random numbers keyed by
/// `key_step`. Per particle the terms are summed in a fixed order: own terms, then pairs
/// stripe by stripe.
pub fn compute(
    state: &mut State,
    nl: &mut NeighborList,
    buf: &mut ForceBuffers,
    k: &Kernel,
    key_step: u64,
    pass: Pass,
) {
    // `all`: conservative and random parts too; `dirty`: only particles events touched.
    let all = pass != Pass::Dissipative;
    let only_dirty = pass == Pass::Dirty;
    let nc = state.cells.len();
    buf.cell_cr.resize(nc, [0.0; 2]);
    buf.cell_d.resize(nc, [0.0; 2]);
    buf.cell_p.resize(nc, [0.0; 2]);
    let parts = &mut state.particles;
    let view = PairView {
        pos: &parts.pos,
        vel: &parts.vel,
        ids: &parts.id,
        bx: &state.sim_box,
    };
    let cells = &state.cells;
    let cell_of = &parts.cell;
    let dirty = &nl.dirty;
    let (f_cr, f_d) = (&mut parts.f_cr, &mut parts.f_d);
    let sign = |i: usize, c: usize| if cells.a[c] as usize == i { 1.0 } else { -1.0 };
    // The full pass of a batched kernel seeds the random streams a block at a time;
    // the reference and the dirty pass draw them one by one (the same numbers).
    let batched = pass == Pass::All && k.isa != Isa::Reference;
    let ids = view.ids;
    // Cells are renumbered by events, so their buffers are redone in every pass (in a
    // dirty pass, those of the cells it will read).
    buf.cell_cr
        .par_chunks_mut(batch::B)
        .zip(buf.cell_d.par_chunks_mut(batch::B))
        .zip(buf.cell_p.par_chunks_mut(batch::B))
        .enumerate()
        .with_min_len(PAR_MIN / batch::B)
        .for_each(|(blk, ((cr, d), p))| {
            let c0 = blk * batch::B;
            let ends = |c: usize| (cells.a[c] as usize, cells.b[c] as usize);
            let st = batched.then(|| {
                let mut index = [0u64; batch::B];
                for (l, x) in index.iter_mut().enumerate().take(cr.len()) {
                    let (a, b) = ends(c0 + l);
                    *x = rng::pair_index(ids[a], ids[b]);
                }
                // SAFETY: Kernel::isa is one this CPU runs.
                unsafe { batch::streams(k.isa, k.seed, key_step, Purpose::CellNoise, &index) }
            });
            for l in 0..cr.len() {
                let c = c0 + l;
                let (a, b) = ends(c);
                if only_dirty && !dirty[a] && !dirty[b] {
                    // Read only for dirty particles until the next full pass.
                    continue;
                }
                let (fcr, fd) = cell_pair(k, &view, a, b, all, || match &st {
                    Some(st) => st.lane(l).normal(),
                    None => rng::pair_normal_purpose(
                        k.seed,
                        key_step,
                        Purpose::CellNoise,
                        ids[a],
                        ids[b],
                    ),
                });
                d[l] = fd;
                if all {
                    cr[l] = fcr;
                    p[l] = polarity(k, cells.theta[c]);
                }
            }
        });
    // Own terms of each particle: its cell pair, substrate friction and noise, motility.
    let (cell_cr, cell_d, cell_p) = (&buf.cell_cr, &buf.cell_d, &buf.cell_p);
    f_cr.par_chunks_mut(batch::B)
        .zip(f_d.par_chunks_mut(batch::B))
        .enumerate()
        .with_min_len(PAR_MIN / batch::B)
        .for_each(|(blk, (cr, d))| {
            let i0 = blk * batch::B;
            let st = batched.then(|| {
                let mut index = [0u64; batch::B];
                index[..cr.len()].copy_from_slice(&ids[i0..i0 + cr.len()]);
                // SAFETY: as above.
                unsafe { batch::streams(k.isa, k.seed, key_step, Purpose::SubstrateNoise, &index) }
            });
            for l in 0..cr.len() {
                let i = i0 + l;
                if only_dirty && !dirty[i] {
                    continue;
                }
                let c = cell_of[i] as usize;
                let cell = (cell_cr[c], cell_d[c], cell_p[c]);
                let (fcr, fd) = own_terms(k, &view, i, sign(i, c), cell, all, || match &st {
                    Some(st) => st.lane(l).normal2(),
                    None => rng::particle_normal2(k.seed, key_step, ids[i]),
                });
                d[l] = fd;
                if all {
                    cr[l] = fcr;
                }
            }
        });
    // Pairs between cells, Newton's third law through the striped loop; the force on i
    // is summed in registers, pair by pair in list order.
    let (pcr, pd) = (Shared::new(f_cr), Shared::new(f_d));
    let independent = nl.independent();
    // A dirty pass visits only the stripes that can hold pairs of dirty particles.
    let mask = only_dirty
        .then(|| nl.stripes_of((0..nl.dirty.len() as u32).filter(|&i| nl.dirty[i as usize])));
    let (stripes, pair_e, dirty) = (&nl.stripes, &mut nl.pair_e, &nl.dirty);
    if all {
        pair_e.resize_with(stripes.len(), Vec::new);
        for (e, st) in pair_e.iter_mut().zip(stripes) {
            e.resize(st.len(), [0.0; 2]);
        }
        let pe = Shared::new(pair_e);
        if !only_dirty && k.isa != Isa::Reference {
            for_each_stripe(stripes, independent, None, |s| {
                // SAFETY: a stripe is processed by one task at a time, and stripes
                // running together share no particle (for_each_stripe).
                unsafe {
                    let out = batch::StripeOut {
                        f_cr: pcr,
                        f_d: pd,
                        pair_e: pe.at(s),
                    };
                    batch::stripe_all(k.isa, k, &view, &stripes[s], key_step, out);
                }
            });
            return;
        }
        // With `only_dirty`, a pair adds to its dirty ends only: the other end's force
        // already holds this unchanged pair (it would be dirty if the pair were new).
        let write = |i: usize| !only_dirty || dirty[i];
        nl_for_each_group(
            stripes,
            independent,
            mask.as_deref(),
            |i, js, stripe, off| {
                let (mut ci, mut di) = ([0.0; 2], [0.0; 2]);
                let wi = write(i);
                // SAFETY: a stripe is processed by one task at a time.
                let pe_s = unsafe { pe.at(stripe) };
                for (o, p) in js.iter().enumerate() {
                    let j = p[1] as usize;
                    let wj = write(j);
                    if !wi && !wj {
                        continue;
                    }
                    let slot = &mut pe_s[off + o];
                    match k.pair(&view, i, j, key_step, true) {
                        Some(pf) => {
                            *slot = pf.q;
                            di[0] += pf.d[0];
                            di[1] += pf.d[1];
                            ci[0] += pf.cr[0];
                            ci[1] += pf.cr[1];
                            if wj {
                                // SAFETY: for_each_group never runs two groups sharing a particle.
                                unsafe {
                                    let dj = pd.at(j);
                                    dj[0] -= pf.d[0];
                                    dj[1] -= pf.d[1];
                                    let cj = pcr.at(j);
                                    cj[0] -= pf.cr[0];
                                    cj[1] -= pf.cr[1];
                                }
                            }
                        }
                        None => *slot = [0.0; 2],
                    }
                }
                if wi {
                    // SAFETY: as above; i belongs to this group only.
                    unsafe {
                        let d = pd.at(i);
                        d[0] += di[0];
                        d[1] += di[1];
                        let c = pcr.at(i);
                        c[0] += ci[0];
                        c[1] += ci[1];
                    }
                }
            },
        );
    } else {
        let pe = &*pair_e;
        let vel = view.vel;
        nl_for_each_group(
            stripes,
            independent,
            mask.as_deref(),
            |i, js, stripe, off| {
                let mut di = [0.0; 2];
                let pe_s = &pe[stripe];
                for (o, p) in js.iter().enumerate() {
                    let j = p[1] as usize;
                    let [qx, qy] = pe_s[off + o];
                    let qv = qx * (vel[i][0] - vel[j][0]) + qy * (vel[i][1] - vel[j][1]);
                    let fd = [-qv * qx, -qv * qy];
                    di[0] += fd[0];
                    di[1] += fd[1];
                    // SAFETY: for_each_group never runs two groups sharing a particle.
                    unsafe {
                        let dj = pd.at(j);
                        dj[0] -= fd[0];
                        dj[1] -= fd[1];
                    }
                }
                // SAFETY: as above.
                unsafe {
                    let d = pd.at(i);
                    d[0] += di[0];
                    d[1] += di[1];
                }
            },
        );
    }
}
