//! Parameter sweeps of the colony simulator, locally or on a SLURM cluster, on one design:
//!
//! - [`spec`]: the sweep spec (base config, `[set]` overrides, axes, analyses).
//! - [`plan()`]: one directory per point with its full config; re-planning keeps results.
//! - [`point::run_point`]: runs one point (simulation, then analyses) under a lock, with
//!   atomic markers, so a killed run is redone from scratch and nothing counts twice.
//! - [`local::run_local`]: `run-point` subprocesses N at a time; [`slurm::submit`]: one job
//!   array whose tasks call the same `run-point`.
//! - [`status()`], [`collect()`] (CSV of parameters and every scalar result), [`plot()`] (phase diagram), [`plot_1d()`] (results against one axis).
//! - [`summary`]: the counts and lists the commands report (default jobs, states, points not done).
//!
//! The library prints nothing; the `colony sweep` command line reports.

pub mod collect;
pub mod error;
pub mod local;
pub mod plan;
pub mod plot;
pub mod plot1d;
pub mod point;
pub mod resume;
pub mod slurm;
pub mod spec;
pub mod status;
pub mod summary;

pub use collect::{Phase, Table, collect};
pub use error::{Result, SweepError};
pub use plan::{Plan, PlanReport, plan};
pub use plot::{PlotOptions, PlotReport, plot};
pub use plot1d::{Plot1dOptions, Plot1dReport, plot_1d};
pub use spec::Spec;
pub use status::{StatusReport, status};
