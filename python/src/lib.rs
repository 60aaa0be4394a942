//! `colony._colony`: the engine of `colony-core` for Python. This layer only moves data
//! between the engine and numpy; the object model lives in the pure-Python `colony`
//! package on top of it.

mod convert;
mod engine;
mod errors;
mod functions;
mod ops;
mod rundir;
mod threads;
mod views;

use errors::{BlowUpError, ConfigError, TrajectoryError};
use functions::{analyze, bulk_measure, locate, n_frames, read_frame, theory_predict};
use pyo3::prelude::*;

#[pymodule]
fn _colony(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // run.backend = "gpu" as in the command line.
    colony_gpu::register();
    m.add_class::<engine::Engine>()?;
    m.add_class::<views::ViewGuard>()?;
    m.add_function(wrap_pyfunction!(read_frame, m)?)?;
    m.add_function(wrap_pyfunction!(n_frames, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(locate, m)?)?;
    m.add_function(wrap_pyfunction!(theory_predict, m)?)?;
    m.add_function(wrap_pyfunction!(bulk_measure, m)?)?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("TrajectoryError", py.get_type::<TrajectoryError>())?;
    m.add("BlowUpError", py.get_type::<BlowUpError>())?;
    m.add("VERSION", colony_core::VERSION)?;
    Ok(())
}
