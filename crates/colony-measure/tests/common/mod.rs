//! Helpers shared by the integration tests.
#![allow(dead_code)]

use colony_core::geometry::SimBox;
use colony_core::state::NewCell;
use colony_core::{Config, Params, Simulation, State};

/// A config from TOML text, simulation units unless the text says otherwise.
pub fn config(text: &str) -> Config {
    Config::from_toml_str(text).expect("test config parses")
}

pub fn params(text: &str) -> Params {
    config(text).params().expect("test config is valid")
}

/// A state of cells given as particle pairs, at rest.
pub fn state_of(bx: SimBox, cells: &[([f64; 2], [f64; 2])]) -> State {
    let mut st = State::new(bx);
    for &(a, b) in cells {
        st.add_cell(NewCell::at_rest(bx.wrap(a), bx.wrap(b)))
            .expect("cell added");
    }
    st
}

/// Particle sites of a triangular lattice of spacing `a`: `nx` per row, `ny` rows, row
/// spacing a·√3/2, odd rows shifted by a/2, starting at `origin`.
pub fn triangular(a: f64, nx: usize, ny: usize, origin: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
    let b = a * 3f64.sqrt() / 2.0;
    (0..ny)
        .map(|j| {
            let shift = if j % 2 == 1 { 0.5 * a } else { 0.0 };
            (0..nx)
                .map(|i| [origin[0] + i as f64 * a + shift, origin[1] + j as f64 * b])
                .collect()
        })
        .collect()
}

/// Cells of neighbouring sites along each row (nx must be even).
pub fn pair_rows(rows: &[Vec<[f64; 2]>]) -> Vec<([f64; 2], [f64; 2])> {
    rows.iter()
        .flat_map(|r| r.chunks(2).filter(|c| c.len() == 2).map(|c| (c[0], c[1])))
        .collect()
}

/// A simulation with forces brought up to date.
pub fn prepared(p: Params, st: State) -> Simulation {
    let mut sim = Simulation::new(p, st).expect("simulation");
    sim.prepare().expect("prepare");
    sim
}

/// A small deterministic generator for test data.
pub struct Lcg(pub u64);
impl Lcg {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}
