//! ELJ against its energy and the constants of MODEL.md section 3; pair-force symmetry.

use colony_core::forces::elj;

const EPS: f64 = 1.0;
const SB: f64 = 0.3;

fn num_force(r: f64) -> f64 {
    let h = 1e-6;
    -(elj::energy(r + h, EPS, SB) - elj::energy(r - h, EPS, SB)) / (2.0 * h)
}

#[test]
fn elj_force_is_minus_energy_gradient_on_all_branches() {
    // Core, plateau and tail, away from the two kinks.
    for &r in &[
        0.8, 0.9, 1.0, 1.05, 1.1, 1.2, 1.3, 1.4, 1.45, 1.5, 1.6, 1.8, 2.2, 2.7,
    ] {
        let f = elj::force(r, EPS, SB);
        let n = num_force(r);
        assert!(
            (f - n).abs() <= 1e-5 * (1.0 + n.abs()),
            "r = {r}: force {f} vs −dV/dr {n}"
        );
    }
    // Both plateau edges: one-sided derivatives of V meet the force (it is continuous there).
    for edge in [elj::R_M, elj::R_M + SB] {
        let h = 1e-7;
        let left = -(elj::energy(edge - h, EPS, SB) - elj::energy(edge - 2.0 * h, EPS, SB)) / h;
        let right = -(elj::energy(edge + 2.0 * h, EPS, SB) - elj::energy(edge + h, EPS, SB)) / h;
        assert!(
            left.abs() < 1e-4 && right.abs() < 1e-4,
            "edge {edge}: {left} {right}"
        );
        assert!(elj::force(edge, EPS, SB).abs() < 1e-9);
        // V is continuous at the edges: −ε on the plateau.
        assert!((elj::energy(edge - 1e-9, EPS, SB) + EPS).abs() < 1e-6);
        assert!((elj::energy(edge + 1e-9, EPS, SB) + EPS).abs() < 1e-6);
    }
}

#[test]
fn elj_constants_of_the_spec() {
    // Plateau 1.1225σ ≤ r < 1.4225σ.
    assert!((elj::R_M - 1.1225).abs() < 1e-4);
    assert_eq!(elj::force(1.1226, EPS, SB), 0.0);
    assert_eq!(elj::force(1.4224, EPS, SB), 0.0);
    assert!(elj::force(1.1224, EPS, SB) > 0.0);
    assert!(elj::force(1.4226, EPS, SB) < 0.0);
    // Largest attraction 2.3964 ε/σ at r = 1.5445σ.
    let (mut rmin, mut fmin) = (0.0, 0.0);
    let mut r = 1.43;
    while r < 2.8 {
        let f = elj::force(r, EPS, SB);
        if f < fmin {
            fmin = f;
            rmin = r;
        }
        r += 1e-5;
    }
    assert!((rmin - 1.5445).abs() < 2e-4, "r of max attraction {rmin}");
    assert!((fmin + 2.3964).abs() < 2e-4, "max attraction {fmin}");
    // Repulsion at 0.8σ about 759 ε/σ; the force scales with ε.
    let f08 = elj::force(0.8, EPS, SB);
    assert!((f08 - 759.0).abs() < 1.0, "{f08}");
    assert!((elj::force(0.8, 2.0, SB) - 2.0 * f08).abs() < 1e-9);
}
