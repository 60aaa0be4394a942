//! [`Simulation`]: parameters, state and the backend that steps them, behind methods
//! that keep the three consistent.

use crate::backend::{Backend, BackendStats, CpuBackend};
use crate::config::{Config, Params};
use crate::error::{ColonyError, Result};
use crate::events::StepInfo;
use crate::forces::{Isa, PairKind, PairPotential, PairTerm, ParticleForce, ParticleTerm};
use crate::observe::{self, Virial};
use crate::state::State;
use std::sync::Arc;

/// A running simulation. The state and parameters can be read freely; they change only
/// through methods that keep what depends on them current.
///
/// ```
/// use colony_core::{Config, Simulation};
/// let cfg = Config::from_toml_str("[run]\nsteps = 100\n").unwrap();
/// let mut sim = Simulation::from_config(&cfg).unwrap();
/// for _ in 0..100 {
///     sim.step().unwrap();
/// }
/// assert_eq!(sim.state().step, 100);
/// assert_eq!(sim.state().cells.len(), 1);
/// ```
pub struct Simulation {
    params: Params,
    state: State,
    backend: Box<dyn Backend>,
    /// Virial tensor of the last step, when requested or needed by the barostat.
    virial: Option<Virial>,
    want_virial: bool,
    /// Seconds in the virial and barostat, which run above the backend.
    other_s: f64,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("backend", &self.backend.name())
            .field("step", &self.state.step)
            .field("cells", &self.state.cells.len())
            .finish()
    }
}

impl Simulation {
    /// A simulation of `state` with `params` on the CPU backend.
    ///
    /// ```
    /// use colony_core::{Config, Simulation, init};
    /// let cfg = Config::default();
    /// let p = cfg.params().unwrap();
    /// let st = init::initial_state(&cfg, &p).unwrap();
    /// let sim = Simulation::new(p, st).unwrap();
    /// assert_eq!(sim.backend_name(), "cpu");
    /// ```
    pub fn new(params: Params, state: State) -> Result<Self> {
        let backend = Box::new(CpuBackend::new(&params));
        Self::with_backend(params, state, backend)
    }

    /// A simulation on the backend of the given kind (`run.backend`).
    pub fn with_kind(
        params: Params,
        state: State,
        kind: crate::config::BackendKind,
    ) -> Result<Self> {
        let backend = crate::backend::create(kind, &params)?;
        Self::with_backend(params, state, backend)
    }

    /// A simulation on another backend.
    pub fn with_backend(params: Params, state: State, backend: Box<dyn Backend>) -> Result<Self> {
        state.check_consistency()?;
        params.check_box(&state)?;
        Ok(Simulation {
            params,
            state,
            backend,
            virial: None,
            want_virial: false,
            other_s: 0.0,
        })
    }

    /// The initial state a config describes, ready to step.
    ///
    /// ```
    /// let cfg = colony_core::Config::from_toml_str("[geometry]\nkind = \"bulk\"\n[init]\nkind = \"fill\"\n").unwrap();
    /// let sim = colony_core::Simulation::from_config(&cfg).unwrap();
    /// assert!(sim.state().cells.len() > 100);
    /// ```
    pub fn from_config(cfg: &Config) -> Result<Self> {
        let p = cfg.params()?;
        let st = crate::init::initial_state(cfg, &p)?;
        let backend = crate::backend::create(cfg.run.backend, &p)?;
        Self::with_backend(p, st, backend)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The state. Storage order is not stable (neighbour-list builds sort particles in
    /// space, events swap-remove): identify particles and cells by their ids.
    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn into_state(self) -> State {
        self.state
    }

    /// Hands out the current state storage and continues on an identical copy: the run
    /// goes on bit for bit as before, while memory borrowed from the returned state (a
    /// zero-copy view handed to Python, say) stays valid after further steps reorder or
    /// reallocate the simulation's own storage.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// let old = sim.split_off_state();
    /// sim.step().unwrap();
    /// assert_eq!((old.step, sim.state().step), (0, 1));
    /// ```
    pub fn split_off_state(&mut self) -> State {
        let copy = self.state.clone();
        std::mem::replace(&mut self.state, copy)
    }

    pub fn backend_name(&self) -> &'static str {
        self.backend.name()
    }

    /// The device of a device backend (GPU adapter, driver); None on the CPU backend.
    pub fn backend_device(&self) -> Option<crate::backend::Device> {
        self.backend.device()
    }

    /// Replaces the parameters; everything derived from them is rebuilt and the forces
    /// recomputed before the next step.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// let mut p = sim.params().clone();
    /// p.gamma_b *= 2.0;
    /// sim.set_params(p).unwrap();
    /// p = sim.params().clone();
    /// p.dt = -1.0;
    /// assert!(sim.set_params(p).unwrap_err().to_string().contains("dt"));
    /// ```
    pub fn set_params(&mut self, params: Params) -> Result<()> {
        params.validate()?;
        params.check_box(&self.state)?;
        self.backend.set_params(&params);
        self.params = params;
        self.virial = None;
        Ok(())
    }

    /// Edits the state; afterwards it is checked and forces are recomputed from scratch
    /// before the next step. An edit that breaks the cell/particle cross references is
    /// undone and reported.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// sim.edit_state(|st| st.particles.vel[0] = [0.1, 0.0]).unwrap();
    /// assert_eq!(sim.state().particles.vel[0], [0.1, 0.0]);
    /// assert!(sim.edit_state(|st| { st.particles.pos.pop(); }).is_err());
    /// ```
    pub fn edit_state<R>(&mut self, f: impl FnOnce(&mut State) -> R) -> Result<R> {
        let before = self.state.clone();
        let r = f(&mut self.state);
        let ok = self
            .state()
            .check_consistency()
            .and_then(|()| self.params.check_box(&self.state));
        if let Err(e) = ok {
            self.state = before;
            return Err(e);
        }
        self.backend.invalidate();
        self.virial = None;
        Ok(r)
    }

    /// One DPD-VV step: the events of the previous step, the step, then (when asked for
    /// or needed by the barostat) the virial, then the barostat.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// let info = sim.step().unwrap();
    /// assert_eq!((sim.state().step, info.divisions), (1, 0));
    /// ```
    pub fn step(&mut self) -> Result<StepInfo> {
        let barostat = self.params.barostat.clone();
        self.backend
            .keep_pair_forces(self.want_virial || barostat.is_some());
        let info = self.backend.step(&mut self.state, &self.params)?;
        let t = std::time::Instant::now();
        self.virial = (self.want_virial || barostat.is_some())
            .then(|| self.backend.virial(&self.state, &self.params));
        if let Some(b) = barostat {
            let Some(area) = self.state.sim_box.area() else {
                return Err(ColonyError::Config(
                    "the barostat needs a periodic box".into(),
                ));
            };
            let pressure = self
                .virial
                .as_ref()
                .map(|v| v.pressure(area))
                .unwrap_or(0.0);
            let mu = crate::barostat::scale_factor(&b, &self.params, pressure, self.state.step)?;
            self.backend.rescale(&mut self.state, mu);
        }
        self.other_s += t.elapsed().as_secs_f64();
        Ok(info)
    }

    /// `n` steps, the same as `n` calls of [`Self::step`] (the virial, when asked for,
    /// is that of the last one). A device backend keeps the state on the device between
    /// them; with a barostat every step is a [`Self::step`], since each needs its virial.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// sim.advance(10).unwrap();
    /// assert_eq!(sim.state().step, 10);
    /// ```
    pub fn advance(&mut self, n: u64) -> Result<StepInfo> {
        let mut sum = StepInfo::default();
        let add = |sum: &mut StepInfo, i: StepInfo| {
            sum.divisions += i.divisions;
            sum.apoptoses += i.apoptoses;
        };
        if n == 0 {
            return Ok(sum);
        }
        if self.params.barostat.is_some() {
            for _ in 0..n {
                add(&mut sum, self.step()?);
            }
            return Ok(sum);
        }
        if n > 1 {
            self.virial = None;
            self.backend.keep_pair_forces(false);
            add(
                &mut sum,
                self.backend.step_n(&mut self.state, &self.params, n - 1)?,
            );
        }
        add(&mut sum, self.step()?);
        Ok(sum)
    }

    /// Whether the backend runs many steps much faster in one [`Self::advance`] than
    /// step by step (a device backend copies the state to the host only at the end).
    pub fn prefers_chunks(&self) -> bool {
        self.backend.prefers_chunks()
    }

    /// Applies the events of the last completed step and brings forces up to date: the
    /// first part of [`Self::step`], exposed so that forces can be compared after events.
    pub fn apply_pending(&mut self) -> Result<StepInfo> {
        self.backend.apply_pending(&mut self.state, &self.params)
    }

    /// Brings forces up to date without stepping, e.g. to measure the stresses of a
    /// loaded frame: they equal the forces the run had at that step (same positions,
    /// same keys). A first call sorts particle storage in space.
    pub fn prepare(&mut self) -> Result<()> {
        self.backend.prepare(&mut self.state, &self.params)
    }

    /// Marks forces for recomputation from scratch before the next step. Done after every
    /// frame write so that a restart from that frame retraces the run bit for bit.
    pub fn invalidate_forces(&mut self) {
        self.backend.invalidate();
    }

    /// Whether [`Self::step`] computes the virial (always with a barostat).
    pub fn set_want_virial(&mut self, want: bool) {
        self.want_virial = want;
    }

    /// The virial of the last step, if it was computed.
    pub fn virial(&self) -> Option<&Virial> {
        self.virial.as_ref()
    }

    /// The virial of the current forces, computed now (forces must be current: after a
    /// step, or [`Self::prepare`]).
    ///
    /// ```
    /// let cfg = colony_core::Config::from_toml_str("[geometry]\nkind = \"bulk\"\nLx = 12.0\nLy = 12.0\n[init]\nkind = \"fill\"\n").unwrap();
    /// let mut sim = colony_core::Simulation::from_config(&cfg).unwrap();
    /// sim.prepare().unwrap();
    /// let w = sim.per_particle_virial();
    /// let total: f64 = w.iter().map(|x| x[0] + x[3]).sum();
    /// let v = sim.compute_virial();
    /// assert!((v.pair[0] + v.pair[3] - total).abs() < 1e-9 * total.abs().max(1.0));
    /// ```
    pub fn compute_virial(&self) -> Virial {
        self.backend.virial(&self.state, &self.params)
    }

    /// Stores [`Self::compute_virial`] as the step's virial.
    pub fn refresh_virial(&mut self) {
        self.virial = Some(self.compute_virial());
    }

    /// Per-particle pair virial W_i = ½ Σ_j r_ij ⊗ F_ij of all pair forces.
    pub fn per_particle_virial(&self) -> Vec<[f64; 4]> {
        self.backend.per_particle_virial(&self.state)
    }

    /// Every pair force of the current step with its conservative, dissipative and
    /// random parts: pairs between cells, then one per cell.
    ///
    /// ```
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// sim.step().unwrap();
    /// let terms = sim.pair_terms();
    /// assert_eq!(terms.len(), 1); // one cell: its growth pair only
    /// ```
    pub fn pair_terms(&self) -> Vec<PairTerm> {
        self.backend.pair_terms(&self.state)
    }

    /// Every per-particle force (friction, substrate noise, motility, added terms), in
    /// storage order.
    pub fn particle_terms(&self) -> Vec<ParticleTerm> {
        self.backend.particle_terms(&self.state)
    }

    /// Potential energy of the conservative forces: ELJ (not shifted at R_PP), −G r per
    /// cell and added terms that have one.
    ///
    /// ```
    /// // One cell of length r: −G r.
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// sim.prepare().unwrap();
    /// let st = sim.state();
    /// let (a, b) = (st.particles.pos[0], st.particles.pos[1]);
    /// let r = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    /// assert!((sim.potential_energy() + sim.params().g * r).abs() < 1e-12);
    /// ```
    pub fn potential_energy(&self) -> f64 {
        self.backend.potential_energy(&self.state)
    }

    /// The conservative force on every particle (ELJ, growth and conservative added
    /// terms), without friction, noise or motility: minus the gradient of
    /// [`Self::potential_energy`].
    pub fn conservative_forces(&self) -> Vec<[f64; 2]> {
        let mut f = vec![[0.0; 2]; self.state.particles.len()];
        for t in self.pair_terms() {
            let (i, j) = (t.i as usize, t.j as usize);
            let c = t.conservative;
            f[i] = [f[i][0] + c[0], f[i][1] + c[1]];
            f[j] = [f[j][0] - c[0], f[j][1] - c[1]];
        }
        for (fi, t) in f.iter_mut().zip(self.particle_terms()) {
            fi[0] += t.extra[0];
            fi[1] += t.extra[1];
        }
        f
    }

    /// The conservative pair virial Σ r_ij ⊗ F^C_ij, [xx, xy, yx, yy]; `kind` restricts
    /// it to adhesion or growth pairs.
    pub fn conservative_virial(&self, kind: Option<PairKind>) -> [f64; 4] {
        let terms = self.pair_terms();
        observe::pair_virial(
            terms
                .iter()
                .filter(|t| kind.is_none_or(|k| t.kind == k))
                .map(|t| (t.r, t.conservative)),
        )
    }

    /// k_B T from the velocity fluctuations.
    pub fn kinetic_temperature(&self) -> f64 {
        observe::kinetic_temperature(&self.state, self.params.mass)
    }

    /// Adds a force term to the model (see [`ParticleForce`]).
    ///
    /// ```
    /// use colony_core::forces::{ParticleCtx, ParticleForce};
    /// #[derive(Debug)]
    /// struct Gravity;
    /// impl ParticleForce for Gravity {
    ///     fn force(&self, _p: &ParticleCtx) -> [f64; 2] {
    ///         [0.0, -0.1]
    ///     }
    /// }
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// sim.add_particle_force(std::sync::Arc::new(Gravity));
    /// sim.step().unwrap();
    /// assert_eq!(sim.particle_terms()[0].extra, [0.0, -0.1]);
    /// ```
    pub fn add_particle_force(&mut self, f: Arc<dyn ParticleForce>) {
        self.backend.add_particle_force(f);
    }

    /// Adds a pair potential between particles of different cells (see
    /// [`PairPotential`]): a soft repulsion U = ½ k (r0 − r)² inside r0, say.
    ///
    /// ```
    /// use colony_core::forces::PairPotential;
    /// #[derive(Debug)]
    /// struct Soft;
    /// impl PairPotential for Soft {
    ///     fn force(&self, r: f64) -> f64 {
    ///         2.0 * (1.0 - r).max(0.0)
    ///     }
    ///     fn energy(&self, r: f64) -> f64 {
    ///         (1.0 - r).max(0.0).powi(2)
    ///     }
    /// }
    /// let mut sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// let before = sim.potential_energy();
    /// sim.add_pair_potential(std::sync::Arc::new(Soft));
    /// assert!(sim.potential_energy() >= before);
    /// ```
    pub fn add_pair_potential(&mut self, f: Arc<dyn PairPotential>) {
        self.backend.add_pair_potential(f);
    }

    /// Chooses the CPU pair kernel (a speed choice: every kernel gives the same bits).
    pub fn set_isa(&mut self, isa: Isa) -> bool {
        self.backend.set_isa(isa)
    }

    pub fn isa(&self) -> Option<Isa> {
        self.backend.isa()
    }

    /// Neighbour-list builds and seconds per phase since the last reset.
    pub fn stats(&self) -> BackendStats {
        let mut s = self.backend.stats();
        s.timers.other += self.other_s;
        s
    }

    pub fn reset_timers(&mut self) {
        self.backend.reset_timers();
        self.other_s = 0.0;
    }
}
