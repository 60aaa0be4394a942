//! Helpers shared by the command-line tests that run the `colony` binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The binary under test, with plain warnings only.
pub fn colony() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_colony"));
    c.env("RUST_LOG", "warn");
    c
}

/// Runs `c`, asserts success and returns its stderr.
pub fn ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{c:?} failed:\n{err}");
    err
}

pub fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Runs the binary with `args` in `dir` (exit status and output left to the caller).
pub fn colony_in(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_colony"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("colony runs")
}

/// Free two-particle cells (no adhesion, growth or events) in a disk of `radius` σ: their
/// centres diffuse with D = k_BT/(2γ_b), the known answer of the calibration tests.
pub fn free_cells(steps: u64, radius: f64, trajectory_every: u64, timeseries_every: u64) -> String {
    format!(
        "[run]\nsteps = {steps}\ndt = 0.01\nseed = 1\n[model]\nunits = \"simulation\"\n\
         epsilon = 0.0\nG = 0.0\ngamma_c = 1.0\ngamma_t = 0.0\nkBT = 0.1\ngrowth = false\n\
         division = false\napoptosis = false\n[geometry]\nkind = \"colony\"\n[init]\n\
         kind = \"disk\"\nradius = {radius:.1}\ndensity = 0.08\n[output]\n\
         trajectory_every = {trajectory_every}\ntimeseries_every = {timeseries_every}\n"
    )
}
