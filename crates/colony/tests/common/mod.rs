//! Helpers shared by the command-line tests that run the `colony` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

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

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    p
}

/// The `summary.json` of a run directory.
pub fn summary(run: &Path) -> serde_json::Value {
    json(&run.join("summary.json"))
}

/// Asserts that `colony args` (which gave `o`) succeeded; returns its stdout then stderr.
pub fn all_text_ok(o: &Output, args: &[&str]) -> String {
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.status.success(),
        "colony {} failed:\n{text}",
        args.join(" ")
    );
    text
}

/// Runs the binary with `args` in `dir`, asserts success and returns its stdout.
pub fn stdout_ok(args: &[&str], dir: &Path) -> String {
    let o = colony_in(args, dir);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{args:?}: {out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// Starts `program args` in `dir` with no input or output but `stderr`.
pub fn spawn_in(program: &Path, args: &[&str], dir: &Path, stderr: Stdio) -> Child {
    Command::new(program)
        .args(args)
        .current_dir(dir)
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// A small disk colony of `steps` steps, with a measurement every `measure_every` if given.
pub fn small_disk(
    steps: u64,
    trajectory_every: u64,
    timeseries_every: u64,
    measure_every: Option<u64>,
) -> String {
    let measure = measure_every.map_or(String::new(), |m| format!("[measure]\nevery = {m}\n"));
    format!(
        "[run]\nsteps = {steps}\n[init]\nkind = \"disk\"\nradius = 3.0\n[output]\n\
         trajectory_every = {trajectory_every}\ntimeseries_every = {timeseries_every}\n{measure}"
    )
}

/// A two-point sweep over model.G of the config `base`, planned in `dir/sw` and run.
pub fn g_sweep(dir: &Path, base: &str) -> PathBuf {
    write(dir, "f.toml", base);
    let spec = write(
        dir,
        "s.toml",
        "base = \"f.toml\"\nthreads = 1\n[axes]\n\"model.G\" = [10.0, 12.0]\n",
    );
    let spec = colony_sweep::Spec::from_file(&spec).unwrap();
    let sw = dir.join("sw");
    colony_sweep::plan(&spec, &sw).unwrap();
    stdout_ok(&["sweep", "run", "sw", "--jobs", "2"], dir);
    sw
}

/// Runs `c`, asserts failure and returns its stderr.
pub fn fails(c: &mut Command) -> String {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{c:?} should fail:\n{err}");
    err
}

/// Case `i` of the bad calibration specs: `spec` (written to `dir/bad{i}.toml`) is refused
/// with exit status 1, a first line of stderr holding `want`, and no output directory.
pub fn assert_spec_refused(dir: &Path, i: usize, spec: &str, want: &str) {
    let f = format!("bad{i}.toml");
    write(dir, &f, spec);
    let o = colony_in(&["calibrate", &f, "--out", &format!("o{i}")], dir);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "case {i}: {err}");
    let first = err.lines().next().unwrap_or("");
    assert!(first.contains(want), "case {i}: `{first}` lacks `{want}`");
    assert!(!dir.join(format!("o{i}")).exists(), "case {i} wrote output");
}

/// `other` (another spec) calibrated into `dir/cal`, which holds a calibration of
/// another spec, is refused and says so.
pub fn assert_other_spec_refused(dir: &Path, other: &str) {
    write(dir, "other.toml", other);
    let err = fails(
        Command::new(env!("CARGO_BIN_EXE_colony"))
            .args(["calibrate", "other.toml", "--out", "cal"])
            .current_dir(dir),
    );
    assert!(err.contains("another spec"), "{err}");
}
