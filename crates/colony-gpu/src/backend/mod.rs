//! [`GpuBackend`]: the DPD-VV step of colony-core on the device. The host sends the
//! state once, then each step is a few submissions with one small read back (the
//! largest displacement, the bounding box and the event counts); the state comes back
//! only when the simulation is looked at. The measurements the device does not make
//! (force terms, energy) come from one CPU evaluation of the copied-back state.

mod step;
mod transfer;

use crate::buffers::{Buffers, Uniform};
use crate::context::Ctx;
use colony_core::Result;
use colony_core::backend::{Backend, BackendStats, HostTerms, Timers};
use colony_core::config::{Params, PolarityRule};
use colony_core::events::StepInfo;
use colony_core::forces::{PairPotential, PairTerm, ParticleForce, ParticleTerm};
use colony_core::geometry::SimBox;
use colony_core::observe::{self, Virial};
use colony_core::state::State;
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// The whole step on a Vulkan device, in single precision: positions, velocities,
/// forces, polarity angles and the per-particle virial are f32 on the device (the
/// host state holds them as f64 copies); ids, counters and random-number keys are
/// exact 32-bit integers. Random numbers are Philox4x32-10 keyed by (seed, step,
/// purpose, stable ids), Gaussians by Box–Muller: the CPU's model, not its bits.
pub struct GpuBackend {
    ctx: Arc<Ctx>,
    p: Params,
    u: Uniform,
    bufs: Option<Buffers>,
    cur: usize,
    /// The device holds the host's state (false after an edit or a new state).
    uploaded: bool,
    forces_current: bool,
    needs_build: bool,
    /// The step whose fates (division, apoptosis) the device holds, and their counts.
    fates: Option<(u64, u32, u32)>,
    events_applied: Option<u64>,
    /// Host copies of what the device tracks.
    step: u64,
    n_cells: u32,
    next_pid: u64,
    next_cid: u64,
    n_divisions: u64,
    n_apoptoses: u64,
    sim_box: SimBox,
    /// Bounding box of the positions at the last drift: min x, min y, max x, max y.
    bbox: [f32; 4],
    extra: usize,
    /// Pair potentials added to ELJ, and the kernels compiled with their WGSL twins
    /// (None: the process's default kernels, or not compiled yet).
    pair_added: Vec<Arc<dyn PairPotential>>,
    kernels: Option<Arc<Vec<wgpu::ComputePipeline>>>,
    /// Neighbour-list length and rebuilds, as the last status read said.
    nl_len: u32,
    builds_seen: u64,
    timers: Timers,
    /// The CPU evaluation of the host state for the measurements, made at the first
    /// one and dropped whenever the state may have changed.
    host: OnceLock<HostTerms>,
}

impl std::fmt::Debug for GpuBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "GpuBackend({:?})", self.ctx)
    }
}

impl GpuBackend {
    pub fn new(p: &Params) -> Result<GpuBackend> {
        let ctx = Ctx::get()?;
        let mut g = GpuBackend {
            ctx,
            p: p.clone(),
            u: Uniform::default(),
            bufs: None,
            cur: 0,
            uploaded: false,
            forces_current: false,
            needs_build: true,
            fates: None,
            events_applied: None,
            step: 0,
            n_cells: 0,
            next_pid: 0,
            next_cid: 0,
            n_divisions: 0,
            n_apoptoses: 0,
            sim_box: SimBox::open(),
            bbox: [0.0; 4],
            extra: 0,
            pair_added: Vec::new(),
            kernels: None,
            nl_len: 0,
            builds_seen: 0,
            timers: Timers::default(),
            host: OnceLock::new(),
        };
        g.set_constants(p);
        Ok(g)
    }

    /// The device's name and driver, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), Vulkan".
    pub fn device_name(&self) -> String {
        let i = &self.ctx.info;
        format!(
            "{} ({:?}, driver {} {})",
            i.name, i.backend, i.driver, i.driver_info
        )
    }

    fn set_constants(&mut self, p: &Params) {
        // Every derived constant comes from colony-core (the CPU kernels read the same).
        let d = p.derived();
        let u = &mut self.u;
        u.seed = p.seed;
        u.eps = p.epsilon as f32;
        u.sigma_bar = p.sigma_bar as f32;
        u.rpp2 = d.rpp2 as f32;
        u.inv_rpp = d.inv_rpp as f32;
        // Rounded like rpp2, so R_ELJ = R_PP cuts nothing inside the pair cutoff.
        u.relj2 = d.relj2 as f32;
        u.rlist2 = d.rlist2 as f32;
        u.skin2 = d.skin2 as f32;
        u.gamma_t = p.gamma_t as f32;
        u.gamma_c = p.gamma_c as f32;
        u.gamma_b = p.gamma_b as f32;
        u.amp_t = d.amp_t as f32;
        u.amp_c = d.amp_c as f32;
        u.amp_b = d.amp_b as f32;
        u.g = d.g as f32;
        u.f_mot = d.f_mot as f32;
        u.h = d.h as f32;
        u.dt = p.dt as f32;
        u.amp_theta = d.amp_theta as f32;
        u.p_apo = d.p_apo as f32;
        u.division = u32::from(p.division);
        u.redraw = u32::from(p.polarity == PolarityRule::Redraw);
        u.rc2 = d.rc2 as f32;
        u.r_d = p.r_d as f32;
        u.mu = 1.0;
    }

    /// The pipeline of a kernel: compiled with the added pair potentials if any.
    pub(super) fn pipeline(&self, name: &str) -> &wgpu::ComputePipeline {
        match &self.kernels {
            Some(k) => &k[crate::context::kernel_index(name)],
            None => self.ctx.kernel(name),
        }
    }

    /// Compiles the kernels with the added pair potentials' WGSL twins, if not yet.
    fn compile_added(&mut self) -> Result<()> {
        if self.kernels.is_none() && !self.pair_added.is_empty() {
            let src = crate::layout::added_pair_source(&self.pair_added)?;
            self.kernels = Some(self.ctx.kernels_with(&src)?);
        }
        Ok(())
    }

    fn bufs(&self) -> &Buffers {
        self.bufs
            .as_ref()
            .expect("device buffers exist once the state is uploaded")
    }

    fn n(&self) -> u32 {
        2 * self.n_cells
    }

    fn ensure_uploaded(&mut self, st: &State) -> Result<()> {
        if !self.uploaded {
            self.upload(st)?;
        }
        Ok(())
    }

    /// The state may change: the next measurement evaluates it again.
    fn state_changed(&mut self) {
        self.host = OnceLock::new();
    }

    /// `f` of the CPU evaluation of `st`: the kept one, made now if there is none. A
    /// state other than the one kept (not the simulation's) is evaluated on its own.
    fn on_host<R>(&self, st: &State, f: impl FnOnce(&HostTerms) -> R) -> R {
        let evaluate = || {
            let h = HostTerms::with_pair_potentials(st, &self.p, &self.pair_added);
            if let Some(e) = h.error() {
                log::error!("{e}");
            }
            h
        };
        let h = self.host.get_or_init(evaluate);
        if h.matches(st) { f(h) } else { f(&evaluate()) }
    }
}

impl Backend for GpuBackend {
    fn device(&self) -> Option<colony_core::backend::Device> {
        Some(self.ctx.adapter())
    }
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn set_params(&mut self, p: &Params) {
        self.p = p.clone();
        self.set_constants(p);
        self.invalidate();
    }

    fn invalidate(&mut self) {
        self.uploaded = false;
        self.state_changed();
    }

    fn prepare(&mut self, st: &mut State, _p: &Params) -> Result<()> {
        self.ensure_uploaded(st)?;
        if !self.forces_current || self.needs_build {
            self.state_changed();
            self.refresh()?;
            self.download(st)?;
        }
        Ok(())
    }

    fn apply_pending(&mut self, st: &mut State, _p: &Params) -> Result<StepInfo> {
        self.state_changed();
        self.ensure_uploaded(st)?;
        let info = self.events()?;
        self.refresh()?;
        self.download(st)?;
        Ok(info)
    }

    fn step(&mut self, st: &mut State, p: &Params) -> Result<StepInfo> {
        self.step_n(st, p, 1)
    }

    fn step_n(&mut self, st: &mut State, _p: &Params, n: u64) -> Result<StepInfo> {
        self.state_changed();
        self.ensure_uploaded(st)?;
        let mut sum = StepInfo::default();
        for _ in 0..n {
            match self.step_device() {
                Ok(i) => {
                    sum.divisions += i.divisions;
                    sum.apoptoses += i.apoptoses;
                }
                Err(e) => {
                    // The host keeps the last state it saw; the device's is suspect.
                    self.uploaded = false;
                    return Err(e);
                }
            }
        }
        let t = Instant::now();
        self.download(st)?;
        self.timers.other += t.elapsed().as_secs_f64();
        Ok(sum)
    }

    fn prefers_chunks(&self) -> bool {
        true
    }

    fn rescale(&mut self, st: &mut State, mu: f64) {
        self.state_changed();
        if !self.uploaded {
            colony_core::barostat::rescale(st, mu);
            return;
        }
        self.u.mu = mu as f32;
        self.write_uniform(self.step, None);
        let mut enc = self.encoder();
        self.dispatch(&mut enc, "rescale", self.n());
        self.submit(enc);
        self.u.mu = 1.0;
        for l in self.sim_box.l.iter_mut().flatten() {
            *l *= mu;
        }
        // The host copy as the device computes it (f32 products).
        st.sim_box = self.sim_box;
        let m = mu as f32;
        for r in &mut st.particles.pos {
            *r = [f64::from(r[0] as f32 * m), f64::from(r[1] as f32 * m)];
        }
        // The bins follow the box.
        self.needs_build = true;
    }

    fn virial(&self, st: &State, p: &Params) -> Virial {
        observe::total_virial(st, p.mass, &self.per_particle_virial(st))
    }

    fn per_particle_virial(&self, st: &State) -> Vec<[f64; 4]> {
        if self.uploaded && self.forces_current && st.particles.len() == self.n() as usize {
            self.device_virial()
        } else {
            self.on_host(st, HostTerms::per_particle_virial)
        }
    }

    fn pair_terms(&self, st: &State) -> Vec<PairTerm> {
        self.on_host(st, HostTerms::pair_terms)
    }

    fn particle_terms(&self, st: &State) -> Vec<ParticleTerm> {
        self.on_host(st, HostTerms::particle_terms)
    }

    fn potential_energy(&self, st: &State) -> f64 {
        self.on_host(st, HostTerms::potential_energy)
    }

    fn add_particle_force(&mut self, _f: Arc<dyn ParticleForce>) {
        self.extra += 1;
        self.invalidate();
    }

    fn add_pair_potential(&mut self, f: Arc<dyn PairPotential>) {
        self.pair_added.push(f);
        self.kernels = None;
        self.state_changed();
        self.invalidate();
    }

    fn stats(&self) -> BackendStats {
        BackendStats {
            neighbor_builds: self.builds_seen,
            timers: self.timers,
        }
    }

    fn reset_timers(&mut self) {
        self.timers = Timers::default();
    }
}
