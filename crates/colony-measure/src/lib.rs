//! `colony-measure`: the measurements of MODEL.md section 8, during a run and on saved
//! trajectories.
//!
//! - [`sample`]: a snapshot with the per-particle pair virial (optionally without the
//!   zero-mean pair noise).
//! - [`profile`]: binned profiles (strip slabs in the lab frame and folded onto the
//!   distance from the front, colony annuli) of density, stresses, pressure, velocity,
//!   polarization, division/apoptosis rates and traction densities, averaged over a time
//!   window with block-average errors.
//! - [`traction`]: the traction balance of the normal pressure, split into friction and
//!   motility parts (and the hoop term for colonies), and the motility tension T.
//! - [`shape`]: strip fronts, boundary cells (angular-gap rule), colony radius, clusters.
//! - [`analysis`]: the analyzer that ties them together, fits (speed, α, β) and the phase.
//! - [`observer`]: the in-run observer; [`trajectory`]: the same on a saved GSD file.
//! - [`output`], [`plots`]: CSV tables, `phases.json` and PNG plots.
//!
//! Units: simulation units inside; tables and plots in reduced units by default (lengths σ,
//! time t·k_a, velocities σ·k_a, rates k_a, stresses ε/σ²).

pub mod analysis;
pub mod error;
pub mod grid;
pub mod observer;
pub mod options;
pub mod output;
pub mod plots;
pub mod profile;
pub mod sample;
pub mod shape;
pub mod stats;
pub mod traction;
pub mod trajectory;

pub use analysis::{Analysis, Analyzer, Context};
pub use error::{MeasureError, Result};
pub use observer::{FanOut, MeasureObserver};
pub use options::{Geometry, MeasureOptions, ProfileKind};
pub use sample::{Needs, PairTerm, Sample};
pub use trajectory::{TrajectoryRequest, analyze_and_write, analyze_trajectory};
