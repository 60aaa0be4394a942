//! Same seed, same result: bit-identical on 1 and 2 threads and across a restart.

mod common;
use colony_core::forces::Isa;
use colony_core::gsd_io::Trajectory;
use colony_core::run::{self, NoObserver, TRAJECTORY};
use colony_core::{Simulation, State};

/// A small motile colony with division and (fast) apoptosis, so events happen often.
const COLONY: &str = include_str!("configs/motile_colony.toml");

fn bits(st: &State) -> Vec<u64> {
    let p = &st.particles;
    let mut v: Vec<u64> = p.id.clone();
    for k in 0..p.len() {
        v.extend([p.pos[k][0], p.pos[k][1], p.vel[k][0], p.vel[k][1]].map(f64::to_bits));
    }
    v.extend(st.cells.id.iter().copied());
    v.extend(st.cells.theta.iter().map(|t| t.to_bits()));
    v.push(st.next_particle_id);
    v.push(st.n_divisions);
    v.push(st.n_apoptoses);
    v
}

fn run_steps(threads: usize, toml: &str, steps: u64) -> State {
    run_with(threads, toml, steps, Isa::detect())
}

fn run_with(threads: usize, toml: &str, steps: u64, isa: Isa) -> State {
    common::in_pool(threads, || {
        let mut s: Simulation = common::sim(&common::config(toml));
        s.set_isa(isa);
        for _ in 0..steps {
            s.step().expect("step");
        }
        s.into_state()
    })
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    let a = run_steps(1, COLONY, 600);
    let b = run_steps(2, COLONY, 600);
    assert!(
        a.n_divisions > 0 && a.n_apoptoses > 0,
        "the test needs events: {} div, {} apo",
        a.n_divisions,
        a.n_apoptoses
    );
    assert_eq!(bits(&a), bits(&b));
}

/// The first build makes storage canonical: a state with its cells reversed (as a file
/// or a caller may store them) runs to the same bits, cell storage order included (which
/// `bits` hashes, so without the build's sort of the cells this fails). That the sort
/// changed no physics is what the golden trajectories' hashes by id showed, recorded
/// before it existed; the neighbour-list tests check the sort itself.
#[test]
fn a_state_with_its_cells_reordered_runs_to_the_same_bits() {
    let cfg = common::config(COLONY);
    let start = run_steps(1, COLONY, 300);
    let mut reversed = start.clone();
    let n = reversed.cells.len() as u32;
    reversed.permute_cells(&(0..n).rev().collect::<Vec<u32>>());
    reversed.check_consistency().unwrap();
    assert_ne!(reversed.cells.id, start.cells.id);
    let go = |st: State| {
        let mut s = Simulation::new(cfg.params().unwrap(), st).unwrap();
        s.advance(300).unwrap();
        s.into_state()
    };
    let (a, b) = (go(start), go(reversed));
    assert!(
        a.n_divisions > 0 && a.n_apoptoses > 0,
        "the test needs events"
    );
    assert_eq!(bits(&a), bits(&b));
}

/// From 600 particles a step runs on the backend's force team: 1, 2 and 3 threads give
/// the same bits, in a growing open colony with events and in periodic bulk.
#[test]
fn the_force_team_gives_the_bits_of_one_thread() {
    let colony = COLONY.replace("radius = 6.0", "radius = 16.0");
    let bulk = include_str!("configs/bulk_barostat.toml")
        .replace("Lx = 24.0", "Lx = 40.0")
        .replace("Ly = 20.0", "Ly = 32.0");
    for (toml, steps) in [(colony.as_str(), 200), (bulk.as_str(), 150)] {
        let a = run_steps(1, toml, steps);
        assert!(a.particles.len() >= 700, "{} particles", a.particles.len());
        for threads in [2, 3] {
            assert!(
                bits(&a) == bits(&run_steps(threads, toml, steps)),
                "{threads} threads differ"
            );
        }
    }
}

const BULK: &str = include_str!("configs/bulk_barostat.toml");

#[test]
fn bulk_with_barostat_is_bit_identical_across_threads() {
    let a = run_steps(1, BULK, 300);
    let b = run_steps(2, BULK, 300);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(
        a.sim_box.l[0].map(f64::to_bits),
        b.sim_box.l[0].map(f64::to_bits)
    );
}

/// The batched pair kernels (every instruction set this CPU has) reproduce the per-pair
/// reference kernel bit for bit: open colony with events, periodic bulk with barostat,
/// and a periodic strip.
#[test]
fn every_pair_kernel_gives_the_reference_bits() {
    let strip = include_str!("configs/strip.toml");
    let kernels = Isa::available();
    assert!(kernels.len() >= 2, "{kernels:?}");
    for (toml, steps) in [(COLONY, 300), (BULK, 200), (strip, 200)] {
        let want = bits(&run_with(2, toml, steps, Isa::Reference));
        for &isa in &kernels[1..] {
            assert!(
                bits(&run_with(2, toml, steps, isa)) == want,
                "{isa:?} differs"
            );
        }
    }
}

/// Fast turnover so that events fall on the restart steps themselves.
const BUSY: &str = include_str!("configs/busy_colony.toml");

/// Column `k` (an integer one: step, cells, ...) of a run's timeseries.
fn timeseries_column(run_dir: &std::path::Path, k: usize) -> Vec<u64> {
    let ts = std::fs::read_to_string(run_dir.join(run::TIMESERIES)).unwrap();
    ts.lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn restart_from_a_frame_is_bit_identical() {
    let cfg = common::config(BUSY);
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let mut s = common::sim(&cfg);
    run::run(&cfg, &mut s, &one, 400, false, 2, &mut NoObserver).unwrap();
    let a = Trajectory::open(&one.join(TRAJECTORY)).unwrap();
    let fa = a.read(-1).unwrap();
    assert!(fa.n_divisions > 0 && fa.n_apoptoses > 0);
    // Restart at frames where the events of that very step are still to be applied.
    let (divisions, apoptoses) = (timeseries_column(&one, 5), timeseries_column(&one, 6));
    let events: Vec<u64> = divisions
        .iter()
        .zip(&apoptoses)
        .map(|(d, a)| d + a)
        .collect();
    let splits: Vec<u64> = (1..20)
        .map(|k| k * 20)
        .filter(|&s| events[s as usize + 1] > events[s as usize])
        .take(2)
        .collect();
    assert_eq!(splits.len(), 2, "the test needs events at frame steps");
    for split in splits {
        let two = dir.path().join(format!("two-{split}"));
        let mut s = common::sim(&cfg);
        run::run(&cfg, &mut s, &two, split, false, 1, &mut NoObserver).unwrap();
        let st = Trajectory::open(&two.join(TRAJECTORY))
            .unwrap()
            .read(-1)
            .unwrap();
        assert_eq!(st.step, split);
        let mut s = Simulation::new(cfg.params().unwrap(), st).unwrap();
        run::run(&cfg, &mut s, &two, 400, true, 2, &mut NoObserver).unwrap();
        let b = Trajectory::open(&two.join(TRAJECTORY)).unwrap();
        assert_eq!(b.n_frames(), a.n_frames());
        assert_eq!(
            bits(&fa),
            bits(&b.read(-1).unwrap()),
            "restart at step {split}"
        );
        // The timeseries of the restarted run has each step once.
        let steps = timeseries_column(&two, 0);
        assert_eq!(steps, (0..=400).collect::<Vec<u64>>());
    }
}

/// A state with events pending can be stepped without `prepare` (the list is built then).
#[test]
fn stepping_a_loaded_state_directly_works() {
    let cfg = common::config(BUSY);
    let mut s = common::sim(&cfg);
    for _ in 0..50 {
        s.step().unwrap();
    }
    let mut t = Simulation::new(s.params().clone(), s.state().clone()).unwrap();
    for _ in 0..20 {
        t.step().unwrap();
    }
    assert_eq!(t.state().step, 70);
}
