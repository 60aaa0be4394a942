//! Stochastic laws: translational diffusion D_T = k_BT/γ_b, polarity decorrelation
//! exp(−D_R t), apoptosis N(t) = N0 exp(−k_a t).

mod common;

/// Non-interacting particles on a sparse lattice: no ELJ, no DPD, no growth.
fn free(extra: &str) -> String {
    format!(
        r#"
[run]
steps = 1
seed = 11
[model]
units = "simulation"
G = 0.0
growth = false
epsilon = 0.0
gamma_t = 0.0
gamma_c = 0.0
gamma_b = 1.0
division = false
{extra}
[geometry]
kind = "colony"
[init]
kind = "disk"
radius = 25.0
density = 0.5
"#
    )
}

#[test]
fn free_particle_diffuses_with_kbt_over_gamma() {
    let cfg = common::config(&free("apoptosis = false"));
    let mut s = common::sim(&cfg);
    let r0 = s.state().particles.pos.clone();
    let ids0 = s.state().particles.id.clone();
    let t = 10.0;
    let steps = (t / s.params().dt) as usize;
    for _ in 0..steps {
        s.step().expect("step");
    }
    // Storage is reordered by the neighbour list: match by id.
    let mut by_id = std::collections::HashMap::new();
    for (k, id) in ids0.iter().enumerate() {
        by_id.insert(*id, r0[k]);
    }
    let p = &s.state().particles;
    let n = p.len() as f64;
    let msd: f64 =
        p.id.iter()
            .zip(&p.pos)
            .map(|(id, r)| {
                let q = by_id[id];
                (r[0] - q[0]).powi(2) + (r[1] - q[1]).powi(2)
            })
            .sum::<f64>()
            / n;
    // Ornstein–Uhlenbeck in 2D: MSD = 4 D (t − τ_m (1 − e^{−t/τ_m})), τ_m = m/γ_b; the
    // initial velocities are Maxwellian, which this formula assumes.
    let (d, tm) = (0.1 / 1.0, 1.0);
    let expect = 4.0 * d * (t - tm * (1.0 - (-t / tm).exp()));
    // Relative standard error of a mean of n squared 2D Gaussian displacements: 1/sqrt(n).
    let tol = 4.0 / n.sqrt();
    assert!(
        (msd / expect - 1.0).abs() < tol,
        "MSD {msd} vs {expect} (n = {n}, tol {tol})"
    );
}

#[test]
fn polarity_decorrelates_as_exp_minus_dr_t() {
    let cfg = common::config(&free("apoptosis = false\nv0 = 0.5"));
    let mut s = common::sim(&cfg);
    let d_r = s.params().d_r;
    assert!((d_r - 0.3).abs() < 1e-12, "D_R = 3 k_BT/(γ_b σ²)");
    let th0: std::collections::HashMap<u64, f64> = s
        .state()
        .cells
        .id
        .iter()
        .zip(&s.state().cells.theta)
        .map(|(a, b)| (*a, *b))
        .collect();
    let nc = s.state().cells.len() as f64;
    for t_check in [1.0, 2.0, 4.0] {
        while (s.state().step as f64) * s.params().dt < t_check - 1e-9 {
            s.step().expect("step");
        }
        let c: f64 = s
            .state()
            .cells
            .id
            .iter()
            .zip(&s.state().cells.theta)
            .map(|(id, th)| (th - th0[id]).cos())
            .sum::<f64>()
            / nc;
        let expect = (-d_r * t_check).exp();
        let var = 0.5 * (1.0 + (-4.0 * d_r * t_check).exp()) - expect * expect;
        let tol = 4.0 * (var / nc).sqrt();
        assert!(
            (c - expect).abs() < tol,
            "t = {t_check}: ⟨cos Δθ⟩ = {c}, want {expect} ± {tol}"
        );
    }
}

#[test]
fn apoptosis_alone_decays_as_exp_minus_ka_t() {
    let cfg = common::config(&free("apoptosis = true\nk_a = 1.0"));
    let mut s = common::sim(&cfg);
    let n0 = s.state().cells.len() as f64;
    let k_a = s.params().k_a;
    for t_check in [0.5, 1.0, 2.0] {
        while (s.state().step as f64) * s.params().dt < t_check - 1e-9 {
            s.step().expect("step");
        }
        // Events of the last step are applied at the start of the next one.
        let t = (s.state().step - 1) as f64 * s.params().dt;
        let q = (-k_a * t).exp();
        let n = s.state().cells.len() as f64;
        let sd = (n0 * q * (1.0 - q)).sqrt();
        assert!(
            (n - n0 * q).abs() < 4.0 * sd + 1.0,
            "t = {t}: N = {n}, want {} ± {sd}",
            n0 * q
        );
        assert_eq!(s.state().n_apoptoses as f64, n0 - n);
    }
}
