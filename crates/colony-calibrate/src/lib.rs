//! Calibration of the parameters a model leaves unstated, against targets measured in runs.
//!
//! - [`spec`]: the calibration spec (searched parameters with ranges, fixed ones, targets).
//! - [`observe`]: what a target measures in a finished run (a result column, the phase, the
//!   cell diffusion constant, the distance of a profile from a reference).
//! - [`search`] and [`surrogate`]: the first-round grid, the loss, and noise-aware
//!   refinement with a weighted quadratic response surface per target.
//! - [`driver::calibrate`]: the loop; every run is a `colony sweep` point, so a calibration
//!   runs locally or on SLURM and resumes where it stopped.
//! - [`report`]: `calibration.json`, `points.csv` and plots of each target against each
//!   searched parameter.
//! - [`screen`] and [`screen_report`]: screening instead of calibration (`[screen]`): a
//!   Latin hypercube over the searched ranges, each knob ranked per target by its partial
//!   rank correlation (PRCC), `screen.csv`, `screen-ranking.csv`, `screen.json`, plots.
//!
//! The library prints nothing; the `colony calibrate` command line reports.

pub mod driver;
pub mod error;
pub mod observe;
pub mod report;
pub mod screen;
pub mod screen_report;
pub mod search;
pub mod spec;
pub mod surrogate;

pub use driver::{Outcome, Progress, Runner, calibrate};
pub use error::{CalError, Result};
pub use spec::CalSpec;
