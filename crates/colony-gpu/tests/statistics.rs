//! The GPU backend runs the CPU's model: at the same parameters the kinetic temperature,
//! the homeostatic pressure P_H and density ρ_H of a bulk point, and the pressure and
//! velocity profiles of a strip agree within their combined error bars (the noise
//! streams differ, so only the statistics can agree).

mod common;
use colony_bulk::BulkInput;
use colony_core::config::BackendKind::{self, Cpu, Gpu};
use colony_core::run;
use colony_measure::MeasureObserver;

fn agree(what: &str, a: (f64, f64), b: (f64, f64)) {
    let z = (a.0 - b.0).abs() / a.1.hypot(b.1);
    eprintln!(
        "{what}: cpu {:.4} ± {:.4}, gpu {:.4} ± {:.4} ({z:.1} combined errors)",
        a.0, a.1, b.0, b.1
    );
    assert!(
        z < 3.5,
        "{what}: cpu {} ± {} against gpu {} ± {}",
        a.0,
        a.1,
        b.0,
        b.1
    );
}

#[test]
fn kinetic_temperature_is_k_bt_on_both_backends() {
    if !common::device() {
        return;
    }
    // A passive tissue under both thermostats.
    let cfg = common::config(&common::scaled(
        "[geometry]\nkind = \"bulk\"\nLx = {L:20}\nLy = {L:20}\n[init]\nkind = \"fill\"\n[model]\ngrowth = false\ndivision = false\napoptosis = false\n",
    ));
    let kbt = cfg.params().unwrap().kbt;
    let t = |kind: BackendKind| {
        let mut sim = common::sim(&cfg, kind);
        sim.advance(2000).unwrap();
        let ts: Vec<f64> = (0..400)
            .map(|_| {
                sim.advance(10).unwrap();
                sim.kinetic_temperature()
            })
            .collect();
        common::mean_err(&ts, 20)
    };
    let (c, g) = (t(Cpu), t(Gpu));
    agree("k_BT", c, g);
    // DPD-VV at Δt = 1e-3 with these frictions runs a few percent cold, on both
    // backends alike (the CPU's tests measure that bias against Δt).
    assert!(
        (g.0 - kbt).abs() < 0.05 * kbt,
        "gpu k_BT {} ± {} against {kbt}",
        g.0,
        g.1
    );
}

/// The bulk tests' fast-turnover parameters: a cell cycle within 1/k_a = 1e4 steps.
const FAST_MODEL: &str = r#"
[model]
units = "simulation"
G = 16.4
epsilon = 2.0
k_a = 0.1
gamma_c = 10.0
gamma_t = 5.0
gamma_b = 1.0
"#;

/// A bulk point at those parameters.
fn fast_bulk() -> String {
    format!(
        "[run]\nseed = 7\n{FAST_MODEL}[bulk]\nbox = [{{L:14}}, {{L:14}}]\ninit_density = 0.45\nrelax_max = 3.0\nmeasure = 1.5\n"
    )
}

#[test]
fn homeostatic_pressure_and_density_agree_with_the_cpu() {
    if !common::device() {
        return;
    }
    let point = |kind: BackendKind| {
        let mut b = BulkInput::from_toml_str(&common::scaled(&fast_bulk())).unwrap();
        b.config.run.backend = kind;
        let (h, _) = colony_bulk::measure::homeostatic(&b.config, &b.options, "fast", &|_| {});
        assert!(h.relaxed, "{kind:?}: {:?}", h.message);
        let q = |x: Option<colony_bulk::measure::Quantity>| {
            let x = x.unwrap();
            (x.value, x.error.unwrap())
        };
        (q(h.p_h), q(h.rho_h))
    };
    let (c, g) = (point(Cpu), point(Gpu));
    agree("P_H", c.0, g.0);
    agree("rho_H", c.1, g.1);
}

/// A growing non-motile strip at those parameters, measured over its second half.
fn strip() -> String {
    format!(
        "[run]\nsteps = 12000\nseed = 4\n{FAST_MODEL}{}",
        r#"
[geometry]
kind = "strip"
Ly = {L:12}
[init]
kind = "band"
width = 10.0
density = 0.55
[output]
trajectory_every = 0
timeseries_every = 1000
[measure]
every = 50
series_every = 1000
window = [0.6, 1.2]
blocks = 10
"#
    )
}

fn profile(dir: &std::path::Path, name: &str) -> Vec<(f64, f64, f64)> {
    std::fs::read_to_string(dir.join("analysis").join(name))
        .unwrap()
        .lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            (v[3] > 0.0 && v[2].is_finite() && v[2] > 0.0).then_some((v[0], v[1], v[2]))
        })
        .collect()
}

#[test]
fn strip_pressure_and_velocity_profiles_agree_with_the_cpu() {
    if !common::device() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cfg = common::config(&common::scaled(&strip()));
    for kind in [Cpu, Gpu] {
        let out = dir.path().join(kind.name());
        let mut sim = common::sim(&cfg, kind);
        let total = cfg.total_steps().unwrap();
        let mut obs = MeasureObserver::new(&cfg, &sim, 0, total).unwrap();
        run::run(&cfg, &mut sim, &out, total, false, 1, &mut obs).unwrap();
        obs.finish(&mut sim, &out).unwrap();
    }
    for name in ["lab_P_x.csv", "lab_v_out.csv"] {
        let c = profile(&dir.path().join("cpu"), name);
        let g = profile(&dir.path().join("gpu"), name);
        let mut chi2 = 0.0;
        let mut bins = 0;
        for (x, v, e) in &c {
            if let Some((_, w, f)) = g.iter().find(|b| (b.0 - x).abs() < 1e-9) {
                chi2 += (v - w).powi(2) / (e * e + f * f);
                bins += 1;
            }
        }
        let per_bin = chi2 / bins as f64;
        eprintln!("{name}: χ² per bin {per_bin:.2} over {bins} bins");
        assert!(bins >= 8, "{name}: only {bins} bins in common");
        assert!(
            per_bin < 2.5,
            "{name}: the profiles differ (χ² per bin {per_bin:.2} over {bins} bins)"
        );
    }
}
