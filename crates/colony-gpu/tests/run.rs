//! Runs with their files on the GPU backend: a restart from a frame repeats the run
//! bit for bit, and the run loop's files are the CPU's.

mod common;
use colony_core::config::BackendKind::Gpu;
use colony_core::gsd_io::Trajectory;
use colony_core::run::{self, NoObserver, TRAJECTORY};
use colony_core::{Simulation, State};

const BUSY: &str = "[run]\nseed = 11\nbackend = \"gpu\"\n[init]\nkind = \"disk\"\nradius = 2.0\n[model]\nunits = \"simulation\"\nG = 30.0\nepsilon = 2.0\nk_a = 0.1\ngamma_c = 5.0\ngamma_t = 5.0\ngamma_b = 1.0\nv0 = 1.0\n[output]\ntrajectory_every = 100\ntimeseries_every = 10\n";

#[test]
fn restart_from_a_frame_is_bit_identical() {
    if !common::device() {
        return;
    }
    let cfg = common::config(BUSY);
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let mut s = common::sim(&cfg, Gpu);
    assert_eq!(s.backend_name(), "gpu");
    run::run(&cfg, &mut s, &one, 3000, false, 1, &mut NoObserver).unwrap();
    let fa = Trajectory::open(&one.join(TRAJECTORY))
        .unwrap()
        .read(-1)
        .unwrap();
    // The colony outgrows its first device storage on the way.
    assert!(fa.cells.len() > 64, "{} cells", fa.cells.len());
    let two = dir.path().join("two");
    let mut s = common::sim(&cfg, Gpu);
    run::run(&cfg, &mut s, &two, 1300, false, 1, &mut NoObserver).unwrap();
    let st: State = Trajectory::open(&two.join(TRAJECTORY))
        .unwrap()
        .read(-1)
        .unwrap();
    assert_eq!(st.step, 1300);
    let backend = colony_core::backend::create(Gpu, &cfg.params().unwrap()).unwrap();
    let mut s = Simulation::with_backend(cfg.params().unwrap(), st, backend).unwrap();
    run::run(&cfg, &mut s, &two, 3000, true, 1, &mut NoObserver).unwrap();
    let fb = Trajectory::open(&two.join(TRAJECTORY))
        .unwrap()
        .read(-1)
        .unwrap();
    assert_eq!(fa, fb, "the restarted run differs");
    let ts = std::fs::read_to_string(two.join(run::TIMESERIES)).unwrap();
    let steps: Vec<u64> = ts
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(steps, (0..=300).map(|k| 10 * k).collect::<Vec<u64>>());
}
