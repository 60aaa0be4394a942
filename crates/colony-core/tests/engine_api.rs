//! The public engine API: division as the model defines it, the potential energy and
//! its forces, the conservative virial, an added force term, the temperature bias of
//! DPD-VV against Δt, and that the state changes only through checked methods.

#![allow(clippy::needless_range_loop)] // index loops over components read clearer here

mod common;
use colony_core::forces::{PairKind, ParticleCtx, ParticleForce};
use colony_core::state::{NO_PARENT, NewCell};
use colony_core::{Config, Simulation};
use std::f64::consts::TAU;
use std::sync::Arc;

/// One cell stretched past r_c, so that it divides after the first step.
fn stretched(polarity: &str) -> Simulation {
    let cfg = common::config(&format!(
        "[run]\nsteps = 10\nseed = 9\n[model]\napoptosis = false\npolarity = \"{polarity}\"\nv0 = 10.0\n"
    ));
    let mut sim = common::sim(&cfg);
    sim.edit_state(|st| {
        let (a, b) = (st.cells.a[0] as usize, st.cells.b[0] as usize);
        st.particles.pos[a] = [0.0, 0.0];
        st.particles.pos[b] = [1.3, 0.0];
        st.particles.vel[a] = [0.01, -0.02];
        st.particles.vel[b] = [-0.03, 0.04];
        st.cells.theta[0] = 1.0;
    })
    .unwrap();
    sim
}

#[test]
fn division_places_daughters_at_r_d_with_copied_velocities_and_lineage() {
    for rule in ["inherit", "redraw"] {
        let mut sim = stretched(rule);
        sim.step().unwrap();
        let before = sim.state().clone();
        let mother = before.cells.id[0];
        let info = sim.apply_pending().unwrap();
        assert_eq!(info.divisions, 1, "{rule}");
        let st = sim.state();
        assert_eq!(
            (st.cells.len(), st.particles.len(), st.n_divisions),
            (2, 4, 1)
        );
        let old = |id: u64| {
            let i = before.particles.id.iter().position(|&x| x == id).unwrap();
            (before.particles.pos[i], before.particles.vel[i])
        };
        let r_d = sim.params().r_d;
        for c in 0..2 {
            assert_eq!(st.cells.parent[c], mother);
            assert_eq!(st.cells.generation[c], 1);
            assert_eq!(st.cells.birth_step[c], before.step);
            assert!(st.cells.id[c] > mother, "daughters get fresh ids");
            let th = st.cells.theta[c];
            let th0 = before.cells.theta[0];
            match rule {
                "inherit" => assert_eq!(th, th0),
                _ => assert!((0.0..TAU).contains(&th) && th != th0, "redrawn θ {th}"),
            }
        }
        if rule == "redraw" {
            assert_ne!(st.cells.theta[0], st.cells.theta[1]);
        }
        // Each daughter holds one old particle and its clone at distance r_d, moving
        // with the old particle's velocity.
        for c in 0..2 {
            let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
            let (ia, ib) = (st.particles.id[a], st.particles.id[b]);
            let (orig, clone) = if before.particles.id.contains(&ia) {
                (a, b)
            } else {
                (b, a)
            };
            assert!(!before.particles.id.contains(&st.particles.id[clone]));
            let (p0, v0) = old(st.particles.id[orig]);
            assert_eq!(st.particles.pos[orig], p0, "the old particle stays");
            assert_eq!(st.particles.vel[clone], v0, "the clone copies its velocity");
            let d = [
                st.particles.pos[clone][0] - p0[0],
                st.particles.pos[clone][1] - p0[1],
            ];
            let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
            assert!(
                (r - r_d).abs() < 1e-12 * r_d.max(1.0),
                "offset {r} vs r_d {r_d}"
            );
            assert!(ia < ib, "a holds the smaller id");
        }
        st.validate().unwrap();
    }
}

/// A constant pull f along x with energy −f·x: the test-only force term. Adding it
/// needs this implementation and one `add_particle_force` call.
#[derive(Debug)]
struct Pull(f64);
impl ParticleForce for Pull {
    fn force(&self, _p: &ParticleCtx) -> [f64; 2] {
        [self.0, 0.0]
    }
    fn energy(&self, p: &ParticleCtx) -> Option<f64> {
        Some(-self.0 * p.pos[0])
    }
}

fn tissue() -> Simulation {
    let cfg = common::config(
        "[run]\nsteps = 10\nseed = 2\n[model]\nv0 = 20.0\n[geometry]\nkind = \"bulk\"\nLx = 14.0\nLy = 14.0\n[init]\nkind = \"fill\"\ndensity = 0.8\n",
    );
    let mut sim = common::sim(&cfg);
    for _ in 0..200 {
        sim.step().unwrap();
    }
    sim
}

#[test]
fn conservative_forces_are_minus_the_gradient_of_the_potential_energy() {
    let mut sim = tissue();
    sim.add_particle_force(Arc::new(Pull(0.7)));
    sim.prepare().unwrap();
    let f = sim.conservative_forces();
    let h = 1e-6;
    let mut checked = 0;
    for i in (0..sim.state().particles.len()).step_by(37) {
        let id = sim.state().particles.id[i];
        for axis in 0..2 {
            let mut e = [0.0; 2];
            for (k, s) in [1.0, -1.0].into_iter().enumerate() {
                sim.edit_state(|st| {
                    let j = st.particles.id.iter().position(|&x| x == id).unwrap();
                    st.particles.pos[j][axis] += s * h;
                })
                .unwrap();
                sim.prepare().unwrap();
                e[k] = sim.potential_energy();
                sim.edit_state(|st| {
                    let j = st.particles.id.iter().position(|&x| x == id).unwrap();
                    st.particles.pos[j][axis] -= s * h;
                })
                .unwrap();
            }
            let grad = (e[0] - e[1]) / (2.0 * h);
            let fi = f[i][axis];
            assert!(
                (fi + grad).abs() < 1e-5 * (1.0 + fi.abs()),
                "particle {id} axis {axis}: F = {fi}, −dE/dx = {}",
                -grad
            );
            checked += 1;
        }
    }
    assert!(checked >= 10);
}

#[test]
fn conservative_virial_equals_the_sum_of_positions_times_forces_in_an_open_colony() {
    // Without periodic images Σ_pairs r_ij ⊗ F_ij = Σ_i r_i ⊗ F_i for pair forces.
    let cfg = common::config(
        "[run]\nsteps = 10\n[geometry]\nkind = \"colony\"\n[init]\nkind = \"disk\"\nradius = 6.0\n",
    );
    let mut sim = common::sim(&cfg);
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let w = sim.conservative_virial(None);
    let f = sim.conservative_forces();
    let pos = &sim.state().particles.pos;
    let mut s = [0.0; 4];
    for (r, fi) in pos.iter().zip(&f) {
        s = [
            s[0] + r[0] * fi[0],
            s[1] + r[0] * fi[1],
            s[2] + r[1] * fi[0],
            s[3] + r[1] * fi[1],
        ];
    }
    let scale = s.iter().map(|x| x.abs()).fold(1.0, f64::max);
    for k in 0..4 {
        assert!((w[k] - s[k]).abs() < 1e-9 * scale, "{w:?} vs {s:?}");
    }
    // Adhesion and growth parts add up to the whole.
    let (a, g) = (
        sim.conservative_virial(Some(PairKind::Adhesion)),
        sim.conservative_virial(Some(PairKind::Cell)),
    );
    assert!((a[0] + g[0] - w[0]).abs() < 1e-9 * scale);
    // Growth pushes the two particles of a cell apart: a positive (tensile) trace.
    assert!(g[0] + g[3] > 0.0);
}

#[test]
fn the_force_parts_add_up_to_the_applied_forces() {
    let sim = tissue();
    let st = sim.state();
    let mut f = vec![[0.0; 2]; st.particles.len()];
    for t in sim.pair_terms() {
        let x = t.total();
        let (i, j) = (t.i as usize, t.j as usize);
        f[i] = [f[i][0] + x[0], f[i][1] + x[1]];
        f[j] = [f[j][0] - x[0], f[j][1] - x[1]];
    }
    for (fi, t) in f.iter_mut().zip(sim.particle_terms()) {
        for a in 0..2 {
            fi[a] += t.friction[a] + t.noise[a] + t.motility[a] + t.extra[a];
        }
    }
    let p = &st.particles;
    for i in 0..p.len() {
        for a in 0..2 {
            let applied = p.f_cr[i][a] + p.f_d[i][a];
            assert!(
                (f[i][a] - applied).abs() < 1e-9 * (1.0 + applied.abs()),
                "particle {i}: parts {} vs applied {applied}",
                f[i][a]
            );
        }
    }
    // The motility part is γ_b v0 along each cell's polarity.
    let t = sim.particle_terms();
    let m = (t[0].motility[0].powi(2) + t[0].motility[1].powi(2)).sqrt();
    let want = sim.params().gamma_b * sim.params().v0;
    assert!((m - want).abs() < 1e-12 * want);
}

#[test]
fn an_added_pull_drives_free_cells_at_the_terminal_speed() {
    // Free cells (no adhesion, growth, events or noise) under a pull f per particle
    // drift at v = f/γ_b once friction balances it.
    let cfg = common::config(
        "[run]\nsteps = 10\nseed = 4\n[model]\nunits = \"simulation\"\nepsilon = 0.0\nG = 0.0\ngamma_b = 2.0\ngamma_t = 0.0\nkBT = 0.0\ngrowth = false\ndivision = false\napoptosis = false\n[geometry]\nkind = \"bulk\"\nLx = 20.0\nLy = 20.0\n[init]\nkind = \"fill\"\ndensity = 0.3\n",
    );
    let mut sim = common::sim(&cfg);
    let f = 0.5;
    sim.add_particle_force(Arc::new(Pull(f)));
    // 10 τ = 20 relaxation times m/γ_b: the transient is down to e^−20.
    for _ in 0..(10.0 / sim.params().dt) as usize {
        sim.step().unwrap();
    }
    let v = colony_core::observe::mean_velocity(sim.state())[0];
    let want = f / sim.params().gamma_b;
    assert!(
        (v - want).abs() < 1e-7 * want,
        "drift {v} vs f/γ_b = {want}"
    );
    assert!(sim.particle_terms().iter().all(|t| t.extra == [f, 0.0]));
}

/// DPD-VV samples k_BT with an error of order Δt: halving Δt halves the bias, and the
/// bias extrapolates to zero.
#[test]
fn kinetic_temperature_bias_vanishes_linearly_with_the_time_step() {
    let kbt = 0.1;
    let mut pts = Vec::new();
    for (dt, tau) in [(4e-3, 10.0), (2e-3, 10.0), (1e-3, 12.0)] {
        let cfg = common::config(&format!(
            "[run]\nsteps = 10\ndt = {dt}\nseed = 5\n[model]\nunits = \"simulation\"\nG = 0.0\nepsilon = 0.0\ngamma_b = 40.0\nkBT = {kbt}\ngrowth = false\ndivision = false\napoptosis = false\n[geometry]\nkind = \"bulk\"\nLx = 30.0\nLy = 30.0\n[init]\nkind = \"fill\"\ndensity = 0.5\n"
        ));
        let mut sim = common::sim(&cfg);
        let steps = (tau / dt) as usize;
        let mut t = Vec::new();
        for k in 0..steps {
            sim.step().unwrap();
            if k > steps / 5 && k % 10 == 0 {
                t.push(sim.kinetic_temperature());
            }
        }
        // Error from 8 block means (samples 10 steps apart are correlated).
        let nb = 8;
        let bl: Vec<f64> = t
            .chunks(t.len() / nb)
            .take(nb)
            .map(|c| c.iter().sum::<f64>() / c.len() as f64)
            .collect();
        let m = bl.iter().sum::<f64>() / nb as f64;
        let var = bl.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (nb as f64 - 1.0);
        pts.push((dt, m / kbt - 1.0, (var / nb as f64).sqrt() / kbt));
    }
    // Weighted line b = a + s·Δt through the three biases.
    let w: Vec<f64> = pts.iter().map(|p| 1.0 / (p.2 * p.2)).collect();
    let sw: f64 = w.iter().sum();
    let mx = pts.iter().zip(&w).map(|(p, w)| w * p.0).sum::<f64>() / sw;
    let my = pts.iter().zip(&w).map(|(p, w)| w * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - mx).powi(2))
        .sum();
    let sxy: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - mx) * (p.1 - my))
        .sum();
    let slope = sxy / sxx;
    let a = my - slope * mx;
    let a_err = (1.0 / sw + mx * mx / sxx).sqrt();
    assert!(
        pts[0].1 < -5.0 * pts[0].2,
        "the largest Δt must show a bias: {pts:?}"
    );
    assert!(
        pts[0].1.abs() > 2.5 * pts[2].1.abs(),
        "bias does not shrink with Δt: {pts:?}"
    );
    assert!(
        a.abs() < 4.0 * a_err + 2e-3,
        "bias extrapolates to {a} ± {a_err} at Δt = 0, not 0: {pts:?}"
    );
}

#[test]
fn the_state_changes_only_through_checked_methods() {
    let mut sim = Simulation::from_config(&Config::default()).unwrap();
    // A broken cross reference is refused and undone.
    let e = sim
        .edit_state(|st| st.cells.a[0] = 7)
        .unwrap_err()
        .to_string();
    assert!(e.contains("inconsistent state"), "{e}");
    assert_eq!(sim.state().cells.a[0], 0);
    // Adding a whole cell is fine.
    sim.edit_state(|st| {
        let at_rest = [0.0; 2];
        let cell = NewCell {
            pos_a: [5.0, 0.0],
            pos_b: [5.9, 0.0],
            vel_a: at_rest,
            vel_b: at_rest,
            theta: 0.0,
            parent: NO_PARENT,
            generation: 0,
        };
        st.add_cell(cell).map(|_| ())
    })
    .unwrap()
    .unwrap();
    assert_eq!(sim.state().cells.len(), 2);
    sim.step().unwrap();
    // A parameter change reaches every force term (friction here).
    let mut p = sim.params().clone();
    p.gamma_b *= 3.0;
    sim.set_params(p.clone()).unwrap();
    sim.prepare().unwrap();
    let t = sim.particle_terms();
    let v = sim.state().particles.vel[0];
    assert!((t[0].friction[0] + p.gamma_b * v[0]).abs() < 1e-15);
    // A bad parameter is refused, naming the field and the range.
    p.skin = 5.0;
    let e = sim.set_params(p).unwrap_err().to_string();
    assert!(e.contains("params.skin") && e.contains("0 < skin"), "{e}");
}

#[test]
fn a_restart_frame_must_match_the_configured_box() {
    let strip = |ly: f64, extra: &str| {
        common::config(&format!(
            "[geometry]\nkind = \"strip\"\nLy = {ly}\n[init]\nkind = \"band\"\n{extra}"
        ))
    };
    let cfg = strip(15.0, "");
    let st = colony_core::init::initial_state(&cfg, &cfg.params().unwrap()).unwrap();
    cfg.check_state_box(&st).unwrap();
    let e = strip(16.0, "")
        .check_state_box(&st)
        .unwrap_err()
        .to_string();
    assert!(e.contains("geometry.Ly") && e.contains("15"), "{e}");
    let colony = common::config("[geometry]\nkind = \"colony\"\n");
    let e = colony.check_state_box(&st).unwrap_err().to_string();
    assert!(e.contains("geometry.kind") && e.contains("strip"), "{e}");
}

#[test]
fn a_motile_free_cell_moves_at_v0_or_half_of_it_when_the_cell_shares_f_m() {
    // Free cells (no adhesion, growth, events, noise, rotation) drift at F^M/γ_b: v0 when
    // each particle carries F^M (the paper's reading), v0/2 when the cell shares it.
    for (rule, factor) in [("particle", 1.0), ("cell", 0.5)] {
        let cfg = common::config(&format!(
            "[run]\nsteps = 10\nseed = 4\n[model]\nunits = \"simulation\"\nepsilon = 0.0\nG = 0.0\nv0 = 0.3\nD_R = 0.0\ngamma_b = 2.0\ngamma_t = 0.0\nkBT = 0.0\ngrowth = false\ndivision = false\napoptosis = false\nmotility_force = \"{rule}\"\n[geometry]\nkind = \"bulk\"\nLx = 20.0\nLy = 20.0\n[init]\nkind = \"fill\"\ndensity = 0.3\n"
        ));
        let mut sim = common::sim(&cfg);
        assert!(
            (sim.params().f_mot() - factor * 0.6).abs() < 1e-15,
            "{rule}"
        );
        // 10 τ = 20 relaxation times m/γ_b.
        for _ in 0..(10.0 / sim.params().dt) as usize {
            sim.step().unwrap();
        }
        let st = sim.state();
        for c in 0..st.cells.len() {
            let th = st.cells.theta[c];
            let v = st.particles.vel[st.cells.a[c] as usize];
            let along = v[0] * th.cos() + v[1] * th.sin();
            assert!((along - factor * 0.3).abs() < 1e-6, "{rule}: {along}");
        }
    }
}

#[test]
fn the_elj_cutoff_removes_adhesion_beyond_it_and_keeps_the_thermostat() {
    let text = |r_elj: &str| {
        format!(
            "[run]\nsteps = 10\nseed = 2\n[model]\n{r_elj}\n[geometry]\nkind = \"bulk\"\nLx = 14.0\nLy = 14.0\n[init]\nkind = \"fill\"\ndensity = 0.6\n"
        )
    };
    let mut full = common::sim(&common::config(&text("")));
    let mut cut = common::sim(&common::config(&text("R_ELJ = 1.8")));
    full.prepare().unwrap();
    cut.prepare().unwrap();
    assert_eq!(full.params().r_elj, full.params().r_pp);
    let (tf, tc) = (full.pair_terms(), cut.pair_terms());
    assert_eq!(tf.len(), tc.len(), "the same pairs: R_PP bounds the list");
    let (mut beyond, mut inside) = (0, 0);
    for (a, b) in tf.iter().zip(&tc) {
        if a.kind != PairKind::Adhesion {
            continue;
        }
        let r = (a.r[0].powi(2) + a.r[1].powi(2)).sqrt();
        assert_eq!(a.dissipative, b.dissipative, "DPD unchanged");
        assert_eq!(a.random, b.random, "DPD unchanged");
        if r >= 1.8 {
            beyond += 1;
            assert_eq!(b.conservative, [0.0; 2], "no ELJ at r = {r}");
            assert!(a.conservative != [0.0; 2], "the full tail pulls at r = {r}");
        } else {
            inside += 1;
            assert_eq!(a.conservative, b.conservative, "r = {r}");
        }
    }
    assert!(beyond > 10 && inside > 10, "{beyond} {inside}");
    // Its energy is cut where its force is: E(full) − E(cut) is the tail energy beyond 1.8σ.
    let tail: f64 = tf
        .iter()
        .filter(|t| t.kind == PairKind::Adhesion)
        .map(|t| (t.r[0].powi(2) + t.r[1].powi(2)).sqrt())
        .filter(|&r| r >= 1.8)
        .map(|r| colony_core::forces::elj::energy(r, 2.0, 0.3))
        .sum();
    let de = full.potential_energy() - cut.potential_energy();
    assert!(
        (de - tail).abs() < 1e-9 * tail.abs().max(1.0),
        "{de} vs {tail}"
    );
}

#[test]
fn the_virial_from_kept_pair_forces_is_the_one_drawn_again() {
    // A step asked for its virial keeps each pair's F^C + F^R; without that the virial
    // draws the random forces again. Both must give the same bits, on both kernels.
    for isa in colony_core::forces::Isa::available() {
        let (mut kept, mut drawn) = (tissue(), tissue());
        for sim in [&mut kept, &mut drawn] {
            assert!(sim.set_isa(isa));
        }
        kept.set_want_virial(true);
        drawn.set_want_virial(false);
        for _ in 0..5 {
            kept.step().unwrap();
            drawn.step().unwrap();
        }
        let name = isa.name();
        assert_eq!(kept.state().step, drawn.state().step);
        let (a, b) = (kept.per_particle_virial(), drawn.per_particle_virial());
        assert!(a.len() > 100, "{name}");
        let bits = |w: &[[f64; 4]]| w.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{name}: per-particle virial");
        let (va, vb) = (kept.virial().unwrap().pair, drawn.compute_virial().pair);
        assert_eq!(va.map(f64::to_bits), vb.map(f64::to_bits), "{name}: total");
        assert!(
            va[0].abs() > 0.0,
            "{name}: a virial of forces, not of nothing"
        );
    }
}
