//! Helpers shared by the `sweep_*` integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

// The helpers of the other command-line tests, for the few the sweep tests share.
#[path = "../common/mod.rs"]
mod shared;
pub use shared::all_text_ok;

pub fn colony() -> &'static str {
    env!("CARGO_BIN_EXE_colony")
}

/// The example colony config, run for `steps` steps.
pub fn write_spec(dir: &Path, name: &str, steps: u64, axes: &str, extra: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/colony.toml");
    let text = format!(
        "name = \"{name}\"\nbase = {base:?}\n{extra}\n[set]\n\"run.steps\" = {steps}\n\"output.trajectory_every\" = 1000\n\"output.timeseries_every\" = 100\n\n[axes]\n{axes}\n",
        base = base.display().to_string()
    );
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

pub fn run(args: &[&str]) -> Output {
    Command::new(colony())
        .args(args)
        .output()
        .expect("colony runs")
}

/// Runs and asserts success, returning stdout + stderr.
pub fn ok(args: &[&str]) -> String {
    all_text_ok(&run(args), args)
}

/// Runs and asserts failure, returning stderr.
pub fn fails(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        !o.status.success(),
        "colony {} should fail; stdout:\n{}",
        args.join(" "),
        String::from_utf8_lossy(&o.stdout)
    );
    err
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `(start lines, done end lines)` of a point's attempt log.
pub fn attempt_counts(point_dir: &Path) -> (usize, usize) {
    let log = std::fs::read_to_string(point_dir.join("attempts.log")).unwrap_or_default();
    let starts = log
        .lines()
        .filter(|l| l.split_whitespace().nth(1) == Some("start"))
        .count();
    let dones = log.lines().filter(|l| l.contains(" end done ")).count();
    (starts, dones)
}

pub fn point_dirs(sweep: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(sweep.join("points"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}
