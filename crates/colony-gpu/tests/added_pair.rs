//! The worked example of docs/architecture.md: a pair force added to the model in one
//! place, a test-only harmonic repulsion U = ½ k (r0 − r)² inside r0 with its WGSL twin,
//! run on both backends. The CPU side is checked against its energy (F = −∇U through
//! the whole force pass) and across the two pair kernels (bit for bit), the GPU side
//! against the CPU.

mod common;
use colony_core::Simulation;
use colony_core::config::BackendKind::{Cpu, Gpu};
use colony_core::forces::{Isa, PairKind, PairPotential};
use colony_core::state::State;
use std::sync::Arc;

/// The whole new force: its law, its energy and its WGSL twin.
#[derive(Debug)]
struct Harmonic {
    k: f64,
    r0: f64,
}

impl PairPotential for Harmonic {
    fn force(&self, r: f64) -> f64 {
        if r < self.r0 {
            self.k * (self.r0 - r)
        } else {
            0.0
        }
    }
    fn energy(&self, r: f64) -> f64 {
        if r < self.r0 {
            0.5 * self.k * (self.r0 - r).powi(2)
        } else {
            0.0
        }
    }
    fn wgsl(&self, name: &str) -> Option<String> {
        Some(format!(
            "fn {name}(r: f32) -> f32 {{\n    return select(0.0, {k:?} * ({r0:?} - r), r < {r0:?});\n}}",
            k = self.k as f32,
            r0 = self.r0 as f32
        ))
    }
}

const K: f64 = 3.0;
const R0: f64 = 2.0;

fn harmonic() -> Arc<Harmonic> {
    Arc::new(Harmonic { k: K, r0: R0 })
}

/// A dense noiseless tissue (many pairs inside r0) after a few CPU steps.
const TISSUE: &str = "[geometry]\nkind = \"bulk\"\nLx = 14\nLy = 12\n[init]\nkind = \"fill\"\n[model]\nkBT = 0.0\nv0 = 2.0\n";

fn tissue() -> (colony_core::Config, State) {
    let cfg = common::config(TISSUE);
    let mut s = common::sim(&cfg, Cpu);
    s.advance(100).unwrap();
    let mut st = s.state().clone();
    common::round_to_f32(&mut st);
    (cfg, st)
}

fn at(cfg: &colony_core::Config, st: &State, kind: colony_core::config::BackendKind) -> Simulation {
    let mut s = common::sim(cfg, kind);
    s.edit_state(|x| *x = st.clone()).unwrap();
    s
}

#[test]
fn added_pair_force_is_its_law_and_minus_the_gradient_of_its_energy() {
    let (cfg, st) = tissue();
    let mut plain = at(&cfg, &st, Cpu);
    let mut with = at(&cfg, &st, Cpu);
    with.add_pair_potential(harmonic());
    plain.prepare().unwrap();
    with.prepare().unwrap();
    let (tp, tw) = (plain.pair_terms(), with.pair_terms());
    assert_eq!(tp.len(), tw.len());
    let mut inside = 0;
    let mut u = 0.0;
    for (a, b) in tp.iter().zip(&tw) {
        assert_eq!((a.i, a.j), (b.i, b.j));
        if a.kind != PairKind::Adhesion {
            assert_eq!(a.conservative, b.conservative);
            continue;
        }
        let r = a.r[0].hypot(a.r[1]);
        let f = Harmonic { k: K, r0: R0 }.force(r);
        inside += usize::from(r < R0);
        u += 0.5 * K * (R0 - r).max(0.0).powi(2);
        for c in 0..2 {
            let added = b.conservative[c] - a.conservative[c];
            assert!(
                (added - f * a.r[c] / r).abs() < 1e-12,
                "pair {a:?}: {added}"
            );
        }
    }
    assert!(
        inside > 50,
        "only {inside} pairs inside r0: the test sees no force"
    );
    let du = with.potential_energy() - plain.potential_energy();
    assert!((du - u).abs() < 1e-9 * u, "energy {du} against {u}");

    // F = −∂E/∂x of one particle, through the whole force pass.
    let h = 1e-6;
    let i = st.particles.len() / 2;
    let energy_at = |dx: f64| {
        let mut s = at(&cfg, &st, Cpu);
        s.add_pair_potential(harmonic());
        s.edit_state(|x| x.particles.pos[i][0] += dx).unwrap();
        s.prepare().unwrap();
        s.potential_energy()
    };
    let grad = (energy_at(h) - energy_at(-h)) / (2.0 * h);
    let fx: f64 = with
        .pair_terms()
        .iter()
        .map(|t| {
            if t.i as usize == i {
                t.conservative[0]
            } else if t.j as usize == i {
                -t.conservative[0]
            } else {
                0.0
            }
        })
        .sum();
    assert!(
        (fx + grad).abs() < 1e-5 * fx.abs().max(1.0),
        "F_x = {fx}, −∂E/∂x = {}",
        -grad
    );
}

#[test]
fn both_cpu_pair_kernels_add_it_bit_for_bit() {
    let (cfg, st) = tissue();
    let run = |isa: Isa| {
        let mut s = at(&cfg, &st, Cpu);
        s.add_pair_potential(harmonic());
        assert!(s.set_isa(isa));
        s.advance(40).unwrap();
        s.state().particles.pos.clone()
    };
    let batched = *Isa::available().last().unwrap();
    assert_ne!(batched, Isa::Reference);
    assert_eq!(run(Isa::Reference), run(batched));
    // And the term moved the particles.
    let mut plain = at(&cfg, &st, Cpu);
    plain.advance(40).unwrap();
    assert_ne!(plain.state().particles.pos, run(batched));
}

#[test]
fn gpu_runs_the_added_pair_force_as_the_cpu_does() {
    if !common::device() {
        return;
    }
    let (cfg, st) = tissue();
    let mut cpu = at(&cfg, &st, Cpu);
    let mut gpu = at(&cfg, &st, Gpu);
    let mut plain = at(&cfg, &st, Cpu);
    cpu.add_pair_potential(harmonic());
    gpu.add_pair_potential(harmonic());
    plain.prepare().unwrap();
    cpu.prepare().unwrap();
    gpu.prepare().unwrap();
    let (c, g, p) = (cpu.state(), gpu.state(), plain.state());
    let (ic, ig) = (common::by_id(c), common::by_id(g));
    let (mut worst, mut change) = (0.0f64, 0.0f64);
    let scale = c
        .particles
        .f_cr
        .iter()
        .map(|f| f[0].abs() + f[1].abs())
        .fold(0.0, f64::max);
    for (&a, &b) in ic.iter().zip(&ig) {
        assert_eq!(c.particles.id[a], g.particles.id[b]);
        for k in 0..2 {
            worst = worst.max((c.particles.f_cr[a][k] - g.particles.f_cr[b][k]).abs());
            change = change.max((c.particles.f_cr[a][k] - p.particles.f_cr[a][k]).abs());
        }
    }
    eprintln!("largest difference {worst:.2e}, added force up to {change:.2e}, scale {scale:.2e}");
    assert!(change > 0.1, "the added force changed nothing ({change})");
    assert!(
        worst < 3e-5 * scale,
        "forces differ by {worst:e} (scale {scale:e})"
    );
    // The measurements of the GPU's state include the term too.
    let (ec, eg) = (cpu.potential_energy(), gpu.potential_energy());
    assert!(
        (ec - eg).abs() < 1e-9 * ec.abs(),
        "energy cpu {ec} gpu {eg}"
    );
}

#[test]
fn gpu_refuses_a_pair_potential_without_a_working_twin() {
    if !common::device() {
        return;
    }
    /// No force; its twin, if any, is `twin` with NAME for the function's name.
    #[derive(Debug)]
    struct NoForce {
        twin: Option<&'static str>,
    }
    impl PairPotential for NoForce {
        fn force(&self, _r: f64) -> f64 {
            0.0
        }
        fn energy(&self, _r: f64) -> f64 {
            0.0
        }
        fn wgsl(&self, name: &str) -> Option<String> {
            self.twin.map(|t| t.replace("NAME", name))
        }
    }
    let (cfg, st) = tissue();
    for (twin, want) in [
        (None, "WGSL twin"),
        (
            Some("fn NAME(r: f32) -> f32 { return r * undefined_name; }"),
            "does not compile",
        ),
    ] {
        let mut gpu = at(&cfg, &st, Gpu);
        gpu.add_pair_potential(Arc::new(NoForce { twin }));
        let e = gpu.prepare().unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
    }
}
