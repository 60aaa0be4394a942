//! `--backend gpu` end to end: the default run, a strip with its measurements, a bulk
//! measurement and the benchmark (skipped without a Vulkan device unless
//! COLONY_REQUIRE_GPU=1; Mesa's lavapipe is one).

mod common;
use common::{colony, ok, summary, write};

fn device() -> bool {
    let o = colony()
        .args([
            "bench",
            "--backend",
            "gpu",
            "--particles",
            "200",
            "--threads",
            "1",
            "--steps",
            "5",
            "--warmup",
            "1",
        ])
        .output()
        .unwrap();
    if o.status.success() {
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("# backend: gpu on "), "{out}");
        assert!(out.lines().last().unwrap().split(',').count() == 6, "{out}");
        return true;
    }
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    if std::env::var("COLONY_REQUIRE_GPU").as_deref() == Ok("1") {
        panic!("COLONY_REQUIRE_GPU=1 but: {err}");
    }
    eprintln!("skipped: {err}");
    false
}

/// A temporary directory for the outputs; None (the test is skipped) without a device.
fn on_device() -> Option<tempfile::TempDir> {
    device().then(|| tempfile::tempdir().unwrap())
}

/// A bulk measurement short enough to run in seconds.
const BULK: &str = "[run]\nseed = 3\n[model]\nunits = \"simulation\"\nG = 16.4\nepsilon = 2.0\nk_a = 0.1\ngamma_c = 10.0\ngamma_t = 5.0\ngamma_b = 1.0\n[bulk]\nbox = [14.0, 14.0]\ninit_density = 0.45\nrelax_max = 1.0\nmeasure = 0.4\noffsets = [-0.6, 0.6]\nbaro_relax = 0.05\nbaro_measure = 0.16\n";

#[test]
fn the_default_run_and_a_strip_run_on_the_gpu() {
    let Some(out) = on_device() else {
        return;
    };
    let d = out.path().join("default");
    ok(colony()
        .args(["run", "--backend", "gpu", "--steps", "20000", "--out"])
        .arg(&d));
    let s = summary(&d);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["config"]["run"]["backend"], "gpu");
    assert!(s["divisions"].as_u64().unwrap() > 0, "{s}");
    assert!(d.join("plots/cells.png").exists());
    // The strip example with its in-run measurements, shortened.
    let cfg = out.path().join("strip.toml");
    let text =
        String::from_utf8(colony().args(["example", "strip"]).output().unwrap().stdout).unwrap();
    std::fs::write(&cfg, text.replace("duration = 1.0", "duration = 0.05")).unwrap();
    let d = out.path().join("strip");
    ok(colony()
        .arg("run")
        .arg(&cfg)
        .args(["--backend", "gpu", "--out"])
        .arg(&d));
    assert_eq!(summary(&d)["status"], "completed");
    assert!(d.join("analysis/phases.json").exists());
    assert!(d.join("analysis/lab_P_x.csv").exists());
}

#[test]
fn a_bulk_measurement_on_the_gpu() {
    let Some(out) = on_device() else {
        return;
    };
    let cfg = write(out.path(), "bulk.toml", BULK);
    let d = out.path().join("bulk");
    let o = colony()
        .arg("bulk")
        .arg(&cfg)
        .args(["--backend", "gpu", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    // So short a run measures P_H and runs the barostat stage, but cannot resolve κ:
    // the point is "partial" (exit status 1), with every run completed.
    let b: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("bulk.json")).unwrap_or_else(|e| panic!("{e}: {err}")),
    )
    .unwrap();
    assert_eq!(b["config"]["run"]["backend"], "gpu");
    assert_eq!(b["homeostatic"]["status"], "ok", "{err}");
    let p_h = b["homeostatic"]["p_h"]["value"].as_f64().unwrap();
    assert!(p_h < 0.0 && p_h > -5.0, "P_H = {p_h}");
    let growth = b["growth"].as_array().unwrap();
    assert_eq!(growth.len(), 2);
    for g in growth {
        assert_eq!(g["status"], "ok", "{g}");
    }
}
