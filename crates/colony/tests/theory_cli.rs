//! `colony theory` end to end on a hand-written bulk.json (and a hand-made analysis
//! directory): Δk·Δx from the measured speed, phase, profiles, comparison plot, physical
//! units, and clear refusals of bad input.

use serde_json::{Value, json};
use std::path::Path;
use std::process::Command;

fn colony() -> Command {
    Command::new(env!("CARGO_BIN_EXE_colony"))
}

// λ = (ρκγ)^(−1/2) = 20.41σ; s = sqrt(κ/(4ργ)) = 0.04082 σ/τ per ε/σ² = 4.082 σ·k_a.
const P_H: f64 = -0.5;
const RHO: f64 = 0.6;
const KAPPA: f64 = 0.004;
const K_A: f64 = 0.01;

fn bulk_json(dir: &Path, kappa: f64) -> std::path::PathBuf {
    let p = dir.join("bulk.json");
    let v = json!({
        "label": "hand",
        "theory_input": {
            "p_h": P_H, "p_h_error": 0.05, "rho": RHO, "rho_error": 0.01,
            "kappa": kappa, "kappa_error": 0.0004, "gamma": 1.0, "v0": 0.0, "k_a": K_A
        }
    });
    std::fs::write(&p, serde_json::to_vec_pretty(&v).unwrap()).unwrap();
    p
}

fn run(args: &[&str]) -> (bool, String, String) {
    let o = colony().args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn json_at(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

fn s() -> f64 {
    (KAPPA / (4.0 * RHO)).sqrt() / K_A
}

fn lambda() -> f64 {
    (RHO * KAPPA).sqrt().recip()
}

/// Writes the phases.json of a strip analysis in `an` (reduced units, measured speed
/// 2.5 ± 0.2, final half-width 150), with the keys of `extra` added.
fn strip_analysis(an: &Path, extra: Value) {
    let mut phases = json!({
        "geometry": "strip",
        "units": {"system": "reduced", "v_scale": 1.0 / K_A},
        "speed": {"value": {"value": 2.5, "error": 0.2, "points": 40, "blocks": 8}},
        "final": {"x0_left": -150.0, "x0_right": 150.0},
    });
    if let (Some(p), Value::Object(extra)) = (phases.as_object_mut(), extra) {
        p.extend(extra);
    }
    std::fs::create_dir_all(an).unwrap();
    std::fs::write(an.join("phases.json"), phases.to_string()).unwrap();
}

/// `colony theory b --analysis an`, which must succeed; its stdout.
fn theory_on(b: &Path, an: &Path) -> String {
    let (ok, stdout, stderr) = run(&[
        "theory",
        b.to_str().unwrap(),
        "--analysis",
        an.to_str().unwrap(),
    ]);
    assert!(ok, "{stdout}\n{stderr}");
    stdout
}

#[test]
fn predictions_from_a_measured_speed() {
    let d = tempfile::tempdir().unwrap();
    let b = bulk_json(d.path(), KAPPA);
    let out = d.path().join("t");
    let (ok, stdout, stderr) = run(&[
        "theory",
        b.to_str().unwrap(),
        "--speed",
        "3.0,0.1",
        "--out",
        out.to_str().unwrap(),
        "--physical",
        "sigma=20um,inv_ka=120h,epsilon=2e-12J,height=5um",
    ]);
    assert!(ok, "{stdout}\n{stderr}");
    let j = json_at(&out.join("theory.json"));
    // v = P_H·s + Δk·Δx for a large strip.
    let dkdx = 3.0 - P_H * s();
    assert!(
        (j["dk_dx"]["value"].as_f64().unwrap() - dkdx).abs() < 1e-9,
        "{}",
        j["dk_dx"]
    );
    assert!(j["dk_dx"]["error"].as_f64().unwrap() > 0.0);
    assert!((j["dk"]["value"].as_f64().unwrap() - dkdx / 0.7).abs() < 1e-9);
    assert_eq!(j["phase"]["phase"], "II");
    let pc = j["phase"]["p_h_critical"].as_f64().unwrap();
    assert!((pc + dkdx / s()).abs() < 1e-9, "P_H^C = {pc}");
    assert!((j["speeds"]["measured"]["value"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    assert!((j["speeds"]["delta"]["value"].as_f64().unwrap() - 3.0).abs() < 1e-9);
    assert!((j["speeds"]["bulk_part"]["value"].as_f64().unwrap() - P_H * s()).abs() < 1e-9);
    // The piecewise layer is fitted to the same speed.
    assert!((j["speeds"]["piecewise"]["value"].as_f64().unwrap() - 3.0).abs() < 1e-6);
    let lambda = lambda();
    assert!((j["lambda"]["value"].as_f64().unwrap() - lambda).abs() < 1e-9);
    // Physical units: σ = 20 µm, ε/σ² = 5 mN/m, a 5 µm monolayer turns 1 mN/m into 200 Pa.
    let ph = &j["physical"];
    assert!((ph["lambda"]["value"].as_f64().unwrap() - 20.0 * lambda).abs() < 1e-6);
    assert!((ph["p_h"]["value"].as_f64().unwrap() - P_H * 5.0).abs() < 1e-9);
    assert!((ph["p_h_3d"]["value"].as_f64().unwrap() - P_H * 5e-3 / 5e-6).abs() < 1e-6);
    let v_um_h = 3.0 * 20.0 / 120.0;
    assert!((ph["speed_measured"]["value"].as_f64().unwrap() - v_um_h).abs() < 1e-9);
    // Profiles: P_x = P_H(1 − e^{u/λ}) at the far end, 0 at the front.
    let csv = std::fs::read_to_string(out.join("theory_profile.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "x_minus_x0,p_x_delta,v_delta,p_x_piecewise,v_piecewise"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 401);
    let (first, last) = (&rows[0], &rows[400]);
    assert!((first[0] + 6.0 * lambda).abs() < 1e-9);
    assert!((first[1] - P_H * (1.0 - (-6f64).exp())).abs() < 1e-9);
    assert_eq!(last[0], 0.0);
    assert!(last[1].abs() < 1e-12 && last[3].abs() < 1e-9);
    assert!((last[2] - P_H * s()).abs() < 1e-9, "v(x0⁻) = P_H·s");
    assert!(rows.iter().flatten().all(|x| x.is_finite()));
    assert!(out.join("comparison.png").exists());
    assert!(out.join("theory_profile_physical.csv").exists());
    let text = std::fs::read_to_string(out.join("theory.json")).unwrap();
    assert!(!text.contains("NaN") && !text.contains("Infinity"));
    assert!(stdout.contains("phase II"), "{stdout}");
}

/// A hand-made analysis directory in the layout of `colony analyze` (phases.json in
/// reduced units, front_*.csv with the distance d from the front, positive inside).
#[test]
fn overlay_on_an_analysis_directory() {
    let d = tempfile::tempdir().unwrap();
    let b = bulk_json(d.path(), KAPPA);
    let an = d.path().join("run/analysis");
    strip_analysis(&an, json!({}));
    let lambda = lambda();
    let mut p = String::from("bin_centre,value,error,samples\n");
    let mut v = p.clone();
    for i in 0..60 {
        let dist = 0.5 + i as f64;
        let e = (-dist / lambda).exp();
        p.push_str(&format!("{dist},{},0.02,100\n", P_H * (1.0 - e)));
        v.push_str(&format!("{dist},{},0.05,100\n", P_H * s() * e + 0.3));
    }
    std::fs::write(an.join("front_P_x.csv"), p).unwrap();
    std::fs::write(an.join("front_v_out.csv"), v).unwrap();
    let stdout = theory_on(&b, &an);
    let out = an.join("theory");
    let j = json_at(&out.join("theory.json"));
    assert!((j["speeds"]["measured"]["value"].as_f64().unwrap() - 2.5).abs() < 1e-9);
    assert!((j["speeds"]["measured"]["error"].as_f64().unwrap() - 0.2).abs() < 1e-9);
    assert_eq!(j["x0"]["value"], 150.0);
    assert_eq!(j["x0"]["from"], "analysis");
    // Finite half-width: v(x0) = P_H·s·tanh(x0/λ) + Δk·Δx.
    let dkdx = 2.5 - P_H * s() * (150.0 / lambda).tanh();
    assert!((j["dk_dx"]["value"].as_f64().unwrap() - dkdx).abs() < 1e-9);
    assert!(stdout.contains("measured 2.5000 ± 0.2000"), "{stdout}");
    assert!(
        j["notes"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n.as_str().unwrap().contains("front_polarization.csv")),
        "{}",
        j["notes"]
    );
    let png = std::fs::read(out.join("comparison.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// The width changes over the window: x0 is its mean over the fit window (the speed's),
/// not the final frame, and the curves end where the measured profile does.
#[test]
fn x0_is_the_window_mean_and_depth_the_measured_extent() {
    let d = tempfile::tempdir().unwrap();
    let b = bulk_json(d.path(), KAPPA);
    let an = d.path().join("analysis");
    strip_analysis(
        &an,
        json!({
            "window": {"t": [1.0, 2.0], "front_mean": {"half_width": 90.0, "rows": 11}},
            "fit_window": {"t": [1.0, 2.0], "front_mean": {"half_width": 100.0, "rows": 11}},
        }),
    );
    let mut p = String::from("bin_centre,value,error,samples\n");
    for i in 0..30 {
        p.push_str(&format!("{},{},0.02,100\n", 0.5 + i as f64, P_H));
    }
    std::fs::write(an.join("front_P_x.csv"), p).unwrap();
    theory_on(&b, &an);
    let j = json_at(&an.join("theory/theory.json"));
    assert_eq!(j["x0"]["value"], 100.0);
    let how = j["x0"]["how"].as_str().unwrap();
    assert!(how.contains("fit window") && how.contains("150"), "{how}");
    let dkdx = 2.5 - P_H * s() * (100.0 / lambda()).tanh();
    assert!((j["dk_dx"]["value"].as_f64().unwrap() - dkdx).abs() < 1e-9);
    let csv = std::fs::read_to_string(an.join("theory/theory_profile.csv")).unwrap();
    let first: f64 = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((first + 29.5).abs() < 1e-9, "{first}");
}

#[test]
fn bad_input_is_refused_with_a_clear_message() {
    let d = tempfile::tempdir().unwrap();
    let b = bulk_json(d.path(), -0.004);
    let (ok, _, err) = run(&[
        "theory",
        b.to_str().unwrap(),
        "--out",
        d.path().join("x").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("kappa = -0.004") && err.contains("must be finite and > 0"),
        "{err}"
    );

    let (ok, _, err) = run(&["theory", d.path().join("nope.json").to_str().unwrap()]);
    assert!(!ok && err.contains("cannot read the bulk numbers"), "{err}");

    // A failed bulk measurement: no κ, with its problems.
    let failed = d.path().join("failed.json");
    std::fs::write(
        &failed,
        json!({"homeostatic": {"p_h": {"value": -1.0}, "rho_h": {"value": 0.6}},
               "problems": ["growth response κ not resolved: 1 usable growth run(s), need at least 2"]})
        .to_string(),
    )
    .unwrap();
    let (ok, _, err) = run(&["theory", failed.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("theory_input.kappa") && err.contains("need at least 2"),
        "{err}"
    );

    let good = bulk_json(d.path(), KAPPA);
    let (ok, _, err) = run(&[
        "theory",
        good.to_str().unwrap(),
        "--analysis",
        d.path().to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("no readable phases.json"), "{err}");
    let (ok, _, err) = run(&["theory", good.to_str().unwrap(), "--dx", "0"]);
    assert!(!ok && err.contains("--dx"), "{err}");
    let (ok, _, err) = run(&["theory", good.to_str().unwrap(), "--physical", "sigma=20um"]);
    assert!(!ok && err.contains("inv_ka"), "{err}");
}
