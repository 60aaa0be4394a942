//! Errors of the calibration library; each names the spec key, target or file at fault.

use colony_sweep::SweepError;
use std::path::Path;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CalError {
    #[error("calibration spec {path}: {msg}")]
    Spec { path: String, msg: String },
    #[error("calibration directory {dir}: {msg}")]
    Dir { dir: String, msg: String },
    #[error("target `{target}`: {msg}")]
    Target { target: String, msg: String },
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error("I/O on {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("plot: {0}")]
    Plot(String),
}

pub type Result<T> = std::result::Result<T, CalError>;

impl CalError {
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        CalError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
    pub fn dir(dir: impl AsRef<Path>, msg: impl Into<String>) -> Self {
        CalError::Dir {
            dir: dir.as_ref().display().to_string(),
            msg: msg.into(),
        }
    }
    pub fn target(t: &str, msg: impl Into<String>) -> Self {
        CalError::Target {
            target: t.to_string(),
            msg: msg.into(),
        }
    }
}
