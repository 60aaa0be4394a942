//! The GPU backend's force terms and energy: one CPU evaluation of the state it copied
//! back (the CPU backend's to the bit, as colony-core's tests check), kept while the
//! state stays and made again after a step or an edit.

mod common;
use colony_core::Simulation;
use colony_core::backend::HostTerms;
use colony_core::config::BackendKind::Gpu;

fn assert_terms_of_state(gpu: &Simulation) {
    let h = HostTerms::new(gpu.state(), gpu.params());
    assert!(h.error().is_none());
    let pairs = gpu.pair_terms();
    assert!(
        pairs.len() > gpu.state().cells.len(),
        "adhesion pairs exist"
    );
    assert_eq!(pairs, h.pair_terms());
    assert_eq!(gpu.particle_terms(), h.particle_terms());
    assert_eq!(
        gpu.potential_energy().to_bits(),
        h.potential_energy().to_bits()
    );
    // Asked again: the same evaluation.
    assert_eq!(gpu.pair_terms(), pairs);
}

#[test]
fn terms_follow_the_copied_back_state() {
    if !common::device() {
        return;
    }
    let cfg = common::config("[init]\nkind = \"disk\"\nradius = 3.0\n[model]\nv0 = 1.0\n");
    let mut gpu = common::sim(&cfg, Gpu);
    gpu.prepare().unwrap();
    assert_terms_of_state(&gpu);
    for _ in 0..2 {
        gpu.advance(20).unwrap();
        assert_terms_of_state(&gpu);
    }
    // An edit keeps the step and the ids: the kept evaluation must go all the same.
    let before = gpu.particle_terms();
    gpu.edit_state(|s| s.particles.vel[0] = [0.5, -0.25])
        .unwrap();
    assert_ne!(gpu.particle_terms(), before);
    assert_terms_of_state(&gpu);
}
