//! Non-motile strip: closed forms against RK4 shooting, limits, phases, inversions, errors.

mod common;

use colony_theory::{
    BulkParams, DeltaStrip, Phase, PiecewiseStrip, StripFront, TheoryError, classify_strip,
    critical_pressure, critical_pressure_piecewise, dk_dx_from_speed, dk_dx_from_speed_finite,
    dk_from_dk_dx, dk_from_speed_piecewise, front_speed, steady_half_width_piecewise, steady_size,
};
use common::{Pt, Source, bulk, max_rel, none, shoot_strip};

#[test]
fn scales() {
    let b = BulkParams::new(-0.3, 1.1, 0.2, 1.0).unwrap();
    let l = (1.1f64 * 0.2 * 1.0).powf(-0.5);
    assert!((b.lambda() - l).abs() < 1e-15);
    assert!((b.speed_scale() - (0.2f64 / 4.4).sqrt()).abs() < 1e-15);
    // s = κλ/2 = 1/(2ργλ): the identities the derivation uses.
    assert!((b.speed_scale() - 0.5 * b.kappa() * b.lambda()).abs() < 1e-15);
    assert!((b.speed_scale() - 1.0 / (b.friction_density() * b.lambda())).abs() < 1e-15);
}

#[test]
fn cosh_profile_matches_shooting() {
    for &(p_h, x0) in &[(-0.4, 3.0), (0.7, 8.0), (-0.1, 0.5)] {
        let b = bulk(p_h);
        let s = DeltaStrip::new(b, 0.02, x0).unwrap();
        let num = shoot_strip(&b, &[(x0, &none)], b.lambda() / 400.0);
        let err_p = max_rel(num.iter().map(|q| (q.p, s.p_x(q.x))), p_h.abs());
        let err_v = max_rel(
            num.iter().map(|q| (q.v, s.v(q.x))),
            p_h.abs() * b.speed_scale(),
        );
        assert!(err_p < 1e-9, "P: {err_p}");
        assert!(err_v < 1e-9, "v: {err_v}");
        // Front speed = bulk v(x0⁻) + Δk·Δx; P is even and v odd.
        let v_edge = num.last().unwrap().v;
        assert!((s.front_speed() - (v_edge + 0.02)).abs() < 1e-9 * b.speed_scale());
        assert_eq!(s.p_x(-1.0), s.p_x(1.0));
        assert_eq!(s.v(-0.3), -s.v(0.3));
        assert_eq!(s.p_x(x0 * 1.01), 0.0);
    }
}

#[test]
fn velocity_is_the_integral_of_the_growth_rate() {
    // ∂x v = k = (κ/2)(P_H − P_x), v(0) = 0: trapezoid quadrature of the closed-form P_x.
    let b = bulk(-0.35);
    let s = DeltaStrip::new(b, 0.0, 6.0).unwrap();
    let n = 200_000;
    let h = 6.0 / n as f64;
    let mut v = 0.0;
    let k = |x: f64| 0.5 * b.kappa() * (b.p_h() - s.p_x(x));
    for i in 0..n {
        let x = i as f64 * h;
        v += 0.5 * h * (k(x) + k(x + h));
        if (i + 1) % 20_000 == 0 {
            let xe = x + h;
            assert!((v - s.v(xe)).abs() < 1e-9, "x = {xe}: {v} vs {}", s.v(xe));
        }
    }
}

#[test]
fn cosh_tends_to_exponential_for_wide_strips() {
    let b = bulk(-0.3);
    let front = StripFront::non_motile(b, 0.01).unwrap();
    let l = b.lambda();
    let mut last = f64::INFINITY;
    for &w in &[2.0, 5.0, 10.0, 20.0] {
        let s = DeltaStrip::new(b, 0.01, w * l).unwrap();
        let err = (0..=50)
            .map(|i| -(i as f64) * 0.1 * l)
            .map(|u| (s.p_x(w * l + u) - front.p_x(u)).abs() + (s.v(w * l + u) - front.v(u)).abs())
            .fold(0.0, f64::max);
        assert!(err < last, "not converging at x0 = {w}λ");
        last = err;
    }
    assert!(last < 1e-14, "x0 = 20λ still differs by {last}");
    assert!(
        (DeltaStrip::new(b, 0.01, 40.0 * l).unwrap().front_speed() - front_speed(&b, 0.01)).abs()
            < 1e-15
    );
    // Huge x0 must not overflow to NaN.
    let s = DeltaStrip::new(b, 0.01, 1e5 * l).unwrap();
    assert!(s.p_x(0.0).is_finite() && s.v(1e5 * l - 1.0).is_finite());
    assert!((s.p_x(1e5 * l - l) - front.p_x(-l)).abs() < 1e-15);
}

#[test]
fn paper_formulas_for_speed_and_critical_pressure() {
    let b = bulk(-0.2);
    let dkdx = 0.015;
    let s = (b.kappa() / (4.0 * b.rho() * b.gamma())).sqrt();
    assert!((front_speed(&b, dkdx) - (-0.2 * s + dkdx)).abs() < 1e-16);
    let pc = -dkdx * (4.0 * b.rho() * b.gamma() / b.kappa()).sqrt();
    assert!((critical_pressure(&b, dkdx) - pc).abs() < 1e-15);
    // At P_H = P_H^C a large colony neither grows nor shrinks.
    let bc = b.with_p_h(pc).unwrap();
    assert!(front_speed(&bc, dkdx).abs() < 1e-16);
}

#[test]
fn steady_size_is_where_the_front_stops() {
    let b = bulk(-0.5);
    let dkdx = 0.02;
    let pc = critical_pressure(&b, dkdx);
    assert!(b.p_h() < pc, "phase I by construction");
    let size = steady_size(&b, dkdx).unwrap();
    assert!((size - 2.0 * b.lambda() * (pc / b.p_h()).atanh()).abs() < 1e-14);
    let s = DeltaStrip::new(b, dkdx, 0.5 * size).unwrap();
    assert!(s.front_speed().abs() < 1e-15);
    // Numerically too: the shooting solution of that size has v(x0⁻) = −Δk·Δx.
    let num = shoot_strip(&b, &[(0.5 * size, &none)], b.lambda() / 400.0);
    assert!((num.last().unwrap().v + dkdx).abs() < 1e-10);
    // Smaller colonies grow, larger ones shrink.
    assert!(DeltaStrip::new(b, dkdx, 0.4 * size).unwrap().front_speed() > 0.0);
    assert!(DeltaStrip::new(b, dkdx, 0.6 * size).unwrap().front_speed() < 0.0);
}

#[test]
fn phases_and_their_numbers() {
    let dkdx = 0.02;
    let pc = critical_pressure(&bulk(0.0), dkdx);
    let d = classify_strip(&bulk(pc - 0.1), dkdx);
    assert_eq!(d.phase, Phase::I);
    assert!(d.front_speed < 0.0 && (d.p_h_c - pc).abs() < 1e-15);
    let d = classify_strip(&bulk(0.5 * pc), dkdx);
    assert_eq!(d.phase, Phase::II);
    assert!(d.front_speed > 0.0 && d.p_h < 0.0);
    assert_eq!(classify_strip(&bulk(0.3), dkdx).phase, Phase::III);
    // No finite size in II and III: typed errors saying which phase.
    match steady_size(&bulk(0.5 * pc), dkdx) {
        Err(TheoryError::NoFiniteSize {
            phase: Phase::II, ..
        }) => {}
        other => panic!("expected phase II error, got {other:?}"),
    }
    match steady_size(&bulk(0.3), dkdx) {
        Err(TheoryError::NoFiniteSize {
            phase: Phase::III, ..
        }) => {}
        other => panic!("expected phase III error, got {other:?}"),
    }
    // Without surface growth a tensile colony just dies out.
    assert!(matches!(
        steady_size(&bulk(-0.3), 0.0),
        Err(TheoryError::NoFiniteSize {
            phase: Phase::I,
            ..
        })
    ));
}

/// Numerical solution of the piecewise problem: extra growth Δk on [a, x0].
fn shoot_piecewise(p: &PiecewiseStrip) -> Vec<Pt> {
    let dk = p.dk();
    let layer = move |_x: f64| (0.0, dk);
    let segs: [(f64, Source); 2] = [(p.a(), &none), (p.x0(), &layer)];
    let h = (p.bulk().lambda() / 400.0).min(p.dx() / 50.0);
    shoot_strip(p.bulk(), &segs, h)
}

#[test]
fn piecewise_matches_shooting_and_is_continuous() {
    for &(p_h, dk, dx, x0) in &[
        (-0.3, 0.05, 0.7, 6.0),
        (0.4, 0.2, 1.5, 3.0),
        (-0.6, 0.01, 0.7, 0.9),
    ] {
        let b = bulk(p_h);
        let p = PiecewiseStrip::new(b, dk, dx, x0).unwrap();
        let num = shoot_piecewise(&p);
        let scale = p_h.abs() + 2.0 * dk / b.kappa();
        let err_p = max_rel(num.iter().map(|q| (q.p, p.p_x(q.x))), scale);
        let err_v = max_rel(num.iter().map(|q| (q.v, p.v(q.x))), scale * b.speed_scale());
        assert!(err_p < 1e-9, "P: {err_p}");
        assert!(err_v < 1e-9, "v: {err_v}");
        assert!(
            (num.last().unwrap().v - p.front_speed()).abs() < 1e-9 * scale * b.speed_scale(),
            "front speed formula"
        );
        // Free edge and continuity at a.
        assert!(p.p_x(x0).abs() < 1e-13 * scale);
        let a = p.a();
        let eps = 1e-9;
        assert!((p.p_x(a - eps) - p.p_x(a + eps)).abs() < 1e-8 * scale);
        assert!((p.v(a - eps) - p.v(a + eps)).abs() < 1e-8 * scale);
        // MODEL.md's A, B, C.
        let (ca, cb, cc) = p.coefficients();
        let l = b.lambda();
        let m = p_h - 2.0 * dk / b.kappa() * ((dx / l).cosh() - 1.0);
        assert!((ca + m / (x0 / l).cosh()).abs() < 1e-14);
        assert!((cb - (ca * (a / l).cosh() - 2.0 * dk / b.kappa())).abs() < 1e-13);
        assert!((cc - ca * (a / l).sinh()).abs() < 1e-13);
    }
}

#[test]
fn piecewise_reduces_to_delta_form_as_layer_shrinks() {
    let b = bulk(-0.25);
    let (dkdx, x0) = (0.02, 7.0);
    let delta = DeltaStrip::new(b, dkdx, x0).unwrap();
    let mut last = f64::INFINITY;
    for &dx in &[0.7, 0.07, 0.007, 0.0007] {
        let p = PiecewiseStrip::from_dk_dx(b, dkdx, dx, x0).unwrap();
        let dv = (p.front_speed() - delta.front_speed()).abs();
        let dp = (0..=60)
            .map(|i| i as f64 * 0.1)
            .map(|x| (p.p_x(x) - delta.p_x(x)).abs())
            .fold(0.0, f64::max);
        let dc = (p.critical_pressure() - critical_pressure(&b, dkdx)).abs();
        let err = dv.max(dp).max(dc);
        assert!(err < last, "no convergence at dx = {dx}");
        // First order in Δx/λ.
        assert!(err < 0.1 * dx, "dx = {dx}: {err}");
        last = err;
    }
    assert!(last < 1e-4);
}

#[test]
fn piecewise_steady_size_and_inversions() {
    let b = bulk(-0.13);
    let (dk, dx) = (0.04, 0.7);
    let pc = critical_pressure_piecewise(&b, dk, dx);
    assert!(b.p_h() < pc);
    let x0 = steady_half_width_piecewise(&b, dk, dx).unwrap();
    let p = PiecewiseStrip::new(b, dk, dx, x0).unwrap();
    assert!(x0 > dx);
    assert!(p.front_speed().abs() < 1e-14);
    assert!((shoot_piecewise(&p).last().unwrap().v).abs() < 1e-10);
    assert!(steady_half_width_piecewise(&bulk(0.1), dk, dx).is_err());
    // Far below P_H^C the steady colony would be thinner than its own growth layer.
    assert!(steady_half_width_piecewise(&bulk(-0.5), dk, dx).is_err());

    // Δk from a speed, finite and infinite x0; Δk·Δx from a speed.
    let b2 = bulk(-0.1);
    let p = PiecewiseStrip::new(b2, 0.03, 0.7, 5.0).unwrap();
    let dk_back = dk_from_speed_piecewise(&b2, 0.7, Some(5.0), p.front_speed()).unwrap();
    assert!((dk_back - 0.03).abs() < 1e-14);
    let big = PiecewiseStrip::new(b2, 0.03, 0.7, 200.0).unwrap();
    let dk_back = dk_from_speed_piecewise(&b2, 0.7, None, big.front_speed()).unwrap();
    assert!((dk_back - 0.03).abs() < 1e-13);
    let v = front_speed(&b2, 0.021);
    assert!((dk_dx_from_speed(&b2, v).unwrap() - 0.021).abs() < 1e-16);
    let s = DeltaStrip::new(b2, 0.021, 3.0).unwrap();
    assert!((dk_dx_from_speed_finite(&b2, 3.0, s.front_speed()).unwrap() - 0.021).abs() < 1e-16);
    assert!((dk_from_dk_dx(0.021, 0.7).unwrap() - 0.03).abs() < 1e-16);
}

#[test]
fn parameter_errors_say_which_field() {
    let check = |r: Result<BulkParams, TheoryError>, field: &str| match r {
        Err(TheoryError::InvalidParameter { name, .. }) => assert_eq!(name, field),
        other => panic!("expected error on {field}, got {other:?}"),
    };
    check(BulkParams::new(0.1, -1.0, 0.2, 1.0), "rho");
    check(BulkParams::new(0.1, 1.0, -0.2, 1.0), "kappa");
    check(BulkParams::new(0.1, 1.0, 0.0, 1.0), "kappa");
    check(BulkParams::new(0.1, 1.0, 0.2, 0.0), "gamma");
    check(BulkParams::new(f64::NAN, 1.0, 0.2, 1.0), "p_h");
    check(BulkParams::new(0.1, f64::INFINITY, 0.2, 1.0), "rho");
    let e = BulkParams::new(0.1, 1.0, -0.2, 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("kappa") && e.contains("> 0"), "{e}");
    let b = bulk(0.1);
    assert!(DeltaStrip::new(b, 0.0, 0.0).is_err());
    assert!(DeltaStrip::new(b, f64::NAN, 1.0).is_err());
    assert!(PiecewiseStrip::new(b, 0.1, 2.0, 1.0).is_err(), "dx > x0");
    assert!(PiecewiseStrip::new(b, 0.1, 0.0, 1.0).is_err());
    assert!(
        PiecewiseStrip::new(b, 0.1, 1000.0, 2000.0).is_err(),
        "Δx ≫ λ"
    );
    assert!(dk_from_dk_dx(0.1, 0.0).is_err());
    assert!(dk_dx_from_speed(&b, f64::NAN).is_err());
    // Serde goes through validation too.
    let ok: BulkParams =
        serde_json::from_str(r#"{"p_h":-0.1,"rho":1.1,"kappa":0.2,"gamma":1.0}"#).unwrap();
    assert_eq!(ok, BulkParams::new(-0.1, 1.1, 0.2, 1.0).unwrap());
    let bad = serde_json::from_str::<BulkParams>(r#"{"p_h":-0.1,"rho":-1,"kappa":0.2,"gamma":1}"#);
    assert!(bad.unwrap_err().to_string().contains("rho"));
}
