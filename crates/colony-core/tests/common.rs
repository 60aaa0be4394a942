#![allow(dead_code)]
//! Helpers shared by the physics tests.

use colony_core::{Config, Simulation, init};

pub fn config(toml: &str) -> Config {
    Config::from_toml_str(toml).expect("test config parses")
}

pub fn sim(cfg: &Config) -> Simulation {
    let p = cfg.params().expect("test config is valid");
    let st = init::initial_state(cfg, &p).expect("initial state");
    Simulation::new(p, st).expect("simulation")
}

pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
        .install(f)
}

pub fn momentum(s: &Simulation) -> [f64; 2] {
    let m = s.params().mass;
    s.state()
        .particles
        .vel
        .iter()
        .fold([0.0, 0.0], |a, v| [a[0] + m * v[0], a[1] + m * v[1]])
}
