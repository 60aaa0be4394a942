//! The command line end to end: golden good and bad configs, the default run, blow-ups,
//! and trajectories that survive a kill.

use std::path::Path;
use std::process::Command;

mod common;
use common::{summary, write};

fn colony() -> Command {
    Command::new(env!("CARGO_BIN_EXE_colony"))
}

/// Runs `colony ARGS --out OUT` and returns its output.
fn run_into(args: &[&str], out: &Path) -> std::process::Output {
    colony().args(args).arg("--out").arg(out).output().unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn golden_bad_configs_are_refused_with_the_field_named() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/configs/bad");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        let text = read(&path);
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .expect("first line # expect: ...");
        let out = tempfile::tempdir().unwrap();
        let o = colony()
            .arg("run")
            .arg(&path)
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{} was accepted", path.display());
        assert!(
            err.contains(expect),
            "{}: expected `{expect}` in:\n{err}",
            path.display()
        );
        assert!(
            !out.path().join("trajectory.gsd").exists(),
            "{}: a refused run wrote output",
            path.display()
        );
        n += 1;
    }
    assert!(n >= 10);
}

#[test]
fn examples_parse_and_validate() {
    for name in ["strip", "colony", "bulk", "motile"] {
        let o = colony().args(["example", name]).output().unwrap();
        assert!(o.status.success());
        let text = String::from_utf8(o.stdout).unwrap();
        let cfg =
            colony_core::Config::from_toml_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        cfg.params().unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let o = colony().args(["example", "nope"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("colony, strip, bulk, motile"));
}

#[test]
fn default_colony_grows_from_one_cell() {
    let out = tempfile::tempdir().unwrap();
    let o = run_into(&["run", "--steps", "40000"], out.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(out.path());
    assert_eq!(s["status"], "completed");
    assert_eq!(s["config"]["init"]["kind"], "single");
    assert!(s["cells"].as_u64().unwrap() >= 4, "cells: {}", s["cells"]);
    assert!(s["divisions"].as_u64().unwrap() >= 3);
    assert!(s["params_simulation_units"]["gamma_c"].as_f64().unwrap() == 100.0);
    assert!(s["version"].is_string() && s["seed"].is_number());
    let ts = read(&out.path().join("timeseries.csv"));
    let first: Vec<&str> = ts.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[3], "1", "starts from one cell");
}

#[test]
fn blow_up_stops_with_a_message_and_keeps_the_last_good_frame() {
    let dir = tempfile::tempdir().unwrap();
    // A growth force far beyond what Δt resolves: partners fly apart in one step.
    let boom =
        "[run]\nsteps = 100\n[model]\nunits = \"simulation\"\nG = 1e7\n[init]\nkind = \"disk\"\n";
    let cfg = write(dir.path(), "boom.toml", boom);
    let out = dir.path().join("out");
    let o = run_into(&["run", cfg.to_str().unwrap()], &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("blew up at step 1")
            && err.matches("blew up").count() == 1
            && err.contains("last good frame (step 0: finite"),
        "{err}"
    );
    let s = summary(&out);
    assert_eq!(s["status"], "blew_up");
    let t = colony_core::gsd_io::Trajectory::open(&out.join("trajectory.gsd")).unwrap();
    assert_eq!(t.n_frames(), 1);
    t.read(-1).unwrap();
}

#[test]
fn restart_continues_a_run_directory() {
    let out = tempfile::tempdir().unwrap();
    let o = run_into(&["run", "--steps", "3000"], out.path());
    assert!(o.status.success());
    let o = colony()
        .args(["run", "--steps", "6000", "--restart"])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(out.path());
    assert_eq!(s["final_step"], 6000);
    assert_eq!(s["start_step"], 3000);
}
