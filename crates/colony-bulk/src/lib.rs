//! `colony-bulk`: the bulk tissue properties that the continuum theory needs (MODEL.md
//! §9), measured in periodic boxes without fitting to colony data:
//!
//! - P_H and ρ_H from a fixed-area run that relaxes to k_div = k_a ([`measure::homeostatic`]);
//! - k(P) from Berendsen-barostat runs at imposed pressures around P_H
//!   ([`measure::growth_run`]), its fit k = κ(P_H − P) and the zero crossing as a second P_H;
//! - λ = (ρκγ_b)^(−1/2) and the other scales of the theory ([`measure::Derived`]);
//! - several parameter points side by side ([`measure::measure_points`]);
//! - `bulk.json`, time series, the k(P) plot and a multi-point table ([`report`]);
//! - the steps `colony bulk` and Python share: points checked before they run, counted and
//!   written ([`batch`]).
//!
//! Units: simulation units (σ = ε = m = 1, time τ) inside and in `bulk.json`, with
//! reduced values (κ* = κ/k_a, time t·k_a) alongside. Run lengths are in t·k_a.
//!
//! Cost and precision of the defaults ([`BulkOptions`]: 20×20σ box, ≈ 240 cells at
//! ε* = 2, G* = 16.4; fixed area relaxes in ≈ 0.5 t·k_a and averages over 2 t·k_a; five
//! barostat runs of 0.3 + 1.5 t·k_a): ≈ 5e8 particle-steps per point, ≈ 3–4 min alone on
//! 2 cores at 2.5e6 particle-steps/s. Measured precision there: P_H ± 0.08 ε/σ² (fixed
//! area) and ± 0.11 (zero crossing), ρ_H ± 0.4 %, κ ± 12 %, λ ± 6 %. The error of k per
//! barostat run is ≈ k_a·(N·k_a·t)^(−1/2) (divisions are counted, apoptosis enters at
//! its known rate), so κ improves as the square root of box area × counting time.

pub mod batch;
pub mod error;
pub mod measure;
pub mod options;
pub mod report;
pub mod runner;
pub mod stats;

pub use error::{BulkError, Result};
pub use measure::{PointResult, Quantity, measure_points};
pub use options::{BulkInput, BulkOptions, Estimator, PointSpec};
