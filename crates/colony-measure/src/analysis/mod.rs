//! The analyzer: takes samples (from a running simulation or from saved frames), keeps
//! the profile accumulators and the time series, and turns them into an [`Analysis`]:
//! profile tables with errors, traction balances, fronts and speeds, exponents, clusters
//! and the growth phase.

mod analyzer;
mod frame;
mod phase;

pub use frame::{box_pressure, local_pressure, outward};
pub use phase::{PHASE_RULE, classify};

use crate::error::{MeasureError, Result};
use crate::options::{Geometry, MeasureOptions, OutputUnits, ProfileKind};
use crate::profile::{BinFrame, Consts, Events, Profile, ProfileAcc, Row};
use crate::sample::Sample;
use crate::shape::{self, Fronts};
use crate::stats::{self, Estimate};
use crate::traction::{self, Balance};
use colony_core::Params;
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// Conversion of simulation units to the output units.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    pub system: OutputUnits,
    /// t_out = (t in τ) · time_scale.
    pub time_scale: f64,
    pub time_label: String,
    pub v_scale: f64,
    pub v_label: String,
    pub rate_scale: f64,
    pub rate_label: String,
    pub length_label: String,
    pub stress_label: String,
    pub traction_label: String,
    pub density_label: String,
}

impl Units {
    pub fn new(system: OutputUnits, k_a: f64) -> Self {
        let reduced = system == OutputUnits::Reduced && k_a > 0.0;
        if reduced {
            Units {
                system,
                time_scale: k_a,
                time_label: "t·k_a".into(),
                v_scale: 1.0 / k_a,
                v_label: "σ·k_a".into(),
                rate_scale: 1.0 / k_a,
                rate_label: "k_a".into(),
                length_label: "σ".into(),
                stress_label: "ε/σ²".into(),
                traction_label: "ε/σ³".into(),
                density_label: "cells/σ²".into(),
            }
        } else {
            Units {
                system: OutputUnits::Simulation,
                time_scale: 1.0,
                time_label: "t [τ]".into(),
                v_scale: 1.0,
                v_label: "σ/τ".into(),
                rate_scale: 1.0,
                rate_label: "1/τ".into(),
                length_label: "σ".into(),
                stress_label: "ε/σ²".into(),
                traction_label: "ε/σ³".into(),
                density_label: "cells/σ²".into(),
            }
        }
    }
}

/// What an analysis is run on.
#[derive(Clone, Debug)]
pub struct Context {
    pub params: Params,
    pub opts: MeasureOptions,
    pub geometry: Geometry,
    pub profiles: Vec<ProfileKind>,
    /// Box of the run (periodic lengths).
    pub lx: Option<f64>,
    pub ly: Option<f64>,
    pub units: Units,
}

impl Context {
    pub fn new(
        params: Params,
        opts: MeasureOptions,
        sim_box: &colony_core::geometry::SimBox,
    ) -> Result<Self> {
        opts.validate()?;
        let geometry = Geometry::of(sim_box)?;
        let profiles = opts.profiles_for(geometry)?;
        let units = Units::new(opts.units, params.k_a);
        if opts.units == OutputUnits::Reduced && params.k_a <= 0.0 {
            log::warn!("k_a = 0: reduced time t·k_a is undefined, writing simulation units (τ)");
        }
        Ok(Context {
            params,
            opts,
            geometry,
            profiles,
            lx: sim_box.l[0],
            ly: sim_box.l[1],
            units,
        })
    }

    /// Steps per output time unit.
    pub fn steps_per_time(&self) -> f64 {
        1.0 / (self.params.dt * self.units.time_scale)
    }

    pub fn time_of(&self, step: u64) -> f64 {
        step as f64 * self.params.dt * self.units.time_scale
    }

    /// A window in output time units as an inclusive step range.
    pub fn window_steps(&self, w: [f64; 2]) -> [u64; 2] {
        let s = self.steps_per_time();
        [
            (w[0] * s).round().max(0.0) as u64,
            (w[1] * s).round().max(0.0) as u64,
        ]
    }
}

/// One row of the measured time series.
#[derive(Clone, Debug, Serialize)]
pub struct SeriesRow {
    pub step: u64,
    /// Time in output units.
    pub t: f64,
    pub cells: usize,
    /// Colony: cells on the outer edge (alpha shape, `edge`); strip and bulk: the
    /// angular-gap rule, as `boundary_cells_all`.
    pub boundary_cells: usize,
    pub x0_left: Option<f64>,
    pub x0_right: Option<f64>,
    pub half_width: Option<f64>,
    pub r0: Option<f64>,
    pub com: [f64; 2],
    pub clusters: usize,
    pub largest_cluster_fraction: f64,
    pub divisions: u64,
    pub apoptoses: u64,
    /// Boundary cells by the angular-gap rule: the outer edge and the rims of holes.
    pub boundary_cells_all: usize,
    /// Colony: relative rms deviation of the outer-edge cells' distances from r0.
    pub edge_roughness: Option<f64>,
    /// Colony: holes of at least `hole_min_area`, their total area (σ²) and the cells on
    /// their contours.
    pub holes: Option<usize>,
    pub hole_area: Option<f64>,
    pub hole_cells: Option<usize>,
}

/// Data of the last frame for the snapshot plots.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub step: u64,
    pub t: f64,
    pub pos: Vec<[f64; 2]>,
    /// Local pressure (disk average of the per-particle stress), averaged by particle over
    /// `averaged_over` samples of the window's last block where the particle was present.
    pub local_pressure: Vec<f64>,
    pub averaged_over: usize,
    /// p·outward per particle.
    pub polarization: Vec<f64>,
    /// Cell age per particle in output time units.
    pub age: Vec<f64>,
    pub boundary: Vec<bool>,
    /// Colony: outer edge and holes of the frame.
    pub edge: Option<crate::edge::ColonyEdge>,
}

struct PrevCells {
    step: u64,
    centre: HashMap<u64, [f64; 2]>,
}

pub struct Analyzer {
    pub ctx: Context,
    /// Inclusive step ranges.
    pub window: [u64; 2],
    pub fit_window: [u64; 2],
    accs: Vec<ProfileAcc>,
    prev: Option<PrevCells>,
    series: Vec<SeriesRow>,
    box_pressure: Vec<(u64, f64)>,
    last: Option<Sample>,
    /// Local pressure per particle id summed over the samples of the window's last block,
    /// so the snapshot shows a time average rather than one frame's thermal noise.
    snap_sum: HashMap<u64, (f64, u32)>,
    snap_samples: usize,
    pub source: String,
    /// Said in the analysis' warnings (e.g. a window shrunk to a run stopped early).
    notes: Vec<String>,
}

/// Everything an analysis produces.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub ctx: Context,
    pub source: String,
    pub window: [u64; 2],
    pub fit_window: [u64; 2],
    pub profiles: Vec<(Profile, Option<Balance>)>,
    pub bulk_pressure: Option<BulkPressure>,
    pub series: Vec<SeriesRow>,
    pub fits: Fits,
    pub phase: Phase,
    pub snapshot: Option<Snapshot>,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct BulkPressure {
    pub value: f64,
    pub error: f64,
    /// Where the bulk was taken (which profile and coordinate range, σ).
    pub region: String,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Fits {
    /// Expansion speed (output velocity units): d(half width)/dt (strip) or dr0/dt (colony).
    pub speed: Option<Estimate>,
    pub speed_left: Option<Estimate>,
    pub speed_right: Option<Estimate>,
    /// N ∝ t^α over the fit window (t from the start of the run).
    pub alpha: Option<Estimate>,
    /// N_b ∝ N^β over the fit window (colony: outer-edge cells).
    pub beta: Option<Estimate>,
    /// The same with the angular-gap count `boundary_cells_all` (holes included).
    pub beta_all: Option<Estimate>,
    /// dN/dt over the fit window (cells per output time unit).
    pub growth: Option<Estimate>,
    /// Largest retrograde (inward) flow: −min of the outward velocity over the bins of the
    /// front-folded (strip) or radial (colony) profile that were occupied in at least half
    /// of the samples of the best-filled bin; 0 when the flow is outward everywhere. Its
    /// error is that bin's block error; the note says where it was.
    pub retrograde: Option<Estimate>,
    pub n_mean: Option<f64>,
    pub largest_cluster_fraction_mean: Option<f64>,
    pub largest_cluster_fraction_min: Option<f64>,
    pub points: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Phase {
    /// "I", "II", "III", "IV", or null when it cannot be decided.
    pub phase: Option<String>,
    pub name: String,
    pub reason: String,
    /// True when the deciding number is within two errors of its threshold.
    pub uncertain: bool,
    pub numbers: serde_json::Value,
}

/// Front positions averaged over the time-series rows of a window: the geometry the
/// window's profiles and speed belong to (the final frame can be far from it).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrontMean {
    pub half_width: Option<f64>,
    pub x0_left: Option<f64>,
    pub x0_right: Option<f64>,
    pub r0: Option<f64>,
    /// Rows averaged.
    pub rows: usize,
}

impl Analysis {
    /// [`FrontMean`] over the rows with step in `w` (inclusive).
    pub fn front_mean(&self, w: [u64; 2]) -> FrontMean {
        let rows: Vec<&SeriesRow> = self
            .series
            .iter()
            .filter(|r| r.step >= w[0] && r.step <= w[1])
            .collect();
        let mean = |f: &dyn Fn(&SeriesRow) -> Option<f64>| {
            let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        FrontMean {
            half_width: mean(&|r| r.half_width),
            x0_left: mean(&|r| r.x0_left),
            x0_right: mean(&|r| r.x0_right),
            r0: mean(&|r| r.r0),
            rows: rows.len(),
        }
    }

    pub fn profile(&self, kind: ProfileKind) -> Option<&(Profile, Option<Balance>)> {
        self.profiles.iter().find(|(p, _)| p.kind == kind)
    }

    /// Rows of a quantity of a profile.
    pub fn rows(&self, kind: ProfileKind, q: &str) -> Option<&Vec<Row>> {
        self.profile(kind).and_then(|(p, _)| p.quantities.get(q))
    }
}
