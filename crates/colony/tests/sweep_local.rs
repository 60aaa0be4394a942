//! `colony sweep` on this machine: plan → run → collect, bad input, failures, kill and rerun,
//! analyses, the phase diagram.

mod sweep_common;

use colony_sweep::Table;
use std::path::Path;
use std::time::{Duration, Instant};
use sweep_common::*;

fn table(dir: &Path) -> Table {
    Table::from_csv(&std::fs::read_to_string(dir.join("results.csv")).unwrap())
}

/// Starts `colony ARGS` quietly, kills it once `ready()` holds, and waits until none of
/// `points` is locked any more (its children die with it: PDEATHSIG).
fn kill_when(args: &[&str], points: &[std::path::PathBuf], mut ready: impl FnMut() -> bool) {
    let mut child = std::process::Command::new(colony())
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !ready() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "colony {} ended before it could be killed; make the points longer",
            args.join(" ")
        );
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "not ready in 120 s"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let t1 = Instant::now();
    while points.iter().any(|p| colony_sweep::point::is_locked(p)) {
        assert!(
            t1.elapsed() < Duration::from_secs(10),
            "point locks still held 10 s after the kill"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs `config` unbroken into `reference` on `threads` threads and asserts that the run in
/// `run` (continued after a kill) ends at the same step with the same particles, bit for bit.
fn assert_as_unbroken(run: &Path, config: &Path, reference: &Path, threads: &str) {
    ok(&[
        "run",
        s(config),
        "--out",
        s(reference),
        "--threads",
        threads,
    ]);
    let a = colony_core::gsd_io::read_state(&run.join("trajectory.gsd"), -1).unwrap();
    let b = colony_core::gsd_io::read_state(&reference.join("trajectory.gsd"), -1).unwrap();
    assert_eq!(a.step, b.step);
    assert!(
        a.particles.id == b.particles.id
            && a.particles.pos == b.particles.pos
            && a.particles.vel == b.particles.vel,
        "{}: the continued run differs from an unbroken one",
        run.display()
    );
}

#[test]
fn plan_run_collect_gives_one_row_per_point_with_its_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "tiny",
        2000,
        "\"model.G\" = [14.0, 16.4]\n\"run.seed\" = { replicas = 2 }",
        "",
    );
    let dir = tmp.path().join("sweep");
    let out = ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    assert!(out.contains("planned 4 points"), "{out}");
    let names: Vec<String> = point_dirs(&dir)
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "G=14_seed=1",
            "G=14_seed=2",
            "G=16.4_seed=1",
            "G=16.4_seed=2"
        ]
    );
    // Each point has its full config with its own parameters.
    let cfg =
        colony_core::Config::from_file(&dir.join("points/G=16.4_seed=2/config.toml")).unwrap();
    assert_eq!(cfg.model.g, 16.4);
    assert_eq!(cfg.run.seed, 2);
    assert_eq!(cfg.run.steps, Some(2000));
    assert_eq!(
        cfg.run.duration, None,
        "run.steps replaces the base's duration"
    );

    ok(&["sweep", "run", s(&dir), "--jobs", "2"]);
    ok(&["sweep", "collect", s(&dir)]);
    let t = table(&dir);
    assert_eq!(t.rows.len(), 4);
    let mut seen = Vec::new();
    for r in 0..4 {
        assert_eq!(t.get(r, "state"), Some("done"));
        assert_eq!(t.get(r, "status"), Some("completed"));
        assert_eq!(t.get(r, "summary.final_step"), Some("2000"));
        assert_eq!(t.get(r, "attempts"), Some("1"));
        assert!(t.get_f64(r, "final_N").unwrap() >= 1.0);
        assert!(t.get_f64(r, "wall_time_s").unwrap() > 0.0);
        let g = t.get_f64(r, "model.G").unwrap();
        let seed = t.get(r, "run.seed").unwrap().to_string();
        // The run really used the row's parameters.
        assert_eq!(t.get(r, "summary.seed"), Some(seed.as_str()));
        seen.push((g, seed));
    }
    let want: Vec<(f64, String)> = vec![
        (14.0, "1".into()),
        (14.0, "2".into()),
        (16.4, "1".into()),
        (16.4, "2".into()),
    ];
    assert_eq!(seen, want);

    // Re-planning the same spec keeps the finished points; running again runs nothing.
    let out = ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    assert!(
        out.contains("kept 4 existing points (4 done), added 0"),
        "{out}"
    );
    let out = ok(&["sweep", "run", s(&dir)]);
    assert!(out.contains("0 done now, 4 were done"), "{out}");
    // Extending an axis adds points and keeps the old ones at their indices.
    let spec2 = write_spec(
        tmp.path(),
        "tiny",
        2000,
        "\"model.G\" = [14.0, 16.4, 18.0]\n\"run.seed\" = { replicas = 2 }",
        "",
    );
    let out = ok(&["sweep", "plan", s(&spec2), "--out", s(&dir)]);
    assert!(
        out.contains("kept 4 existing points (4 done), added 2"),
        "{out}"
    );
    let plan = colony_sweep::Plan::load(&dir).unwrap();
    assert_eq!(plan.points[4].name, "G=18_seed=1");
    assert_eq!(plan.points[0].name, "G=14_seed=1");
    let st = colony_sweep::status(&dir).unwrap();
    assert_eq!(st.count(colony_sweep::status::Kind::Done), 4);
    assert_eq!(st.count(colony_sweep::status::Kind::Pending), 2);
}

#[test]
fn bad_specs_are_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 5] = [
        (
            "unknown",
            "\"model.Gx\" = [1.0, 2.0]",
            "axis `model.Gx`: unknown parameter",
        ),
        (
            "empty",
            "\"model.G\" = []",
            "axis `model.G`: the axis is empty",
        ),
        (
            "range",
            "\"model.G\" = [16.4, -1.0]",
            "config field `model.G` = -1",
        ),
        (
            "step",
            "\"model.v0\" = { start = 10, stop = 0, step = 5 }",
            "axis `model.v0`: step = 5 does not lead from 10 to 0",
        ),
        (
            "type",
            "\"run.seed\" = [\"one\"]",
            "axis `run.seed`: unknown parameter or wrong type",
        ),
    ];
    for (name, axes, expect) in cases {
        let spec = write_spec(tmp.path(), name, 1000, axes, "");
        let dir = tmp.path().join(name);
        let err = fails(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
        assert!(
            err.contains(expect),
            "{name}: expected `{expect}` in:\n{err}"
        );
        assert!(!dir.exists(), "{name}: nothing may be written");
    }
    let spec = write_spec(
        tmp.path(),
        "keys",
        1000,
        "\"model.G\" = [1.0]",
        "analyse = true",
    );
    let err = fails(&[
        "sweep",
        "plan",
        s(&spec),
        "--out",
        s(&tmp.path().join("keys")),
    ]);
    assert!(err.contains("unknown field `analyse`"), "{err}");

    // A sweep directory from another spec.
    let a = write_spec(tmp.path(), "a", 1000, "\"model.G\" = [14.0]", "");
    let dir = tmp.path().join("ab");
    ok(&["sweep", "plan", s(&a), "--out", s(&dir)]);
    let b = write_spec(tmp.path(), "b", 1500, "\"model.G\" = [14.0]", "");
    let err = fails(&["sweep", "plan", s(&b), "--out", s(&dir)]);
    assert!(
        err.contains("planned from another spec") && err.contains("run.steps"),
        "{err}"
    );
    let c = write_spec(tmp.path(), "c", 1000, "\"model.v0\" = [0.0]", "");
    let err = fails(&["sweep", "plan", s(&c), "--out", s(&dir)]);
    assert!(
        err.contains("planned from another spec") && err.contains("axes"),
        "{err}"
    );
    // A point config edited by hand is caught before anything runs.
    let cfg = dir.join("points/G=14/config.toml");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("G = 14.0", "G = 15.0");
    std::fs::write(&cfg, text).unwrap();
    let err = fails(&["sweep", "run", s(&dir)]);
    assert!(err.contains("differs from the plan"), "{err}");
    assert!(!dir.join("points/G=14/attempts.log").exists());
    // Not a sweep directory at all.
    let err = fails(&["sweep", "run", s(tmp.path())]);
    assert!(err.contains("not a sweep directory"), "{err}");
}

#[test]
fn a_failing_point_is_recorded_and_does_not_stop_the_others() {
    let tmp = tempfile::tempdir().unwrap();
    // init.kind = "frame" passes validation but the trajectory to start from is missing.
    let spec = write_spec(
        tmp.path(),
        "fail",
        1000,
        "\"init.kind\" = [\"frame\", \"single\"]\n\"model.G\" = [15.0, 16.4]",
        "",
    );
    let text = std::fs::read_to_string(&spec).unwrap().replace(
        "[set]\n",
        "[set]\n\"init.file\" = \"/nonexistent/start.gsd\"\n",
    );
    std::fs::write(&spec, text).unwrap();
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    let err = fails(&["sweep", "run", s(&dir), "--jobs", "2"]);
    assert!(err.contains("2 points failed"), "{err}");
    let st = colony_sweep::status(&dir).unwrap();
    use colony_sweep::status::Kind;
    assert_eq!(st.count(Kind::Done), 2);
    assert_eq!(st.count(Kind::Failed), 2);
    for p in &st.points {
        if p.name.starts_with("kind=frame") {
            assert_eq!(p.kind, Kind::Failed);
            assert!(p.detail.contains("/nonexistent/start.gsd"), "{}", p.detail);
        }
    }
    let out = ok(&["sweep", "status", s(&dir)]);
    assert!(
        out.contains("2 done, 2 failed") && out.contains("nonexistent"),
        "{out}"
    );
    ok(&["sweep", "collect", s(&dir)]);
    let t = table(&dir);
    assert_eq!(t.rows.len(), 4);
    let failed: Vec<usize> = (0..4)
        .filter(|&r| t.get(r, "state") == Some("failed"))
        .collect();
    assert_eq!(failed.len(), 2);
    assert!(t.get(failed[0], "error").unwrap().contains("start.gsd"));
    // Failed points are not retried unless asked.
    let err = fails(&["sweep", "run", s(&dir)]);
    assert!(err.contains("2 points failed"), "{err}");
    for p in point_dirs(&dir) {
        assert_eq!(attempt_counts(&p).0, 1, "{}", p.display());
    }
    fails(&["sweep", "run", s(&dir), "--retry-failed"]);
    assert_eq!(attempt_counts(&dir.join("points/kind=frame_G=15")).0, 2);
    assert_eq!(attempt_counts(&dir.join("points/kind=single_G=15")).0, 1);
}

#[test]
fn killing_sweep_run_and_rerunning_completes_each_point_once() {
    let tmp = tempfile::tempdir().unwrap();
    let steps = 40_000;
    let spec = write_spec(
        tmp.path(),
        "kill",
        steps,
        "\"model.G\" = [15.0, 16.4, 17.0]\n\"run.seed\" = { replicas = 2 }",
        "",
    );
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    let points = point_dirs(&dir);
    assert_eq!(points.len(), 6);

    // Killed once some point is done and another is in the middle of its run.
    kill_when(
        &["sweep", "run", s(&dir), "--jobs", "2", "--threads", "1"],
        &points,
        || {
            let done = points
                .iter()
                .filter(|p| p.join("done.json").exists())
                .count();
            let busy = points
                .iter()
                .any(|p| p.join("running.json").exists() && !p.join("done.json").exists());
            done >= 1 && busy
        },
    );
    let done_before: Vec<bool> = points
        .iter()
        .map(|p| colony_sweep::point::is_done(p, &[]))
        .collect();
    let n_before = done_before.iter().filter(|d| **d).count();
    assert!(
        (1..6).contains(&n_before),
        "{n_before} points done at the kill"
    );
    let st = colony_sweep::status(&dir).unwrap();
    assert!(
        st.count(colony_sweep::status::Kind::Interrupted) >= 1,
        "the killed point shows as interrupted"
    );

    let out = ok(&["sweep", "run", s(&dir), "--jobs", "2", "--threads", "1"]);
    assert!(
        out.contains(&format!("{} done now, {n_before} were done", 6 - n_before)),
        "{out}"
    );
    for (p, before) in points.iter().zip(&done_before) {
        let (starts, dones) = attempt_counts(p);
        assert!(dones >= 1, "{}: finished", p.display());
        // At most one simulation was published (a kill after publishing only redoes the
        // finishing step, logged with simulated=false).
        let log = std::fs::read_to_string(p.join("attempts.log")).unwrap();
        assert!(
            log.matches("simulated=true").count() <= 1,
            "{}: {log}",
            p.display()
        );
        if *before {
            assert_eq!(
                starts,
                1,
                "{}: done before the kill, not run again",
                p.display()
            );
        }
        // No work directory of the killed attempt is left behind.
        let leftovers: Vec<String> = std::fs::read_dir(p)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("work-") || n == "running.json")
            .collect();
        assert!(leftovers.is_empty(), "{}: {leftovers:?}", p.display());
    }
    ok(&["sweep", "collect", s(&dir)]);
    let t = table(&dir);
    assert_eq!(t.rows.len(), 6);
    for r in 0..6 {
        assert_eq!(t.get(r, "state"), Some("done"));
        assert_eq!(
            t.get(r, "summary.final_step"),
            Some(steps.to_string().as_str())
        );
    }
    // A point killed in the middle of its run went on from the last frame of its trajectory
    // (or started again when it had none), and ended where a run never stopped ends, bit for bit.
    let mut resumed = 0;
    for (p, before) in points.iter().zip(&done_before) {
        let run = p.join("run");
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap())
                .unwrap();
        let start = summary["start_step"].as_u64().unwrap();
        let segments = colony_sweep::resume::segments(&run);
        if *before || start == 0 {
            assert!(segments.is_empty(), "{}: {segments:?}", p.display());
            continue;
        }
        resumed += 1;
        assert_eq!(segments.len(), 1, "{}", p.display());
        assert_eq!(segments[0].kept_step, start);
        assert!(segments[0].particle_steps > 0.0 && segments[0].wall_s > 0.0);
        let log = std::fs::read_to_string(p.join("attempts.log")).unwrap();
        assert!(
            log.contains(&format!("resumes attempt=1 from step={start}")),
            "{log}"
        );
        let reference = tmp
            .path()
            .join(format!("ref-{}", p.file_name().unwrap().display()));
        assert_as_unbroken(&run, &p.join("config.toml"), &reference, "1");
    }
    eprintln!("{resumed} killed point(s) continued from their last frame");
}

#[test]
fn a_killed_point_continues_from_its_last_frame_bit_identical_to_an_unbroken_run() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), "resume", 200_000, "\"model.G\" = [16.4]", "");
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    let p = point_dirs(&dir).remove(0);
    let traj = p.join("work-1").join("trajectory.gsd");
    // Killed once a few frames past the start are written (the simulation dies with it).
    kill_when(
        &["sweep", "run-point", s(&dir), "0", "--threads", "1"],
        std::slice::from_ref(&p),
        || colony_core::gsd_io::Trajectory::open(&traj).map_or(0, |t| t.n_frames()) >= 4,
    );
    let st = colony_sweep::status(&dir).unwrap();
    assert_eq!(st.count(colony_sweep::status::Kind::Interrupted), 1);

    ok(&["sweep", "run-point", s(&dir), "0", "--threads", "1"]);
    let run = p.join("run");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let start = summary["start_step"].as_u64().unwrap();
    assert!(start >= 3000, "continued from step {start}");
    let seg = colony_sweep::resume::segments(&run);
    assert_eq!(seg.len(), 1);
    assert_eq!(
        (seg[0].attempt, seg[0].from_step, seg[0].kept_step),
        (1, 0, start)
    );
    assert!(seg[0].last_step >= start && seg[0].wall_s > 0.0 && seg[0].particle_steps > 0.0);
    let log = std::fs::read_to_string(p.join("attempts.log")).unwrap();
    assert!(
        log.contains(&format!("attempt=2 resumes attempt=1 from step={start}")),
        "{log}"
    );
    // The whole series is there once: rows up to the restart from the first attempt.
    let series = std::fs::read_to_string(run.join("timeseries.csv")).unwrap();
    let steps: Vec<u64> = series
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        steps.windows(2).all(|w| w[1] > w[0]),
        "steps repeat or go back"
    );
    assert_eq!((steps[0], *steps.last().unwrap()), (0, 200_000));

    let reference = tmp.path().join("reference");
    assert_as_unbroken(&run, &p.join("config.toml"), &reference, "2");
    let ra = std::fs::read_to_string(reference.join("timeseries.csv")).unwrap();
    assert_eq!(
        series, ra,
        "the continued time series differs from an unbroken one"
    );
}

#[test]
fn analysis_results_are_collected_and_a_failed_analysis_keeps_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "ana",
        1000,
        "\"model.G\" = [15.0]",
        "analyze = true",
    );
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    let pd = dir.join("points/G=15");
    let _ = run(&["sweep", "run", s(&dir)]);
    let summary = pd.join("run/summary.json");
    assert!(
        summary.exists(),
        "the simulation is published even if the analysis fails"
    );
    let st = colony_sweep::status(&dir).unwrap();
    let p = &st.points[0];
    match p.kind {
        // `colony analyze` exists: it ran on the point.
        colony_sweep::status::Kind::Done => assert!(pd.join("analyses.json").exists()),
        colony_sweep::status::Kind::Failed => {
            assert!(p.detail.starts_with("analyze:"), "{}", p.detail);
            // Retrying reruns only the analysis, not the simulation.
            let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
            let _ = run(&["sweep", "run", s(&dir), "--retry-failed"]);
            assert_eq!(
                std::fs::metadata(&summary).unwrap().modified().unwrap(),
                before
            );
            let log = std::fs::read_to_string(pd.join("attempts.log")).unwrap();
            assert_eq!(log.matches(" start ").count(), 2, "{log}");
        }
        k => panic!("unexpected state {k:?}: {}", p.detail),
    }
}

#[test]
fn phase_diagram_uses_analysis_and_bulk_results_when_present() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(
        tmp.path(),
        "pd",
        1000,
        "\"model.G\" = [14.0, 15.0, 16.4]\n\"model.v0\" = [0.0, 20.0]",
        "",
    );
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    ok(&["sweep", "run", s(&dir), "--jobs", "2"]);
    // Without analyses: phases are provisional (or undetermined for such short runs).
    let out = ok(&[
        "sweep",
        "plot",
        s(&dir),
        "--x",
        "model.G",
        "--y",
        "model.v0",
    ]);
    assert!(out.contains("6 points at 6 positions"), "{out}");
    assert!(out.contains("no bulk P_H"), "{out}");
    assert!(dir.join("phase-diagram.png").exists());

    // Results of `colony analyze` and `colony bulk`, as those tools will write them.
    let plan = colony_sweep::Plan::load(&dir).unwrap();
    for p in &plan.points {
        let g = p.param("model.G").unwrap().as_float().unwrap();
        let v0 = p.param("model.v0").unwrap().as_float().unwrap();
        let run = plan.point_dir(&dir, p.index).join("run");
        let p_h = g - 15.5 + 0.01 * v0;
        let p_h_c = -0.8;
        let phase = if p_h <= p_h_c {
            "I"
        } else if p_h > 0.0 {
            "III"
        } else {
            "II"
        };
        std::fs::create_dir_all(run.join("analysis")).unwrap();
        std::fs::write(
            run.join("analysis/phases.json"),
            format!(r#"{{"phase": "{phase}", "expansion_speed": {{"value": 0.5, "error": 0.05}}, "alpha": 1.9, "P_H_C": {p_h_c}, "profile": [1, 2, 3, 4, 5, 6]}}"#),
        )
        .unwrap();
        std::fs::write(
            run.join("bulk.json"),
            format!(r#"{{"P_H": {p_h}, "rho_H": 1.1}}"#),
        )
        .unwrap();
    }
    ok(&["sweep", "collect", s(&dir)]);
    let t = table(&dir);
    for col in [
        "phases.phase",
        "phases.expansion_speed.value",
        "phases.expansion_speed.error",
        "phases.alpha",
        "bulk.P_H",
    ] {
        assert!(
            t.column(col).is_some(),
            "no column {col} in {:?}",
            t.columns
        );
    }
    assert!(
        t.column("phases.profile").is_none() && t.column("phases.profile.0").is_none(),
        "long arrays are not scalars"
    );
    for r in 0..t.rows.len() {
        assert!(t.get(r, "phase_source").unwrap().starts_with("analysis"));
        assert_eq!(t.get(r, "phase"), t.get(r, "phases.phase"));
    }
    let out = ok(&["sweep", "plot", s(&dir)]);
    assert!(out.contains("over (model.G, model.v0)"), "{out}");
    assert!(
        !out.contains("no bulk P_H") && !out.contains("no P_H^C"),
        "{out}"
    );
    assert!(
        out.contains("I: 2") && out.contains("II: 2") && out.contains("III: 2"),
        "{out}"
    );
}
