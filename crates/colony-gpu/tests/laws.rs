//! Each force law's WGSL twin (colony-core's src/forces/*.wgsl, the very text the kernels
//! are assembled from) evaluated on the device and compared, term by term, with the Rust
//! law over a grid of distances (0.3σ … R_PP, around r_m, the plateau's end r_m + σ̄ and
//! the ELJ cut) and of relative velocities, for two parameter sets.
//!
//! Inputs are f32 on both sides (the CPU evaluates the same f32 numbers in f64), so the
//! difference is the device's f32 arithmetic alone. Tolerance: |gpu − cpu| ≤ 1e-5 |cpu| +
//! a floor in the law's own units (1e-5 of its natural scale), which covers the rounding of
//! a zero crossing (ELJ at r_m, at r_m + σ̄) and a branch taken one ulp apart there; sin and
//! cos get an absolute 2e-6 (Vulkan allows 2^-11; lavapipe and current GPUs are far better).

mod common;

use colony_core::Config;
use colony_core::config::Params;
use colony_core::forces::elj::R_M;
use colony_core::forces::laws::Laws;

/// Laws and the number of outputs each writes; the index is the case's first input.
const LAWS: &[(&str, usize)] = &[
    ("elj_force", 1),
    ("dpd_weight", 1),
    ("dpd_conservative", 1),
    ("dpd_dissipative", 1),
    ("dpd_random", 1),
    ("dpd_conservative_random", 1),
    ("growth_axis", 2),
    ("growth_dissipative", 1),
    ("growth_random", 1),
    ("growth_growth_random", 1),
    ("substrate_friction", 2),
    ("substrate_has_noise", 1),
    ("substrate_noise", 2),
    ("motility_polarity", 2),
    ("motility_force", 2),
    ("motility_diffuse", 1),
];

/// Floats of parameters in front of the cases, floats per case in and out.
const NP: usize = 16;
const IN: usize = 8;
const OUT: usize = 2;

/// The test's entry point: case i reads its law and arguments, writes its outputs.
const ENTRY: &str = r#"
@group(0) @binding(0) var<storage, read> inp: array<f32>;
@group(0) @binding(1) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(64)
fn eval_laws(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = (arrayLength(&inp) - 16u) / 8u;
    if (i >= n) { return; }
    let eps = inp[0]; let sigma_bar = inp[1]; let inv_rpp = inp[2]; let relj2 = inp[3];
    let gamma_t = inp[4]; let amp_t = inp[5]; let gamma_c = inp[6]; let amp_c = inp[7];
    let g = inp[8]; let gamma_b = inp[9]; let amp_b = inp[10]; let f_mot = inp[11];
    let amp_theta = inp[12];
    let b = 16u + 8u * i;
    let law = u32(inp[b]);
    let a = inp[b + 1u]; let c = inp[b + 2u]; let d = inp[b + 3u]; let e = inp[b + 4u];
    var o = vec2<f32>(0.0, 0.0);
    switch law {
        case 0u: { o.x = elj_force(a, c, eps, sigma_bar); }
        case 1u: { o.x = dpd_weight(a, inv_rpp); }
        case 2u: { o.x = dpd_conservative(a, c, d, relj2, eps, sigma_bar); }
        case 3u: { o.x = dpd_dissipative(a, c, gamma_t); }
        case 4u: { o.x = dpd_random(a, c, amp_t); }
        case 5u: { o.x = dpd_conservative_random(a, c); }
        case 6u: { o = growth_axis(vec2<f32>(a, c)); }
        case 7u: { o.x = growth_dissipative(vec2<f32>(a, c), vec2<f32>(d, e), gamma_c); }
        case 8u: { o.x = growth_random(a, amp_c); }
        case 9u: { o.x = growth_growth_random(g, a); }
        case 10u: { o = substrate_friction(vec2<f32>(a, c), gamma_b); }
        case 11u: { o.x = select(0.0, 1.0, substrate_has_noise(amp_b)); }
        case 12u: { o = substrate_noise(vec2<f32>(a, c), amp_b); }
        case 13u: { o = motility_polarity(a, f_mot); }
        case 14u: { o = motility_force(vec2<f32>(a, c), f_mot); }
        case 15u: { o.x = motility_diffuse(a, c, amp_theta); }
        default: { o = vec2<f32>(-1.0e30, -1.0e30); }
    }
    out[2u * i] = o.x;
    out[2u * i + 1u] = o.y;
}
"#;

struct Case {
    law: usize,
    args: Vec<f32>,
    /// The Rust law's outputs and the floor of the tolerance.
    cpu: Vec<f64>,
    floor: f64,
}

fn f(x: f32) -> f64 {
    x as f64
}

/// Cases of every law on the grid, evaluated on the CPU.
fn cases(p: &Params) -> Vec<Case> {
    let k = Laws::new(p);
    let d = p.derived();
    let mut v = Vec::new();
    let mut push = |law: &str, args: &[f32], cpu: &[f64], floor: f64| {
        let l = LAWS.iter().position(|(n, _)| *n == law).expect("a law");
        assert_eq!(cpu.len(), LAWS[l].1, "{law}: outputs");
        v.push(Case {
            law: l,
            args: args.to_vec(),
            cpu: cpu.to_vec(),
            floor,
        });
    };
    // Distances: a uniform grid, and either side of every place the law changes.
    let mut rs: Vec<f64> = (0..=120)
        .map(|i| 0.3 + (p.r_pp - 0.3) * i as f64 / 121.0)
        .collect();
    for x in [R_M, R_M + p.sigma_bar, p.r_elj, p.r_pp] {
        for dx in [-1e-2, -1e-3, -1e-4, 1e-4, 1e-3, 1e-2] {
            rs.push(x * (1.0 + dx));
        }
    }
    rs.retain(|r| *r < p.r_pp);
    let dvs = [-3.0, -0.7, -0.05, 0.0, 0.02, 0.9, 4.0];
    let xis = [-2.5, -0.3, 0.0, 1.1];
    let e = p.epsilon;
    for &r in &rs {
        let r = r as f32;
        let (r2, inv_r) = (r * r, 1.0 / r);
        let elj = k.elj_force(f(r), f(inv_r));
        push("elj_force", &[r, inv_r], &[elj], 1e-5 * 24.0 * e);
        let cons = k.dpd_conservative(f(r2), f(r), f(inv_r));
        push(
            "dpd_conservative",
            &[r2, r, inv_r],
            &[cons],
            1e-5 * 24.0 * e,
        );
        let w = k.dpd_weight(f(r)) as f32;
        push("dpd_weight", &[r], &[f(w)], 1e-6);
        for &dv in &dvs {
            let ev = dv as f32;
            let dis = k.dpd_dissipative(f(w), f(ev));
            push("dpd_dissipative", &[w, ev], &[dis], 1e-6 * p.gamma_t);
        }
        for &xi in &xis {
            let xi = xi as f32;
            let rnd = k.dpd_random(f(w), f(xi));
            push("dpd_random", &[w, xi], &[rnd], 1e-6 * d.amp_t);
            let (c32, r32) = (cons as f32, rnd as f32);
            let cr = k.dpd_conservative_random(f(c32), f(r32));
            push(
                "dpd_conservative_random",
                &[c32, r32],
                &[cr],
                1e-5 * 24.0 * e,
            );
        }
    }
    // The within-cell pair: separations at several angles (and none), relative velocities.
    for &r in &[0.0, 0.05, 0.5, 1.0, 1.7] {
        for a in 0..7 {
            let t = a as f64 * 0.9 - 2.6;
            let dr = [(r * t.cos()) as f32, (r * t.sin()) as f32];
            let ax = k.growth_axis([f(dr[0]), f(dr[1])]);
            push("growth_axis", &dr, &ax, 1e-6);
            let ex = [ax[0] as f32, ax[1] as f32];
            for &dv in &dvs {
                let dvv = [dv as f32, (0.3 * dv - 0.1) as f32];
                let dis = k.growth_dissipative([f(ex[0]), f(ex[1])], [f(dvv[0]), f(dvv[1])]);
                push(
                    "growth_dissipative",
                    &[ex[0], ex[1], dvv[0], dvv[1]],
                    &[dis],
                    1e-6 * p.gamma_c,
                );
            }
        }
    }
    for &xi in &xis {
        let xi = xi as f32;
        let rnd = k.growth_random(f(xi));
        push("growth_random", &[xi], &[rnd], 1e-6 * d.amp_c);
        let r32 = rnd as f32;
        push(
            "growth_growth_random",
            &[r32],
            &[k.growth_growth_random(f(r32))],
            1e-6 * (d.g + d.amp_c),
        );
        // substrate and motility: per particle, velocities and noise
        for &dv in &dvs {
            let vv = [dv as f32, xi];
            let fr = k.substrate_friction([f(vv[0]), f(vv[1])]);
            push("substrate_friction", &vv, &fr, 1e-6 * p.gamma_b);
            push(
                "substrate_noise",
                &vv,
                &k.substrate_noise([f(vv[0]), f(vv[1])]),
                1e-6 * d.amp_b,
            );
            push(
                "motility_force",
                &vv,
                &k.motility_force([f(vv[0]), f(vv[1])]),
                1e-6 * d.f_mot.abs(),
            );
        }
    }
    push(
        "substrate_has_noise",
        &[],
        &[f64::from(u8::from(k.substrate_has_noise()))],
        0.0,
    );
    for a in 0..=40 {
        let th = (-std::f64::consts::PI + a as f64 * std::f64::consts::TAU / 40.0) as f32;
        // Vulkan's sin/cos bound is stated on [−π, π]: keep θ inside it.
        let th = th.clamp(-std::f32::consts::PI, std::f32::consts::PI);
        push(
            "motility_polarity",
            &[th],
            &k.motility_polarity(f(th)),
            2e-6,
        );
        // The CPU's step uses ξ in f64, the device its f32 rounding: ~1e-7 relative.
        let (th2, xi) = Laws::motility_diffuse(p, f(th), 1000 + a, 77);
        let xi = xi as f32;
        push("motility_diffuse", &[th, xi], &[th2], 1e-6);
    }
    v
}

fn check(p: &Params, label: &str) {
    let d = p.derived();
    let cs = cases(p);
    let mut inp = vec![0f32; NP];
    let pars = [
        p.epsilon,
        p.sigma_bar,
        d.inv_rpp,
        d.relj2,
        p.gamma_t,
        d.amp_t,
        p.gamma_c,
        d.amp_c,
        d.g,
        p.gamma_b,
        d.amp_b,
        d.f_mot,
        d.amp_theta,
    ];
    for (k, x) in pars.iter().enumerate() {
        inp[k] = *x as f32;
    }
    for c in &cs {
        let mut row = [0f32; IN];
        row[0] = c.law as f32;
        row[1..1 + c.args.len()].copy_from_slice(&c.args);
        inp.extend_from_slice(&row);
    }
    let src = format!("{}{ENTRY}", colony_gpu::testing::laws_wgsl());
    let out =
        colony_gpu::testing::eval_wgsl(&src, "eval_laws", &inp, OUT * cs.len(), cs.len() as u32)
            .expect("the laws run on the device");
    let mut worst = vec![0f64; LAWS.len()];
    let mut seen = vec![0usize; LAWS.len()];
    let mut bad = Vec::new();
    for (i, c) in cs.iter().enumerate() {
        seen[c.law] += 1;
        for (m, &want) in c.cpu.iter().enumerate() {
            let got = f64::from(out[OUT * i + m]);
            let tol = 1e-5 * want.abs() + c.floor;
            let err = (got - want).abs();
            worst[c.law] = worst[c.law].max(err / tol.max(f64::MIN_POSITIVE));
            if err.is_nan() || err > tol {
                bad.push(format!(
                    "{label}: {}{:?}[{m}]: device {got:e}, CPU {want:e} (|Δ| {err:e} > {tol:e})",
                    LAWS[c.law].0, c.args
                ));
            }
        }
    }
    for (l, (name, _)) in LAWS.iter().enumerate() {
        assert!(seen[l] > 0, "{label}: {name} has no case");
        eprintln!(
            "{label}: {name}: {} cases, worst |Δ|/tol {:.3}",
            seen[l], worst[l]
        );
    }
    assert!(
        bad.is_empty(),
        "{} of {} outputs differ:\n{}",
        bad.len(),
        cs.len(),
        bad[..bad.len().min(20)].join("\n")
    );
}

#[test]
fn every_law_on_the_device_is_its_cpu_twin() {
    if !common::device() {
        return;
    }
    let p = Config::default().params().unwrap();
    check(&p, "default");
    // An ELJ cut inside R_PP, a wider plateau, motility with rotational diffusion.
    let mut q = p.clone();
    q.r_elj = 2.3;
    q.sigma_bar = 0.45;
    q.v0 = 0.5;
    q.d_r = 0.2;
    q.kbt = 0.3;
    check(&q, "cut, motile");
    assert!(q.derived().relj2 < q.derived().rpp2 && q.derived().f_mot != 0.0);
}

/// The test is not vacuous: a law altered on the device (ELJ's depth doubled) is caught.
#[test]
fn a_wrong_twin_is_caught() {
    if !common::device() {
        return;
    }
    let p = Config::default().params().unwrap();
    let laws = colony_gpu::testing::laws_wgsl().replace("24.0 * eps", "48.0 * eps");
    assert_ne!(
        laws,
        colony_gpu::testing::laws_wgsl(),
        "the ELJ prefactor is where it was"
    );
    let src = format!("{laws}{ENTRY}");
    let r = 1.0f32;
    let mut inp = vec![0f32; NP];
    inp[0] = p.epsilon as f32;
    inp[1] = p.sigma_bar as f32;
    inp.extend_from_slice(&[0.0, r, 1.0 / r, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let out = colony_gpu::testing::eval_wgsl(&src, "eval_laws", &inp, 2, 1).unwrap();
    let want = Laws::new(&p).elj_force(1.0, 1.0);
    assert!(
        (f64::from(out[0]) - 2.0 * want).abs() <= 1e-5 * want.abs(),
        "{} vs 2×{want}",
        out[0]
    );
}

/// The law files are pure functions (no bindings, no module variables), so the per-law
/// entry point evaluates exactly what the kernels call; and no `%` (see kernels.rs).
#[test]
fn law_files_are_pure_functions_without_remainder() {
    assert_eq!(
        colony_core::forces::WGSL_LAWS.len(),
        5,
        "elj, dpd, growth, substrate, motility"
    );
    for (name, src) in colony_core::forces::WGSL_LAWS {
        for (k, line) in src.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for bad in ["%", "@group", "@binding", "var<", "P."] {
                assert!(!code.contains(bad), "{name}:{}: `{bad}` in {line}", k + 1);
            }
        }
    }
}
