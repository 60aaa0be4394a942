//! `colony-runner`: one run with its outputs, as `colony run` and Python's
//! `Simulation.run(out=...)` make it. Above `colony-core` (the run loop, its files) and
//! `colony-measure` (in-run measurements, run plots), it holds what both front ends do
//! around the loop:
//!
//! - [`restart`]: where a run starts (a config, or the last readable frame of an earlier
//!   run), the checks of a restart's physics and the record of its allowed changes;
//! - [`dir`]: when a new run may take a directory (`--force`), and what a continued run
//!   keeps of the earlier parts;
//! - [`Job`]: claims the directory, then runs with the `[measure]` measurements, draws
//!   the run plots and finishes the measurements;
//! - [`bench`]: the benchmark tissue and one timed measurement (`colony bench`), the pair
//!   kernel `COLONY_ISA` chooses; [`progress`]: the end time a progress line shows.
//!
//! It never prints: progress and the end of the run go to an [`Events`] observer, warnings
//! to the `log` facade (or [`Events::warn`]).
//!
//! ```
//! use colony_core::{Config, Simulation};
//! use colony_runner::{Existing, Job, NoEvents};
//! let cfg = Config::from_toml_str("[run]\nsteps = 100\n[output]\ntrajectory_every = 50\n").unwrap();
//! let mut sim = Simulation::from_config(&cfg).unwrap();
//! let dir = tempfile::tempdir().unwrap();
//! let job = Job::new(cfg, dir.path().to_path_buf(), 100, false, Existing::Refuse);
//! let _lock = job.claim(0, None).unwrap();
//! let done = job.run(&mut sim, 1, false, &mut NoEvents).unwrap();
//! assert_eq!((done.summary.status.as_str(), done.summary.final_step), ("completed", 100));
//! assert!(done.measurements.is_empty() && done.plots.is_empty());
//! // Where the time went: the phases of the steps account for part of the wall time.
//! let phases = done.summary.phase_seconds.total();
//! assert!(phases > 0.0 && phases <= done.summary.wall_time_s);
//! ```

pub mod bench;
pub mod dir;
pub mod error;
pub mod progress;
pub mod restart;

pub use dir::{Existing, PLOTS_DIR, RUN_FILES};
pub use error::{Result, RunError};
pub use restart::{Change, Request, Source, prepare};

use colony_core::lock::DirLock;
use colony_core::run::{self, CHANGES, Observer, RunSummary};
use colony_core::{Config, Params, Simulation, State};
use colony_measure::observer::ANALYSIS_DIR;
use colony_measure::{FanOut, MeasureObserver};
use std::path::{Path, PathBuf};

/// The plots every run draws into `plots/`.
pub const RUN_PLOTS: [&str; 3] = ["cells.png", "pressure.png", "snapshot.png"];

/// What a front end sees of a run: the run loop's hooks (progress, every step), the end
/// of the run before its measurements are finished, and warnings.
pub trait Events: Observer {
    /// The run ended (its summary written, its plots drawn); the measurements follow.
    fn ran(&mut self, _summary: &RunSummary) {}
    /// Something the run goes on without (plots not drawn).
    fn warn(&mut self, msg: &str) {
        log::warn!("{msg}");
    }
}

/// Events of nobody.
pub struct NoEvents;
impl Observer for NoEvents {}
impl Events for NoEvents {}

/// One run into one directory.
#[derive(Clone, Debug)]
pub struct Job {
    /// The config of this part of the run (config.toml).
    pub cfg: Config,
    pub out: PathBuf,
    /// The run length in steps counted from step 0.
    pub total: u64,
    /// Append to the run in `out`, whose last frame is the state the run starts from.
    pub resume: bool,
    /// A new run into a directory that holds one.
    pub existing: Existing,
    /// The physics changes of a restart, for `config-changes.json` (`None`: not a restart).
    pub changes: Option<Vec<Change>>,
}

/// A checked request: the run and its first state, before the directory is claimed.
pub struct Prepared {
    pub job: Job,
    pub params: Params,
    pub state: State,
    /// The directory a restart continues, locked since its trajectory was read.
    pub lock: Option<DirLock>,
}

impl Prepared {
    /// Claims the directory and builds the engine on `run.backend`.
    pub fn start(self) -> Result<(Job, Simulation, DirLock)> {
        let lock = self.job.claim(self.state.step, self.lock)?;
        let sim = Simulation::with_kind(self.params, self.state, self.job.cfg.run.backend)?;
        Ok((self.job, sim, lock))
    }
}

/// What a run wrote besides its trajectory, time series and summary.
pub struct Outcome {
    pub summary: RunSummary,
    /// The run plots drawn (none when not asked or when they failed: see [`Events::warn`]).
    pub plots: Vec<PathBuf>,
    /// The files of `analysis/` (none without `[measure]`).
    pub measurements: Vec<PathBuf>,
}

impl Job {
    /// A job that is no restart.
    pub fn new(cfg: Config, out: PathBuf, total: u64, resume: bool, existing: Existing) -> Self {
        Job {
            cfg,
            out,
            total,
            resume,
            existing,
            changes: None,
        }
    }

    /// Takes the run directory for this run (held until the lock is dropped): a new run
    /// takes it as [`Job::existing`] says, a restart records its physics changes, and a
    /// continued run with measurements keeps the earlier ones. Call it on the thread that
    /// runs the job (the lock is re-entrant on that thread only). `start_step` is the
    /// step the run starts from; `held`, the lock on `out` when the caller holds it.
    pub fn claim(&self, start_step: u64, held: Option<DirLock>) -> Result<DirLock> {
        let out = &self.out;
        let lock = if let Some(l) = held {
            l
        } else if self.resume {
            colony_core::lock::lock_dir(out)?
        } else {
            if out.exists() && !out.is_dir() {
                error::refuse!("--out {}: exists and is not a directory", out.display());
            }
            let lock = colony_core::lock::lock_dir(out)?;
            dir::claim_out(out, self.existing)?;
            lock
        };
        if let Some(c) = &self.changes {
            let path = out.join(CHANGES);
            if c.is_empty() {
                if path.exists() {
                    std::fs::remove_file(&path)
                        .map_err(RunError::file(format!("removing {}", path.display())))?;
                }
            } else {
                run::write_atomic(&path, &serde_json::to_vec_pretty(c)?)?;
            }
        }
        if self.resume && self.cfg.measure.is_some() {
            // The continued part is measured alone.
            dir::keep_analysis(out, start_step, self.total)?;
        }
        Ok(lock)
    }

    /// Runs `sim` (at the state the run starts from) to [`Job::total`] with the
    /// `[measure]` measurements when the config has them (checked before the first
    /// step), then draws the run plots when `plots` (a run's results stand without
    /// them), tells `events` that the run ended, and finishes the measurements.
    pub fn run(
        &self,
        sim: &mut Simulation,
        threads: usize,
        plots: bool,
        events: &mut dyn Events,
    ) -> Result<Outcome> {
        let (cfg, out, total) = (&self.cfg, self.out.as_path(), self.total);
        let mut measure = match cfg.measure {
            Some(_) => Some(MeasureObserver::new(cfg, sim, sim.state().step, total)?),
            None => None,
        };
        let summary = match measure.as_mut() {
            Some(m) => {
                let mut both = FanOut {
                    first: &mut *events,
                    second: m,
                };
                run::run(cfg, sim, out, total, self.resume, threads, &mut both)
            }
            None => run::run(cfg, sim, out, total, self.resume, threads, &mut *events),
        }?;
        let plots = if plots {
            draw_plots(out, sim.params(), events)
        } else {
            Vec::new()
        };
        events.ran(&summary);
        let measurements = match measure {
            Some(m) => m
                .finish(sim, out)
                .map_err(|source| RunError::Measurements {
                    dir: out.join(ANALYSIS_DIR).display().to_string(),
                    source,
                })?,
            None => Vec::new(),
        };
        Ok(Outcome {
            summary,
            plots,
            measurements,
        })
    }
}

/// The most worker threads a run accepts, and the cores here: far above the cores is a
/// typo or oversubscription (four times the cores, or 64).
pub fn thread_limit() -> (usize, usize) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores.max(16), cores)
}

/// Draws the run plots of `out`; a failure is a warning.
fn draw_plots(out: &Path, p: &Params, events: &mut dyn Events) -> Vec<PathBuf> {
    match colony_measure::runplots::write(out, p.k_a, p.dt, p.kbt) {
        Ok(()) => RUN_PLOTS
            .map(|f| out.join(PLOTS_DIR).join(f))
            .into_iter()
            .filter(|f| f.exists())
            .collect(),
        Err(e) => {
            events.warn(&format!("plots not written: {e:#}"));
            Vec::new()
        }
    }
}
