//! After events the patched neighbour list still holds every pair within R_PP exactly
//! once, and the NVE dynamics without thermostats conserve energy.

mod common;
use colony_core::forces::elj;
use std::collections::HashSet;

#[test]
fn nve_conserves_energy() {
    // ELJ only between cells and growth within (V = −G r); no thermostat, no noise.
    let toml = include_str!("configs/nve_bulk.toml");
    let cfg = common::config(toml);
    let mut s = common::sim(&cfg);
    let energy = |s: &colony_core::Simulation| -> f64 {
        let st = s.state();
        let p = &st.particles;
        let mut e = 0.0;
        for i in 0..p.len() {
            e += 0.5 * s.params().mass * (p.vel[i][0].powi(2) + p.vel[i][1].powi(2));
            for j in i + 1..p.len() {
                if p.cell[i] == p.cell[j] {
                    let d = st
                        .sim_box
                        .min_image([p.pos[i][0] - p.pos[j][0], p.pos[i][1] - p.pos[j][1]]);
                    e -= s.params().g * (d[0] * d[0] + d[1] * d[1]).sqrt();
                    continue;
                }
                let d = st
                    .sim_box
                    .min_image([p.pos[i][0] - p.pos[j][0], p.pos[i][1] - p.pos[j][1]]);
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if r < s.params().r_pp {
                    // Shifted so that V(R_PP) = 0: the cut then costs no energy.
                    e += elj::energy(r, 1.0, 0.3) - elj::energy(s.params().r_pp, 1.0, 0.3);
                }
            }
        }
        e
    };
    for _ in 0..50 {
        s.step().unwrap();
    }
    let e0 = energy(&s);
    let ke0: f64 = s
        .state()
        .particles
        .vel
        .iter()
        .map(|v| 0.5 * (v[0] * v[0] + v[1] * v[1]))
        .sum();
    for _ in 0..2000 {
        s.step().unwrap();
    }
    let e1 = energy(&s);
    let n = s.state().particles.len() as f64;
    assert!(ke0 > 0.01 * n, "the test needs motion: KE {ke0}");
    assert!(
        ((e1 - e0) / n).abs() < 2e-3,
        "energy per particle drifted {} (E0 = {e0}, E1 = {e1})",
        (e1 - e0) / n
    );
}

/// After divisions and deaths the patched list (no rebuild) still holds every pair
/// within R_PP exactly once, and never two partners.
#[test]
fn list_patched_by_events_stays_complete() {
    let toml = include_str!("configs/events_strip.toml");
    let mut s = common::sim(&common::config(toml));
    let (mut events, mut checked) = (0, 0);
    for _ in 0..400 {
        let info = s.step().unwrap();
        events += info.divisions + info.apoptoses;
        // Forces after step() always match the list; check it now.
        let st = s.state();
        let mut listed = HashSet::new();
        for t in s.pair_terms() {
            if t.kind != colony_core::forces::PairKind::Adhesion {
                continue;
            }
            let p = [t.i, t.j];
            let key = (p[0].min(p[1]), p[0].max(p[1]));
            assert!(listed.insert(key), "pair listed twice");
            assert_ne!(
                st.particles.cell[p[0] as usize], st.particles.cell[p[1] as usize],
                "partners listed"
            );
        }
        if info.divisions + info.apoptoses > 0 {
            let pos = &st.particles.pos;
            for i in 0..pos.len() {
                for j in i + 1..pos.len() {
                    if st.particles.cell[i] == st.particles.cell[j] {
                        continue;
                    }
                    let d = st
                        .sim_box
                        .min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
                    if d[0] * d[0] + d[1] * d[1] < s.params().r_pp * s.params().r_pp {
                        assert!(
                            listed.contains(&(i as u32, j as u32)),
                            "pair ({i},{j}) missing after events"
                        );
                    }
                }
            }
            checked += 1;
        }
    }
    assert!(events > 5 && checked > 3, "the test needs events: {events}");
}

/// Forces redone only for the particles that events touched equal a recomputation of
/// everything from scratch (to rounding: the summation order differs).
#[test]
fn forces_after_events_match_a_full_recompute() {
    let toml = include_str!("configs/events_bulk.toml");
    let cfg = common::config(toml);
    let mut s = common::sim(&cfg);
    let mut checked = 0;
    for _ in 0..300 {
        s.step().unwrap();
        let info = s.apply_pending().unwrap();
        if info.divisions + info.apoptoses == 0 {
            continue;
        }
        let mut fresh =
            colony_core::Simulation::new(s.params().clone(), s.state().clone()).unwrap();
        fresh.prepare().unwrap();
        let index: std::collections::HashMap<u64, usize> = fresh
            .state()
            .particles
            .id
            .iter()
            .enumerate()
            .map(|(k, id)| (*id, k))
            .collect();
        let (a, b) = (&s.state().particles, &fresh.state().particles);
        let mut worst: f64 = 0.0;
        for i in 0..a.len() {
            let k = index[&a.id[i]];
            for c in 0..2 {
                let scale = 1.0 + b.f_cr[k][c].abs() + b.f_d[k][c].abs();
                worst = worst.max((a.f_cr[i][c] - b.f_cr[k][c]).abs() / scale);
                worst = worst.max((a.f_d[i][c] - b.f_d[k][c]).abs() / scale);
            }
        }
        assert!(
            worst < 1e-9,
            "after {} divisions and {} deaths forces differ by {worst:e}",
            info.divisions,
            info.apoptoses
        );
        checked += 1;
    }
    assert!(checked >= 5, "the test needs event steps: {checked}");
}
