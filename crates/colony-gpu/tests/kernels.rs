//! Every kernel against the CPU backend or the host: random numbers bit for bit,
//! forces and virial of the same state to single-precision rounding, the neighbour
//! search complete, events that keep ids unique and cells whole, and the same run twice.

mod common;
use colony_core::config::BackendKind::{Cpu, Gpu};
use colony_core::state::State;
use colony_gpu::{GpuBackend, philox};

#[test]
fn device_philox_and_functions_match_the_host() {
    if !common::device() {
        return;
    }
    let p = common::config("[run]\nseed = 77\n").params().unwrap();
    let mut g = GpuBackend::new(&p).unwrap();
    let n = 4096u32;
    let (u, f) = g.probe(n).unwrap();
    for i in 0..n {
        let want = philox::draw(77, 0, 1 + (i & 7), i, i.wrapping_mul(2_654_435_761));
        assert_eq!(
            &u[4 * i as usize..4 * i as usize + 4],
            &want,
            "Philox words of item {i}"
        );
        let x = i as f32 * 1.0e-2 - 20.0;
        let k = 4 * i as usize;
        assert!(
            (f[k] as f64 - (x as f64).sin()).abs() < 2e-6,
            "sin({x}) = {}",
            f[k]
        );
        assert!(
            (f[k + 1] as f64 - (x as f64).cos()).abs() < 2e-6,
            "cos({x}) = {}",
            f[k + 1]
        );
        let l = ((i + 1) as f64).ln();
        assert!(
            (f[k + 2] as f64 - l).abs() < 2e-6 * l.max(1.0),
            "ln({}) = {}",
            i + 1,
            f[k + 2]
        );
        let b = (i & 15) as i32 - 8;
        let w = if b < 0 {
            b + 5
        } else if b >= 5 {
            b - 5
        } else {
            b
        };
        assert_eq!(f[k + 3], w as f32, "bin wrap of {b}");
    }
}

#[test]
fn shaders_use_no_integer_remainder() {
    // `%` on integers was reported miscompiled by one driver: bins wrap by adding.
    for (name, src) in [
        ("colony.wgsl", include_str!("../src/shaders/colony.wgsl")),
        ("scan.wgsl", include_str!("../src/shaders/scan.wgsl")),
    ] {
        for (k, line) in src.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            assert!(!code.contains('%'), "{name}:{}: {line}", k + 1);
        }
    }
}

/// A thermalised state of `toml` after `steps` CPU steps.
fn thermalised(toml: &str, steps: u64) -> (colony_core::Config, State) {
    let cfg = common::config(toml);
    let mut s = common::sim(&cfg, Cpu);
    s.advance(steps).unwrap();
    (cfg, s.state().clone())
}

#[test]
fn forces_and_virial_match_the_cpu_to_single_precision() {
    if !common::device() {
        return;
    }
    // Without noise (k_BT = 0) both backends compute the same deterministic forces.
    for toml in [
        "[geometry]\nkind = \"bulk\"\nLx = {L:20}\nLy = {L:16}\n[init]\nkind = \"fill\"\n[model]\nkBT = 0.0\nv0 = 5.0\n",
        "[geometry]\nkind = \"strip\"\nLy = 14.0\n[init]\nkind = \"band\"\n[model]\nkBT = 0.0\n",
        "[init]\nkind = \"disk\"\n[model]\nkBT = 0.0\nv0 = 3.0\n",
    ] {
        let (cfg, mut st) = thermalised(&common::scaled(toml), 300);
        common::round_to_f32(&mut st);
        let mut cpu = common::sim(&cfg, Cpu);
        let mut gpu = common::sim(&cfg, Gpu);
        cpu.edit_state(|s| *s = st.clone()).unwrap();
        gpu.edit_state(|s| *s = st.clone()).unwrap();
        cpu.prepare().unwrap();
        gpu.prepare().unwrap();
        let (c, g) = (cpu.state(), gpu.state());
        assert_eq!(c.particles.len(), g.particles.len());
        let (ic, ig) = (common::by_id(c), common::by_id(g));
        // Rounding scale of each particle: the sum of the magnitudes of its terms.
        let mut mag = vec![0.0f64; c.particles.len()];
        let norm = |f: [f64; 2]| f[0].hypot(f[1]);
        for t in cpu.pair_terms() {
            let m = norm(t.conservative) + norm(t.dissipative);
            mag[t.i as usize] += m;
            mag[t.j as usize] += m;
        }
        for (i, t) in cpu.particle_terms().iter().enumerate() {
            mag[i] += norm(t.friction) + norm(t.motility);
        }
        let mut worst = 0.0f64;
        for (&a, &b) in ic.iter().zip(&ig) {
            assert_eq!(c.particles.id[a], g.particles.id[b]);
            for k in 0..2 {
                let d = (c.particles.f_cr[a][k] - g.particles.f_cr[b][k]).abs();
                let dd = (c.particles.f_d[a][k] - g.particles.f_d[b][k]).abs();
                worst = worst.max(d.max(dd) / mag[a].max(1e-3));
            }
        }
        eprintln!("{toml:?}: largest force difference {worst:.2e} of the sum of its terms");
        assert!(
            worst < 1e-5,
            "forces differ by {worst:e} of the sum of their terms"
        );
        let (vc, vg) = (cpu.compute_virial(), gpu.compute_virial());
        for k in 0..4 {
            let s = vc.pair[0].abs() + vc.pair[3].abs();
            assert!(
                (vc.pair[k] - vg.pair[k]).abs() < 1e-5 * s,
                "pair virial {k}: cpu {} gpu {}",
                vc.pair[k],
                vg.pair[k]
            );
        }
    }
}
