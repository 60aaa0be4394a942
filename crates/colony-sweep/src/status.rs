//! `colony sweep status`: each point done, failed, running, queued (SLURM), interrupted,
//! damaged or pending. A point is damaged when it finished once (or says so) but a record
//! or result file it needs is missing or unreadable: it is named with the file and the
//! reason, never shown as pending or done.

use crate::error::Result;
use crate::plan::Plan;
use crate::point::{self, PointState};
use crate::slurm;
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    Done,
    Failed,
    Running,
    /// Waiting in a SLURM queue.
    Queued,
    /// An attempt was killed; it will be redone.
    Interrupted,
    /// Finished once, but a record or result file is missing or unreadable (the detail
    /// says which); `colony sweep run` runs it again.
    Damaged,
    Pending,
}

impl Kind {
    pub fn label(self) -> &'static str {
        match self {
            Kind::Done => "done",
            Kind::Failed => "failed",
            Kind::Running => "running",
            Kind::Queued => "queued",
            Kind::Interrupted => "interrupted",
            Kind::Damaged => "damaged",
            Kind::Pending => "pending",
        }
    }
}

#[derive(Clone, Debug)]
pub struct PointStatus {
    pub index: usize,
    pub name: String,
    pub kind: Kind,
    /// Error, who runs it, or the SLURM task.
    pub detail: String,
    pub attempts: u32,
}

#[derive(Clone, Debug)]
pub struct StatusReport {
    pub name: String,
    pub points: Vec<PointStatus>,
    /// Why SLURM queue states are missing, when they are.
    pub slurm_note: Option<String>,
}

impl StatusReport {
    pub fn count(&self, k: Kind) -> usize {
        self.points.iter().filter(|p| p.kind == k).count()
    }
    pub fn all_done(&self) -> bool {
        self.points.iter().all(|p| p.kind == Kind::Done)
    }
    /// Nothing running or queued: done or failed everywhere, or pending with nobody on it.
    pub fn idle(&self) -> bool {
        self.points
            .iter()
            .all(|p| !matches!(p.kind, Kind::Running | Kind::Queued))
    }
}

/// Why a JSON file cannot be read: missing, or damaged with the parser's reason.
fn json_problem(path: &Path) -> Option<String> {
    match std::fs::read_to_string(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some("is missing".into()),
        Err(e) => Some(format!("cannot be read ({e})")),
        Ok(t) => serde_json::from_str::<serde_json::Value>(&t)
            .err()
            .map(|e| {
                format!(
                    "is damaged ({e}; {} bytes): truncated or overwritten",
                    t.len()
                )
            }),
    }
}

/// What is damaged about a point in state `st`: a done record that cannot be read, a
/// finished run whose `run/summary.json` is missing, unreadable or not finished, or a
/// result file of a done point that does not parse. None for an intact point (and for
/// running or failed ones, which say what they are themselves).
pub fn damage(pd: &Path, st: &PointState) -> Option<String> {
    let run = pd.join(point::RUN_DIR);
    match st {
        PointState::Pending => {
            let done = pd.join(point::DONE);
            let claims_done = done.exists();
            if claims_done && let Some(p) = json_problem(&done) {
                return Some(format!("{} {p}", point::DONE));
            }
            if !(claims_done || run.is_dir()) {
                return None;
            }
            let summary = run.join(point::SUMMARY);
            if let Some(p) = json_problem(&summary) {
                return Some(format!("{}/{} {p}", point::RUN_DIR, point::SUMMARY));
            }
            if point::summary_ok(&run).is_none() {
                let status = std::fs::read_to_string(&summary)
                    .ok()
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                    .and_then(|v| v.get("status").and_then(|s| s.as_str()).map(String::from))
                    .unwrap_or_else(|| "none".into());
                return Some(format!(
                    "{}/{} has status `{status}`, not a finished one ({})",
                    point::RUN_DIR,
                    point::SUMMARY,
                    point::OK_STATUSES.join(", ")
                ));
            }
            // Done and intact but an analysis asked for is not recorded: it is to be run,
            // which is pending, not damage.
            None
        }
        PointState::Done(_) => crate::collect::result_files(&run)
            .into_iter()
            .find_map(|(_, f)| {
                json_problem(&f).map(|p| {
                    let rel = f.strip_prefix(pd).unwrap_or(&f).display().to_string();
                    format!("{rel} {p}")
                })
            }),
        _ => None,
    }
}

pub fn status(dir: &Path) -> Result<StatusReport> {
    let plan = Plan::load(dir)?;
    let subs = slurm::read_submissions(dir);
    let (queue, slurm_note) = if subs.iter().any(|s| s.job_id.is_some()) {
        match slurm::queued_tasks(dir) {
            Some(q) => (q, None),
            None => (
                Default::default(),
                Some("squeue is unavailable here: SLURM queue states are not shown".to_string()),
            ),
        }
    } else {
        (Default::default(), None)
    };
    let mut points = Vec::with_capacity(plan.points.len());
    for p in &plan.points {
        let pd = plan.point_dir(dir, p.index);
        let st = point::state(&pd, &plan.analysis);
        if let Some(why) = damage(&pd, &st) {
            points.push(PointStatus {
                index: p.index,
                name: p.name.clone(),
                kind: Kind::Damaged,
                detail: why,
                attempts: point::attempts(&pd),
            });
            continue;
        }
        let (mut kind, mut detail) = match st {
            PointState::Done(d) => (
                Kind::Done,
                format!(
                    "{} at step {}, {} cells, {:.1} s",
                    d.status, d.final_step, d.cells, d.wall_time_s
                ),
            ),
            PointState::Failed(f) => (Kind::Failed, format!("{}: {}", f.stage, f.error)),
            PointState::Running(r) => (
                Kind::Running,
                match r {
                    Some(r) => format!(
                        "attempt {}, pid {} on {}{}",
                        r.attempt,
                        r.pid,
                        r.host,
                        r.slurm_job
                            .map(|j| format!(", job {j}"))
                            .unwrap_or_default()
                    ),
                    None => String::new(),
                },
            ),
            PointState::Interrupted(r) => (
                Kind::Interrupted,
                format!(
                    "attempt {} (pid {} on {}{}) stopped before finishing; {}",
                    r.attempt,
                    r.pid,
                    r.host,
                    r.slurm_job
                        .map(|j| format!(", job {j}"))
                        .unwrap_or_default(),
                    match crate::resume::find(&pd) {
                        Some(c) => format!("the next attempt continues from step {}", c.step),
                        None => "the next attempt starts it again".into(),
                    }
                ),
            ),
            PointState::Pending => (Kind::Pending, String::new()),
        };
        if let Some((task, st)) = queue.get(&p.index)
            && matches!(kind, Kind::Pending | Kind::Interrupted)
        {
            // Queued or just starting: run-point has not taken the lock yet.
            kind = if st == "PENDING" {
                Kind::Queued
            } else {
                Kind::Running
            };
            detail = format!("SLURM task {task} {st}");
        }
        points.push(PointStatus {
            index: p.index,
            name: p.name.clone(),
            kind,
            detail,
            attempts: point::attempts(&pd),
        });
    }
    Ok(StatusReport {
        name: plan.name,
        points,
        slurm_note,
    })
}
