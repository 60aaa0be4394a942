//! What ran is what is recorded, and nothing is lost: restarts with --seed/--out, kept
//! measurements, runs stopped by max_cells, one set of defaults, D_R without motility.

use std::path::Path;

mod common;
use common::{colony, json, ok, small_disk};

/// A small disk run of `steps` steps, measured in the run.
fn small(steps: u64) -> String {
    small_disk(steps, 100, 100, Some(50))
}

fn small_run(root: &Path) -> std::path::PathBuf {
    std::fs::write(root.join("c.toml"), small(600)).unwrap();
    let out = root.join("run");
    ok(colony()
        .args(["run", "--threads", "1", "--out"])
        .arg(&out)
        .arg(root.join("c.toml")));
    out
}

#[test]
fn restart_records_the_new_seed_and_keeps_the_earlier_measurement() {
    let tmp = tempfile::tempdir().unwrap();
    let run = small_run(tmp.path());
    let err = ok(colony()
        .args(["run", "--steps", "900", "--seed", "77", "--restart"])
        .arg(&run));
    assert!(
        err.contains("the earlier measurement (up to step 600) is kept"),
        "{err}"
    );
    let now = std::fs::read_to_string(run.join("config.toml")).unwrap();
    let before = std::fs::read_to_string(run.join("config.until-step-600.toml")).unwrap();
    assert!(
        now.contains("seed = 77") && now.contains("steps = 900"),
        "{now}"
    );
    assert!(
        before.contains("seed = 1") && before.contains("steps = 600"),
        "{before}"
    );
    let s = json(&run.join("summary.json"));
    assert_eq!(s["seed"], 77);
    assert_eq!(s["config"]["run"]["seed"], 77);
    assert_eq!(
        (s["start_step"].as_u64(), s["final_step"].as_u64()),
        (Some(600), Some(900))
    );
    // Both measurements are there, each saying its window.
    let old = json(&run.join("analysis.until-step-600/phases.json"));
    let new = json(&run.join("analysis/phases.json"));
    assert_ne!(old, new);
    assert!(run.join("analysis.until-step-600/series.csv").exists());
}

#[test]
fn restart_with_out_leaves_the_run_as_it_was() {
    let tmp = tempfile::tempdir().unwrap();
    let run = small_run(tmp.path());
    let traj = std::fs::read(run.join("trajectory.gsd")).unwrap();
    let x = tmp.path().join("x");
    ok(colony()
        .args(["run", "--steps", "800", "--restart"])
        .arg(&run)
        .arg("--out")
        .arg(&x));
    assert_eq!(
        std::fs::read(run.join("trajectory.gsd")).unwrap(),
        traj,
        "the run was changed"
    );
    let s = json(&x.join("summary.json"));
    assert_eq!(
        (s["start_step"].as_u64(), s["final_step"].as_u64()),
        (Some(600), Some(800))
    );
    let t = colony_core::gsd_io::Trajectory::open(&x.join("trajectory.gsd")).unwrap();
    assert_eq!(t.step(0).unwrap(), 600);
    // A second time into the same --out is refused: it holds a run now.
    let o = colony()
        .args(["run", "--steps", "800", "--restart"])
        .arg(&run)
        .arg("--out")
        .arg(&x)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already holds a run"));
}

#[test]
fn force_replaces_the_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let run = small_run(tmp.path());
    std::fs::write(tmp.path().join("n.toml"), "[run]\nsteps = 30\n").unwrap();
    ok(colony()
        .args(["run", "--force", "--out"])
        .arg(&run)
        .arg(tmp.path().join("n.toml")));
    // No stale measurement of the earlier run beside the new one.
    assert!(!run.join("analysis").exists());
    assert_eq!(json(&run.join("summary.json"))["final_step"], 30);
}

#[test]
fn analyze_never_overwrites_the_in_run_measurement() {
    let tmp = tempfile::tempdir().unwrap();
    let run = small_run(tmp.path());
    let inrun = std::fs::read(run.join("analysis/phases.json")).unwrap();
    ok(colony().args(["analyze", "--no-plots"]).arg(&run));
    assert_eq!(
        std::fs::read(run.join("analysis/phases.json")).unwrap(),
        inrun
    );
    assert!(run.join("analysis-frames/phases.json").exists());
    ok(colony()
        .args(["analyze", "--no-plots", "--force", "--out"])
        .arg(run.join("analysis"))
        .arg(&run));
    assert_ne!(
        std::fs::read(run.join("analysis/phases.json")).unwrap(),
        inrun
    );
}

#[test]
fn a_run_stopped_by_max_cells_keeps_its_measurements() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small(4000).replace("steps = 4000", "steps = 4000\nmax_cells = 18");
    std::fs::write(tmp.path().join("m.toml"), cfg).unwrap();
    let out = tmp.path().join("m");
    let err = ok(colony()
        .args(["run", "--threads", "1", "--out"])
        .arg(&out)
        .arg(tmp.path().join("m.toml")));
    let s = json(&out.join("summary.json"));
    assert_eq!(s["status"], "max_cells");
    let stop = s["final_step"].as_u64().unwrap();
    assert!(
        stop < 2000,
        "stopped at step {stop}, before the default window"
    );
    assert!(err.contains("the window shrinks"), "{err}");
    let ph = json(&out.join("analysis/phases.json"));
    let text = ph.to_string();
    assert!(
        text.contains("the window shrinks"),
        "warning not recorded: {text}"
    );
    assert!(out.join("analysis/series.csv").exists());
}

#[test]
fn no_config_and_an_empty_config_share_one_set_of_defaults() {
    let o = colony().args(["example", "colony"]).output().unwrap();
    let example =
        colony_core::Config::from_toml_str(&String::from_utf8(o.stdout).unwrap()).unwrap();
    let empty = colony_core::Config::from_toml_str("").unwrap();
    // The example spells out the default run length; an empty config gets it too.
    let mut run = example.run.clone();
    assert_eq!(run.duration, Some(colony_core::config::DEFAULT_DURATION));
    run.duration = None;
    assert_eq!(run, empty.run);
    assert_eq!(example.total_steps().unwrap(), empty.total_steps().unwrap());
    assert_eq!(example.model, empty.model);
    assert_eq!(example.geometry, empty.geometry);
    assert_eq!(example.init, empty.init);
    assert_eq!(example.output, empty.output);
    // 6 t·k_a from one cell, as the README says.
    assert_eq!(empty.total_steps().unwrap(), 600_000);
    assert!(example.measure.is_some());
}

#[test]
fn rotational_diffusion_is_recorded_only_where_it_acts() {
    let still = colony_core::Config::from_toml_str("")
        .unwrap()
        .params()
        .unwrap();
    assert_eq!(still.v0, 0.0);
    assert_eq!(still.d_r, 0.0, "no motility: the polarity never diffuses");
    let motile = colony_core::Config::from_toml_str("[model]\nv0 = 1.0")
        .unwrap()
        .params()
        .unwrap();
    assert!(
        (motile.d_r - 3.0 * motile.kbt / motile.gamma_b).abs() < 1e-12,
        "D_R = 3 k_BT/γ_b: {}",
        motile.d_r
    );
}
