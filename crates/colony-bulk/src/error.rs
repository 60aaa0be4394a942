//! Errors of a bulk measurement. Each names what went wrong in the terms of the
//! measurement (which field, which run, which limit), so the CLI can print it as is.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum BulkError {
    /// A `[bulk]` option or a model parameter outside what a bulk measurement can use.
    #[error("bulk option `{field}` = {value}: {allowed}")]
    Option {
        field: String,
        value: String,
        allowed: String,
    },
    /// The configuration could not be read or is invalid for the engine.
    #[error(transparent)]
    Core(#[from] colony_core::ColonyError),
    /// The fixed-area run did not reach a steady state within `relax_max`.
    #[error(
        "run too short to relax: after t·k_a = {t_ka:.3} the cell number and pressure still drift \
         (MSER truncation at the limit); raise [bulk] relax_max (now {relax_max}) or start \
         nearer the homeostatic density (init_density)"
    )]
    TooShort { t_ka: f64, relax_max: f64 },
    /// The tissue died out (or shrank below the smallest size that has statistics).
    #[error(
        "tissue dies out in the {run}: {cells} cells left at t·k_a = {t_ka:.3} (below min_cells = \
         {min_cells}){hint}"
    )]
    DiedOut {
        run: String,
        hint: &'static str,
        cells: usize,
        min_cells: usize,
        t_ka: f64,
    },
    /// The tissue tore: large voids opened or the density collapsed.
    #[error("tissue tears (cavitates) in the {run} at t·k_a = {t_ka:.3}: {what}{hint}")]
    Cavitated {
        run: String,
        t_ka: f64,
        what: String,
        hint: &'static str,
    },
    /// The periodic box is (or the barostat made it) too small for the interaction cutoff.
    #[error(
        "box too small for the cutoff: {which} L = {l:.3}σ < 3·(R_PP + skin) = {l_min:.3}σ{hint}"
    )]
    BoxTooSmall {
        which: String,
        l: f64,
        l_min: f64,
        hint: String,
    },
    /// The simulation itself failed (blow-up, barostat scale factor invalid, ...).
    #[error("{run}: {source}")]
    Run {
        run: String,
        #[source]
        source: colony_core::ColonyError,
    },
    /// κ could not be obtained from the growth runs.
    #[error("growth response κ not resolved: {0}")]
    Fit(String),
    #[error("I/O on {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("plot {path}: {source}")]
    Plot {
        path: String,
        #[source]
        source: colony_plot::PlotError,
    },
}

pub type Result<T> = std::result::Result<T, BulkError>;

impl BulkError {
    pub fn option(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        BulkError::Option {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        BulkError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
}
