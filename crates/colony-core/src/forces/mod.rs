//! Forces of the model document (docs/model.md §3), one file per term: [`elj`] adhesion,
//! `dpd` thermostat between cells, [`growth`] within a cell, `substrate` friction and
//! noise, `motility`. Each term is written once; the drivers (`pass` per pair, `batch` a
//! block of pairs at a time) and the measurements ([`terms`]) call the same functions.
//!
//! Pair forces are summed per particle in a fixed order (own terms, then pairs stripe
//! by stripe), so the result does not depend on the number of threads.

pub(crate) mod batch;
pub(crate) mod dpd;
pub mod elj;
pub mod growth;
#[doc(hidden)]
pub mod laws;
pub(crate) mod motility;
mod pass;
pub(crate) mod substrate;
pub mod terms;

pub use batch::Isa;

/// Lanes of [`streams`].
pub(crate) const STREAM_BLOCK: usize = batch::B;

/// [`crate::rng::Streams::new`] for a block of [`STREAM_BLOCK`] objects, in the build
/// for the widest vectors this CPU has (the numbers do not depend on it).
pub(crate) fn streams(
    seed: u32,
    step: u64,
    purpose: crate::rng::Purpose,
    index: &[u64; STREAM_BLOCK],
) -> crate::rng::Streams<STREAM_BLOCK> {
    // SAFETY: `Isa::detect` picks a build this CPU runs.
    unsafe { batch::streams(Isa::detect(), seed, step, purpose, index) }
}
pub(crate) use pass::{Pass, compute};
pub use terms::{PairKind, PairTerm, ParticleTerm};

/// The force laws in WGSL, `(file, source)`, each beside its Rust twin (`elj.wgsl` next to
/// `elj.rs`, ...; dpd.wgsl calls elj.wgsl's `elj_force`): the GPU backend puts them in
/// front of its kernels, and its per-law test (colony-gpu's tests/laws.rs) evaluates each
/// on the device against its Rust twin, reached through [`laws`].
#[doc(hidden)]
pub const WGSL_LAWS: &[(&str, &str)] = &[
    ("elj.wgsl", include_str!("elj.wgsl")),
    ("dpd.wgsl", include_str!("dpd.wgsl")),
    ("growth.wgsl", include_str!("growth.wgsl")),
    ("substrate.wgsl", include_str!("substrate.wgsl")),
    ("motility.wgsl", include_str!("motility.wgsl")),
];

use crate::config::Params;
use crate::geometry::SimBox;
use std::sync::Arc;

/// A force on every particle that depends on its own position, id and cell polarity
/// (not on velocities: those enter the dissipative pass). Added after the model's
/// terms; registered with [`crate::Simulation::add_particle_force`]. A new term of this
/// kind needs only its implementation and its registration.
pub trait ParticleForce: Send + Sync + std::fmt::Debug {
    /// Force on the particle.
    fn force(&self, p: &ParticleCtx) -> [f64; 2];
    /// Its potential energy, when the force is conservative (None: active or random).
    fn energy(&self, _p: &ParticleCtx) -> Option<f64> {
        None
    }
}

/// A central, conservative force between particles of different cells, added to ELJ
/// for every pair closer than R_PP (the pair list's cutoff, so the potential should
/// vanish there); registered with [`crate::Simulation::add_pair_potential`]. Both
/// drivers, the virial, the stress and the energy include it. A new pair force of this
/// kind is one implementation (with its WGSL twin for the GPU backend) and its
/// registration: docs/architecture.md has the worked example.
pub trait PairPotential: Send + Sync + std::fmt::Debug {
    /// F(r) = −dU/dr along e_ij = (r_i − r_j)/r on i (positive pushes i from j).
    fn force(&self, r: f64) -> f64;
    /// U(r).
    fn energy(&self, r: f64) -> f64;
    /// The WGSL twin of [`PairPotential::force`] for the GPU backend: the source of one
    /// function `fn <name>(r: f32) -> f32` with no bindings (constants written into the
    /// source). None: the potential runs on the CPU backend only.
    fn wgsl(&self, _name: &str) -> Option<String> {
        None
    }
}

/// What a [`ParticleForce`] may depend on.
#[derive(Clone, Copy, Debug)]
pub struct ParticleCtx {
    pub id: u64,
    pub pos: [f64; 2],
    /// Polarity angle θ of the particle's cell.
    pub theta: f64,
    /// The step whose forces are computed (for counter-based noise).
    pub step: u64,
}

/// Per-cell force buffers (the within-cell pair and the polarity), and the threads that
/// run the passes.
#[derive(Default, Clone, Debug)]
pub(crate) struct ForceBuffers {
    /// Within-cell force on particle a: growth + random, and dissipative.
    pub cell_cr: Vec<[f64; 2]>,
    pub cell_d: Vec<[f64; 2]>,
    /// Polarity unit vector per cell.
    pub cell_p: Vec<[f64; 2]>,
    /// (F^C + F^R, F^D) of each particle side by side during a batched full pass: the
    /// pair scatter then updates a particle with one 32-byte read and write.
    pub f4: Vec<[f64; 4]>,
    pub team: TeamSlot,
    /// Whether the next full pass keeps each listed pair's F^C + F^R in `pair_cr`.
    pub keep_pair_cr: bool,
    /// F^C + F^R of each listed pair in the last full pass (zero beyond the cutoff),
    /// aligned with the list's stripes, for the virial of the step: without it each
    /// virial would draw every pair's random number again.
    pub pair_cr: Vec<Vec<[f64; 2]>>,
    /// `pair_cr` holds the forces of the current positions, step and list.
    pub pair_cr_fresh: bool,
}

/// Fewest particles for which a step uses more than one thread: at 400 particles two
/// threads were no faster than one on a 2-core VM, at 1 000 1.7 times as fast.
pub(crate) const TEAM_MIN: usize = 600;

/// The backend's [`Team`](crate::team::Team), made for the thread count of the rayon pool
/// the pass runs in (none on one thread); a clone starts without one.
#[derive(Default, Debug)]
pub(crate) struct TeamSlot(Option<crate::team::Team>);

impl Clone for TeamSlot {
    fn clone(&self) -> Self {
        TeamSlot(None)
    }
}

impl TeamSlot {
    /// The team for the current rayon pool's thread count, if it has more than one and
    /// the system has `particles` ≥ [`TEAM_MIN`] (below, one thread is as fast).
    pub fn get(&mut self, particles: usize) -> Option<&crate::team::Team> {
        let n = rayon::current_num_threads();
        if n < 2 || particles < TEAM_MIN {
            return None;
        }
        if self.0.as_ref().is_none_or(|t| t.size() != n) {
            self.0 = crate::team::Team::new(n);
        }
        self.0.as_ref()
    }
}

/// Constants of the force terms, derived once from [`Params`]; rebuilt whenever the
/// parameters change.
#[derive(Clone, Debug)]
pub(crate) struct Kernel {
    pub eps: f64,
    pub sigma_bar: f64,
    pub r_pp: f64,
    pub rpp2: f64,
    pub inv_rpp: f64,
    /// ELJ cutoff squared (= rpp2 by default, so the comparison is exact).
    pub relj2: f64,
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
    /// Terms added to the model's (none by default).
    pub extra: Vec<Arc<dyn ParticleForce>>,
    /// Pair potentials added to ELJ (none by default).
    pub pair_added: Vec<Arc<dyn PairPotential>>,
}

impl Kernel {
    pub fn new(p: &Params, isa: Isa) -> Self {
        let d = p.derived();
        Kernel {
            eps: p.epsilon,
            sigma_bar: p.sigma_bar,
            r_pp: p.r_pp,
            rpp2: d.rpp2,
            inv_rpp: d.inv_rpp,
            relj2: d.relj2,
            gamma_t: p.gamma_t,
            sqrt_gamma_t: p.gamma_t.sqrt(),
            gamma_c: p.gamma_c,
            gamma_b: p.gamma_b,
            amp_t: d.amp_t,
            amp_c: d.amp_c,
            amp_b: d.amp_b,
            g: d.g,
            f_mot: d.f_mot,
            seed: p.seed,
            isa,
            extra: Vec::new(),
            pair_added: Vec::new(),
        }
    }

    /// The pair's conservative magnitude: ELJ, then the added potentials in the order
    /// they were registered (both drivers sum them so, keeping their bits equal).
    #[inline(always)]
    pub fn conservative(&self, elj: f64, r: f64) -> f64 {
        let mut f = elj;
        for t in &self.pair_added {
            f += t.force(r);
        }
        f
    }
}

/// Read-only view of what the pair terms need.
#[derive(Clone, Copy)]
pub(crate) struct PairView<'a> {
    pub pos: &'a [[f64; 2]],
    pub vel: &'a [[f64; 2]],
    pub ids: &'a [u64],
    pub bx: &'a SimBox,
}

impl<'a> PairView<'a> {
    pub fn of(st: &'a crate::State) -> Self {
        PairView {
            pos: &st.particles.pos,
            vel: &st.particles.vel,
            ids: &st.particles.id,
            bx: &st.sim_box,
        }
    }
}

/// A pair between two cells: separation r_ij and the forces on i.
pub(crate) struct PairForce {
    pub r: [f64; 2],
    /// F^C + F^R, summed as the drivers store it.
    pub cr: [f64; 2],
    pub d: [f64; 2],
    /// q = √γ_t·w·e: F^D = −(q·v_ij) q with other velocities (DPD-VV step 5).
    pub q: [f64; 2],
    /// The parts of `cr`.
    pub conservative: [f64; 2],
    pub random: [f64; 2],
}

impl Kernel {
    /// r_ij, the pair geometry and v_ij of a pair inside R_PP; None beyond it.
    #[inline(always)]
    fn pair_geometry(
        &self,
        v: &PairView,
        i: usize,
        j: usize,
    ) -> Option<([f64; 2], dpd::PairGeom, [f64; 2])> {
        let (pos, vel) = (v.pos, v.vel);
        let dr =
            v.bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
        let r2 = dr[0] * dr[0] + dr[1] * dr[1];
        if r2 >= self.rpp2 {
            return None;
        }
        let dv = [vel[i][0] - vel[j][0], vel[i][1] - vel[j][1]];
        Some((dr, dpd::geometry(self, dr, r2), dv))
    }

    /// ELJ + pair DPD on i from j, noise keyed by `key_step`; `None` beyond R_PP.
    #[inline(always)]
    pub fn pair(&self, v: &PairView, i: usize, j: usize, key_step: u64) -> Option<PairForce> {
        let (dr, g, dv) = self.pair_geometry(v, i, j)?;
        let m = dpd::magnitudes(self, &g, dv);
        let fc = self.conservative(m.elj, g.r);
        let xi = crate::rng::pair_normal(self.seed, key_step, v.ids[i], v.ids[j]);
        let fr = dpd::random(self, g.w, xi);
        let f = dpd::conservative_random(fc, fr);
        let e = g.e;
        Some(PairForce {
            r: dr,
            cr: [f * e[0], f * e[1]],
            d: [m.dissipative * e[0], m.dissipative * e[1]],
            q: dpd::q(self, g.w, e),
            conservative: [fc * e[0], fc * e[1]],
            random: [fr * e[0], fr * e[1]],
        })
    }

    /// r_ij and F^C + F^R + F^D of a pair, given the F^C + F^R a full pass kept for it:
    /// what [`Self::pair`] gives, with the same bits, without drawing the random number
    /// again. None beyond R_PP.
    #[inline]
    pub(crate) fn pair_total_kept(
        &self,
        v: &PairView,
        i: usize,
        j: usize,
        cr: [f64; 2],
    ) -> Option<([f64; 2], [f64; 2])> {
        let (dr, g, dv) = self.pair_geometry(v, i, j)?;
        let m = dpd::magnitudes(self, &g, dv);
        let d = [m.dissipative * g.e[0], m.dissipative * g.e[1]];
        Some((dr, [cr[0] + d[0], cr[1] + d[1]]))
    }
}

/// Shared mutable access to per-particle arrays for the striped pair loop, which
/// guarantees that concurrent pairs never touch the same particle.
#[derive(Clone, Copy)]
pub(crate) struct Shared<T>(*mut T);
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
    /// Elements `start..start + len`.
    ///
    /// # Safety
    /// In bounds, and no other thread may access them meanwhile.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, start: usize, len: usize) -> &mut [T] {
        unsafe { std::slice::from_raw_parts_mut(self.0.add(start), len) }
    }
}

#[cfg(test)]
mod tests;
