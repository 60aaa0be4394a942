//! The module's functions: trajectory reading, `colony analyze`, the theory and the bulk
//! measurements.

use crate::convert::{state_dict, table_dict};
use crate::errors::{ConfigError, measure_err, readable, to_py};
use crate::threads::{
    CANCELLING, Cancelled, SIGNAL_POLL, interruptible, pool, quiet_cancel_panics,
};
use colony_core::Config;
use colony_core::gsd_io::{self, Trajectory};
use colony_core::run;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// One frame of a trajectory read by colony's own reader.
#[pyfunction]
#[pyo3(signature = (path, frame=-1))]
pub(crate) fn read_frame<'py>(
    py: Python<'py>,
    path: PathBuf,
    frame: i64,
) -> PyResult<Bound<'py, PyDict>> {
    readable(&path)?;
    let st = gsd_io::read_state(&path, frame).map_err(to_py)?;
    state_dict(py, &st)
}

#[pyfunction]
pub(crate) fn n_frames(path: PathBuf) -> PyResult<u64> {
    readable(&path)?;
    Ok(Trajectory::open(&path).map_err(to_py)?.n_frames())
}

/// `colony analyze INPUT --out OUT` (with `--no-plots` unless `plots`): writes the
/// analysis and returns the files written. Ctrl-C returns at once with KeyboardInterrupt
/// and nothing is written: the analysis has no place to stop early, so it finishes on
/// its worker thread and drops its results.
#[pyfunction]
#[pyo3(signature = (input, out=None, plots=false, start=None, stop=None, stride=1, threads=0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn analyze(
    py: Python<'_>,
    input: PathBuf,
    out: Option<PathBuf>,
    plots: bool,
    start: Option<i64>,
    stop: Option<i64>,
    stride: usize,
    threads: usize,
) -> PyResult<(PathBuf, Vec<PathBuf>)> {
    if stride == 0 {
        return Err(ConfigError::new_err("stride = 0: at least 1"));
    }
    let pool = pool(threads)?;
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let job_cancel = cancel.clone();
    pool.spawn(move || {
        let r = (|| -> PyResult<(PathBuf, Vec<PathBuf>)> {
            let (dir, _) = colony_measure::trajectory::locate(&input).map_err(measure_err)?;
            let out = match out {
                Some(o) => o,
                None => colony_measure::trajectory::default_out(&input).map_err(measure_err)?,
            };
            // The options as the CLI builds them: the run's [measure], else the defaults.
            let cfg_path = dir.join(run::CONFIG);
            let mut o = if cfg_path.exists() {
                let cfg = Config::from_file(&cfg_path).map_err(to_py)?;
                colony_measure::MeasureOptions::from_config(&cfg).map_err(measure_err)?
            } else {
                colony_measure::MeasureOptions::default()
            };
            o.plots = plots;
            o.validate().map_err(measure_err)?;
            let req = colony_measure::TrajectoryRequest {
                from: start,
                to: stop,
                stride,
                options: Some(o),
                config: None,
            };
            let a = colony_measure::trajectory::analyze_trajectory(&input, &req)
                .map_err(measure_err)?;
            if job_cancel.load(Ordering::SeqCst) {
                return Ok((out, Vec::new()));
            }
            let files = colony_measure::output::write_analysis(&a, &out, serde_json::json!({}))
                .map_err(measure_err)?;
            Ok((out, files))
        })();
        let _ = tx.send(r);
    });
    py.detach(move || {
        loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(r) => return r,
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("the analysis panicked"));
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                cancel.store(true, Ordering::SeqCst);
                return Err(e);
            }
        }
    })
}

/// Whether a path holds a colony run directory or trajectory (for error messages).
#[pyfunction]
pub(crate) fn locate(input: PathBuf) -> PyResult<(PathBuf, PathBuf)> {
    colony_measure::trajectory::locate(Path::new(&input)).map_err(measure_err)
}

/// `colony_theory::predict` on bulk numbers in simulation units: the theory.json
/// document (as JSON) and the main and delta-strip profile tables.
#[pyfunction]
#[pyo3(signature = (p_h, rho, kappa, gamma, k_a, v0=0.0, p_h_error=None, rho_error=None, kappa_error=None, speed=None, dk_dx=None, x0=None, dx=None, depth=None, points=401, label="python", physical=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn theory_predict<'py>(
    py: Python<'py>,
    p_h: f64,
    rho: f64,
    kappa: f64,
    gamma: f64,
    k_a: f64,
    v0: f64,
    p_h_error: Option<f64>,
    rho_error: Option<f64>,
    kappa_error: Option<f64>,
    speed: Option<(f64, f64)>,
    dk_dx: Option<f64>,
    x0: Option<f64>,
    dx: Option<f64>,
    depth: Option<f64>,
    points: usize,
    label: &str,
    physical: Option<(f64, f64, f64, Option<f64>)>,
) -> PyResult<(String, Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let bulk = colony_theory::TheoryInput {
        p_h,
        p_h_error,
        rho,
        rho_error,
        kappa,
        kappa_error,
        gamma,
        v0,
        k_a,
        units: "simulation".into(),
    };
    let mut req = colony_theory::TheoryRequest::new(bulk, label);
    req.speed = speed;
    req.dk_dx = dk_dx;
    req.x0 = x0;
    if let Some(dx) = dx {
        req.dx = dx;
    }
    req.depth = depth;
    req.points = points;
    if let Some((sigma_m, inv_ka_s, epsilon_j, height_m)) = physical {
        req.physical = Some(
            colony_theory::PhysicalUnits::new(sigma_m, inv_ka_s, epsilon_j, height_m)
                .map_err(|e| PyValueError::new_err(e.to_string()))?,
        );
    }
    let r = colony_theory::predict(&req).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let json = serde_json::to_string(&r).unwrap_or_default();
    Ok((
        json,
        table_dict(py, &r.tables.main)?,
        table_dict(py, &r.tables.delta)?,
    ))
}

/// `colony bulk` from Python: P_H, ρ_H, κ and λ of each (G, ε, v0) point of a bulk config
/// (TOML text with an optional `[bulk]` table). Writes what the CLI writes into `out`
/// (one directory per point when there are several) and returns each point's bulk.json.
#[pyfunction]
#[pyo3(signature = (text, g=Vec::new(), epsilon=Vec::new(), v0=Vec::new(), out=None, threads=1))]
pub(crate) fn bulk_measure(
    py: Python<'_>,
    text: &str,
    g: Vec<f64>,
    epsilon: Vec<f64>,
    v0: Vec<f64>,
    out: Option<PathBuf>,
    threads: usize,
) -> PyResult<Vec<String>> {
    use colony_bulk::{BulkError, BulkInput, PointSpec, report};
    let err = |e: BulkError| match e {
        BulkError::Core(c) => to_py(c),
        other => ConfigError::new_err(other.to_string()),
    };
    let input = BulkInput::from_toml_str(text).map_err(err)?;
    let specs = PointSpec::grid(&g, &epsilon, &v0);
    // Every point is checked before any runs, as the CLI does.
    colony_bulk::batch::check_points(&input.config, &specs, &input.options)
        .map_err(|p| err(p.error))?;
    let threads = threads.max(1);
    let t0 = std::time::Instant::now();
    // Ctrl-C: the progress callback of each run (once per block) unwinds it.
    quiet_cancel_panics();
    let (points, raised) = interruptible(py, &*pool(1)?, |stop| {
        let cancel = |_: &colony_bulk::runner::ProgressEvent| {
            if stop.load(Ordering::Relaxed) {
                std::panic::resume_unwind(Box::new(Cancelled));
            }
        };
        CANCELLING.fetch_add(1, Ordering::SeqCst);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            colony_bulk::measure_points(&input.config, &specs, &input.options, threads, &cancel)
        }));
        CANCELLING.fetch_sub(1, Ordering::SeqCst);
        match r {
            Ok(p) => Some(p),
            Err(_) if stop.load(Ordering::Relaxed) => None,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let points = points.expect("only a stopped measurement has no points");
    let tmp;
    let out = match out {
        Some(o) => o,
        None => {
            tmp = std::env::temp_dir().join(format!("colony-bulk-{}", std::process::id()));
            tmp.clone()
        }
    };
    let inv = report::Invocation {
        command: "colony.bulk.measure (Python)".into(),
        threads,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    let written =
        colony_bulk::batch::write_all(&out, &points, &input.options, &inv).map_err(err)?;
    let mut jsons = Vec::new();
    for (dir, _) in &written.points {
        let f = dir.join("bulk.json");
        jsons.push(
            std::fs::read_to_string(&f).map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", f.display()))
            })?,
        );
    }
    Ok(jsons)
}
