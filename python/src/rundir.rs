//! `Simulation.run(out=...)`: a run directory written by `colony_runner`, as `colony run`
//! writes it, with Ctrl-C, the Python callback and the progress display as its events.

use crate::convert::{force_dict, state_dict};
use crate::engine::{Engine, new_sim};
use crate::errors::{ConfigError, run_err, to_py};
use crate::threads::{interruptible, log_warning};
use colony_core::Simulation;
use colony_core::error::ColonyError;
use colony_core::gsd_io::Trajectory;
use colony_core::run::{self, Observer, Progress};
use colony_runner::{Events, Existing, Job};
use pyo3::exceptions::PyFileExistsError;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The error an observer returns to stop a run from Python.
fn stopped(out: &Path) -> ColonyError {
    ColonyError::io(
        out,
        std::io::Error::new(std::io::ErrorKind::Interrupted, "stopped from Python"),
    )
}
/// Observer of a run with outputs: Ctrl-C (through `stop`), the Python callback and the
/// progress display, each taking the GIL only when due.
struct PyObserver<'a> {
    stop: &'a AtomicBool,
    callback: Option<(Py<PyAny>, u64)>,
    progress: Option<Py<PyAny>>,
    err: Option<PyErr>,
    /// Whether the run was stopped from Python (Ctrl-C or the callback's exception).
    stopped: bool,
    out: PathBuf,
}

impl Observer for PyObserver<'_> {
    fn progress(&mut self, p: &Progress) {
        if let Some(f) = &self.progress {
            Python::attach(|py| {
                // A failing progress display must not stop the run.
                let _ = f.call1(py, (p.step, p.total_steps, p.cells));
            });
        }
    }

    fn after_step(&mut self, sim: &Simulation) -> colony_core::Result<()> {
        if self.stop.load(Ordering::Relaxed) {
            self.stopped = true;
            return Err(stopped(&self.out));
        }
        let s = sim.state().step;
        let Some((f, every)) = &self.callback else {
            return Ok(());
        };
        if !s.is_multiple_of(*every) {
            return Ok(());
        }
        let r = Python::attach(|py| -> PyResult<()> {
            let d = state_dict(py, sim.state())?;
            d.set_item("forces", force_dict(py, sim)?)?;
            f.call1(py, (d,))?;
            Ok(())
        });
        r.map_err(|e| {
            self.err = Some(e);
            self.stopped = true;
            stopped(&self.out)
        })
    }
}

/// After a run into `out` was stopped from Python at a complete step: summary.json
/// says so and how to continue. The directory's last frame stays the last periodic one,
/// so that continuing from it gives the bits of an uninterrupted run (as a restart of a
/// killed `colony run` does).
fn finish_stopped(sim: &Simulation, out: &Path, why: &str) -> Result<(), ColonyError> {
    let step = sim.state().step;
    let path = out.join(run::SUMMARY);
    let text = std::fs::read_to_string(&path).map_err(|e| ColonyError::io(&path, e))?;
    let mut doc: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ColonyError::Config(format!("{}: {e}", path.display())))?;
    let last = doc["last_frame_step"].clone();
    doc["status"] = "interrupted".into();
    doc["message"] = format!(
        "{why} at step {step}; the last frame is step {last}: sim.run(out=...) again on this directory, or `colony run --restart {}`, continues from it (the steps after it are redone, giving the bits of an uninterrupted run)",
        out.display()
    )
    .into();
    let json = serde_json::to_vec_pretty(&doc).unwrap_or_default();
    run::write_atomic(&path, &json)
}

impl Events for PyObserver<'_> {
    fn warn(&mut self, msg: &str) {
        log_warning(msg);
    }
}

impl Engine {
    /// The body of `run_dir` (see there).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run_into(
        &mut self,
        py: Python<'_>,
        out: PathBuf,
        total: u64,
        every: Option<u64>,
        (callback, callback_every): (Option<Py<PyAny>>, u64),
        progress: Option<Py<PyAny>>,
        force: bool,
        plots: bool,
    ) -> PyResult<(String, Vec<PathBuf>)> {
        let mut cfg = self.cfg.clone();
        if let Some(e) = every {
            cfg.output.trajectory_every = e;
        }
        let traj = out.join(run::TRAJECTORY);
        // Stopped from Python into this directory, and unchanged since: continue from
        // the directory's last frame, as a restart from it would.
        if self
            .stopped_at
            .take()
            .is_some_and(|(d, g)| d == out && g == self.generation)
        {
            let st = Trajectory::open(&traj)
                .and_then(|t| t.read(-1))
                .map_err(to_py)?;
            self.views.release(py, &mut self.sim);
            self.generation += 1;
            self.sim = new_sim(self.sim.params().clone(), st, &self.cfg).map_err(to_py)?;
        }
        // Continue in place when the directory's last frame is this state.
        let resume = colony_runner::dir::ends_at(&out, self.sim.state().step);
        if traj.exists() && !resume && !force {
            return Err(PyFileExistsError::new_err(format!(
                "{} already holds a run whose last frame is not step {}: give another directory, or force=True to replace it",
                out.display(),
                self.sim.state().step
            )));
        }
        if self.sim.state().step >= total {
            return Err(ConfigError::new_err(format!(
                "the state is at step {} and the run would end at step {total}: nothing to run",
                self.sim.state().step
            )));
        }
        if !self.ops.is_empty() {
            return Err(ConfigError::new_err(
                "run(out=...) writes its own run directory: detach the attached writers and measurements first (or run without out=)",
            ));
        }
        // A folder one cannot write to fails here with the system's error (the writers
        // would report it as a trajectory error).
        let existed = traj.exists();
        std::fs::create_dir_all(&out)
            .and_then(|_| {
                std::fs::OpenOptions::new()
                    .write(true)
                    .create(true)
                    .truncate(false)
                    .open(&traj)
            })
            .and_then(|_| match existed {
                true => Ok(()),
                false => std::fs::remove_file(&traj),
            })
            .map_err(|e| to_py(ColonyError::io(&traj, e)))?;
        self.views.release(py, &mut self.sim);
        self.generation += 1;
        let threads = self.pool.current_num_threads();
        let callback = callback
            .filter(|_| callback_every > 0)
            .map(|f| (f, callback_every));
        // force=True replaces a run that this state does not continue; other files of a
        // directory without a trajectory stay.
        let existing = if existed && !resume {
            Existing::Replace
        } else {
            Existing::Keep
        };
        let job = Job::new(cfg, out.clone(), total, resume, existing);
        let sim = &mut self.sim;
        let start = sim.state().step;
        let (res, raised) = interruptible(py, &self.pool, |stop| {
            let mut obs = PyObserver {
                stop,
                callback,
                progress,
                err: None,
                stopped: false,
                out: out.clone(),
            };
            // Claimed on the thread that runs it: the lock is re-entrant on it only.
            let res = job
                .claim(start, None)
                .and_then(|_lock| job.run(sim, threads, plots, &mut obs));
            if obs.stopped {
                let why = if obs.err.is_some() {
                    "stopped by the callback's exception"
                } else {
                    "interrupted (KeyboardInterrupt)"
                };
                if let Err(e) = finish_stopped(sim, &out, why) {
                    log_warning(&format!("the interrupted run's summary: {e}"));
                }
            }
            (res, obs.err, obs.stopped)
        });
        let (res, cb_err, was_stopped) = res;
        if was_stopped {
            self.stopped_at = Some((out.clone(), self.generation));
        }
        if let Some(e) = raised.or(cb_err) {
            return Err(e);
        }
        let done = res.map_err(run_err)?;
        let mut files = done.measurements;
        files.extend(done.plots);
        Ok((
            serde_json::to_string(&done.summary).unwrap_or_default(),
            files,
        ))
    }
}
