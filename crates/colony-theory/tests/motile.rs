//! Motile front: closed form against RK4 shooting, T → 0, λm → λ, speeds and P_H^C.

mod common;

use colony_theory::{
    Motility, Phase, StripFront, critical_pressure, dk_dx_from_speed_motile, front_speed,
};
use common::{Source, bulk, max_rel, shoot_strip};

/// Shoots a wide strip (half-width X0 = 20·max(λ, λm)) with the motility force at both fronts,
/// f_m = F(e^{(x−X0)/λm} − e^{−(x+X0)/λm}), and returns (u = x − X0, P, v) for u ≥ −depth.
///
/// X0 is wide enough that the finite strip equals the semi-infinite front to e^{−40}, yet not so
/// wide that forward shooting loses digits: the centre's tiny forcing e^{−X0/λm} excites the
/// growing mode e^{X0/λ}, and for λm > λ their product must stay far below 1/ε_mach.
fn shoot_motile(front: &StripFront, depth: f64) -> Vec<(f64, f64, f64)> {
    let b = front.bulk();
    let m = *front.motility().expect("motile");
    let x0 = 20.0 * b.lambda().max(m.lambda_m());
    let src = move |x: f64| {
        let f = m.f() * (((x - x0) / m.lambda_m()).exp() - (-(x + x0) / m.lambda_m()).exp());
        (f, 0.0)
    };
    let segs: [(f64, Source); 1] = [(x0, &src)];
    let h = b.lambda().min(m.lambda_m()) / 300.0;
    shoot_strip(b, &segs, h)
        .into_iter()
        .map(|q| (q.x - x0, q.p, q.v))
        .filter(|q| q.0 >= -depth)
        .collect()
}

fn check_against_shooting(p_h: f64, f: f64, lambda_m: f64) {
    let b = bulk(p_h);
    let front = StripFront::motile(b, 0.01, Motility::new(f, lambda_m).unwrap()).unwrap();
    let num = shoot_motile(&front, 10.0 * b.lambda());
    let scale = p_h.abs() + (f * lambda_m).abs();
    let ep = max_rel(num.iter().map(|q| (q.1, front.p_x(q.0))), scale);
    let ev = max_rel(
        num.iter().map(|q| (q.2, front.v(q.0))),
        scale * b.speed_scale(),
    );
    assert!(ep < 1e-8, "P (λm = {lambda_m}): {ep}");
    assert!(ev < 1e-8, "v (λm = {lambda_m}): {ev}");
    let v_edge = num.last().unwrap().2;
    assert!(
        (front.front_speed() - (v_edge + 0.01)).abs() < 1e-8 * scale * b.speed_scale(),
        "front speed (λm = {lambda_m})"
    );
}

#[test]
fn motile_profile_matches_shooting() {
    let l = bulk(0.0).lambda();
    check_against_shooting(-0.2, 0.3, 0.4 * l);
    check_against_shooting(0.3, 0.5, 1.7 * l);
    check_against_shooting(-0.05, 0.2, 0.9 * l);
}

#[test]
fn motile_profile_at_lambda_m_equal_lambda_matches_shooting() {
    let l = bulk(0.0).lambda();
    check_against_shooting(-0.2, 0.3, l);
    check_against_shooting(-0.2, 0.3, l * (1.0 + 1e-9));
}

#[test]
fn lambda_m_to_lambda_is_continuous() {
    let b = bulk(-0.2);
    let l = b.lambda();
    let t = 0.4;
    let at = |lm: f64| StripFront::motile(b, 0.0, Motility::from_tension(t, lm).unwrap()).unwrap();
    let exact = at(l);
    for i in 0..=40 {
        let u = -(i as f64) * 0.25 * l;
        // The analytic limit: P_H(1 − e^{u/λ}) + T·u·e^{u/λ}/(2λ).
        let limit = b.p_h() * (1.0 - (u / l).exp()) + t * u * (u / l).exp() / (2.0 * l);
        assert!((exact.p_x(u) - limit).abs() < 1e-14, "u = {u}");
        assert!(exact.p_x(u).is_finite() && exact.v(u).is_finite());
        for &eps in &[1e-12, 1e-9, 1e-6, 1e-3] {
            for sign in [-1.0, 1.0] {
                let near = at(l * (1.0 + sign * eps));
                assert!(
                    (near.p_x(u) - exact.p_x(u)).abs() < 10.0 * eps * t,
                    "P jumps at λm = λ(1 {sign:+} {eps}), u = {u}"
                );
                assert!((near.v(u) - exact.v(u)).abs() < 10.0 * eps * t);
            }
        }
    }
}

#[test]
fn vanishing_motility_is_the_non_motile_front() {
    let b = bulk(-0.15);
    let plain = StripFront::non_motile(b, 0.02).unwrap();
    let zero = StripFront::motile(b, 0.02, Motility::new(0.0, 0.8).unwrap()).unwrap();
    for i in 0..=30 {
        let u = -(i as f64) * 0.3;
        assert_eq!(zero.p_x(u), plain.p_x(u));
        assert_eq!(zero.v(u), plain.v(u));
        let l = b.lambda();
        assert!((plain.p_x(u) - b.p_h() * (1.0 - (u / l).exp())).abs() < 1e-15);
        assert!((plain.v(u) - b.p_h() * b.speed_scale() * (u / l).exp()).abs() < 1e-15);
    }
    assert_eq!(zero.front_speed(), front_speed(&b, 0.02));
    assert_eq!(zero.critical_pressure(), critical_pressure(&b, 0.02));
    // Small T: the change is linear in T.
    let d = |t: f64| {
        let m = StripFront::motile(b, 0.02, Motility::from_tension(t, 0.8).unwrap()).unwrap();
        (
            m.p_x(-1.0) - plain.p_x(-1.0),
            m.front_speed() - plain.front_speed(),
        )
    };
    let (a1, s1) = d(1e-4);
    let (a2, s2) = d(2e-4);
    assert!((a2 / a1 - 2.0).abs() < 1e-9 && (s2 / s1 - 2.0).abs() < 1e-9);
}

#[test]
fn motile_speed_and_critical_pressure_formulas() {
    let b = bulk(-0.3);
    let (f, lm, dkdx) = (0.8, 0.6, 0.01);
    let m = Motility::new(f, lm).unwrap();
    let front = StripFront::motile(b, dkdx, m).unwrap();
    let (l, s) = (b.lambda(), b.speed_scale());
    let t = f * lm;
    assert!((m.tension() - t).abs() < 1e-16);
    // Both forms of the paper's v(x0).
    let v1 = (b.p_h() / l + t / (l + lm)) / b.friction_density() + dkdx;
    let v2 = (b.p_h() + t / (1.0 + lm / l)) * s + dkdx;
    assert!((front.front_speed() - v1).abs() < 1e-15 && (v1 - v2).abs() < 1e-15);
    let pc = -dkdx * (4.0 * b.rho() * b.gamma() / b.kappa()).sqrt() - t / (1.0 + lm / l);
    assert!((front.critical_pressure() - pc).abs() < 1e-15);
    // Motility widens phase II: P_H = −0.3 would be phase I without it.
    assert_eq!(
        StripFront::non_motile(b, dkdx).unwrap().classify().phase,
        Phase::I
    );
    assert_eq!(front.classify().phase, Phase::II);
    // Inversion of the speed.
    let back = dk_dx_from_speed_motile(&b, &m, front.front_speed()).unwrap();
    assert!((back - dkdx).abs() < 1e-15);
    // Free edge, and outside the colony nothing.
    assert!(front.p_x(0.0).abs() < 1e-16);
    assert_eq!(front.p_x(0.5), 0.0);
    assert_eq!(m.force_density(0.5), 0.0);
    // Tension dip near the edge: the motility term is negative inside.
    assert!(front.p_x(-lm) < StripFront::non_motile(b, dkdx).unwrap().p_x(-lm));
}

#[test]
fn motility_errors() {
    assert!(Motility::new(0.1, 0.0).is_err());
    assert!(Motility::new(0.1, -1.0).is_err());
    assert!(Motility::new(f64::NAN, 1.0).is_err());
    assert!(Motility::from_tension(0.1, f64::INFINITY).is_err());
    assert!(StripFront::non_motile(bulk(0.1), f64::NAN).is_err());
}
