//! One `colony paper` call over several figures: every figure planned first, the runs any
//! of them needs gathered once (shared runs run once), run `jobs` at a time here, and the
//! costs in the terms `colony paper list` and the report give them.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use colony_sweep::point::{PointOptions, PointOutcome, run_point};

use crate::Result;
use crate::figure::{self, EST_RATE, Figure, FigureRecord, Needed, Scale};

/// Core hours of `particle_steps` at the estimated rate [`EST_RATE`].
pub fn core_hours(particle_steps: f64) -> f64 {
    particle_steps / EST_RATE / 3600.0
}

/// What the figures of one call need: their sweep directories, and the runs not done yet,
/// each once.
#[derive(Debug, Default)]
pub struct Planned {
    pub dirs: Vec<PathBuf>,
    pub todo: Vec<Needed>,
}

impl Planned {
    /// The point indices of `dir` that are to run (for a SLURM submission of that sweep).
    pub fn indices_in(&self, dir: &Path) -> Vec<usize> {
        self.todo
            .iter()
            .filter(|n| n.dir == dir)
            .map(|n| n.index)
            .collect()
    }
}

/// Plans every figure (writing their sweep directories) and gathers what they need.
pub fn plan_all(figs: &[Figure], scale: Scale, out: &Path) -> Result<Planned> {
    let mut p = Planned::default();
    for f in figs {
        for d in figure::plan(f, scale, out)? {
            if !p.dirs.contains(&d) {
                p.dirs.push(d);
            }
        }
        for n in figure::needed(f, scale, out)? {
            if !p.todo.contains(&n) {
                p.todo.push(n);
            }
        }
    }
    Ok(p)
}

/// The run time (s) and particle-steps of a figure's runs, summed.
pub fn run_totals(rec: &FigureRecord) -> (f64, f64) {
    rec.runs
        .iter()
        .fold((0.0, 0.0), |(w, p), r| (w + r.wall_s, p + r.particle_steps))
}

/// What [`run_pool`] reports as it goes.
#[derive(Debug, Clone, PartialEq)]
pub enum PoolEvent<'a> {
    Started {
        label: &'a str,
    },
    /// A run ended; `done` of `total` have ended so far; `what` says how ("FAILED in
    /// simulate", "already done", ...).
    Ended {
        label: &'a str,
        what: String,
        done: usize,
        total: usize,
        seconds: f64,
    },
}

/// Runs the points `jobs` at a time (each through `run_point`, which holds the point's lock
/// and spawns the simulation `exe`); returns the failures, one line each.
pub fn run_pool(
    todo: &[Needed],
    jobs: usize,
    exe: &Path,
    on: &(dyn Fn(PoolEvent<'_>) + Sync),
) -> Vec<String> {
    let queue = Mutex::new(todo.iter().collect::<VecDeque<_>>());
    let failed = Mutex::new(Vec::new());
    let total = todo.len();
    let done = Mutex::new(0usize);
    let fail = |m: String| {
        if let Ok(mut f) = failed.lock() {
            f.push(m);
        }
    };
    std::thread::scope(|s| {
        for _ in 0..jobs.min(total.max(1)) {
            s.spawn(|| {
                // The guard is consumed inside and_then: no lock is held while a point runs.
                let next = || queue.lock().ok().and_then(|mut q| q.pop_front());
                while let Some(n) = next() {
                    on(PoolEvent::Started { label: &n.label });
                    let t = std::time::Instant::now();
                    let opts = PointOptions {
                        exe: exe.to_path_buf(),
                        threads: None,
                        retry_failed: false,
                    };
                    let what = match run_point(&n.dir, n.index, &opts) {
                        Ok(PointOutcome::Done { status, .. }) => status,
                        Ok(PointOutcome::AlreadyDone) => "already done".into(),
                        Ok(PointOutcome::Busy) => "run by another process".into(),
                        Ok(PointOutcome::SkippedFailed(e)) => {
                            fail(format!("{}: failed before ({e})", n.label));
                            "failed before".into()
                        }
                        Ok(PointOutcome::Failed { stage, error, .. }) => {
                            fail(format!("{} ({stage}): {error}", n.label));
                            format!("FAILED in {stage}")
                        }
                        Err(e) => {
                            fail(format!("{}: {e}", n.label));
                            "FAILED".into()
                        }
                    };
                    let k = done
                        .lock()
                        .map(|mut d| {
                            *d += 1;
                            *d
                        })
                        .unwrap_or(0);
                    on(PoolEvent::Ended {
                        label: &n.label,
                        what,
                        done: k,
                        total,
                        seconds: t.elapsed().as_secs_f64(),
                    });
                }
            });
        }
    });
    failed.into_inner().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_hours_at_the_estimated_rate() {
        assert_eq!(core_hours(EST_RATE * 3600.0), 1.0);
        assert_eq!(core_hours(0.0), 0.0);
    }

    #[test]
    fn only_the_runs_of_a_directory_are_submitted_with_it() {
        let n = |d: &str, i: usize| Needed {
            dir: PathBuf::from(d),
            index: i,
            label: format!("{d}/{i}"),
            state: "pending",
        };
        let p = Planned {
            dirs: vec!["a".into(), "b".into()],
            todo: vec![n("a", 0), n("b", 3), n("a", 2)],
        };
        assert_eq!(p.indices_in(Path::new("a")), vec![0, 2]);
        assert_eq!(p.indices_in(Path::new("c")), Vec::<usize>::new());
    }

    #[test]
    fn a_pool_reports_every_run_and_its_failures() {
        let d = tempfile::tempdir().unwrap();
        // No sweep here: each run fails to load its plan, and says so.
        let todo: Vec<Needed> = (0..3)
            .map(|i| Needed {
                dir: d.path().join("nosweep"),
                index: i,
                label: format!("p{i}"),
                state: "pending",
            })
            .collect();
        let seen = Mutex::new(Vec::new());
        let failed = run_pool(&todo, 2, Path::new("/nonexistent/colony"), &|e| {
            if let PoolEvent::Ended { done, total, .. } = e {
                seen.lock().unwrap().push((done, total));
            }
        });
        assert_eq!(failed.len(), 3, "{failed:?}");
        let mut seen = seen.into_inner().unwrap();
        seen.sort();
        assert_eq!(seen, vec![(1, 3), (2, 3), (3, 3)]);
    }
}
