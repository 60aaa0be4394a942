//! `colony sweep plot` over one axis: results columns against the swept parameter with error
//! bars, replicas averaged, one panel per column, one curve per value of another axis.

mod sweep_common;

use colony_sweep::{Plan, Plot1dOptions, plot_1d};
use std::path::{Path, PathBuf};
use sweep_common::*;

/// Writes the results `colony analyze` would: a speed that rises with G (value ± error,
/// the seed adding ±0.1) and a bulk P_H without an error.
fn fake_results(dir: &Path) {
    let plan = Plan::load(dir).unwrap();
    for p in &plan.points {
        let g = p.param("model.G").unwrap().as_float().unwrap();
        let seed = p
            .param("run.seed")
            .and_then(|v| v.as_integer())
            .unwrap_or(1);
        let v0 = p
            .param("model.v0")
            .and_then(|v| v.as_float())
            .unwrap_or(0.0);
        let run = plan.point_dir(dir, p.index).join("run");
        let speed = 0.1 * g + 0.01 * v0 + if seed == 1 { -0.1 } else { 0.1 };
        std::fs::create_dir_all(run.join("analysis")).unwrap();
        std::fs::write(
            run.join("analysis/phases.json"),
            format!(r#"{{"phase": "II", "speed": {{"value": {speed}, "error": 0.05}}}}"#),
        )
        .unwrap();
        std::fs::write(run.join("bulk.json"), format!(r#"{{"P_H": {}}}"#, g - 15.0)).unwrap();
    }
    ok(&["sweep", "collect", s(dir)]);
}

/// The sweep `name` over `axes`, 500 steps a point, planned in `sweep` of a new
/// temporary directory.
fn planned(name: &str, axes: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), name, 500, axes, "");
    let dir = tmp.path().join("sweep");
    ok(&["sweep", "plan", s(&spec), "--out", s(&dir)]);
    (tmp, dir)
}

/// `colony sweep plot DIR ARGS`, which must succeed; its output.
fn plot(dir: &Path, args: &[&str]) -> String {
    ok(&[&["sweep", "plot", s(dir)], args].concat())
}

/// `colony sweep plot DIR ARGS`, which must fail; its stderr.
fn plot_fails(dir: &Path, args: &[&str]) -> String {
    fails(&[&["sweep", "plot", s(dir)], args].concat())
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG", "{} is not a PNG", path.display());
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}

#[test]
fn one_axis_sweep_plots_columns_with_error_bars_and_replicas_averaged() {
    let axes = "\"model.G\" = [14.0, 15.0, 16.4]\n\"run.seed\" = { replicas = 2 }";
    let (tmp, dir) = planned("g1", axes);
    // Before any run there is nothing to draw, and it says so.
    let err = plot_fails(&dir, &[]);
    assert!(
        err.contains("final_N") && err.contains("sweep run"),
        "{err}"
    );
    ok(&["sweep", "run", s(&dir), "--jobs", "2"]);

    // One varying axis: no --x or --column needed; the default column is final_N.
    let out = plot(&dir, &[]);
    assert!(
        out.contains("final_N against model.G: 1 curve(s), 3 positions"),
        "{out}"
    );
    let png = dir.join("sweep-G.png");
    assert_eq!(png_size(&png), (1000, 620));

    fake_results(&dir);
    let path = tmp.path().join("speed.png");
    let columns = ["--column", "speed", "--column", "bulk.P_H"];
    let out = plot(
        &dir,
        &[&columns[..], &["--log-x", "--out", s(&path)]].concat(),
    );
    assert!(
        out.contains("phases.speed.value against model.G")
            && out.contains("error bars from phases.speed.error"),
        "{out}"
    );
    // Two panels stacked.
    assert_eq!(png_size(&path), (1000, 1240));

    let r = plot_1d(
        &dir,
        &Plot1dOptions {
            columns: vec!["phases.speed".into(), "P_H".into()],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.x, "model.G");
    let sp = &r.panels[0];
    assert_eq!(sp.column, "phases.speed.value");
    assert_eq!(sp.error_column.as_deref(), Some("phases.speed.error"));
    let c = &sp.curves[0];
    assert_eq!(c.x, vec![14.0, 15.0, 16.4]);
    assert_eq!(c.replicas, vec![2, 2, 2]);
    for (x, (y, e)) in c.x.iter().zip(c.y.iter().zip(&c.err)) {
        // Seeds at ±0.1 around 0.1·G: the mean 0.1·G, the standard error 0.1 (larger than
        // the propagated 0.05·√2/2).
        assert!((y - 0.1 * x).abs() < 1e-9, "{y} at {x}");
        assert!((e - 0.1).abs() < 1e-9, "{e}");
    }
    let ph = &r.panels[1];
    assert_eq!(ph.column, "bulk.P_H");
    assert_eq!(ph.error_column, None);
    let want = [-1.0, 0.0, 1.4];
    assert_eq!(ph.curves[0].y.len(), want.len());
    for (y, w) in ph.curves[0].y.iter().zip(want) {
        assert!((y - w).abs() < 1e-12, "{:?}", ph.curves[0].y);
    }

    // Unknown columns name what there is; a phase diagram needs two axes.
    let err = plot_fails(&dir, &["--column", "nope"]);
    assert!(
        err.contains("nope") && err.contains("phases.speed"),
        "{err}"
    );
    let err = plot_fails(&dir, &["--x", "model.G", "--y", "run.seed", "--log-y"]);
    assert!(err.contains("--log-y"), "{err}");
}

#[test]
fn a_second_axis_gives_one_curve_per_value_unless_pinned() {
    let (_tmp, dir) = planned(
        "g2",
        "\"model.G\" = [14.0, 16.4]\n\"model.v0\" = [0.0, 10.0]",
    );
    ok(&["sweep", "run", s(&dir), "--jobs", "2"]);
    fake_results(&dir);
    // Two axes vary: without --column it is a phase diagram, as before.
    let out = plot(&dir, &[]);
    assert!(out.contains("phase diagram"), "{out}");
    // With --column, --x picks the axis; the other gives a curve per value.
    let err = plot_fails(&dir, &["--column", "speed"]);
    assert!(err.contains("give --x"), "{err}");
    let out = plot(&dir, &["--column", "speed", "--x", "model.G"]);
    assert!(out.contains("2 curve(s), 4 positions"), "{out}");
    let r = plot_1d(
        &dir,
        &Plot1dOptions {
            x: Some("model.G".into()),
            columns: vec!["speed".into()],
            ..Default::default()
        },
    )
    .unwrap();
    let labels: Vec<&str> = r.panels[0]
        .curves
        .iter()
        .map(|c| c.label.as_str())
        .collect();
    assert_eq!(labels, ["model.v0=0", "model.v0=10"]);
    // Pinned: one curve; a single replica keeps its own error.
    let r = plot_1d(
        &dir,
        &Plot1dOptions {
            x: Some("model.G".into()),
            columns: vec!["speed".into()],
            fixed: vec![("model.v0".into(), "10".into())],
            ..Default::default()
        },
    )
    .unwrap();
    let c = &r.panels[0].curves;
    assert_eq!(c.len(), 1);
    assert_eq!(c[0].label, "");
    assert_eq!(c[0].err, vec![0.05, 0.05]);
    assert!(
        (c[0].y[1] - (1.64 + 0.1 - 0.1)).abs() < 1e-9,
        "{:?}",
        c[0].y
    );
}
