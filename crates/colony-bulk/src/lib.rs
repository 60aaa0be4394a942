//! `colony-bulk`: the bulk tissue properties that the continuum theory needs (MODEL.md
//! §9), measured in periodic boxes without fitting to colony data:
//!
//! - P_H and ρ_H from a fixed-area run that relaxes to k_div = k_a ([`measure::homeostatic`]);
//! - k(P) from Berendsen-barostat runs at imposed pressures around P_H
//!   ([`measure::growth_run`]), its fit k = κ(P_H − P) and the zero crossing as a second P_H;
//! - λ = (ρκγ_b)^(−1/2) and the other scales of the theory ([`measure::Derived`]);
//! - several parameter points side by side ([`measure::measure_points`]);
//! - `bulk.json`, time series, the k(P) plot and a multi-point table ([`report`]).
//!
//! Units: simulation units (σ = ε = m = 1, time τ) inside and in `bulk.json`, with
//! reduced values (κ* = κ/k_a, time t·k_a) alongside. Run lengths are in t·k_a.

pub mod error;
pub mod measure;
pub mod options;
pub mod report;
pub mod runner;
pub mod stats;

pub use error::{BulkError, Result};
pub use measure::{PointResult, Quantity, measure_points};
pub use options::{BulkInput, BulkOptions, Estimator, PointSpec};
