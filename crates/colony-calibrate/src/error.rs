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
    /// Also the I/O errors: the sweep's error names the file the same way.
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

pub type Result<T> = std::result::Result<T, CalError>;

impl CalError {
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        SweepError::io(path, source).into()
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
