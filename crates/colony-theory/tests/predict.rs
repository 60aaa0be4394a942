//! `predict` on hand-written inputs: the numbers `colony theory` prints for them, error
//! propagation of cases with a closed form, and the choices of x0 and depth.

use colony_theory::predict::Profile;
use colony_theory::{
    Geometry, MeasuredRun, MeasuredX0, PhysicalUnits, TheoryInput, TheoryRequest, predict,
    propagate_bulk_error,
};

// λ = (ρκγ)^(−1/2) = 20.41σ; s = sqrt(κ/(4ργ)) = 0.04082 σ/τ per ε/σ² = 4.082 σ·k_a.
const P_H: f64 = -0.5;
const RHO: f64 = 0.6;
const KAPPA: f64 = 0.004;
const K_A: f64 = 0.01;

fn bulk(p_err: f64, rho_err: f64, kappa_err: f64) -> TheoryInput {
    TheoryInput {
        p_h: P_H,
        p_h_error: Some(p_err),
        rho: RHO,
        rho_error: Some(rho_err),
        kappa: KAPPA,
        kappa_error: Some(kappa_err),
        gamma: 1.0,
        v0: 0.0,
        k_a: K_A,
        units: String::new(),
    }
}

/// s in σ·k_a per ε/σ².
fn s() -> f64 {
    (KAPPA / (4.0 * RHO)).sqrt() / K_A
}

fn lambda() -> f64 {
    (RHO * KAPPA).sqrt().recip()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

#[test]
fn reproduces_the_command_line_numbers() {
    // The case of tests/theory_cli.rs: --speed 3.0,0.1 on a large strip.
    let mut r = TheoryRequest::new(bulk(0.05, 0.01, 0.0004), "hand");
    r.speed = Some((3.0 * K_A, 0.1 * K_A));
    let rep = predict(&r).unwrap();
    let dkdx = 3.0 - P_H * s();
    assert!(close(rep.dk_dx.value, dkdx, 1e-12));
    assert!(rep.dk_dx.err_or_zero() > 0.0);
    assert_eq!(
        rep.dk_dx.source.as_deref(),
        Some("from the measured expansion speed")
    );
    assert!(close(rep.dk.value, dkdx / 0.7, 1e-12));
    assert_eq!(rep.phase.phase, "II");
    assert!(close(rep.phase.p_h_critical, -dkdx / s(), 1e-12));
    assert!(close(rep.speeds.delta.value, 3.0, 1e-9));
    assert!(close(
        rep.speeds.piecewise.as_ref().unwrap().value,
        3.0,
        1e-6
    ));
    assert!(close(rep.speeds.bulk_part.value, P_H * s(), 1e-12));
    assert!(close(rep.lambda.value, lambda(), 1e-12));
    assert_eq!(rep.main_model, "piecewise");
    // Without a measurement the profiles reach 6λ.
    assert!(close(
        rep.tables.delta.x_minus_x0[0],
        -6.0 * lambda(),
        1e-12
    ));
    assert_eq!(rep.tables.delta.x_minus_x0.len(), 401);
    // The JSON keeps the keys readers use.
    let j = serde_json::to_value(&rep).unwrap();
    for path in [
        "/dk_dx/value",
        "/dk_dx/error",
        "/dk/value",
        "/phase/p_h_critical",
        "/speeds/measured/value",
        "/speeds/measured/error",
        "/speeds/delta/value",
        "/bulk/kappa_reduced/value",
        "/lambda/error",
    ] {
        assert!(j.pointer(path).is_some_and(|v| v.is_number()), "{path}");
    }
    assert!(j.pointer("/physical").is_none() && j.pointer("/tables").is_none());
}

#[test]
fn errors_propagate_like_the_closed_forms() {
    // Large strip: Δk·Δx = v − P_H·s is linear in v and P_H, so with ρ and κ exact its error
    // is sqrt(σ_v² + (s·σ_P)²) exactly, and the bulk part's error s·σ_P.
    let (sp, sv) = (0.05, 0.1);
    let mut r = TheoryRequest::new(bulk(sp, 0.0, 0.0), "hand");
    r.speed = Some((3.0 * K_A, sv * K_A));
    let rep = predict(&r).unwrap();
    let expect = (sv * sv + (s() * sp).powi(2)).sqrt();
    assert!(close(rep.dk_dx.err_or_zero(), expect, 1e-9));
    assert!(close(rep.speeds.bulk_part.err_or_zero(), s() * sp, 1e-9));
    // λ ∝ (ρκ)^(−1/2): for small relative errors δλ/λ = ½·sqrt((δρ/ρ)² + (δκ/κ)²).
    let (er, ek) = (1e-5 * RHO, 2e-5 * KAPPA);
    let b = bulk(0.0, er, ek);
    let (l, le) = propagate_bulk_error(&b, &|p| Ok(p.lambda())).unwrap();
    let rel = 0.5 * ((er / RHO).powi(2) + (ek / KAPPA).powi(2)).sqrt();
    assert!(close(le / l, rel, 1e-4), "{} vs {rel}", le / l);
    let rep = predict(&TheoryRequest::new(b, "hand")).unwrap();
    assert!(close(rep.lambda.err_or_zero(), le, 1e-12));
}

fn strip_profile(depth: usize) -> Profile {
    let u: Vec<f64> = (0..depth).rev().map(|i| -(0.5 + i as f64)).collect();
    let value = u
        .iter()
        .map(|x| P_H * (1.0 - (x / lambda()).exp()))
        .collect();
    Profile {
        value,
        error: vec![0.02; u.len()],
        u,
    }
}

#[test]
fn measured_x0_and_extent_are_used() {
    let mut r = TheoryRequest::new(bulk(0.05, 0.01, 0.0004), "hand");
    r.measured = Some(MeasuredRun {
        geometry: Geometry::Strip,
        speed: Some((2.5 * K_A, 0.2 * K_A)),
        x0: Some(MeasuredX0 {
            value: 100.0,
            how: "mean half width over the fit window".into(),
        }),
        p_x: Some(strip_profile(30)),
        v: None,
        polarization: None,
    });
    let rep = predict(&r).unwrap();
    let x0 = rep.x0.as_ref().unwrap();
    assert_eq!((x0.value, x0.from), (100.0, "analysis"));
    assert!(x0.how.contains("fit window"));
    // Finite half-width: v(x0) = P_H·s·tanh(x0/λ) + Δk·Δx.
    let dkdx = 2.5 - P_H * s() * (100.0 / lambda()).tanh();
    assert!(close(rep.dk_dx.value, dkdx, 1e-9));
    // The curves end where the measured profile does (29.5σ), not at 6λ.
    assert!(close(rep.tables.main.x_minus_x0[0], -29.5, 1e-12));
    assert!(close(rep.tables.delta.x_minus_x0[0], -29.5, 1e-12));
    // An explicit x0 wins and says so.
    r.x0 = Some(80.0);
    let rep = predict(&r).unwrap();
    assert_eq!(rep.x0.as_ref().unwrap().from, "--x0");
    // And an explicit depth wins over the extent.
    r.depth = Some(50.0);
    let rep = predict(&r).unwrap();
    assert!(close(rep.tables.delta.x_minus_x0[0], -50.0, 1e-12));
}

#[test]
fn physical_block_reports_v0() {
    let mut b = bulk(0.05, 0.01, 0.0004);
    b.v0 = 0.5; // σ/τ = 50 σ·k_a
    let mut r = TheoryRequest::new(b, "motile");
    r.physical = Some(PhysicalUnits::new(20e-6, 120.0 * 3600.0, 2e-12, None).unwrap());
    let rep = predict(&r).unwrap();
    let p = rep.physical.as_ref().unwrap();
    // 50 σ·k_a = 50 · 20 µm / 120 h.
    assert!(close(p.v0.value, 50.0 * 20.0 / 120.0, 1e-12));
    assert_eq!(p.v0.unit, "µm/h");
    // Without a polarization profile the motility is left out, with a note.
    assert!(
        rep.notes
            .iter()
            .any(|n| n.contains("no measured polarization"))
    );
    let j = serde_json::to_value(&rep).unwrap();
    assert!(j.pointer("/physical/v0/value").is_some());
}

#[test]
fn bad_requests_are_refused() {
    let mut r = TheoryRequest::new(bulk(0.05, 0.01, 0.0004), "hand");
    r.dx = 0.0;
    assert!(predict(&r).unwrap_err().to_string().contains("--dx"));
    r.dx = 0.7;
    r.x0 = Some(-1.0);
    assert!(predict(&r).unwrap_err().to_string().contains("x0 = -1"));
    let mut b = bulk(0.05, 0.01, 0.0004);
    b.kappa = -0.004;
    let e = predict(&TheoryRequest::new(b, "x"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("kappa = -0.004"), "{e}");
}

#[test]
fn bulk_files_are_read_through_serde() {
    // A bulk.json that `colony bulk` wrote.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/figures/bulk-G22-eps2.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let f: colony_theory::BulkFile = serde_json::from_str(&text).unwrap();
    let t = f.theory_input().unwrap();
    // The typed reading gives the numbers the file holds.
    let raw: serde_json::Value = serde_json::from_str(&text).unwrap();
    let p_h = raw["theory_input"]["p_h"].as_f64().unwrap();
    assert!(close(t.p_h, p_h, 1e-15) && t.kappa_error.is_some());
    assert!(close(
        t.rho,
        raw["theory_input"]["rho"].as_f64().unwrap(),
        1e-15
    ));
    assert_eq!(f.params_simulation_units.unwrap().g, Some(22.0));
    // Without the theory_input table: the measurement's fields, or what is missing.
    let f: colony_theory::BulkFile = serde_json::from_value(serde_json::json!({
        "homeostatic": {"p_h": {"value": -1.0, "error": 0.1, "unit": "ε/σ²"}, "rho_h": {"value": 0.6}},
        "fit": {"kappa": {"value": 0.004, "error": null}},
        "params_simulation_units": {"gamma_b": 1.0, "k_a": 0.01, "v0": 0.2, "polarity": "inherit"},
    }))
    .unwrap();
    let t = f.theory_input().unwrap();
    assert_eq!(
        (t.p_h, t.p_h_error, t.kappa_error, t.v0),
        (-1.0, Some(0.1), None, 0.2)
    );
    let f: colony_theory::BulkFile = serde_json::from_value(serde_json::json!({
        "theory_input": {"p_h": 1.0, "rho": 0.6, "gamma": 1.0, "k_a": 0.01},
    }))
    .unwrap();
    assert!(f.theory_input().unwrap_err().contains("theory_input.kappa"));
}
