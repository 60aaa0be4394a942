//! Virial stress: a static lattice against its analytic pressure, the kinetic part of an
//! ideal gas, the bin sums against the total virial, and the pair terms against the
//! engine.

mod common;

use colony_core::geometry::SimBox;
use colony_core::{Simulation, init};
use colony_measure::analysis::box_pressure;
use colony_measure::options::{KineticReference, ProfileKind, StressAssignment};
use colony_measure::profile::{BinFrame, Consts, ProfileAcc, Quantity, derive};
use colony_measure::sample::{Needs, Sample, pair_terms, virial_of};
use colony_measure::shape;
use common::*;

const STATIC: &str = include_str!("configs/static_bulk.toml");

/// ELJ force magnitude written out independently of the engine (MODEL.md section 3).
fn elj_force(r: f64, eps: f64, sbar: f64) -> f64 {
    let rm = 2f64.powf(1.0 / 6.0);
    let lj = |s: f64| 24.0 * eps * (2.0 * s.powi(-13) - s.powi(-7));
    if r < rm {
        lj(r)
    } else if r < rm + sbar {
        0.0
    } else {
        lj(r - sbar)
    }
}

fn all_needs(noise: bool) -> Needs {
    Needs {
        virial: true,
        pairs: true,
        noise,
    }
}

#[test]
fn static_lattice_pressure_matches_the_lattice_sum() {
    // Triangular lattice at spacing 1.0σ (repulsive ELJ branch); cells pair neighbours
    // along x. No noise (k_BT = 0), no velocities (no dissipation), no growth force.
    let a = 1.0;
    let (nx, ny) = (12, 14);
    let (lx, ly) = (nx as f64 * a, ny as f64 * a * 3f64.sqrt() / 2.0);
    let mut p = params(&STATIC.replace("Ly = 12.0", &format!("Ly = {ly}")));
    p.kbt = 0.0;
    let bx = SimBox::bulk(lx, ly);
    let rows = triangular(a, nx, ny, [-0.5 * lx + 0.25, -0.5 * ly + 0.25]);
    let st = state_of(bx, &pair_rows(&rows));
    let n = st.particles.len() as f64;
    let sim = prepared(p.clone(), st);

    // Lattice sum over all lattice vectors within R_PP, minus the same-cell partner
    // (at distance a), which has no ELJ.
    let mut s = 0.0;
    for m in -5i32..=5 {
        for k in -5i32..=5 {
            let v = [
                m as f64 * a + 0.5 * k as f64 * a,
                k as f64 * a * 3f64.sqrt() / 2.0,
            ];
            let r = (v[0] * v[0] + v[1] * v[1]).sqrt();
            if r > 1e-9 && r < p.r_pp {
                s += r * elj_force(r, p.epsilon, p.sigma_bar);
            }
        }
    }
    let area = lx * ly;
    let analytic = n / (4.0 * area) * (s - a * elj_force(a, p.epsilon, p.sigma_bar));
    assert!(analytic > 1.0, "the lattice is compressed: P = {analytic}");

    let sample = Sample::from_sim(&sim, all_needs(true));
    let vir = sample.virial.as_ref().unwrap();
    let pb = box_pressure(&sample, vir, area, p.mass);
    assert!(
        (pb - analytic).abs() < 1e-9 * analytic,
        "box pressure {pb} vs analytic {analytic}"
    );
    let pe = sim.compute_virial().pressure(area);
    assert!(
        (pe - analytic).abs() < 1e-9 * analytic,
        "engine pressure {pe} vs analytic {analytic}"
    );
    // Kinetic part is zero at rest.
    assert!(sample.vel.iter().all(|v| v[0] == 0.0 && v[1] == 0.0));

    // Lab slabs: each slab of a uniform lattice carries the same pressure, for both
    // assignments of the virial.
    for asg in [StressAssignment::Particle, StressAssignment::Bond] {
        let acc = one_sample_acc(
            ProfileKind::Lab,
            2.0,
            ly,
            Some(6),
            asg,
            &sample,
            BinFrame::Lab {
                centre: None,
                origin: -0.5 * lx,
            },
        );
        for (&k, _) in acc.bins.iter() {
            let v = derive(
                Quantity::P,
                &acc.window_sums(k),
                1.0,
                acc.area(k),
                &acc.consts,
            )
            .unwrap();
            assert!(
                (v - analytic).abs() < 0.02 * analytic,
                "{asg:?} slab {k}: P = {v} vs {analytic}"
            );
        }
    }
}

fn one_sample_acc(
    kind: ProfileKind,
    width: f64,
    ly: f64,
    wrap: Option<i64>,
    asg: StressAssignment,
    s: &Sample,
    frame: BinFrame,
) -> ProfileAcc {
    let consts = Consts {
        mass: 1.0,
        gamma_b: 1.0,
        f_mot: 0.0,
    };
    let mut acc = ProfileAcc::new(
        kind,
        width,
        ly,
        2,
        KineticReference::Global,
        asg,
        wrap,
        consts,
    );
    acc.add(0, s, &frame, None, 0.0).unwrap();
    acc
}

#[test]
fn kinetic_part_is_kbt_times_density_for_an_ideal_gas() {
    // No pair forces at all (ε = 0, no pair friction, no growth): an ideal gas held at
    // k_BT by the substrate thermostat. P = ρ_particles · k_BT in 2D.
    let text = include_str!("configs/ideal_gas.toml");
    let cfg = config(text);
    let p = cfg.params().unwrap();
    let st = init::initial_state(&cfg, &p).unwrap();
    let area = 26.0 * 26.0;
    let rho = st.particles.len() as f64 / area;
    let mut sim = Simulation::new(p.clone(), st).unwrap();
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    let (mut sum, mut n) = (0.0, 0.0);
    for k in 0..6000 {
        sim.step().unwrap();
        if k % 20 == 0 {
            let s = Sample::from_sim(&sim, all_needs(true));
            let v = s.virial.as_ref().unwrap();
            assert!(
                v.iter().all(|w| w.iter().all(|x| *x == 0.0)),
                "an ideal gas has no pair virial"
            );
            sum += box_pressure(&s, v, area, p.mass);
            n += 1.0;
        }
    }
    let pk = sum / n;
    let expect = rho * p.kbt;
    assert!(
        (pk - expect).abs() < 0.04 * expect,
        "kinetic pressure {pk} vs ρ k_BT = {expect}"
    );
}

const STRIP: &str = include_str!("configs/growing_strip.toml");

fn evolved(text: &str, steps: usize) -> Simulation {
    let cfg = config(text);
    let p = cfg.params().unwrap();
    let st = init::initial_state(&cfg, &p).unwrap();
    let mut sim = Simulation::new(p, st).unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

#[test]
fn pair_terms_reproduce_the_engine_virial_and_split_off_the_noise() {
    let sim = evolved(STRIP, 300);
    let n = sim.state().particles.len();
    let eng = sim.per_particle_virial();
    let mine = virial_of(&pair_terms(&sim, true), n);
    let scale = eng.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    for (a, b) in eng.iter().zip(&mine) {
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() < 1e-10 * scale, "{a:?} vs {b:?}");
        }
    }
    // Without the pair noise = the engine's virial of the same state at k_BT = 0 (which
    // leaves every other force as it is).
    let quiet = virial_of(&pair_terms(&sim, false), n);
    let mut p0 = sim.params().clone();
    p0.kbt = 0.0;
    let sim0 = prepared(p0, sim.state().clone());
    // Storage order may differ after the fresh neighbour build: compare by particle id.
    let by_id = |s: &Simulation, w: &[[f64; 4]]| -> std::collections::HashMap<u64, [f64; 4]> {
        s.state()
            .particles
            .id
            .iter()
            .copied()
            .zip(w.iter().copied())
            .collect()
    };
    let e0 = by_id(&sim0, &sim0.per_particle_virial());
    let q = by_id(&sim, &quiet);
    for (id, a) in &e0 {
        let b = q[id];
        for k in 0..4 {
            assert!(
                (a[k] - b[k]).abs() < 1e-9 * scale,
                "particle {id}: {a:?} vs {b:?}"
            );
        }
    }
    let noise = quiet
        .iter()
        .zip(&mine)
        .map(|(a, b)| (a[0] - b[0]).abs())
        .fold(0.0, f64::max);
    let differs = noise > 1e-3 * scale;
    assert!(
        differs,
        "the noise must change the virial, else this test checks nothing"
    );
}

#[test]
fn binned_stresses_sum_to_the_total_virial() {
    let sim = evolved(STRIP, 300);
    let s = Sample::from_sim(&sim, all_needs(true));
    let tot = sim.compute_virial();
    let want = [tot.pair[0] + tot.kinetic[0], tot.pair[3] + tot.kinetic[3]];
    let ly = sim.state().sim_box.l[1].unwrap();
    let f = shape::strip_fronts(&s, 1.0).unwrap();
    let frames = [
        (
            ProfileKind::Lab,
            BinFrame::Lab {
                centre: Some(f.centre()),
                origin: 0.0,
            },
        ),
        (
            ProfileKind::Front,
            BinFrame::Front {
                left: f.left,
                right: f.right,
            },
        ),
    ];
    for asg in [StressAssignment::Particle, StressAssignment::Bond] {
        for (kind, frame) in frames {
            for w in [0.7, 1.0, 2.5] {
                let acc = one_sample_acc(kind, w, ly, None, asg, &s, frame);
                let (mut sxx, mut syy) = (0.0, 0.0);
                for &k in acc.bins.keys() {
                    let ws = acc.window_sums(k);
                    let a = acc.area(k);
                    sxx += a * derive(Quantity::S11, &ws, 1.0, a, &acc.consts).unwrap();
                    syy += a * derive(Quantity::S22, &ws, 1.0, a, &acc.consts).unwrap();
                }
                let tol = 1e-9 * (want[0].abs() + want[1].abs());
                assert!(
                    (-sxx - want[0]).abs() < tol,
                    "{asg:?} {kind:?} w={w}: Σ A σ_xx = {} vs {}",
                    -sxx,
                    want[0]
                );
                assert!(
                    (-syy - want[1]).abs() < tol,
                    "{asg:?} {kind:?} w={w}: Σ A σ_yy = {} vs {}",
                    -syy,
                    want[1]
                );
            }
        }
    }
    // A 2D colony: annuli about the centre of mass carry the trace of the total.
    let colony = include_str!("configs/motile_colony.toml");
    let sim = evolved(colony, 300);
    let s = Sample::from_sim(&sim, all_needs(true));
    let tot = sim.compute_virial();
    let want = tot.pair[0] + tot.pair[3] + tot.kinetic[0] + tot.kinetic[3];
    for asg in [StressAssignment::Particle, StressAssignment::Bond] {
        let acc = one_sample_acc(
            ProfileKind::Radial,
            1.0,
            0.0,
            None,
            asg,
            &s,
            BinFrame::Radial { com: s.com() },
        );
        let mut tr = 0.0;
        for &k in acc.bins.keys() {
            let ws = acc.window_sums(k);
            let a = acc.area(k);
            tr += 2.0 * a * derive(Quantity::P, &ws, 1.0, a, &acc.consts).unwrap();
        }
        assert!(
            (tr - want).abs() < 1e-9 * want.abs(),
            "{asg:?}: Σ A tr = {tr} vs {want}"
        );
    }
}
