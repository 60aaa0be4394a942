//! 2D radial theory: numerical BVP against the Bessel closed form, global balance, the
//! quasi-1d limit R ≫ λ (with and without motility), and the literal fixed-hoop closure.

mod common;

use colony_theory::ode::rk4_path;
use colony_theory::{FixedHoopDisk, Motility, RadialColony, StripFront, TheoryError};
use common::bulk;

#[test]
fn numerical_solution_matches_bessel_closed_form() {
    for &(p_h, r_over_l) in &[(-0.3, 0.5), (0.4, 3.0), (-0.2, 20.0), (0.1, 80.0)] {
        let b = bulk(p_h);
        let c = RadialColony::new(b, 0.01, r_over_l * b.lambda(), None).unwrap();
        let sol = c.solve(101).unwrap();
        let sc = p_h.abs();
        for i in 0..sol.r.len() {
            let e = c.exact_at(sol.r[i]).unwrap();
            let tol = 1e-8 * sc;
            assert!((sol.p[i] - e.p).abs() < tol, "P at r = {}", sol.r[i]);
            assert!(
                (sol.sigma_rr[i] - e.sigma_rr).abs() < tol,
                "σ_rr at {}",
                sol.r[i]
            );
            assert!(
                (sol.sigma_tt[i] - e.sigma_tt).abs() < tol,
                "σ_θθ at {}",
                sol.r[i]
            );
            assert!(
                (sol.v[i] - e.v).abs() < tol * b.speed_scale(),
                "v at {}",
                sol.r[i]
            );
        }
        let exact = c.front_speed_exact().unwrap();
        assert!((sol.front_speed - exact).abs() < 1e-8 * sc * b.speed_scale());
        // Boundary conditions: free edge, isotropic and at rest at the centre.
        assert!(sol.sigma_rr.last().unwrap().abs() < 1e-10 * sc);
        assert_eq!(sol.v[0], 0.0);
        assert!((sol.sigma_rr[0] - sol.sigma_tt[0]).abs() < 1e-12 * sc);
        assert!((sol.sigma_rr[0] + sol.p[0]).abs() < 1e-12 * sc);
        // P is the mean of the normal stresses everywhere.
        for i in 0..sol.r.len() {
            assert!((sol.p[i] + 0.5 * (sol.sigma_rr[i] + sol.sigma_tt[i])).abs() < 1e-12);
        }
    }
}

#[test]
fn growth_in_the_disk_feeds_the_rim_flux() {
    // Continuity integrated: ∫0^R r·κ(P_H − P) dr = R·v(R), with and without motility.
    let b = bulk(-0.25);
    let big_r = 7.0 * b.lambda();
    let m = Motility::new(0.3, 0.5 * b.lambda()).unwrap();
    for motility in [None, Some(m)] {
        rim_flux_balance(b, big_r, motility);
    }
}

fn rim_flux_balance(b: colony_theory::BulkParams, big_r: f64, motility: Option<Motility>) {
    let c = RadialColony::new(b, 0.0, big_r, motility).unwrap();
    let n = 4001;
    let sol = c.solve(n).unwrap();
    let h = big_r / (n - 1) as f64;
    let g: Vec<f64> = (0..n)
        .map(|i| sol.r[i] * b.kappa() * (b.p_h() - sol.p[i]))
        .collect();
    // Simpson's rule.
    let mut integral = g[0] + g[n - 1];
    for (i, gi) in g.iter().enumerate().take(n - 1).skip(1) {
        integral += if i % 2 == 1 { 4.0 } else { 2.0 } * gi;
    }
    integral *= h / 3.0;
    assert!((integral - big_r * sol.edge_velocity).abs() < 1e-9 * b.p_h().abs());
}

#[test]
fn radial_tends_to_quasi_1d_for_large_radius() {
    let b = bulk(-0.2);
    let dkdx = 0.03;
    let strip = StripFront::non_motile(b, dkdx).unwrap();
    let l = b.lambda();
    let scale = b.p_h().abs() * b.speed_scale();
    let mut last = f64::INFINITY;
    for &r_over_l in &[5.0, 20.0, 80.0, 320.0] {
        let c = RadialColony::new(b, dkdx, r_over_l * l, None).unwrap();
        let dv = (c.front_speed_exact().unwrap() - strip.front_speed()).abs() / scale;
        // The leading correction is λ/(2R).
        assert!(dv < 0.6 / r_over_l, "R = {r_over_l}λ: {dv}");
        assert!(
            dv > 0.3 / r_over_l,
            "correction should be ~λ/(2R), got {dv}"
        );
        assert!(dv < last);
        last = dv;
        // Front-frame profile P_x = −σ_rr against the strip over the last 6λ.
        let sol = c.solve(2001).unwrap();
        let table = sol.front_table();
        let dp = table
            .x_minus_x0
            .iter()
            .zip(&table.p_x)
            .filter(|(u, _)| **u >= -6.0 * l)
            .map(|(u, p)| (p - strip.p_x(*u)).abs())
            .fold(0.0, f64::max)
            / b.p_h().abs();
        assert!(dp < 3.0 / r_over_l, "profile at R = {r_over_l}λ: {dp}");
        // The hoop stress approaches the paper's closure σ_θθ = −P_H near the rim.
        let hoop = (sol.sigma_tt.last().unwrap() + b.p_h()).abs() / b.p_h().abs();
        assert!(hoop < 3.0 / r_over_l, "σ_θθ + P_H at the rim: {hoop}");
    }
    assert!(last < 2e-3);
}

#[test]
fn motile_radial_tends_to_motile_strip() {
    let b = bulk(-0.2);
    let m = Motility::new(0.4, 0.7 * b.lambda()).unwrap();
    let strip = StripFront::motile(b, 0.01, m).unwrap();
    let scale = (b.p_h().abs() + m.tension()) * b.speed_scale();
    // The curvature corrections of the P_H and the motility parts have opposite signs here
    // (they cross near R = 40λ), so the difference is bounded by ~λ/R rather than monotone.
    for &r_over_l in &[10.0, 40.0, 160.0, 320.0] {
        let c = RadialColony::new(b, 0.01, r_over_l * b.lambda(), Some(m)).unwrap();
        let sol = c.solve(401).unwrap();
        let dv = (sol.front_speed - strip.front_speed()).abs() / scale;
        assert!(dv < 1.0 / r_over_l, "R = {r_over_l}λ: {dv}");
        assert!(sol.sigma_rr.last().unwrap().abs() < 1e-10);
        // The motility contribution alone converges to the strip's T/(1 + λm/λ)·s.
        let plain = RadialColony::new(b, 0.01, r_over_l * b.lambda(), None).unwrap();
        let motile_part = sol.front_speed - plain.front_speed_exact().unwrap();
        let strip_part = m.effective_tension(b.lambda()) * b.speed_scale();
        let d = (motile_part / strip_part - 1.0).abs();
        assert!(d < 2.0 / r_over_l, "motility part at R = {r_over_l}λ: {d}");
    }
    // Motility has no closed form in 2D.
    let c = RadialColony::new(b, 0.01, 10.0, Some(m)).unwrap();
    assert!(c.front_speed_exact().is_err());
}

#[test]
fn fixed_hoop_closure_solves_its_ode_and_has_an_origin_source() {
    let b = bulk(-0.3);
    let big_r = 4.0 * b.lambda();
    let d = FixedHoopDisk::new(b, 0.02, big_r).unwrap();
    // ODE with σ_θθ = −P_H: Q = P_r − P_H, w = r v:
    //   Q' = −Q/r − 2ργ w/r,  w' = −(κ/2) r Q. Integrate from r1 = R/4 to R.
    let r1 = 0.25 * big_r;
    let y0 = [d.p_r(r1) - b.p_h(), r1 * d.v(r1).unwrap()];
    let (two_rg, half_k) = (b.friction_density(), 0.5 * b.kappa());
    let path = rk4_path(
        |r, y: &[f64; 2]| [-y[0] / r - two_rg * y[1] / r, -half_k * r * y[0]],
        r1,
        y0,
        big_r,
        20_000,
    );
    for (r, y) in path.iter().step_by(1000) {
        assert!((y[0] + b.p_h() - d.p_r(*r)).abs() < 1e-10, "P_r at {r}");
        assert!((y[1] / r - d.v(*r).unwrap()).abs() < 1e-10, "v at {r}");
    }
    assert!(d.p_r(big_r).abs() < 1e-15, "free edge");
    assert!((d.front_speed() - (d.v(big_r).unwrap() + 0.02)).abs() < 1e-14);
    assert_eq!(d.sigma_tt(), -b.p_h());
    // The singularity is real: r·v does not vanish at the centre.
    let small = 1e-6 * big_r;
    assert!((small * d.v(small).unwrap() - d.origin_source()).abs() < 1e-9);
    assert!(
        d.origin_source() < 0.0,
        "a tensile disk has a sink at the centre"
    );
    assert!(matches!(
        d.v(0.0),
        Err(TheoryError::InvalidParameter { .. })
    ));
    // For R ≫ λ it also tends to the strip, and its P at the centre is finite.
    let far = FixedHoopDisk::new(b, 0.02, 300.0 * b.lambda()).unwrap();
    let strip = StripFront::non_motile(b, 0.02).unwrap();
    assert!((far.front_speed() - strip.front_speed()).abs() < 1e-12);
    assert!(d.p_r(0.0).is_finite());
}

#[test]
fn radial_errors() {
    let b = bulk(0.1);
    assert!(RadialColony::new(b, 0.0, 0.0, None).is_err());
    assert!(RadialColony::new(b, 0.0, 1e4 * b.lambda(), None).is_err());
    assert!(RadialColony::new(b, f64::NAN, 1.0, None).is_err());
    let c = RadialColony::new(b, 0.0, 3.0, None).unwrap();
    assert!(c.solve(1).is_err());
    assert!(c.exact_at(3.5).is_err());
    assert!(c.exact_at(-0.1).is_err());
    assert!(FixedHoopDisk::new(b, 0.0, -1.0).is_err());
}
