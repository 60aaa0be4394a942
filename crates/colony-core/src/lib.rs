//! `colony-core`: the simulation engine of `colony` — growing two-particle cells with
//! extended-LJ adhesion, a DPD thermostat, substrate friction and active-Brownian
//! motility, integrated with DPD-VV. MODEL.md is the specification; names follow it.

pub mod config;
pub mod error;
pub mod forces;
pub mod geometry;
pub mod gsd_io;
pub mod init;
pub mod neighbor;
pub mod observe;
pub mod rng;
pub mod run;
pub mod simulation;
pub mod state;

pub use config::{Config, Params, Preset};
pub use error::{ColonyError, Result};
pub use simulation::Simulation;
pub use state::State;

/// Fewest particles (or cells) per parallel task: below it a loop runs on one thread,
/// so a small colony does not pay for waking the others.
pub(crate) const PAR_MIN: usize = 1024;

/// Version written into every output.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
