//! Thermostats and conservation laws: k_BT held by pair DPD, by substrate friction and
//! by both; momentum conserved by pair forces.

mod common;
use colony_core::observe;

/// A non-growing, non-dividing, immortal bulk tissue. Without growth the two particles
/// of a cell do not repel, so a dense adhesive tissue keeps collapsing and releasing
/// heat. A weakly adhesive tissue (ε = 0.2) is stationary under pair DPD, whose strong
/// within-cell friction keeps partners together; with substrate friction alone the
/// partners wander freely and merge, so that case is a dilute adhesive gas. Δt = 2.5e-4 keeps DPD-VV's
/// O(γ_c Δt) temperature bias (−3.5% at Δt = 1e-3 with γ_c = 100) below 1%.
const ADHESIVE: &str = "epsilon = 0.2";
const WCA: &str = "epsilon = 1.0\nsigma_bar = 0.0\nR_PP = 1.13";

fn tissue(gamma_t: f64, gamma_c: f64, gamma_b: f64, density: f64) -> String {
    format!(
        r#"
[run]
steps = 1
seed = 7
dt = 2.5e-4
[model]
units = "simulation"
G = 0.0
growth = false
division = false
apoptosis = false
epsilon = 0.2
gamma_t = {gamma_t}
gamma_c = {gamma_c}
gamma_b = {gamma_b}
[geometry]
kind = "bulk"
Lx = 36.0
Ly = 36.0
[init]
kind = "fill"
density = {density}
"#
    )
}

fn mean_temperature(toml: &str, density: f64) -> f64 {
    // Equilibrate the structure with both thermostats (fast), then switch to the one
    // under test and let it take over before measuring.
    let mut eq = tissue(50.0, 100.0, 1.0, density);
    if toml.contains(WCA) {
        eq = eq.replace(ADHESIVE, WCA);
    }
    let mut s = common::sim(&common::config(&eq));
    for _ in 0..6000 {
        s.step().expect("step");
    }
    let params = common::config(toml).params().expect("valid");
    let mut s = colony_core::Simulation::new(params, s.state().clone()).expect("switch");
    for _ in 0..4000 {
        s.step().expect("step");
    }
    let (mut acc, mut n) = (0.0, 0);
    for k in 0..8000 {
        s.step().expect("step");
        if k % 20 == 0 {
            acc += observe::kinetic_temperature(s.state(), s.params().mass);
            n += 1;
        }
    }
    acc / n as f64
}

/// The tissue `toml` (at density 0.3) holds k_BT = 0.1 to 2%.
fn assert_holds_kbt(toml: &str) {
    let t = mean_temperature(toml, 0.3);
    assert!((t / 0.1 - 1.0).abs() < 0.02, "k_BT = {t}, want 0.1 ± 2%");
}

#[test]
fn pair_dpd_alone_holds_kbt() {
    assert_holds_kbt(&tissue(50.0, 100.0, 0.0, 0.3));
}

#[test]
fn substrate_alone_holds_kbt() {
    // The ELJ cut at its minimum (σ̄ = 0, R_PP = 1.13σ) is the purely repulsive WCA
    // fluid, which stays stationary even when cell partners overlap.
    assert_holds_kbt(&tissue(0.0, 0.0, 1.0, 0.3).replace(ADHESIVE, WCA));
}

#[test]
fn pair_dpd_and_substrate_hold_kbt() {
    assert_holds_kbt(&tissue(50.0, 100.0, 1.0, 0.3));
}

/// Σ |x| + |y| over the vectors `v`.
fn abs_sum(v: &[[f64; 2]]) -> f64 {
    v.iter().map(|c| c[0].abs() + c[1].abs()).sum()
}

#[test]
fn pair_forces_conserve_momentum() {
    // Growth, ELJ, pair and within-cell DPD on; substrate, noise on the substrate,
    // motility and events off. Division would copy velocities, so it is off too.
    let toml = include_str!("configs/growing_colony.toml");
    let cfg = common::config(toml);
    let mut s = common::sim(&cfg);
    let p0 = common::momentum(&s);
    let scale = abs_sum(&s.state().particles.vel);
    for _ in 0..500 {
        s.step().expect("step");
    }
    let p1 = common::momentum(&s);
    let dp = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt();
    // Rounding only: each step adds O(1e-16) of |forces|·Δt per particle.
    assert!(
        dp < 1e-9 * scale.max(1.0),
        "momentum changed by {dp} (scale {scale})"
    );
    // Forces on the whole system sum to zero at every step.
    let f: [f64; 2] = s
        .state()
        .particles
        .f_cr
        .iter()
        .zip(&s.state().particles.f_d)
        .fold([0.0; 2], |a, (c, d)| {
            [a[0] + c[0] + d[0], a[1] + c[1] + d[1]]
        });
    let fs = abs_sum(&s.state().particles.f_cr);
    assert!(
        f[0].abs() + f[1].abs() < 1e-10 * fs,
        "net force {f:?} of total {fs}"
    );
}
