//! `colony sweep run`: runs the points on this machine, N at a time, each as a
//! `colony sweep run-point DIR INDEX` subprocess, so the local and SLURM paths share one code
//! path and a point's lock lives exactly as long as the process running it.

use crate::error::{Result, SweepError};
use crate::plan::Plan;
use crate::point::{self, PointState};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct LocalOptions {
    /// Points run at once.
    pub jobs: usize,
    /// Threads per point (None: the plan's).
    pub threads: Option<usize>,
    pub retry_failed: bool,
    /// The `colony` binary.
    pub exe: PathBuf,
}

/// What happened to one point, for the caller to print.
#[derive(Clone, Debug)]
pub enum Event {
    Started {
        index: usize,
        name: String,
    },
    Done {
        index: usize,
        name: String,
        status: String,
        seconds: f64,
    },
    Failed {
        index: usize,
        name: String,
        error: String,
    },
    /// Another process (another `sweep run`, a SLURM task) runs it.
    Busy {
        index: usize,
        name: String,
    },
}

#[derive(Clone, Debug, Default)]
pub struct LocalReport {
    pub total: usize,
    pub already_done: usize,
    pub done: usize,
    pub failed: usize,
    /// Failed earlier, not retried.
    pub skipped_failed: usize,
    pub busy: usize,
}

/// Runs every pending point of the sweep in `dir`. All point configs are validated before the
/// first one starts. A failing point is recorded and the others go on.
pub fn run_local(
    dir: &Path,
    opts: &LocalOptions,
    on_event: &mut dyn FnMut(&Event),
) -> Result<LocalReport> {
    let plan = Plan::load(dir)?;
    plan.validate_points(dir)?;
    if opts.jobs == 0 {
        return Err(SweepError::Usage("--jobs must be >= 1".into()));
    }
    let mut rep = LocalReport {
        total: plan.points.len(),
        ..Default::default()
    };
    let mut queue = VecDeque::new();
    for p in &plan.points {
        match point::state(&plan.point_dir(dir, p.index), &plan.analysis) {
            PointState::Done(_) => rep.already_done += 1,
            PointState::Failed(_) if !opts.retry_failed => rep.skipped_failed += 1,
            PointState::Running(_) => {
                rep.busy += 1;
                on_event(&Event::Busy {
                    index: p.index,
                    name: p.name.clone(),
                });
            }
            _ => queue.push_back(p.index),
        }
    }

    let mut running: Vec<(usize, Child, Instant)> = Vec::new();
    while !queue.is_empty() || !running.is_empty() {
        while running.len() < opts.jobs {
            let Some(i) = queue.pop_front() else { break };
            let name = plan.points[i].name.clone();
            let pd = plan.point_dir(dir, i);
            let log = pd.join("run-point.log");
            let f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&log)
                .map_err(|e| SweepError::io(&log, e))?;
            let f2 = f.try_clone().map_err(|e| SweepError::io(&log, e))?;
            let mut cmd = Command::new(&opts.exe);
            cmd.arg("sweep")
                .arg("run-point")
                .arg(dir)
                .arg(i.to_string());
            if let Some(t) = opts.threads {
                cmd.arg("--threads").arg(t.to_string());
            }
            if opts.retry_failed {
                cmd.arg("--retry-failed");
            }
            cmd.stdin(Stdio::null()).stdout(f).stderr(f2);
            // Spawned from this (the main) thread: PDEATHSIG follows the spawning thread.
            let child = point::spawn_tied(&mut cmd).map_err(|e| SweepError::io(&opts.exe, e))?;
            on_event(&Event::Started { index: i, name });
            running.push((i, child, Instant::now()));
        }
        std::thread::sleep(Duration::from_millis(50));
        let mut k = 0;
        while k < running.len() {
            let exited = running[k]
                .1
                .try_wait()
                .map_err(|e| SweepError::io(&opts.exe, e))?;
            let Some(code) = exited else {
                k += 1;
                continue;
            };
            let (i, _, t0) = running.swap_remove(k);
            let name = plan.points[i].name.clone();
            let pd = plan.point_dir(dir, i);
            match point::state(&pd, &plan.analysis) {
                PointState::Done(d) => {
                    rep.done += 1;
                    on_event(&Event::Done {
                        index: i,
                        name,
                        status: d.status,
                        seconds: t0.elapsed().as_secs_f64(),
                    });
                }
                PointState::Failed(f) => {
                    rep.failed += 1;
                    on_event(&Event::Failed {
                        index: i,
                        name,
                        error: format!("{}: {}", f.stage, f.error),
                    });
                }
                PointState::Running(_) => {
                    rep.busy += 1;
                    on_event(&Event::Busy { index: i, name });
                }
                PointState::Interrupted(_) | PointState::Pending => {
                    // run-point itself failed (I/O, a bad plan): its log says why.
                    rep.failed += 1;
                    on_event(&Event::Failed {
                        index: i,
                        name,
                        error: format!(
                            "`colony sweep run-point` exited with {code}: {}",
                            point::log_excerpt(&pd.join("run-point.log"))
                        ),
                    });
                }
            }
        }
    }
    Ok(rep)
}
