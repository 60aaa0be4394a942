//! Golden trajectories: hashes of the full state (positions, velocities, ids, cell
//! topology, polarities, box, counters) along three runs, recorded before the engine was
//! restructured, and of the time series. Each checkpoint has two state hashes: one in
//! storage order (any change of the order in which particles or cells are stored
//! changes it) and one by id (the physics). A refactor that changes no physics keeps
//! every bit; one that only reorders storage keeps the hashes by id and the time
//! series, and re-records the storage hashes. A change of physics must re-record them
//! on purpose (`COLONY_GOLDEN_RECORD=1 cargo test --release -p colony-core --test
//! golden`) and say why in its commit. (The storage hashes were re-recorded once, when
//! the neighbour-list build began to sort the cells: the hashes by id did not change.)

use colony_core::run::{self, Observer};
use colony_core::{Config, Result, Simulation, State, init};
use std::path::PathBuf;

/// FNV-1a over the bit patterns: order-sensitive, and any changed bit changes it.
struct Fnv(u64);
impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    /// The step and the box, first in both hashes.
    fn start(st: &State) -> Self {
        let mut h = Fnv::new();
        h.u64(st.step);
        for l in st.sim_box.l {
            h.f64(l.unwrap_or(-1.0));
        }
        h
    }
    /// The id counters and event counts, last in both hashes.
    fn finish(mut self, st: &State) -> u64 {
        self.u64(st.next_particle_id);
        self.u64(st.next_cell_id);
        self.u64(st.n_divisions);
        self.u64(st.n_apoptoses);
        self.0
    }
    fn v2(&mut self, v: &[[f64; 2]]) {
        for r in v {
            self.f64(r[0]);
            self.f64(r[1]);
        }
    }
}

fn state_hash(st: &State) -> u64 {
    let mut h = Fnv::start(st);
    let p = &st.particles;
    p.id.iter().for_each(|&x| h.u64(x));
    h.v2(&p.pos);
    h.v2(&p.vel);
    p.cell.iter().for_each(|&x| h.u64(x as u64));
    let c = &st.cells;
    c.id.iter().for_each(|&x| h.u64(x));
    c.a.iter().for_each(|&x| h.u64(x as u64));
    c.b.iter().for_each(|&x| h.u64(x as u64));
    c.theta.iter().for_each(|&x| h.f64(x));
    c.parent.iter().for_each(|&x| h.u64(x));
    c.generation.iter().for_each(|&x| h.u64(x as u64));
    c.birth_step.iter().for_each(|&x| h.u64(x));
    h.finish(st)
}

/// The state as physics sees it, whatever the storage order: particles by id (with the
/// ids of their cells), cells by id (with the ids of their particles). Storage order is
/// the engine's business; two engines that differ only there agree on this hash.
fn physics_hash(st: &State) -> u64 {
    let mut h = Fnv::start(st);
    let p = &st.particles;
    let c = &st.cells;
    let mut by_id: Vec<usize> = (0..p.len()).collect();
    by_id.sort_unstable_by_key(|&i| p.id[i]);
    for i in by_id {
        h.u64(p.id[i]);
        h.v2(&[p.pos[i], p.vel[i]]);
        h.u64(c.id[p.cell[i] as usize]);
    }
    let mut by_id: Vec<usize> = (0..c.len()).collect();
    by_id.sort_unstable_by_key(|&k| c.id[k]);
    for k in by_id {
        h.u64(c.id[k]);
        h.u64(p.id[c.a[k] as usize]);
        h.u64(p.id[c.b[k] as usize]);
        h.f64(c.theta[k]);
        h.u64(c.parent[k]);
        h.u64(c.generation[k] as u64);
        h.u64(c.birth_step[k]);
    }
    h.finish(st)
}

/// A checkpoint line: step, cells, the storage hash and the physics hash.
fn line(st: &State) -> String {
    format!(
        "{} {} {:016x} {:016x}",
        st.step,
        st.cells.len(),
        state_hash(st),
        physics_hash(st)
    )
}

struct Hasher {
    every: u64,
    lines: Vec<String>,
}

impl Observer for Hasher {
    fn after_step(&mut self, sim: &Simulation) -> Result<()> {
        let st = sim.state();
        if st.step.is_multiple_of(self.every) {
            self.lines.push(line(st));
        }
        Ok(())
    }
}

/// Runs `cfg` through the library's run loop (frame writes included, as `colony run`).
fn trace(cfg: &Config, every: u64) -> Vec<String> {
    let p = cfg.params().unwrap();
    let st = init::initial_state(cfg, &p).unwrap();
    let mut sim = Simulation::new(p, st).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let steps = cfg.total_steps().unwrap();
    let mut obs = Hasher {
        every,
        lines: vec![line(sim.state())],
    };
    run::run(cfg, &mut sim, dir.path(), steps, false, 1, &mut obs).unwrap();
    // The time series holds k_BT and the virial pressure: the observables, too.
    let ts = std::fs::read(dir.path().join(run::TIMESERIES)).unwrap();
    let mut h = Fnv::new();
    ts.iter().for_each(|&b| h.u64(b as u64));
    obs.lines.push(format!("timeseries {:016x}", h.0));
    obs.lines
}

fn check(name: &str, cfg: &str, every: u64) {
    let cfg = Config::from_toml_str(cfg).unwrap();
    let got = trace(&cfg, every).join("\n") + "\n";
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.txt"));
    if std::env::var_os("COLONY_GOLDEN_RECORD").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path).unwrap();
    for (k, (g, w)) in got.lines().zip(want.lines()).enumerate() {
        assert_eq!(
            g, w,
            "{name}: first difference at checkpoint {k} (step cells storage-hash physics-hash)"
        );
    }
    assert_eq!(
        got.lines().count(),
        want.lines().count(),
        "{name}: checkpoints"
    );
}

/// The default run (colony from one cell at the calibrated defaults), its first
/// 1.2 t·k_a: growth, divisions and apoptoses in an open box.
#[test]
fn default_colony_is_bit_identical() {
    check(
        "default",
        "[run]\nsteps = 120000\n[output]\ntrajectory_every = 20000\n",
        5000,
    );
}

/// A motile strip: periodic y, polarity diffusion and inheritance, motility force.
#[test]
fn motile_strip_is_bit_identical() {
    check(
        "motile-strip",
        r#"
[run]
steps = 6000
seed = 7
[model]
G = 17.8
epsilon = 2.0
v0 = 238.5
[geometry]
kind = "strip"
Ly = 10.0
[init]
kind = "band"
width = 6.0
density = 0.5
[output]
trajectory_every = 1500
"#,
        250,
    );
}

/// Bulk tissue under the Berendsen barostat: the box and all positions rescale.
#[test]
fn bulk_barostat_is_bit_identical() {
    check(
        "bulk-barostat",
        r#"
[run]
steps = 6000
seed = 3
[model]
G = 16.4
epsilon = 1.0
[geometry]
kind = "bulk"
Lx = 12.0
Ly = 12.0
[init]
kind = "fill"
density = 0.6
[barostat]
P0 = -0.5
beta_t = 1.0
t_p = 1.0
[output]
trajectory_every = 1500
"#,
        250,
    );
}
