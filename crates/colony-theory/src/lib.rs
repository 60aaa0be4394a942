//! Continuum theory of growing colonies on a substrate (MODEL.md §10; Yao & Elgeti, "Free
//! Growth under Tension"), as a library: closed forms, their limits, a radial solver, fits and
//! unit conversion. Pure math; the only I/O is in [`files`] (reading bulk.json and an
//! analysis directory, writing the CSVs through the caller's writer) and comparison PNGs.
//!
//! Symbols follow the spec: P_H homeostatic pressure, ρ cell density, κ growth response,
//! γ friction per particle, λ = (ρκγ)^(−1/2), s = sqrt(κ/(4ργ)), Δk·Δx surface growth,
//! F and λm the motility force density e-fold, T = F·λm. Units: any consistent set — the
//! project passes simulation units (σ = ε = m = 1, time τ); see [`units`] for reduced and SI.
//!
//! Map of the crate:
//! - [`BulkParams`]: validated bulk numbers and the scales λ, s.
//! - [`strip`]: non-motile quasi-1d — exact cosh profile ([`DeltaStrip`]), steady size,
//!   critical pressure, phase, piecewise growth layer ([`PiecewiseStrip`]), Δk inversions.
//! - [`motile`]: the front of a large strip with motility ([`StripFront`]).
//! - [`fit`]: F, λm, T from a measured polarization / force-density profile.
//! - [`radial`]: 2D disk ([`RadialColony`]), numerical BVP and Bessel closed form.
//! - [`analysis`]: a run's analysis (phases.json, profile CSVs) read into a
//!   [`predict::MeasuredRun`]: the speed, the x0 that goes with it, the front frame.
//! - [`files`]: bulk.json and an analysis directory read into those inputs, the outputs
//!   written from a report.
//! - [`physical_spec`]: the `--physical` spec as written (theory and movie).
//! - [`table`], [`compare`]: profile tables (CSV) and theory-vs-measurement PNGs.
//! - [`predict()`]: the whole `colony theory` computation from typed inputs ([`input`]:
//!   the bulk numbers of bulk.json; [`predict::MeasuredRun`]: a run's analysis).
//!
//! The derivations are in `THEORY.md` next to this crate's Cargo.toml.

pub mod analysis;
pub mod bessel;
pub mod compare;
mod error;
pub mod files;
pub mod fit;
pub mod input;
pub mod motile;
pub mod ode;
mod params;
mod phase;
pub mod physical_spec;
pub mod predict;
pub mod radial;
pub mod strip;
pub mod table;
pub mod units;

pub use analysis::{MeasuredField, PhasesFile, ProfileFolding};
pub use compare::{ComparisonCurve, ComparisonFigure, MeasuredProfile};
pub use error::{Result, TheoryError};
pub use fit::{ExpFit, fit_front_exponential, fit_polarization_profile};
pub use input::{BulkFile, RunParams, TheoryInput};
pub use motile::{Motility, StripFront, dk_dx_from_speed_motile};
pub use params::{BulkParams, DEFAULT_DX, dk_from_dk_dx};
pub use phase::{Phase, PhaseDecision, classify};
pub use physical_spec::{PhysicalScale, PhysicalSpec};
pub use predict::{
    Geometry, MeasuredRun, MeasuredX0, TheoryReport, TheoryRequest, predict, propagate_bulk_error,
};
pub use radial::{FixedHoopDisk, RadialColony, RadialPoint, RadialSolution};
pub use strip::{
    DeltaStrip, PiecewiseStrip, classify_strip, critical_pressure, critical_pressure_piecewise,
    dk_dx_from_speed, dk_dx_from_speed_finite, dk_from_speed_piecewise, front_speed,
    steady_half_width_piecewise, steady_size,
};
pub use table::{FrontProfile, ProfileTable, front_grid, profile_table, write_csv};
pub use units::{PhysicalUnits, ReducedScale};
