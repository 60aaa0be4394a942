//! Shared by the GPU tests: a device or a clear skip, and simulations on either backend.

#![allow(dead_code)]

use colony_core::config::BackendKind;
use colony_core::{Config, Simulation};

/// Whether a Vulkan device (lavapipe will do) exists; without one the test is skipped,
/// unless COLONY_REQUIRE_GPU=1 (CI) makes it fail.
pub fn device() -> bool {
    colony_gpu::register();
    match colony_gpu::device() {
        Ok(d) => {
            eprintln!("GPU backend on {d}");
            true
        }
        Err(e) => {
            if std::env::var("COLONY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("COLONY_REQUIRE_GPU=1 but {e}");
            }
            eprintln!("skipped: {e}");
            false
        }
    }
}

pub fn config(toml: &str) -> Config {
    Config::from_toml_str(toml).unwrap()
}

pub fn sim(cfg: &Config, kind: BackendKind) -> Simulation {
    let mut c = cfg.clone();
    c.run.backend = kind;
    Simulation::from_config(&c).unwrap()
}

/// Mean and standard error of a series from `blocks` block means.
pub fn mean_err(x: &[f64], blocks: usize) -> (f64, f64) {
    let m = x.len() / blocks;
    let bm: Vec<f64> = (0..blocks)
        .map(|b| x[b * m..(b + 1) * m].iter().sum::<f64>() / m as f64)
        .collect();
    let mean = bm.iter().sum::<f64>() / blocks as f64;
    let var = bm.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    (mean, (var / blocks as f64).sqrt())
}

/// Linear size factor of the validation systems: COLONY_GPU_SCALE (default 1; the GPU
/// check script runs them larger on a real device).
pub fn scale() -> f64 {
    std::env::var("COLONY_GPU_SCALE")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| *s >= 1.0 && *s <= 20.0)
        .unwrap_or(1.0)
}

/// `toml` with every `{L:x}` replaced by x times [`scale`].
pub fn scaled(toml: &str) -> String {
    let mut out = String::new();
    let mut rest = toml;
    while let Some(i) = rest.find("{L:") {
        let j = i + rest[i..].find('}').expect("closing brace");
        let x: f64 = rest[i + 3..j].parse().expect("a length");
        out.push_str(&rest[..i]);
        out.push_str(&format!("{:.1}", x * scale()));
        rest = &rest[j + 1..];
    }
    out.push_str(rest);
    out
}

/// Storage indices of `st`'s particles in id order (the backends store them differently).
pub fn by_id(st: &colony_core::State) -> Vec<usize> {
    let mut ix: Vec<usize> = (0..st.particles.len()).collect();
    ix.sort_by_key(|&i| st.particles.id[i]);
    ix
}

/// Rounds positions and velocities to f32, which the device holds: both backends then
/// start from the same state, and what differs is the arithmetic's rounding.
pub fn round_to_f32(st: &mut colony_core::State) {
    for v in st
        .particles
        .pos
        .iter_mut()
        .chain(st.particles.vel.iter_mut())
    {
        *v = [v[0] as f32 as f64, v[1] as f32 as f64];
    }
}
