//! Operations attached to an engine from Python (HOOMD's writers and analyzers): a GSD
//! writer, a time-series table and the `[measure]` measurements, each with a period in
//! steps. They run inside the GIL-free step loop, with the same code as `colony run`.

use colony_core::error::ColonyError;
use colony_core::gsd_io::TrajectoryWriter;
use colony_core::run::{self, Observer};
use colony_core::{Config, Simulation};
use colony_measure::MeasureObserver;
use std::io::Write;
use std::path::{Path, PathBuf};

pub enum Kind {
    /// Frames at its trigger's steps; the config is stored with the first frame.
    Gsd {
        w: Box<TrajectoryWriter>,
        config: Option<String>,
    },
    /// timeseries.csv rows at its trigger's steps.
    Table {
        w: std::io::BufWriter<std::fs::File>,
    },
    /// The in-run measurements; `None` once finished.
    Measure {
        obs: Option<Box<MeasureObserver>>,
        stop: u64,
    },
}

/// When an op runs: HOOMD's triggers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trigger {
    /// Steps `phase + k·period`, k ≥ 0.
    Periodic { period: u64, phase: u64 },
    /// Every step after this one.
    After(u64),
    /// Every step before this one.
    Before(u64),
    /// This step only.
    On(u64),
}

impl Trigger {
    /// From the Python triggers' (kind, a, b): ("periodic", period, phase), ("after",
    /// step, 0), ("before", step, 0), ("on", step, 0).
    pub fn new(kind: &str, a: u64, b: u64) -> Result<Trigger, ColonyError> {
        Ok(match kind {
            "periodic" if a == 0 => {
                return Err(ColonyError::Config(
                    "trigger period = 0: a period of at least 1 step".into(),
                ));
            }
            "periodic" => Trigger::Periodic {
                period: a,
                phase: b,
            },
            "after" => Trigger::After(a),
            "before" => Trigger::Before(a),
            "on" => Trigger::On(a),
            k => {
                return Err(ColonyError::Config(format!(
                    "trigger kind {k:?}: one of periodic, after, before, on"
                )));
            }
        })
    }

    pub fn fires(&self, step: u64) -> bool {
        match *self {
            Trigger::Periodic { period, phase } => {
                step >= phase && (step - phase).is_multiple_of(period)
            }
            Trigger::After(t) => step > t,
            Trigger::Before(t) => step < t,
            Trigger::On(t) => step == t,
        }
    }
}

pub struct Op {
    pub id: u64,
    pub trigger: Trigger,
    pub path: PathBuf,
    pub kind: Kind,
    /// Whether the op has had its chance at the step it was attached at.
    started: bool,
}

/// How a writer treats an existing file: "x" refuse, "w" replace, "a" append (GSD).
/// Also opens the file for writing (creating it, keeping what it holds), so that a
/// folder one cannot write to fails here with the system's error.
fn check_mode(path: &Path, mode: &str) -> Result<(), ColonyError> {
    match mode {
        "x" if path.exists() => Err(ColonyError::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "the file exists: give another file, or mode=\"w\" to replace it (\"a\" appends)",
            ),
        )),
        "x" | "w" | "a" => std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map(drop)
            .map_err(|e| ColonyError::io(path, e)),
        m => Err(ColonyError::Config(format!(
            "mode = {m:?}: one of \"x\" (new file only), \"w\" (replace), \"a\" (append)"
        ))),
    }
}

impl Op {
    pub fn gsd(
        id: u64,
        path: PathBuf,
        trigger: Trigger,
        mode: &str,
        cfg: &Config,
    ) -> Result<Op, ColonyError> {
        let existed = path.exists();
        check_mode(&path, mode)?;
        let append = mode == "a" && existed;
        let w = if append {
            TrajectoryWriter::append(&path)?
        } else {
            TrajectoryWriter::create(&path)?
        };
        let config = (w.frames() == 0).then(|| cfg.to_toml_string());
        Ok(Op {
            id,
            trigger,
            path,
            kind: Kind::Gsd {
                w: Box::new(w),
                config,
            },
            started: false,
        })
    }

    pub fn table(id: u64, path: PathBuf, trigger: Trigger, mode: &str) -> Result<Op, ColonyError> {
        let existed = path.exists();
        check_mode(&path, mode)?;
        let append = mode == "a" && existed;
        let f = std::fs::OpenOptions::new()
            .create(true)
            .append(append)
            .write(true)
            .truncate(!append)
            .open(&path)
            .map_err(|e| ColonyError::io(&path, e))?;
        let mut w = std::io::BufWriter::new(f);
        if !append {
            writeln!(w, "{}", run::TS_HEADER).map_err(|e| ColonyError::io(&path, e))?;
        }
        Ok(Op {
            id,
            trigger,
            path,
            kind: Kind::Table { w },
            started: false,
        })
    }

    /// The measurements of `cfg`'s `[measure]` from now to step `stop`, written into
    /// `out/analysis/` when finished.
    pub fn measure(
        id: u64,
        out: PathBuf,
        cfg: &Config,
        sim: &Simulation,
        stop: u64,
    ) -> Result<Op, ColonyError> {
        let start = sim.state().step;
        if stop <= start {
            return Err(ColonyError::Config(format!(
                "stop = {stop}: after the current step {start}"
            )));
        }
        let obs = MeasureObserver::new(cfg, sim, start, stop)
            .map_err(|e| ColonyError::Config(e.to_string()))?;
        Ok(Op {
            id,
            trigger: Trigger::Periodic {
                period: 1,
                phase: 0,
            },
            path: out,
            kind: Kind::Measure {
                obs: Some(Box::new(obs)),
                stop,
            },
            started: true,
        })
    }

    fn due(&self, step: u64) -> bool {
        match &self.kind {
            Kind::Measure { obs, stop } => obs.is_some() && step <= *stop,
            _ => self.trigger.fires(step),
        }
    }

    /// Whether the step to `next` must compute the virial for this op.
    pub fn wants_virial(&self, next: u64) -> bool {
        match &self.kind {
            Kind::Table { .. } => self.trigger.fires(next),
            Kind::Measure { obs: Some(o), stop } => next <= *stop && o.wants_virial(next),
            _ => false,
        }
    }

    /// Finishes: flushes a writer; writes a measurement's analysis. Returns its files.
    pub fn finish(&mut self, sim: &mut Simulation) -> Result<Vec<PathBuf>, ColonyError> {
        match &mut self.kind {
            Kind::Gsd { .. } => Ok(vec![self.path.clone()]),
            Kind::Table { w } => {
                w.flush().map_err(|e| ColonyError::io(&self.path, e))?;
                Ok(vec![self.path.clone()])
            }
            Kind::Measure { obs, .. } => match obs.take() {
                Some(o) => o
                    .finish(sim, &self.path)
                    .map_err(|e| ColonyError::Config(e.to_string())),
                None => Ok(Vec::new()),
            },
        }
    }

    /// Whether a measurement has reached its stop step (and can be finished).
    pub fn measure_done(&self, step: u64) -> bool {
        matches!(&self.kind, Kind::Measure { obs: Some(_), stop } if step >= *stop)
    }
}

/// Runs the ops due at the current step. A GSD frame is followed by recomputing forces
/// from scratch, as `colony run` does after each frame, so that a restart from it retraces
/// the run bit for bit (and a run with the same frame period gives the CLI's bits).
pub fn fire(ops: &mut [Op], sim: &mut Simulation, first: bool) -> Result<(), ColonyError> {
    let step = sim.state().step;
    let mut wrote_frame = false;
    for op in ops.iter_mut() {
        // At the start of a run only ops that never ran at this step fire.
        if first && op.started {
            continue;
        }
        op.started = true;
        if !op.due(step) {
            continue;
        }
        match &mut op.kind {
            Kind::Gsd { w, config } => {
                if !sim.state().cells.is_empty() {
                    sim.prepare()?;
                    w.write(sim.state(), config.take().as_deref())?;
                    wrote_frame = true;
                }
            }
            Kind::Table { w } => {
                if first {
                    sim.prepare()?;
                    sim.refresh_virial();
                }
                w.write_all(run::timeseries_row(sim).as_bytes())
                    .and_then(|_| w.flush())
                    .map_err(|e| ColonyError::io(&op.path, e))?;
            }
            Kind::Measure { obs: Some(o), .. } => {
                if !first {
                    o.after_step(sim)?;
                }
            }
            Kind::Measure { obs: None, .. } => {}
        }
    }
    if wrote_frame {
        sim.invalidate_forces();
        sim.prepare()?;
    }
    Ok(())
}
