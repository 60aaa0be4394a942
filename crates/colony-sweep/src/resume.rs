//! Continuing a killed attempt from the last complete frame of its trajectory, so that a
//! point stopped by a SLURM time limit, a preemption or a machine going down loses at most
//! one trajectory interval instead of the whole run. The restart itself is `colony run
//! --restart`, which checks the physics against the trajectory and is bit-identical to a run
//! that was never stopped.

use crate::point::{ATTEMPTS, CONFIG, WORK_PREFIX, read_json};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Earlier segments of a resumed run (in its run directory, beside summary.json).
pub const RESUMED: &str = "resumed.json";
const SERIES: &str = "timeseries.csv";
const TRAJECTORY: &str = "trajectory.gsd";
const LOG: &str = "run.log";

/// What one killed attempt ran before it was stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub attempt: u32,
    /// The step it started from (0, or the frame an earlier segment was continued from).
    pub from_step: u64,
    /// The step of the frame the next attempt continued from; later work was lost.
    pub kept_step: u64,
    /// The last step its time series reached.
    pub last_step: u64,
    /// From the attempt's start (attempts.log) to the last write into its directory.
    pub wall_s: f64,
    /// Particle-steps it computed (from its time series), the lost ones included.
    pub particle_steps: f64,
}

/// A work directory of an earlier attempt that can be continued.
#[derive(Clone, Debug)]
pub struct Resumable {
    pub dir: PathBuf,
    pub attempt: u32,
    /// Step of its last complete frame.
    pub step: u64,
    /// Its own earlier segments and its own, to be written as `resumed.json`.
    pub segments: Vec<Segment>,
}

/// The newest `work-K/` of the point that ran its config and holds a frame past its start.
pub fn find(pd: &Path) -> Option<Resumable> {
    let config = std::fs::read_to_string(pd.join(CONFIG)).ok()?;
    let mut work: Vec<(u32, PathBuf)> = std::fs::read_dir(pd)
        .ok()?
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let k = name.strip_prefix(WORK_PREFIX)?.parse().ok()?;
            Some((k, e.path()))
        })
        .collect();
    work.sort_by_key(|w| std::cmp::Reverse(w.0));
    work.into_iter()
        .find_map(|(k, dir)| candidate(pd, k, &dir, &config))
}

fn candidate(pd: &Path, attempt: u32, dir: &Path, config: &str) -> Option<Resumable> {
    if std::fs::read_to_string(dir.join(CONFIG)).ok()? != config {
        return None;
    }
    let t = colony_core::gsd_io::Trajectory::open(&dir.join(TRAJECTORY)).ok()?;
    // The frame `colony run --restart` will take: the last one that reads whole.
    let step = (0..t.n_frames())
        .rev()
        .find_map(|f| t.read(f as i64).ok().map(|s| s.step))?;
    let mut segments: Vec<Segment> = read_json(&dir.join(RESUMED)).unwrap_or_default();
    let from_step = segments.last().map_or(0, |s| s.kept_step);
    if step <= from_step {
        return None; // nothing gained over starting this segment again
    }
    let (last_step, particle_steps) = series_work(&dir.join(SERIES), from_step);
    segments.push(Segment {
        attempt,
        from_step,
        kept_step: step,
        last_step: last_step.max(step),
        wall_s: attempt_wall(pd, attempt, dir),
        particle_steps,
    });
    Some(Resumable {
        dir: dir.to_path_buf(),
        attempt,
        step,
        segments,
    })
}

/// (last step, Σ particles·Δstep) of the series rows from `from_step` on.
fn series_work(path: &Path, from_step: u64) -> (u64, f64) {
    let t = crate::Table::from_csv(&std::fs::read_to_string(path).unwrap_or_default());
    let rows: Vec<(u64, f64)> = (0..t.rows.len())
        .filter_map(|r| Some((t.get(r, "step")?.parse().ok()?, t.get_f64(r, "particles")?)))
        .filter(|(s, _)| *s >= from_step)
        .collect();
    let work = rows
        .windows(2)
        .map(|w| w[0].1 * w[1].0.saturating_sub(w[0].0) as f64)
        .sum();
    (rows.last().map_or(from_step, |r| r.0), work)
}

/// Seconds from the attempt's `start` line to the newest write in its directory.
fn attempt_wall(pd: &Path, attempt: u32, dir: &Path) -> f64 {
    let start = std::fs::read_to_string(pd.join(ATTEMPTS))
        .ok()
        .and_then(|s| {
            s.lines()
                .filter(|l| l.starts_with(&format!("attempt={attempt} start ")))
                .find_map(|l| {
                    l.split_whitespace()
                        .find_map(|w| w.strip_prefix("unix=")?.parse::<f64>().ok())
                })
        });
    let end = [LOG, SERIES, TRAJECTORY]
        .iter()
        .filter_map(|f| std::fs::metadata(dir.join(f)).ok()?.modified().ok())
        .max()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map(|d| d.as_secs_f64());
    match (start, end) {
        (Some(s), Some(e)) if e >= s => e - s,
        _ => f64::NAN,
    }
}

/// The earlier segments recorded in a run directory (empty for a run never resumed).
pub fn segments(run_dir: &Path) -> Vec<Segment> {
    read_json(&run_dir.join(RESUMED)).unwrap_or_default()
}

/// (wall seconds, particle-steps) of a run directory's earlier segments.
pub fn earlier_cost(run_dir: &Path) -> (f64, f64) {
    segments(run_dir).iter().fold((0.0, 0.0), |(w, p), s| {
        (
            w + if s.wall_s.is_finite() { s.wall_s } else { 0.0 },
            p + s.particle_steps,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_work_sums_particles_times_steps_from_the_segment_start() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(SERIES);
        std::fs::write(&p, "step,t,particles\n0,0,2\n100,1,4\n200,2,8\n300,3,8\n").unwrap();
        assert_eq!(
            series_work(&p, 0),
            (300, 2.0 * 100.0 + 4.0 * 100.0 + 8.0 * 100.0)
        );
        assert_eq!(series_work(&p, 200), (300, 800.0));
        assert_eq!(series_work(&d.path().join("none.csv"), 7), (7, 0.0));
    }
}
