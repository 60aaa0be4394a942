//! Errors of the measurement crate. Every message says what was wrong and what to change.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum MeasureError {
    /// Errors of the engine: trajectory I/O, configuration, forces.
    #[error(transparent)]
    Core(#[from] colony_core::ColonyError),
    /// The `[measure]` section or a command-line option is invalid.
    #[error("measure option `{field}`: {reason}")]
    Option { field: String, reason: String },
    /// The input cannot be measured (wrong geometry, no frames, missing fields).
    #[error("input: {0}")]
    Input(String),
    /// The time window does not fit the run or the chosen frames.
    #[error("window: {0}")]
    Window(String),
    /// Not enough samples for an average with an error bar.
    #[error("too few samples: {0}")]
    TooFewSamples(String),
    /// Bins inside the tissue never held a particle: the bin width is too small.
    #[error("empty bins: {0}")]
    EmptyBins(String),
    /// A computed number is not finite (a blown-up run, or a bug).
    #[error("non-finite result: {0}")]
    NonFinite(String),
    #[error("plot: {0}")]
    Plot(#[from] colony_plot::PlotError),
    #[error("I/O on {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, MeasureError>;

impl MeasureError {
    pub fn option(field: &str, reason: impl Into<String>) -> Self {
        MeasureError::Option {
            field: field.to_string(),
            reason: reason.into(),
        }
    }
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        MeasureError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
}
