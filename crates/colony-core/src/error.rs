//! Errors of the library. Messages name the field, the value and what is allowed.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum ColonyError {
    #[error("config: {0}")]
    Config(String),
    #[error("config field `{field}` = {value}: {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
    #[error("simulation blew up at step {step}: {reason}")]
    BlowUp { step: u64, reason: String },
    /// Another process writes the directory (see [`crate::lock`]).
    #[error("{0}")]
    Busy(String),
    #[error("geometry: {0}")]
    Geometry(String),
    #[error("trajectory {path}: {reason}")]
    Trajectory { path: String, reason: String },
    #[error("I/O on {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T> = std::result::Result<T, ColonyError>;

impl ColonyError {
    pub fn range(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        ColonyError::OutOfRange {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        ColonyError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
    pub fn traj(path: impl AsRef<std::path::Path>, reason: impl Into<String>) -> Self {
        ColonyError::Trajectory {
            path: path.as_ref().display().to_string(),
            reason: reason.into(),
        }
    }
}
