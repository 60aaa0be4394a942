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
//! - [`edge`]: the outer edge and the holes of a 2D colony (alpha shape), r0 and roughness.
//! - [`analysis`]: the analyzer that ties them together, fits (speed, α, β) and the phase.
//! - [`observer`]: the in-run observer; [`trajectory`]: the same on a saved GSD file.
//! - [`output`], [`plots`]: CSV tables, `phases.json` and PNG plots.
//! - [`movie`]: the frames of `colony movie` (particles coloured by age, pressure, polarity).
//!
//! Units: simulation units inside; tables and plots in reduced units by default (lengths σ,
//! time t·k_a, velocities σ·k_a, rates k_a, stresses ε/σ², traction densities ε/σ³).
//!
//! # The `[measure]` section
//!
//! Its presence makes `colony run` measure in-run and write `OUT/analysis/`; `colony
//! analyze DIR` reads the same section (or `--measure FILE`, or flags). Keys (defaults):
//!
//! | key | default | meaning |
//! |---|---|---|
//! | `profiles` | by geometry | `lab`, `front` (strip), `radial` (colony); bulk: `lab` |
//! | `bin_width` | 1.0 | slab or annulus width, σ |
//! | `every` | 100 | steps between profile samples (in-run) |
//! | `series_every` | max(every, 1000) | steps between N, N_b, fronts, clusters (in-run) |
//! | `window` | second half | [start, end] t·k_a of the profile average |
//! | `fit_window` | `window` | [start, end] t·k_a of the speed and exponent fits |
//! | `blocks` | 10 | blocks for the error bars |
//! | `stress_assignment` | `particle` | `particle` (MODEL.md) or `bond` (Irving–Kirkwood) |
//! | `virial_noise` | true | keep the zero-mean pair random forces in the virial |
//! | `kinetic_reference` | `bin` | ū of the kinetic stress: the bin's or the `global` mean |
//! | `boundary_angle`, `boundary_radius` | 90°, 1.8 σ | angular-gap rule |
//! | `cluster_link`, `scattered_fraction` | 1.8 σ, 0.9 | clusters and phase IV |
//! | `edge_link`, `hole_min_area` | `cluster_link`, `edge_link`² | colony outer edge and holes (alpha shape) |
//! | `front_row` | 1.0 σ | row height of the strip front average |
//! | `bulk_depth` | half the depth | the bulk of the phase's bulk pressure, σ from the edge |
//! | `finite_growth` | 0.02 | phase I below this dN/dt / N per t·k_a |
//! | `min_phase_duration` | 4.0 | t·k_a a run needs (its fit window a quarter of it) for its phase to count |
//! | `snapshot_radius` | 2.5 σ | disk of the snapshot's local pressure |
//! | `units` | `reduced` | or `simulation` |
//! | `plots` | true | PNG plots |
//!
//! The particle assignment puts each W_i in its particle's bin, as MODEL.md defines the
//! stress of a region. At a free surface this leaves a dipole on the bond scale (the
//! outermost bin in tension, the next in compression), so its P_x profile matches the
//! traction integral only about 2σ and more inside the front; the bond assignment spreads
//! each pair's r ⊗ F along the pair, gives the same totals, and closes the balance up to
//! the edge. Dropping the pair noise (`virial_noise = false`) leaves every mean unchanged
//! and roughly halves the error bars.

pub mod analysis;
pub mod edge;
pub mod error;
pub mod grid;
pub mod movie;
mod names;
pub mod observer;
pub mod options;
pub mod output;
pub mod plots;
pub mod profile;
pub mod runplots;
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
