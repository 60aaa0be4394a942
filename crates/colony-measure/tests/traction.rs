//! Traction balance of a motile strip: the virial P_x profile against −∫(f_fric + f_mot)
//! from the front in (MODEL.md section 8).

mod common;

use colony_core::{Simulation, init};
use colony_measure::analysis::{Analysis, Analyzer, Context};
use colony_measure::options::{MeasureOptions, ProfileKind, StressAssignment};
use colony_measure::sample::{Needs, Sample};
use common::*;

/// The paper's motile strip point (ε* = 2, G* = 17.8, v0* = 238.5).
const MOTILE_STRIP: &str = include_str!("configs/motile_strip.toml");

fn options(asg: StressAssignment) -> MeasureOptions {
    MeasureOptions {
        profiles: Some(vec![ProfileKind::Front]),
        bin_width: 1.0,
        blocks: 10,
        stress_assignment: asg,
        virial_noise: false,
        plots: false,
        ..Default::default()
    }
}

/// Runs `warm` steps, then samples every `every` steps for `steps` steps into one
/// analyzer per stress assignment.
fn measure(text: &str, warm: u64, steps: u64, every: u64) -> (Analysis, Analysis) {
    measure_from(text, |_| {}, warm, steps, every)
}

fn measure_from(
    text: &str,
    setup: impl Fn(&mut colony_core::State),
    warm: u64,
    steps: u64,
    every: u64,
) -> (Analysis, Analysis) {
    let cfg = config(text);
    let p = cfg.params().unwrap();
    let mut st = init::initial_state(&cfg, &p).unwrap();
    setup(&mut st);
    let mut sim = Simulation::new(p.clone(), st).unwrap();
    for _ in 0..warm {
        sim.step().unwrap();
    }
    let window = [warm + every, warm + steps];
    let mk = |asg| {
        let ctx = Context::new(p.clone(), options(asg), &sim.state().sim_box).unwrap();
        Analyzer::new(ctx, window, window, "test").unwrap()
    };
    let (mut bond, mut part) = (mk(StressAssignment::Bond), mk(StressAssignment::Particle));
    let needs = Needs {
        virial: true,
        pairs: true,
        noise: false,
    };
    while sim.state().step < warm + steps {
        sim.step().unwrap();
        let s = sim.state().step;
        if s.is_multiple_of(every) {
            let sample = Sample::from_sim(&sim, needs);
            bond.add_profile_sample(&sample).unwrap();
            part.add_profile_sample(&sample).unwrap();
        }
        if s.is_multiple_of(500) {
            let sample = Sample::from_sim(&sim, Needs::NONE);
            bond.add_series_sample(&sample);
            part.add_series_sample(&sample);
        }
    }
    (bond.finish().unwrap(), part.finish().unwrap())
}

fn parts(a: &Analysis) -> &colony_measure::traction::Balance {
    a.profile(ProfileKind::Front).unwrap().1.as_ref().unwrap()
}

/// Every cell polarized outward, without rotational diffusion (inherited at division):
/// large motility and friction parts of known sign, so the check cannot pass by accident.
const POLARIZED_STRIP: &str = include_str!("configs/polarized_strip.toml");

fn outward(st: &mut colony_core::State) {
    for c in 0..st.cells.len() {
        let x = st.particles.pos[st.cells.a[c] as usize][0]
            + st.particles.pos[st.cells.b[c] as usize][0];
        st.cells.theta[c] = if x >= 0.0 { 0.0 } else { std::f64::consts::PI };
    }
}

#[test]
fn traction_balance_closes_for_an_outward_polarized_strip() {
    let (bond, part) = measure_from(POLARIZED_STRIP, outward, 2000, 10000, 10);
    let b = parts(&bond);
    let dev = b.max_deviation.as_ref().unwrap();
    // Irving–Kirkwood assignment: closes in every bin within its error.
    eprintln!("polarized: {dev:?}, T = {:?}", b.tension);
    assert!(dev.max_sigma < 4.0, "bond assignment: deviation {dev:?}");
    // Not vacuous: a large outward motility tension, and leaving it out breaks the balance
    // (the friction part is small here: adhesion holds the cells nearly in place).
    let (t, te) = b.tension.unwrap();
    assert!(t > 0.5 && t > 10.0 * te, "motility tension T = {t} ± {te}");
    let off = b.parts["deviation"]
        .iter()
        .zip(&b.parts["motility"])
        .map(|(d, m)| (d.value + m.value).abs() / d.error)
        .fold(0.0, f64::max);
    assert!(
        off > 5.0,
        "dropping the motility part should break the balance ({off:.1} errors)"
    );
    // Particle assignment (MODEL.md): the same balance away from the surface layer, where
    // it carries a dipole on the bond scale.
    for r in &parts(&part).parts["deviation"] {
        if r.centre >= 2.5 {
            assert!(
                r.value.abs() < 4.0 * r.error,
                "particle assignment at d = {}: {} ± {}",
                r.centre,
                r.value,
                r.error
            );
        }
    }
}

#[test]
fn traction_balance_closes_for_the_motile_strip_of_the_paper() {
    // Random, diffusing polarities: the motility part is whatever the sorting made of it.
    let (bond, _) = measure(MOTILE_STRIP, 5000, 15000, 10);
    let dev = parts(&bond).max_deviation.clone().unwrap();
    assert!(dev.max_sigma < 4.5, "bond assignment: deviation {dev:?}");
}

/// Longer runs at the default temperature (release mode: `cargo test --release -- --ignored`).
#[test]
#[ignore]
fn traction_balance_closes_for_a_motile_strip_long() {
    for text in [
        MOTILE_STRIP.to_string(),
        MOTILE_STRIP.replace("kBT = 0.03", "kBT = 0.1"),
    ] {
        let (bond, _) = measure(&text, 5000, 100_000, 10);
        let b = parts(&bond);
        let dev = b.max_deviation.as_ref().unwrap();
        for k in ["virial", "friction", "motility", "deviation"] {
            eprintln!(
                "{k}: {:?}",
                b.parts[k]
                    .iter()
                    .map(|r| format!("{:.2}:{:.3}±{:.3}", r.centre, r.value, r.error))
                    .collect::<Vec<_>>()
            );
        }
        assert!(dev.max_sigma < 4.0, "bond assignment: deviation {dev:?}");
    }
}
