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
    /// Frames every `every` steps; the config is stored with the first frame.
    Gsd {
        w: Box<TrajectoryWriter>,
        config: Option<String>,
    },
    /// timeseries.csv rows every `every` steps.
    Table {
        w: std::io::BufWriter<std::fs::File>,
    },
    /// The in-run measurements; `None` once finished.
    Measure {
        obs: Option<Box<MeasureObserver>>,
        stop: u64,
    },
}

pub struct Op {
    pub id: u64,
    pub every: u64,
    pub path: PathBuf,
    pub kind: Kind,
    /// Whether the op has had its chance at the step it was attached at.
    started: bool,
}

/// How a writer treats an existing file: "x" refuse, "w" replace, "a" append (GSD).
fn check_mode(path: &Path, mode: &str) -> Result<(), ColonyError> {
    match mode {
        "x" if path.exists() => Err(ColonyError::Config(format!(
            "{} exists: give another file, or mode=\"w\" to replace it (\"a\" appends)",
            path.display()
        ))),
        "x" | "w" | "a" => Ok(()),
        m => Err(ColonyError::Config(format!(
            "mode = {m:?}: one of \"x\" (new file only), \"w\" (replace), \"a\" (append)"
        ))),
    }
}

fn check_every(every: u64) -> Result<(), ColonyError> {
    if every == 0 {
        return Err(ColonyError::Config(
            "trigger = 0: a period of at least 1 step".into(),
        ));
    }
    Ok(())
}

impl Op {
    pub fn gsd(
        id: u64,
        path: PathBuf,
        every: u64,
        mode: &str,
        cfg: &Config,
    ) -> Result<Op, ColonyError> {
        check_every(every)?;
        check_mode(&path, mode)?;
        let append = mode == "a" && path.exists();
        let w = if append {
            TrajectoryWriter::append(&path)?
        } else {
            TrajectoryWriter::create(&path)?
        };
        let config = (w.frames() == 0).then(|| cfg.to_toml_string());
        Ok(Op {
            id,
            every,
            path,
            kind: Kind::Gsd {
                w: Box::new(w),
                config,
            },
            started: false,
        })
    }

    pub fn table(id: u64, path: PathBuf, every: u64, mode: &str) -> Result<Op, ColonyError> {
        check_every(every)?;
        check_mode(&path, mode)?;
        let append = mode == "a" && path.exists();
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
            every,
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
            every: 1,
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
            _ => step.is_multiple_of(self.every),
        }
    }

    /// Whether the step to `next` must compute the virial for this op.
    pub fn wants_virial(&self, next: u64) -> bool {
        match &self.kind {
            Kind::Table { .. } => next.is_multiple_of(self.every),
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
