//! Bulk measurement tests, sized for a 2-core CI (about a minute in all): small boxes and
//! a fast-turnover parameter set (k_a = 0.1/τ, intracell and pair frictions 10× below
//! the defaults so a cell cycle fits into 1/k_a = 1e4 steps).

use colony_bulk::measure::{self, GrowthSpec, Relaxed, RunStatus};
use colony_bulk::options::{BulkOptions, PointSpec, fixed_area_config, min_box_length};
use colony_bulk::runner::Runner;
use colony_bulk::{BulkInput, report, stats};
use colony_core::config::{BarostatConfig, GeometryKind, InitKind};
use colony_core::{Config, Simulation, init};

const FAST: &str = include_str!("configs/fast_bulk.toml");

fn fast() -> BulkInput {
    BulkInput::from_toml_str(FAST).unwrap()
}

fn no_progress() -> &'static (dyn Fn(&colony_bulk::runner::ProgressEvent) + Sync) {
    &|_| {}
}

/// A tissue that neither grows nor turns over, held by the Berendsen barostat. The
/// discrete scaling μ² = 1 − c(P0 − P), c = β_TΔt/t_P, keeps the box steady when the
/// geometric mean of μ² is 1, which puts the time-mean pressure at P0 + c·Var(P)/2 with
/// Var(P) the (large) variance of the single-step virial. With MODEL.md's t_P = 1τ that
/// offset is resolved; with t_P = 10τ it is below the error and ⟨P⟩ = P0.
#[test]
fn barostat_holds_a_non_growing_tissue_at_the_imposed_pressure() {
    let p0 = 0.8;
    let mut cfg = Config::default();
    cfg.model.growth = false;
    cfg.model.division = false;
    cfg.model.apoptosis = false;
    cfg.geometry.kind = GeometryKind::Bulk;
    cfg.geometry.lx = 12.0;
    cfg.geometry.ly = 12.0;
    cfg.init.kind = InitKind::Fill;
    cfg.init.density = 0.5;
    cfg.barostat = Some(BarostatConfig {
        p0,
        beta_t: 1.0,
        t_p: 1.0,
    });
    let params = cfg.params().unwrap();
    let mut st = init::initial_state(&cfg, &params).unwrap();
    let area0 = st.sim_box.area().unwrap();
    let o = BulkOptions::default();
    // t_P = 1τ relaxes the box fast; t_P = 10τ then continues from there.
    for (t_p, relax) in [(1.0, 10), (10.0, 4)] {
        let mut p = params.clone();
        p.barostat.as_mut().unwrap().t_p = t_p;
        let c = p.dt / t_p;
        let mut sim = Simulation::new(p, st.clone()).unwrap();
        sim.prepare().unwrap();
        let mut r = Runner::new(sim, "passive", &o, 500, min_box_length(&cfg), no_progress());
        assert!(r.run_blocks(relax).unwrap().is_none());
        assert!(r.run_blocks(48).unwrap().is_none());
        let w = &r.blocks[relax..];
        let pres: Vec<f64> = w.iter().map(|b| b.pressure).collect();
        let m = stats::block_mean(&pres);
        let err = m.error.unwrap();
        let var = w.iter().map(|b| b.pressure_var).sum::<f64>() / w.len() as f64;
        let offset = 0.5 * c * var;
        assert!(
            (m.mean - p0 - offset).abs() < 3.0 * err && err < 0.05,
            "t_P = {t_p}: ⟨P⟩ = {} ± {err}, expected offset {offset}",
            m.mean
        );
        if t_p >= 10.0 {
            assert!(
                (m.mean - p0).abs() < 3.0 * err,
                "t_P = {t_p}: ⟨P⟩ = {} ± {err} is not P0 = {p0}",
                m.mean
            );
        } else {
            assert!(
                offset > 3.0 * err,
                "the offset c·Var(P)/2 = {offset} should be resolved"
            );
        }
        st = r.sim.state().clone();
    }
    let area = st.sim_box.area().unwrap();
    assert!(
        (area - area0).abs() > 1e-3,
        "the barostat never moved the box"
    );
}

/// The whole measurement on a small fast tissue: κ > 0 (raising the pressure lowers the
/// growth rate), the net growth rate at the measured P_H is zero within error, and the
/// fixed-area and zero-crossing estimates of P_H agree.
#[test]
fn growth_response_is_positive_and_the_two_homeostatic_pressures_agree() {
    let b = fast();
    let spec = PointSpec::default();
    let pts = measure::measure_points(&b.config, &[spec], &b.options, 2, no_progress());
    let p = &pts[0];
    assert_eq!(p.status, "ok", "problems: {:?}", p.problems);
    let h = &p.homeostatic;
    assert!(h.relaxed);
    let ph = h.p_h.as_ref().unwrap();
    let rho = h.rho_h.as_ref().unwrap();
    assert!(rho.value > 0.3 && rho.value < 1.0, "ρ_H = {rho:?}");
    // The fixed box is steady: no net growth over the window.
    let kn = h.k_net.as_ref().unwrap();
    assert!(kn.value.abs() < 3.0 * kn.err(), "fixed-area k = {kn:?}");
    let f = p.fit.as_ref().unwrap();
    assert!(
        f.kappa.value > 2.0 * f.kappa.err(),
        "κ = {:?} not positive within error",
        f.kappa
    );
    // Sign, run by run: higher imposed pressure, lower growth.
    let ks: Vec<(f64, f64)> = p
        .growth
        .iter()
        .map(|g| {
            (
                g.pressure.as_ref().unwrap().value,
                g.k.as_ref().unwrap().value,
            )
        })
        .collect();
    assert!(ks[0].0 < ks[2].0 && ks[0].1 > ks[2].1, "{ks:?}");
    // The run at offset 0 sits at the fixed-area P_H: its growth rate is zero within error.
    let at = p.growth.iter().find(|g| g.offset == Some(0.0)).unwrap();
    let k0 = at.k.as_ref().unwrap();
    assert!(k0.value.abs() < 3.0 * k0.err(), "k(P_H) = {k0:?}");
    let kf = f.k_at_p_h.as_ref().unwrap();
    assert!(kf.value.abs() < 3.0 * kf.err(), "fitted k(P_H) = {kf:?}");
    let d = p.derived.as_ref().unwrap();
    assert!(
        d.p_h_difference_sigmas.unwrap() < 3.0,
        "P_H fixed area {ph:?} vs zero crossing {:?}",
        f.p_h
    );
    let lambda = (rho.value * f.kappa.value * 1.0f64).sqrt().recip();
    assert!((d.lambda.value - lambda).abs() < 1e-9 * lambda);
    let ti = p.theory_input.as_ref().unwrap();
    assert_eq!((ti.gamma, ti.k_a), (1.0, 0.1));

    // Outputs: bulk.json with errors and units, series, plot.
    let dir = tempfile::tempdir().unwrap();
    let inv = report::Invocation {
        command: "test".into(),
        threads: 2,
        wall_s: 0.0,
    };
    let (files, notes) = report::write_point(dir.path(), p, &b.options, &inv).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    assert!(files.iter().any(|f| f.ends_with(report::K_PLOT)));
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join(report::BULK_JSON)).unwrap())
            .unwrap();
    assert_eq!(j["homeostatic"]["p_h"]["unit"], "ε/σ² (2D stress)");
    assert!(j["fit"]["kappa"]["error"].as_f64().unwrap() > 0.0);
    assert!(j["derived"]["lambda"]["value"].as_f64().unwrap() > 0.0);
    assert_eq!(j["seed"], 3);
    assert!(j["colony_core_version"].is_string());
    assert!(j["cost"]["particle_steps"].as_f64().unwrap() > 1e6);
    assert!(j["params_simulation_units"]["gamma_b"].is_number());
    let csv = std::fs::read_to_string(dir.path().join(report::GROWTH_CSV)).unwrap();
    assert!(csv.lines().count() > 3 * 80);
}

#[test]
fn too_short_a_run_says_so_and_keeps_its_averages() {
    let mut b = fast();
    // Far above ρ_H the tissue can only shrink at rate k_a: it cannot relax in 0.05/k_a.
    b.options.init_density = 0.9;
    b.options.relax_min = 0.0;
    b.options.relax_max = 0.04;
    b.options.measure = 0.16;
    let (h, relaxed) = measure::homeostatic(&b.config, &b.options, "short", no_progress());
    assert!(relaxed.is_none());
    assert_eq!(h.status, RunStatus::Failed);
    let m = h.message.unwrap();
    assert!(
        m.contains("too short to relax") && m.contains("relax_max"),
        "{m}"
    );
    assert!(h.p_h.is_some() && h.rho_h.is_some(), "partial results kept");
    assert!(!h.blocks.is_empty());
}

#[test]
fn a_box_below_the_cutoff_is_refused_before_running() {
    let mut b = fast();
    b.options.box_size = [9.0, 14.0];
    let e = b.options.validate(&b.config).unwrap_err().to_string();
    assert!(
        e.contains("too small for the cutoff") && e.contains("9.000σ"),
        "{e}"
    );
    let (h, _) = measure::homeostatic(&b.config, &b.options, "small", no_progress());
    assert!(h.message.unwrap().contains("too small for the cutoff"));
}

fn start(b: &BulkInput) -> Relaxed {
    let c = fixed_area_config(&b.config, &b.options);
    let params = c.params().unwrap();
    let state = init::initial_state(&c, &params).unwrap();
    Relaxed {
        state,
        params,
        backend: c.run.backend,
    }
}

#[test]
fn imposed_tension_that_tears_the_tissue_is_reported() {
    let b = fast();
    let s = start(&b);
    let l_min = min_box_length(&b.config);
    let spec = GrowthSpec {
        index: 0,
        p0: -40.0,
        offset: None,
        l_min,
    };
    let g = measure::growth_run(&s, &b.options, spec, "tear", no_progress());
    assert_eq!(g.status, RunStatus::Failed);
    let m = g.message.unwrap();
    assert!(
        m.contains("tears (cavitates)") && m.contains("P0 = -40"),
        "{m}"
    );
    assert!(!g.used_in_fit);
}

#[test]
fn a_tissue_that_dies_out_is_reported() {
    let mut b = fast();
    let s = start(&b);
    // More cells required than there are: the run reports the tissue as died out at once.
    b.options.min_cells = 10_000;
    let l_min = min_box_length(&b.config);
    let spec = GrowthSpec {
        index: 0,
        p0: 5.0,
        offset: None,
        l_min,
    };
    let g = measure::growth_run(&s, &b.options, spec, "die", no_progress());
    assert_eq!(g.status, RunStatus::Failed);
    let m = g.message.unwrap();
    assert!(m.contains("dies out") && m.contains("far above P_H"), "{m}");
}

#[test]
fn points_run_side_by_side_keep_their_order() {
    let out = measure::run_tasks((0..7).collect(), 3, |i: usize| {
        (i, rayon::current_num_threads())
    });
    assert_eq!(
        out.iter().map(|t| t.0).collect::<Vec<_>>(),
        (0..7).collect::<Vec<_>>()
    );
    assert!(out.iter().all(|t| t.1 == 1));
    let one = measure::run_tasks(vec![0], 4, |_| rayon::current_num_threads());
    assert_eq!(one, vec![4]);
}
