//! Specs, plans, point states, tables and contours, without running a simulation.

use colony_sweep::collect::{Phase, Table, flatten_json, provisional_phase};
use colony_sweep::plot::contour_grid;
use colony_sweep::point::{self, PointState};
use colony_sweep::{Plan, Spec, SweepError};
use std::path::Path;

const BASE: &str = r#"
[run]
steps = 1000
seed = 1
[model]
G = 16.4
"#;

fn spec(extra: &str) -> Result<Spec, SweepError> {
    // Top-level keys of `extra` must come before any table header.
    let text = format!(
        "{extra}\n{}",
        BASE.replace("[run]", "[base.run]")
            .replace("[model]", "[base.model]")
    );
    parse(&text, "test")
}

/// The spec `text` as read from `./{name}.toml`.
fn parse(text: &str, name: &str) -> Result<Spec, SweepError> {
    Spec::parse(text, Path::new("."), &format!("{name}.toml"), name)
}

fn names(s: &Spec) -> Vec<String> {
    s.points().into_iter().map(|p| p.name).collect()
}

#[test]
fn axes_keep_the_spec_order_and_name_points_stably() {
    let s = spec("[axes]\n\"run.seed\" = { replicas = 2 }\n\"model.v0\" = [42.1, 0.0]\n\"model.G\" = [16.4]\n").unwrap();
    let paths: Vec<&str> = s.axes.iter().map(|a| a.path.as_str()).collect();
    assert_eq!(paths, ["run.seed", "model.v0", "model.G"]);
    assert_eq!(
        names(&s),
        [
            "seed=1_v0=42.1_G=16.4",
            "seed=1_v0=0_G=16.4",
            "seed=2_v0=42.1_G=16.4",
            "seed=2_v0=0_G=16.4"
        ]
    );
    // Dotted keys under [axes] are the same as quoted paths.
    let t = spec("[axes]\nmodel.G = [15.0, 16.4]\nrun.seed = [3]\n").unwrap();
    assert_eq!(names(&t), ["G=15_seed=3", "G=16.4_seed=3"]);
}

/// The values of the single axis `axis` (a line of [axes]), each read by `get`.
fn axis_values<T>(axis: &str, get: impl Fn(&toml::Value) -> Option<T>) -> Vec<T> {
    let s = spec(&format!("[axes]\n{axis}\n")).unwrap();
    s.axes[0].values.iter().map(|v| get(v).unwrap()).collect()
}

#[test]
fn ranges_linear_stepped_log_and_replicas() {
    let float = toml::Value::as_float;
    assert_eq!(
        axis_values("\"model.v0\" = { start = 0, stop = 0.3, num = 4 }", float),
        [0.0, 0.1, 0.2, 0.3]
    );
    assert_eq!(
        axis_values(
            "\"run.seed\" = { start = 1, stop = 7, step = 3 }",
            toml::Value::as_integer
        ),
        [1, 4, 7]
    );
    assert_eq!(
        axis_values(
            "\"model.G\" = { start = 1, stop = 100, num = 3, log = true }",
            float
        ),
        [1.0, 10.0, 100.0]
    );
    let s = spec("[axes]\n\"run.seed\" = { replicas = 3 }\n").unwrap();
    assert_eq!(names(&s), ["seed=1", "seed=2", "seed=3"]);
}

#[test]
fn point_configs_are_full_and_validated() {
    let s = spec("[set]\n\"run.duration\" = 0.5\n[axes]\n\"model.G\" = [15, 16.4]\n").unwrap();
    let pts = s.points();
    let cfg = s.point_config(&pts[0]).unwrap();
    // An integer given for a float field is converted; duration replaced steps.
    assert_eq!(cfg.model.g, 15.0);
    assert_eq!(cfg.run.steps, None);
    assert_eq!(cfg.run.duration, Some(0.5));
    assert_eq!(cfg.model.epsilon, 2.0, "defaults are filled in");
}

#[test]
fn bad_specs_name_the_axis_or_key() {
    let msg = |e: Result<Spec, SweepError>| e.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(
        msg(spec("[axes]\n\"model.Gx\" = [1.0]\n")).contains("axis `model.Gx`: unknown parameter")
    );
    assert!(msg(spec("[axes]\n\"nosuch.x\" = [1.0]\n")).contains("axis `nosuch.x`"));
    assert!(msg(spec("[axes]\n\"model.G\" = []\n")).contains("axis `model.G`: the axis is empty"));
    assert!(msg(spec("[axes]\n\"model.G\" = [1.0, 1.0]\n")).contains("appears twice"));
    assert!(msg(spec("[axes]\n\"model.G\" = 3.0\n")).contains("single value"));
    assert!(msg(spec("[axes]\n\"model.G\" = { start = 1, stop = 2 }\n")).contains("needs `num`"));
    assert!(
        msg(spec(
            "[axes]\n\"model.G\" = { start = 1, stop = 2, num = 2, step = 1 }\n"
        ))
        .contains("not both")
    );
    assert!(
        msg(spec(
            "[axes]\n\"model.G\" = { start = 0, stop = 2, num = 2, log = true }\n"
        ))
        .contains("start > 0")
    );
    assert!(
        msg(spec("[axes]\n\"model.G\" = { begin = 0 }\n")).contains("unknown range key `begin`")
    );
    assert!(
        msg(spec(
            "[set]\n\"run.stepz\" = 3\n[axes]\n\"model.G\" = [1.0]\n"
        ))
        .contains("set `run.stepz`")
    );
    assert!(msg(spec("")).contains("no axes"));
    assert!(msg(spec("threads = 0\n[axes]\n\"model.G\" = [1.0]\n")).contains("threads"));
    assert!(
        msg(spec("analysis = [\"run\"]\n[axes]\n\"model.G\" = [1.0]\n")).contains("analysis `run`")
    );
    let e = parse("[axes]\n\"model.G\" = [1.0]\n", "x").unwrap_err();
    assert!(e.to_string().contains("no `base`"), "{e}");
    // Out of range is caught per point, naming the point and the field.
    let s = spec("[axes]\n\"model.G\" = [16.4, -2.0]\n").unwrap();
    let e = s.point_config(&s.points()[1]).unwrap_err().to_string();
    assert!(e.contains("point G=-2") && e.contains("model.G"), "{e}");
    let tmp = tempfile::tempdir().unwrap();
    let e = colony_sweep::plan(&s, &tmp.path().join("d"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("model.G"), "{e}");
    assert!(!tmp.path().join("d").exists());
}

#[test]
fn replanning_adds_points_keeps_indices_and_refuses_another_spec() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("sweep");
    let s1 = spec("[axes]\n\"model.G\" = [15.0, 16.4]\n").unwrap();
    let r = colony_sweep::plan(&s1, &dir).unwrap();
    assert_eq!((r.points, r.new_points), (2, 2));
    let s2 = spec("[axes]\n\"model.G\" = [14.0, 15.0, 16.4]\n").unwrap();
    let r = colony_sweep::plan(&s2, &dir).unwrap();
    assert_eq!((r.points, r.new_points, r.kept), (3, 1, 2));
    let plan = Plan::load(&dir).unwrap();
    let order: Vec<&str> = plan.points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(order, ["G=15", "G=16.4", "G=14"]);
    plan.validate_points(&dir).unwrap();

    let other = "[base.model]\nG = 16.4\nepsilon = 1.0\n[base.run]\nsteps = 1000\nseed = 1\n[axes]\n\"model.G\" = [15.0]\n";
    let other = parse(other, "o").unwrap();
    let e = colony_sweep::plan(&other, &dir).unwrap_err().to_string();
    assert!(
        e.contains("another spec") && e.contains("model.epsilon"),
        "{e}"
    );
    let axes = spec("[axes]\n\"model.v0\" = [0.0]\n").unwrap();
    assert!(
        colony_sweep::plan(&axes, &dir)
            .unwrap_err()
            .to_string()
            .contains("axes are [model.G]")
    );
    std::fs::write(tmp.path().join("junk"), "x").unwrap();
    assert!(
        colony_sweep::plan(&s1, tmp.path())
            .unwrap_err()
            .to_string()
            .contains("not a sweep directory")
    );
}

fn fake_run(pd: &Path, status: &str) {
    let run = pd.join("run");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(
        run.join("summary.json"),
        format!(r#"{{"status": "{status}", "final_step": 10, "cells": 3}}"#),
    )
    .unwrap();
}

#[test]
fn a_point_is_done_only_with_done_json_and_a_finished_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let pd = tmp.path();
    assert!(matches!(point::state(pd, &[]), PointState::Pending));
    // A killed attempt's work directory and marker: interrupted, not done.
    std::fs::create_dir_all(pd.join("work-1")).unwrap();
    std::fs::write(pd.join("work-1/summary.json"), r#"{"status": "completed"}"#).unwrap();
    std::fs::write(
        pd.join("running.json"),
        r#"{"attempt": 1, "pid": 1, "host": "h", "started_unix": 0.0, "slurm_job": null}"#,
    )
    .unwrap();
    assert!(matches!(point::state(pd, &[]), PointState::Interrupted(_)));
    // Published run but no done.json (killed between the rename and the marker).
    fake_run(pd, "completed");
    assert!(!point::is_done(pd, &[]));
    std::fs::write(
        pd.join("done.json"),
        r#"{"attempt": 1, "status": "completed", "final_step": 10, "cells": 3, "wall_time_s": 0.1, "analysis": [], "finished_unix": 0.0, "host": "h"}"#,
    )
    .unwrap();
    assert!(point::is_done(pd, &[]));
    // An analysis the plan asks for and that has not run: not done.
    assert!(!point::is_done(pd, &["analyze".to_string()]));
    // A summary of a blown-up run never counts.
    fake_run(pd, "blew_up");
    assert!(!point::is_done(pd, &[]));
}

#[test]
fn phases_parse_from_many_spellings() {
    for (s, p) in [
        ("I", Phase::I),
        ("phase II", Phase::II),
        ("III", Phase::III),
        ("IV", Phase::IV),
        ("2", Phase::II),
        ("finite", Phase::I),
        ("growing under tension", Phase::II),
        ("pressure", Phase::III),
        ("scattered", Phase::IV),
        ("II_tension", Phase::II),
    ] {
        assert_eq!(Phase::parse(s), Some(p), "{s}");
    }
    assert_eq!(Phase::parse("unknown"), None);
}

#[test]
fn json_flattening_keeps_scalars_and_small_arrays() {
    let v: serde_json::Value = serde_json::from_str(r#"{"a": 1.5, "b": {"c": "x,y", "d": [1, 2]}, "big": [1, 2, 3, 4, 5], "n": null, "t": true}"#).unwrap();
    let mut out = Default::default();
    flatten_json("p", &v, &mut out);
    let keys: Vec<&str> = out.keys().map(String::as_str).collect();
    assert_eq!(keys, ["p.a", "p.b.c", "p.b.d.0", "p.b.d.1", "p.n", "p.t"]);
    assert_eq!(out["p.a"], "1.5");
}

#[test]
fn csv_round_trips_quotes_and_commas() {
    let t = Table {
        columns: vec!["a".into(), "b".into()],
        rows: vec![
            vec!["1".into(), "x, \"y\"".into()],
            vec!["".into(), "line".into()],
        ],
    };
    assert_eq!(Table::from_csv(&t.to_csv()), t);
}

#[test]
fn contour_crosses_where_the_sign_changes() {
    let xs = [0.0, 1.0, 2.0];
    let ys = [0.0, 1.0];
    // f = x - 1.5: a vertical line at x = 1.5 through the second column of cells.
    let segs = contour_grid(&xs, &ys, &|i, _| xs[i] - 1.5);
    assert_eq!(segs.len(), 1);
    for (x, _) in segs[0] {
        assert!((x - 1.5).abs() < 1e-12);
    }
    assert!(contour_grid(&xs, &ys, &|_, _| 1.0).is_empty());
    assert!(
        contour_grid(&xs, &ys, &|i, j| if i == 2 && j == 1 {
            f64::NAN
        } else {
            -1.0
        })
        .is_empty()
    );
}

#[test]
fn provisional_phase_from_the_timeseries() {
    let tmp = tempfile::tempdir().unwrap();
    let ts = |rows: &[(u32, f64)]| {
        let mut s =
            String::from("step,t,t_ka,cells,particles,divisions,apoptoses,kBT,pressure,extent\n");
        for (k, (n, p)) in rows.iter().enumerate() {
            s.push_str(&format!("{k},0,0,{n},0,0,0,0,{p},0\n"));
        }
        std::fs::write(tmp.path().join("timeseries.csv"), s).unwrap();
    };
    let summary = serde_json::json!({"status": "completed"});
    ts(&[(10, -1.0), (20, -1.0), (40, -1.0), (80, -1.0)]);
    assert_eq!(
        provisional_phase(tmp.path(), &summary).map(|p| p.0),
        Some(Phase::II)
    );
    ts(&[(10, 1.0), (20, 1.0), (40, 1.0), (80, 1.0)]);
    assert_eq!(
        provisional_phase(tmp.path(), &summary).map(|p| p.0),
        Some(Phase::III)
    );
    ts(&[(10, 1.0), (20, 1.0), (20, 1.0), (20, 1.0)]);
    assert_eq!(
        provisional_phase(tmp.path(), &summary).map(|p| p.0),
        Some(Phase::I)
    );
    ts(&[(1, 1.0), (1, 1.0), (2, 1.0), (2, 1.0)]);
    assert_eq!(
        provisional_phase(tmp.path(), &summary),
        None,
        "too few cells to tell"
    );
    assert_eq!(
        provisional_phase(tmp.path(), &serde_json::json!({"status": "extinct"})).map(|p| p.0),
        Some(Phase::I)
    );
}

#[test]
fn the_example_spec_plans() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/g-v0.toml");
    let s = Spec::from_file(&path).unwrap();
    assert_eq!(s.analysis, ["analyze"]);
    let tmp = tempfile::tempdir().unwrap();
    let r = colony_sweep::plan(&s, &tmp.path().join("g-v0")).unwrap();
    assert_eq!(r.points, 9);
    let cfg =
        colony_core::Config::from_file(&tmp.path().join("g-v0/points/G=10_v0=50/config.toml"))
            .unwrap();
    assert_eq!(
        (cfg.model.g, cfg.model.v0, cfg.model.epsilon),
        (10.0, 50.0, 1.0)
    );
}
