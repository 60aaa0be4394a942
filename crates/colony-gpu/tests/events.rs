//! Division and apoptosis on the device: ids stay unique, cells whole, lineages and
//! counters consistent, the death rate is k_a, and the same seed repeats a run bit for bit.

mod common;
use colony_core::State;
use colony_core::config::BackendKind::Gpu;
use std::collections::{HashMap, HashSet};

const GROWING: &str = "[run]\nseed = 5\n[init]\nkind = \"disk\"\nradius = 2.0\n[model]\nunits = \"simulation\"\nG = 30.0\nepsilon = 2.0\nk_a = 0.1\ngamma_c = 5.0\ngamma_t = 5.0\ngamma_b = 1.0\n";

fn check(st: &State, r_max: f64) {
    st.validate()
        .unwrap_or_else(|e| panic!("step {}: {e}", st.step));
    assert_eq!(st.particles.len(), 2 * st.cells.len());
    for c in 0..st.cells.len() {
        let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
        assert_eq!(st.particles.cell[a] as usize, c);
        assert_eq!(st.particles.cell[b] as usize, c);
        assert!(
            st.particles.id[a] < st.particles.id[b],
            "a holds the smaller id"
        );
        let (pa, pb) = (st.particles.pos[a], st.particles.pos[b]);
        let d = (pa[0] - pb[0]).hypot(pa[1] - pb[1]);
        assert!(d < r_max, "cell {} is {d}σ long", st.cells.id[c]);
    }
}

#[test]
fn divisions_keep_ids_unique_cells_whole_and_lineages_consistent() {
    if !common::device() {
        return;
    }
    let cfg = common::config(GROWING);
    let mut sim = common::sim(&cfg, Gpu);
    let r_max = 1.5 * sim.params().r_c;
    let mut known: HashMap<u64, u64> = HashMap::new(); // cell id → birth step
    let st0 = sim.state().clone();
    for &id in &st0.cells.id {
        known.insert(id, 0);
    }
    let mut divisions = 0;
    for _ in 0..20 {
        let before: HashSet<u64> = sim.state().cells.id.iter().copied().collect();
        let info = sim.advance(250).unwrap();
        divisions += info.divisions;
        let st = sim.state();
        check(st, r_max);
        assert_eq!(
            st.cells.len() as u64,
            st0.cells.len() as u64 + st.n_divisions - st.n_apoptoses
        );
        for c in 0..st.cells.len() {
            let id = st.cells.id[c];
            if !before.contains(&id) {
                // A new cell: born in this stretch, daughter of a cell seen or born in it.
                assert!(st.cells.birth_step[c] < st.step);
                assert!(st.cells.generation[c] >= 1);
                assert!(
                    known.contains_key(&st.cells.parent[c])
                        || st.cells.parent[c] >= st0.next_cell_id,
                    "cell {id} has an unknown parent {}",
                    st.cells.parent[c]
                );
                known.insert(id, st.cells.birth_step[c]);
            }
        }
    }
    // From a few cells to many: the device storage grew several times on the way.
    assert!(
        sim.state().cells.len() > 8 * st0.cells.len(),
        "the colony grew from {} to {} cells",
        st0.cells.len(),
        sim.state().cells.len()
    );
    assert_eq!(u64::from(divisions), sim.state().n_divisions);
}

#[test]
fn the_same_seed_repeats_the_run_bit_for_bit() {
    if !common::device() {
        return;
    }
    let cfg = common::config(&format!("{GROWING}v0 = 20.0\n"));
    let run = || {
        let mut s = common::sim(&cfg, Gpu);
        s.advance(1500).unwrap();
        s.state().clone()
    };
    let (a, b) = (run(), run());
    assert!(a.n_divisions > 0);
    assert_eq!(a, b, "two runs of one seed on one device differ");
    // Stepping in other chunks (host copies in between) changes nothing either.
    let mut s = common::sim(&cfg, Gpu);
    for _ in 0..15 {
        s.advance(100).unwrap();
    }
    assert_eq!(s.state(), &a, "chunked stepping changed the run");
}

#[test]
fn cells_die_at_rate_k_a() {
    if !common::device() {
        return;
    }
    // No growth or division: N(t) only decays, with deaths per cell-time = k_a.
    let cfg = common::config(
        "[run]\nseed = 3\n[geometry]\nkind = \"bulk\"\nLx = 24.0\nLy = 24.0\n[init]\nkind = \"fill\"\n[model]\nunits = \"simulation\"\nk_a = 2.0\nG = 0.0\ngrowth = false\ndivision = false\n",
    );
    let mut sim = common::sim(&cfg, Gpu);
    let dt = sim.params().dt;
    let k_a = sim.params().k_a;
    let mut cell_time = 0.0;
    let mut deaths = 0u64;
    for _ in 0..40 {
        let n = sim.state().cells.len() as f64;
        let info = sim.advance(10).unwrap();
        deaths += u64::from(info.apoptoses);
        cell_time += n * 10.0 * dt;
    }
    let rate = deaths as f64 / cell_time;
    let err = (deaths as f64).sqrt() / cell_time;
    eprintln!("{deaths} deaths, rate {rate:.3} ± {err:.3}, k_a = {k_a}");
    assert!(deaths > 100);
    assert!(
        (rate - k_a).abs() < 3.0 * err + 0.02 * k_a,
        "death rate {rate} ± {err} against k_a = {k_a}"
    );
}
