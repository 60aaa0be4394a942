//! Errors of the sweep library. Each message names the spec key, axis, point or file at fault.

use std::path::Path;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SweepError {
    /// The spec file itself: syntax, unknown keys, missing `base`.
    #[error("sweep spec {path}: {msg}")]
    Spec { path: String, msg: String },
    /// One axis: unknown parameter, empty, bad range.
    #[error("axis `{axis}`: {msg}")]
    Axis { axis: String, msg: String },
    /// One point's config does not validate.
    #[error("point {point}: {msg}")]
    Point { point: String, msg: String },
    /// The sweep directory: not a sweep, planned from another spec, edited by hand.
    #[error("sweep directory {dir}: {msg}")]
    Dir { dir: String, msg: String },
    #[error("I/O on {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {msg}")]
    Parse { path: String, msg: String },
    #[error("slurm: {0}")]
    Slurm(String),
    #[error("plot: {0}")]
    Plot(String),
    #[error("{0}")]
    Usage(String),
}

pub type Result<T> = std::result::Result<T, SweepError>;

impl SweepError {
    pub fn io(path: impl AsRef<Path>, source: std::io::Error) -> Self {
        SweepError::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }
    pub fn parse(path: impl AsRef<Path>, msg: impl std::fmt::Display) -> Self {
        SweepError::Parse {
            path: path.as_ref().display().to_string(),
            msg: msg.to_string(),
        }
    }
    pub fn dir(dir: impl AsRef<Path>, msg: impl Into<String>) -> Self {
        SweepError::Dir {
            dir: dir.as_ref().display().to_string(),
            msg: msg.into(),
        }
    }
    pub fn axis(axis: &str, msg: impl Into<String>) -> Self {
        SweepError::Axis {
            axis: axis.to_string(),
            msg: msg.into(),
        }
    }
}
