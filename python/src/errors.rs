//! Python exceptions of the engine's errors, with the command line's texts.

use colony_core::error::ColonyError;
use colony_runner::RunError;
use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyNotADirectoryError, PyOSError,
    PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use std::path::Path;

create_exception!(
    _colony,
    ConfigError,
    PyValueError,
    "A config or state the engine refuses; the text is the CLI's (field, value, allowed range)."
);
create_exception!(
    _colony,
    TrajectoryError,
    PyValueError,
    "A trajectory that cannot be read as asked."
);
create_exception!(
    _colony,
    BlowUpError,
    PyRuntimeError,
    "The simulation blew up (non-finite or runaway state)."
);

/// An I/O error as the OSError subclass Python would raise for it, with the CLI's text.
pub(crate) fn os_err(kind: std::io::ErrorKind, msg: String) -> PyErr {
    use std::io::ErrorKind as K;
    match kind {
        K::NotFound => PyFileNotFoundError::new_err(msg),
        K::PermissionDenied | K::ReadOnlyFilesystem => PyPermissionError::new_err(msg),
        K::AlreadyExists => PyFileExistsError::new_err(msg),
        K::IsADirectory => PyIsADirectoryError::new_err(msg),
        K::NotADirectory => PyNotADirectoryError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

/// A trajectory to read: a missing file or a folder raise the OSError subclass Python's
/// `open` would (the trajectory reader reports them as trajectory errors).
pub(crate) fn readable(path: &Path) -> PyResult<()> {
    let m = std::fs::metadata(path).map_err(|e| to_py(ColonyError::io(path, e)))?;
    if m.is_dir() {
        return Err(os_err(
            std::io::ErrorKind::IsADirectory,
            format!("{}: a folder, not a trajectory file", path.display()),
        ));
    }
    Ok(())
}

pub(crate) fn to_py(e: ColonyError) -> PyErr {
    let msg = e.to_string();
    if let ColonyError::Io { source, .. } = &e {
        return os_err(source.kind(), msg);
    }
    match e {
        ColonyError::Config(_) | ColonyError::OutOfRange { .. } | ColonyError::Geometry(_) => {
            ConfigError::new_err(msg)
        }
        ColonyError::Trajectory { .. } => TrajectoryError::new_err(msg),
        ColonyError::BlowUp { .. } => BlowUpError::new_err(msg),
        ColonyError::Io { .. } | ColonyError::Busy(_) => PyOSError::new_err(msg),
    }
}

pub(crate) fn measure_err(e: colony_measure::MeasureError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

/// A run's error: the engine's as [`to_py`]; a measurement's as the config error it was
/// before the runner existed; a file of the run directory as its OSError.
pub(crate) fn run_err(e: RunError) -> PyErr {
    match e {
        RunError::Core(c) => to_py(c),
        RunError::Measure(m) | RunError::Measurements { source: m, .. } => {
            to_py(ColonyError::Config(m.to_string()))
        }
        RunError::File { what, source } => os_err(source.kind(), format!("{what}: {source}")),
        other => ConfigError::new_err(other.to_string()),
    }
}
