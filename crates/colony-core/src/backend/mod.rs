//! The backend boundary: what runs the steps of a [`crate::Simulation`]. A backend owns
//! everything derived from the state (neighbour search, force buffers, device copies)
//! and the force passes and topology changes; the state itself, the parameters, the run
//! loop and every measurement stay above it. `cpu` is the first backend ([`HostTerms`]
//! evaluates its measurements for a state another backend copied back); the design
//! note in `docs/backends.md` says what a GPU backend implements and how it is
//! validated.

pub(crate) mod cpu;
mod host;

use crate::config::Params;
use crate::error::Result;
use crate::events::StepInfo;
use crate::forces::{PairPotential, PairTerm, ParticleForce, ParticleTerm};
use crate::observe::Virial;
use crate::state::State;
use std::sync::{Arc, OnceLock};

pub use cpu::CpuBackend;
pub use host::HostTerms;

/// Makes a backend for the given parameters.
pub type Factory = fn(&Params) -> Result<Box<dyn Backend>>;

static GPU: OnceLock<Factory> = OnceLock::new();

/// Registers the GPU backend (done by `colony_gpu::register`; the core does not depend
/// on the device crate). A second registration is ignored.
pub fn register_gpu(f: Factory) {
    let _ = GPU.set(f);
}

/// Whether a GPU backend was registered by this program.
pub fn gpu_registered() -> bool {
    GPU.get().is_some()
}

/// A backend of the given kind.
pub fn create(kind: crate::config::BackendKind, p: &Params) -> Result<Box<dyn Backend>> {
    use crate::config::BackendKind;
    match kind {
        BackendKind::Cpu => Ok(Box::new(CpuBackend::new(p))),
        BackendKind::Gpu => match GPU.get() {
            Some(f) => f(p),
            None => Err(crate::ColonyError::Config(
                "run.backend = \"gpu\": this program was built without the GPU backend (the colony command line has it; a library user calls colony_gpu::register())".into(),
            )),
        },
    }
}

/// The device a backend runs its steps on, as the run summary records it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Device {
    pub name: String,
    /// The graphics API (Vulkan).
    pub api: String,
    pub driver: String,
    pub driver_info: String,
    /// DiscreteGpu, IntegratedGpu, VirtualGpu, Cpu or Other.
    pub device_type: String,
    /// A CPU implementation of the API (Mesa's lavapipe, SwiftShader): far slower than
    /// the CPU backend.
    pub cpu_implementation: bool,
}

impl Device {
    /// One line: name, API and driver, and whether it is a CPU implementation.
    pub fn describe(&self) -> String {
        format!(
            "{} ({}, driver {} {}{})",
            self.name,
            self.api,
            self.driver,
            self.driver_info,
            if self.cpu_implementation {
                "; a CPU implementation, not a GPU"
            } else {
                ""
            }
        )
    }
}

/// Seconds spent in each phase of the step.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timers {
    pub events: f64,
    pub neighbor: f64,
    pub forces_all: f64,
    pub forces_dissipative: f64,
    pub integrate: f64,
    pub other: f64,
}

impl Timers {
    pub fn total(&self) -> f64 {
        self.events
            + self.neighbor
            + self.forces_all
            + self.forces_dissipative
            + self.integrate
            + self.other
    }
}

/// Counters of a backend, for benchmarks and summaries.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct BackendStats {
    pub neighbor_builds: u64,
    pub timers: Timers,
}

/// What a [`crate::Simulation`] needs from whatever runs its steps. The state passed in
/// is always the simulation's own; a backend may keep a copy elsewhere (a device) but
/// must leave the host state current when a method returns.
pub trait Backend: Send + Sync {
    /// A short name ("cpu").
    fn name(&self) -> &'static str;
    /// The device the steps run on; None for the host's CPU.
    fn device(&self) -> Option<Device> {
        None
    }
    /// The parameters changed: rebuild everything derived from them.
    fn set_params(&mut self, p: &Params);
    /// The state was replaced or edited: rebuild neighbour search and forces before the
    /// next step.
    fn invalidate(&mut self);
    /// Brings the forces up to date with the state without applying events (they stay
    /// pending for the next step).
    fn prepare(&mut self, st: &mut State, p: &Params) -> Result<()>;
    /// Applies the events of the step the state has completed, if not yet applied, and
    /// brings the forces up to date with the state.
    fn apply_pending(&mut self, st: &mut State, p: &Params) -> Result<StepInfo>;
    /// One DPD-VV step (MODEL.md §4), the pending events first. The barostat and the
    /// virial are the simulation's.
    fn step(&mut self, st: &mut State, p: &Params) -> Result<StepInfo>;
    /// `n` steps without a barostat and without a virial; the host state is current
    /// only at the end. A device backend overrides it to skip the host copies between.
    fn step_n(&mut self, st: &mut State, p: &Params, n: u64) -> Result<StepInfo> {
        let mut sum = StepInfo::default();
        for _ in 0..n {
            let i = self.step(st, p)?;
            sum.divisions += i.divisions;
            sum.apoptoses += i.apoptoses;
        }
        Ok(sum)
    }
    /// Whether [`Backend::step_n`] is much faster than as many [`Backend::step`]s (the
    /// run loop then steps from one output to the next in one call).
    fn prefers_chunks(&self) -> bool {
        false
    }
    /// Whether the virial of the next [`Backend::step`] will be asked for: a backend may
    /// keep what the virial needs of that step (the CPU keeps each pair's F^C + F^R).
    fn keep_pair_forces(&mut self, _keep: bool) {}
    /// Scales the box and every position by `mu` (barostat).
    fn rescale(&mut self, st: &mut State, mu: f64);
    /// Total virial of the current forces (pair + kinetic).
    fn virial(&self, st: &State, p: &Params) -> Virial;
    /// Per-particle pair virial W_i = ½ Σ_j r_ij ⊗ F_ij, [xx, xy, yx, yy].
    fn per_particle_virial(&self, st: &State) -> Vec<[f64; 4]>;
    /// Every pair force of the current step, split into its parts.
    fn pair_terms(&self, st: &State) -> Vec<PairTerm>;
    /// Every per-particle force of the current step, split into its parts.
    fn particle_terms(&self, st: &State) -> Vec<ParticleTerm>;
    /// Potential energy of the conservative forces.
    fn potential_energy(&self, st: &State) -> f64;
    /// Adds a force term; forces are recomputed before the next step.
    fn add_particle_force(&mut self, f: Arc<dyn ParticleForce>);
    /// Adds a pair potential; forces are recomputed before the next step.
    fn add_pair_potential(&mut self, f: Arc<dyn PairPotential>);
    fn stats(&self) -> BackendStats;
    fn reset_timers(&mut self);
    /// Chooses the CPU pair kernel; false if the backend has no such choice.
    fn set_isa(&mut self, _isa: crate::forces::Isa) -> bool {
        false
    }
    fn isa(&self) -> Option<crate::forces::Isa> {
        None
    }
}
