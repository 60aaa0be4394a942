//! `colony sweep status`: each point done, failed, running, queued (SLURM), interrupted or pending.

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
        let (mut kind, mut detail) = match point::state(&pd, &plan.analysis) {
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
                    "attempt {} (pid {} on {}{}) stopped before finishing",
                    r.attempt,
                    r.pid,
                    r.host,
                    r.slurm_job
                        .map(|j| format!(", job {j}"))
                        .unwrap_or_default()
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
