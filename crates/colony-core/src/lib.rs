//! `colony-core`: the simulation engine of `colony` — growing two-particle cells with
//! extended-LJ adhesion, a DPD thermostat, substrate friction and active-Brownian
//! motility, integrated with DPD-VV (the model document, docs/model.md, is the
//! specification; names follow it).
//!
//! The public surface: [`Config`] (TOML input, validated into [`Params`]), [`State`]
//! (particles and cells with stable ids), [`Simulation`] (steps them on a
//! [`backend::Backend`], and reports forces by part, virial and energies), [`run::run`]
//! (a run with its output files), [`gsd_io`] (trajectories) and [`observe`].
//!
//! ```
//! use colony_core::{Config, Simulation};
//! let cfg = Config::from_toml_str(r#"
//! [geometry]
//! kind = "bulk"
//! Lx = 12.0
//! Ly = 12.0
//! [init]
//! kind = "fill"
//! "#).unwrap();
//! let mut sim = Simulation::from_config(&cfg).unwrap();
//! sim.set_want_virial(true);
//! for _ in 0..50 {
//!     sim.step().unwrap();
//! }
//! let area = sim.state().sim_box.area().unwrap();
//! let p = sim.virial().unwrap().pressure(area);
//! assert!(p.is_finite());
//! ```

pub mod backend;
pub mod barostat;
pub mod config;
pub mod derived;
pub mod error;
pub mod events;
pub mod forces;
pub mod geometry;
pub mod gsd_io;
pub mod init;
mod integrator;
pub mod lock;
pub(crate) mod neighbor;
pub mod observe;
pub mod rng;
pub mod run;
mod simd;
pub mod simulation;
pub mod state;
mod team;

pub use config::{Config, MotilityForce, Params, Preset};
pub use derived::Derived;
pub use error::{ColonyError, Result};
pub use events::StepInfo;
pub use simulation::Simulation;
pub use state::State;

/// Fewest particles (or cells) per parallel task: below it a loop runs on one thread,
/// so a small colony does not pay for waking the others.
pub(crate) const PAR_MIN: usize = 1024;

/// [`PAR_MIN`] of the loops that do a few operations per particle (the kicks, the drift,
/// the skin check, the barostat's scaling): below it waking a second thread costs more
/// than the loop itself.
pub(crate) const PAR_MIN_LIGHT: usize = 16384;

/// Version written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
