//! The run directory: what a run writes into it, when a new run may take it, and what a
//! continued run keeps of the earlier parts.

use crate::error::{Result, RunError, refuse};
use colony_core::run::{CHANGES, CONFIG, SUMMARY, TIMESERIES, TRAJECTORY};
use colony_measure::observer::ANALYSIS_DIR;
use std::path::Path;

/// The folder of the run plots inside a run directory.
pub const PLOTS_DIR: &str = "plots";

/// Files and folders a run writes into its directory.
pub const RUN_FILES: [&str; 7] = [
    TRAJECTORY,
    TIMESERIES,
    SUMMARY,
    CONFIG,
    CHANGES,
    ANALYSIS_DIR,
    PLOTS_DIR,
];

/// What a new run does with a directory that already holds (part of) a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Existing {
    /// Refuse it (`colony run` without `--force`).
    Refuse,
    /// Remove the earlier run's files first (`--force`, `force=True`).
    Replace,
    /// Write over what is there (Python, which refused a trajectory already).
    Keep,
}

/// The first run file `dir` holds, if any.
pub fn holds_run(dir: &Path) -> Option<&'static str> {
    RUN_FILES.into_iter().find(|f| dir.join(f).exists())
}

/// Makes `out` ready for a new run: refused when it holds one, unless replaced or kept.
pub fn claim_out(out: &Path, existing: Existing) -> Result<()> {
    if out.exists() && !out.is_dir() {
        refuse!("--out {}: exists and is not a directory", out.display());
    }
    let Some(f) = holds_run(out) else {
        return Ok(());
    };
    match existing {
        Existing::Keep => Ok(()),
        Existing::Refuse => refuse!(
            "--out {} already holds a run ({f}): give another --out, --force to replace it, or --restart {} to continue it",
            out.display(),
            out.display()
        ),
        Existing::Replace => {
            for f in RUN_FILES {
                let p = out.join(f);
                let r = if p.is_dir() {
                    std::fs::remove_dir_all(&p)
                } else if p.exists() {
                    std::fs::remove_file(&p)
                } else {
                    Ok(())
                };
                r.map_err(RunError::file(format!("--force: removing {}", p.display())))?;
            }
            Ok(())
        }
    }
}

/// Whether the last frame of `out`'s trajectory is at `step` (a run from that state
/// continues the directory).
pub fn ends_at(out: &Path, step: u64) -> bool {
    let traj = out.join(TRAJECTORY);
    traj.exists()
        && colony_core::gsd_io::Trajectory::open(&traj)
            .and_then(|t| t.step(t.n_frames().saturating_sub(1)))
            .is_ok_and(|s| s == step)
}

/// A continued run measures its own part: the earlier measurement (up to `step`) is kept
/// beside it as `analysis.until-step-STEP`.
pub(crate) fn keep_analysis(out: &Path, step: u64, total: u64) -> Result<()> {
    let dir = out.join(ANALYSIS_DIR);
    if !dir.exists() {
        return Ok(());
    }
    let keep = out.join(format!("{ANALYSIS_DIR}.until-step-{step}"));
    if keep.exists() {
        std::fs::remove_dir_all(&keep)
            .map_err(RunError::file(format!("removing {}", keep.display())))?;
    }
    std::fs::rename(&dir, &keep).map_err(RunError::file(format!(
        "keeping {} as {}",
        dir.display(),
        keep.display()
    )))?;
    log::warn!(
        "the earlier measurement (up to step {step}) is kept in {}; {} will cover steps {step}..{total} only",
        keep.display(),
        dir.display(),
    );
    Ok(())
}

/// Whether two paths name one directory.
pub fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_with_a_run_is_refused_replaced_or_kept() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path();
        claim_out(out, Existing::Refuse).unwrap();
        std::fs::write(out.join(SUMMARY), "{}").unwrap();
        std::fs::create_dir(out.join(PLOTS_DIR)).unwrap();
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = claim_out(out, Existing::Refuse).unwrap_err().to_string();
        assert!(e.contains("already holds a run (summary.json)"), "{e}");
        claim_out(out, Existing::Keep).unwrap();
        assert!(out.join(SUMMARY).exists());
        claim_out(out, Existing::Replace).unwrap();
        assert!(!out.join(SUMMARY).exists() && !out.join(PLOTS_DIR).exists());
        // Files that are not the run's stay.
        assert!(out.join("notes.txt").exists());
        let f = out.join("notes.txt");
        let e = claim_out(&f, Existing::Replace).unwrap_err().to_string();
        assert!(e.contains("exists and is not a directory"), "{e}");
    }

    #[test]
    fn a_continued_run_keeps_the_earlier_measurement() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path();
        keep_analysis(out, 100, 200).unwrap();
        std::fs::create_dir(out.join(ANALYSIS_DIR)).unwrap();
        std::fs::write(out.join(ANALYSIS_DIR).join("phases.json"), "{}").unwrap();
        // A stale copy of the same step is replaced.
        std::fs::create_dir(out.join("analysis.until-step-100")).unwrap();
        keep_analysis(out, 100, 200).unwrap();
        assert!(!out.join(ANALYSIS_DIR).exists());
        assert!(out.join("analysis.until-step-100/phases.json").exists());
    }
}
