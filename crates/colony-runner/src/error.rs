//! Errors of a run. The texts are the command line's: `colony run` prints them with their
//! causes (`{:#}`), Python raises them as its exceptions.

use colony_core::ColonyError;
use colony_measure::MeasureError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum RunError {
    /// The engine's own errors (config, trajectory, I/O, blow-up, a busy directory).
    #[error(transparent)]
    Core(#[from] ColonyError),
    /// The in-run measurement refused before the run started.
    #[error(transparent)]
    Measure(#[from] MeasureError),
    /// The run ran; its measurements could not be finished.
    #[error("the run finished, but its measurements for {dir} failed")]
    Measurements {
        dir: String,
        #[source]
        source: MeasureError,
    },
    /// A request the run refuses; the text says what to give instead.
    #[error("{0}")]
    Refused(String),
    /// A file of the run directory that could not be changed, with what it was for.
    #[error("{what}")]
    File {
        what: String,
        #[source]
        source: std::io::Error,
    },
    /// A document that does not serialise (never for the engine's own types).
    #[error(transparent)]
    Encode(#[from] serde_json::Error),
    /// A JSON document of the run directory that does not parse.
    #[error("{what}")]
    Json {
        what: String,
        #[source]
        source: serde_json::Error,
    },
}

pub type Result<T> = std::result::Result<T, RunError>;

impl RunError {
    pub(crate) fn file(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> Self {
        let what = what.into();
        move |source| RunError::File { what, source }
    }
}

/// `bail!` of the run's refusals.
macro_rules! refuse {
    ($($t:tt)*) => {
        return Err($crate::error::RunError::Refused(format!($($t)*)))
    };
}
pub(crate) use refuse;
