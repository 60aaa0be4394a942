//! Motility fit, unit conversion, profile tables / CSV, and the comparison figure.

mod common;

use colony_theory::{
    ComparisonCurve, ComparisonFigure, DeltaStrip, MeasuredProfile, Motility, PhysicalUnits,
    PiecewiseStrip, ReducedScale, StripFront, TheoryError, fit_front_exponential,
    fit_polarization_profile, front_grid, profile_table,
};
use common::bulk;

/// Deterministic pseudo-noise in [−1, 1] (no RNG dependency).
fn noise(i: usize) -> f64 {
    let x = ((i as f64 + 1.0) * 12.9898).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

#[test]
fn fit_recovers_an_exact_exponential() {
    let u: Vec<f64> = (0..40).map(|i| -0.25 * i as f64).collect();
    let f: Vec<f64> = u.iter().map(|u| 0.8 * (u / 1.3).exp()).collect();
    let fit = fit_front_exponential(&u, &f, None, 8.0).unwrap();
    assert!((fit.f - 0.8).abs() < 1e-7, "F = {}", fit.f);
    assert!((fit.lambda_m - 1.3).abs() < 1e-7, "λm = {}", fit.lambda_m);
    assert!((fit.tension - 0.8 * 1.3).abs() < 1e-7);
    assert_eq!(fit.n_used, 33); // u from 0 to −8
    assert!(fit.f_err < 1e-6 && fit.lambda_m_err < 1e-6);
    let m = fit.motility().unwrap();
    assert!((m.tension() - fit.tension).abs() < 1e-12);
}

#[test]
fn fit_with_noise_is_within_its_error_bars() {
    let (f0, l0, sig) = (0.5, 0.9, 0.01);
    let u: Vec<f64> = (0..60).map(|i| -0.1 * i as f64).collect();
    let f: Vec<f64> = u
        .iter()
        .enumerate()
        .map(|(i, u)| f0 * (u / l0).exp() + sig * noise(i))
        .collect();
    let err = vec![sig / 3f64.sqrt(); u.len()]; // std of U(−σ, σ)
    let fit = fit_front_exponential(&u, &f, Some(&err), 10.0).unwrap();
    assert!(
        (fit.f - f0).abs() < 4.0 * fit.f_err,
        "F {} ± {}",
        fit.f,
        fit.f_err
    );
    assert!((fit.lambda_m - l0).abs() < 4.0 * fit.lambda_m_err);
    assert!((fit.tension - f0 * l0).abs() < 4.0 * fit.tension_err);
    assert!(fit.f_err > 0.0 && fit.f_err < 0.05 && fit.tension_err > 0.0);
    assert!(
        fit.chi2_reduced > 0.3 && fit.chi2_reduced < 3.0,
        "χ² {}",
        fit.chi2_reduced
    );
    // Without errors the covariance is scaled by χ²: similar error bars.
    let fit2 = fit_front_exponential(&u, &f, None, 10.0).unwrap();
    assert!((fit2.f_err / fit.f_err).ln().abs() < 1.0);
}

#[test]
fn polarization_fit_and_bad_inputs() {
    let b = bulk(-0.1);
    let v0 = 2.385;
    let u: Vec<f64> = (0..30).map(|i| -0.2 * i as f64).collect();
    let mut pol: Vec<f64> = u.iter().map(|u| 0.6 * (u / 0.7).exp()).collect();
    pol[5] = f64::NAN;
    let fit = fit_polarization_profile(&b, v0, &u, &pol, None, 6.0).unwrap();
    assert_eq!(fit.n_nonfinite, 1);
    let f_expected = b.motility_force_density(v0, 0.6);
    assert!((fit.f - f_expected).abs() < 1e-6 * f_expected);
    assert!((fit.lambda_m - 0.7).abs() < 1e-6);
    // Errors, not NaNs.
    assert!(matches!(
        fit_front_exponential(&[0.0, -1.0], &[1.0, 0.5], None, 5.0),
        Err(TheoryError::Fit(_))
    ));
    assert!(matches!(
        fit_front_exponential(&[0.0, -1.0, -2.0], &[1.0, 0.5], None, 5.0),
        Err(TheoryError::LengthMismatch { .. })
    ));
    let flat = vec![1.0; 20];
    let uu: Vec<f64> = (0..20).map(|i| -0.5 * i as f64).collect();
    assert!(matches!(
        fit_front_exponential(&uu, &flat, None, 20.0),
        Err(TheoryError::Fit(_))
    ));
    let growing: Vec<f64> = uu.iter().map(|u| (-u / 2.0).exp()).collect();
    assert!(fit_front_exponential(&uu, &growing, None, 20.0).is_err());
    let nan = vec![f64::NAN; 20];
    assert!(fit_front_exponential(&uu, &nan, None, 20.0).is_err());
    assert!(fit_polarization_profile(&b, 0.0, &u, &pol, None, 6.0).is_err());
    assert!(fit_front_exponential(&uu, &flat, None, -1.0).is_err());
}

#[test]
fn physical_units_reproduce_the_papers_numbers() {
    let p = PhysicalUnits::paper_experiment();
    // 1 velocity unit σ·k_a = 20 µm / 120 h = 0.1667 µm/h.
    assert!((p.velocity_um_per_h(1.0) - 0.1667).abs() < 1e-4);
    // v0* = 238.5 → about 40 µm/h.
    let v = p.velocity_um_per_h(238.5);
    assert!((v - 39.75).abs() < 1e-9 && (v - 40.0).abs() < 0.5, "{v}");
    // Force ε/σ = 100 nN; 2D stress ε/σ² = 5 mN/m.
    assert!((p.force_n(1.0) - 100e-9).abs() < 1e-18);
    assert!((p.stress_2d_n_per_m(1.0) - 5e-3).abs() < 1e-15);
    assert!((p.time_h(1.0) - 120.0).abs() < 1e-12);
    assert!((p.length_m(2.0) - 40e-6).abs() < 1e-18);
    // 3D stress needs a height: with h = σ = 20 µm, 5 mN/m → 250 Pa.
    assert!(matches!(
        p.stress_3d_pa(1.0),
        Err(TheoryError::MissingParameter { .. })
    ));
    let p3 = p.with_height(20e-6).unwrap();
    assert!((p3.stress_3d_pa(1.0).unwrap() - 250.0).abs() < 1e-9);
    // Friction and κ units are inverse-consistent: κ*·γ* is dimensionless in both systems.
    let (k, g) = (p.kappa_m_per_n_s(3.0), p.friction_n_s_per_m(2.0));
    let rho = p.density_per_m2(1.1);
    // λ² = 1/(ρκγ) in σ² units ↔ metres².
    let lam_m = (rho * k * g).powf(-0.5);
    let lam_star = (1.1f64 * 3.0 * 2.0).powf(-0.5);
    assert!((lam_m - p.length_m(lam_star)).abs() < 1e-18);
    assert!(PhysicalUnits::new(0.0, 1.0, 1.0, None).is_err());
    assert!(PhysicalUnits::new(1.0, 1.0, 1.0, Some(-1.0)).is_err());
}

#[test]
fn reduced_scale_round_trips() {
    let r = ReducedScale::new(0.01).unwrap();
    // MODEL.md §1: v = 0.01·v*.
    assert!((r.velocity_from_reduced(238.5) - 2.385).abs() < 1e-12);
    assert!((r.velocity_to_reduced(2.385) - 238.5).abs() < 1e-9);
    assert!((r.time_to_reduced(100.0) - 1.0).abs() < 1e-15);
    assert!((r.friction_to_reduced(1.0) - 0.01).abs() < 1e-15); // γ_b = 1 ⇒ γ* = 0.01
    assert!((r.kappa_from_reduced(r.kappa_to_reduced(0.3)) - 0.3).abs() < 1e-15);
    // λ is unit-free of time: λ(sim) = λ(reduced).
    let (rho, kap, gam) = (1.1f64, 0.2f64, 1.0f64);
    let l_sim = (rho * kap * gam).powf(-0.5);
    let l_red = (rho * r.kappa_to_reduced(kap) * r.friction_to_reduced(gam)).powf(-0.5);
    assert!((l_sim - l_red).abs() < 1e-14);
    assert!(ReducedScale::new(-1.0).is_err());
}

#[test]
fn profile_tables_and_csv() {
    let b = bulk(-0.2);
    let grid = front_grid(10.0, 101).unwrap();
    assert_eq!(grid.len(), 101);
    assert_eq!(grid[0], -10.0);
    assert_eq!(*grid.last().unwrap(), 0.0);
    let strip = PiecewiseStrip::from_dk_dx(b, 0.02, 0.7, 30.0).unwrap();
    let t = profile_table(&strip, &grid).unwrap();
    assert_eq!(t.p_x.len(), 101);
    assert!(t.p_x.last().unwrap().abs() < 1e-12, "free edge");
    assert!((t.v.last().unwrap() - strip.front_speed()).abs() < 1e-12);
    let mut buf = Vec::new();
    t.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x_minus_x0,p_x,v"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 101);
    assert_eq!(rows[3][1], t.p_x[3], "round-trip float formatting");
    // The other models sample too.
    let delta = DeltaStrip::new(b, 0.02, 30.0).unwrap();
    let front = StripFront::motile(b, 0.02, Motility::new(0.3, 0.8).unwrap()).unwrap();
    assert!(profile_table(&delta, &grid).is_ok());
    assert!(profile_table(&front, &[0.5]).unwrap().p_x[0] == 0.0);
    assert!(profile_table(&front, &[f64::NAN]).is_err());
    assert!(front_grid(10.0, 1).is_err());
    assert!(front_grid(0.0, 10).is_err());
}

#[test]
fn comparison_figure_renders() {
    let b = bulk(-0.2);
    let grid = front_grid(12.0, 121).unwrap();
    let strip = PiecewiseStrip::from_dk_dx(b, 0.02, 0.7, 40.0).unwrap();
    let theory = profile_table(&strip, &grid).unwrap();
    let measured: Vec<f64> = theory
        .p_x
        .iter()
        .enumerate()
        .map(|(i, p)| p + 0.01 * noise(i))
        .collect();
    let err = vec![0.01; measured.len()];
    let v_meas: Vec<f64> = theory.v.iter().map(|v| v * 1.05).collect();
    let other = StripFront::non_motile(b.with_p_h(0.1).unwrap(), 0.02).unwrap();
    let theory2 = profile_table(&other, &grid).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("compare.png");
    let rep = ComparisonFigure::new("strip G* = 17.8")
        .curve(ComparisonCurve {
            label: "P_H = −0.2",
            theory: &theory,
            measured: Some(MeasuredProfile {
                x_minus_x0: &grid,
                p_x: &measured,
                p_x_err: Some(&err),
                v: Some(&v_meas),
                v_err: None,
            }),
            speed_theory: strip.front_speed(),
            speed_measured: Some((strip.front_speed() * 1.02, 0.001)),
        })
        .curve(ComparisonCurve {
            label: "P_H = 0.1",
            theory: &theory2,
            measured: None,
            speed_theory: other.front_speed(),
            speed_measured: None,
        })
        .panel_size(600, 350)
        .save_png(&path)
        .unwrap();
    assert_eq!((rep.width, rep.height), (600, 700));
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 600);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 700);
    assert!(ComparisonFigure::new("empty").save_png(&path).is_err());
}
