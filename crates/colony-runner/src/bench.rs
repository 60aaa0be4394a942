//! `colony bench`: the benchmark tissue, its box check, one timed measurement, and the
//! machine facts the table is headed with (CPU model, pair kernel).

use colony_core::backend::Timers;
use colony_core::config::{BackendKind, GeometryKind, InitKind};
use colony_core::forces::Isa;
use colony_core::{Config, Params, Simulation, State};
use std::time::Instant;

/// The benchmark tissue: a periodic box at `density` (cells/σ², two particles a cell),
/// default parameters (ε* = 2, G* = 16.4), growth, division, apoptosis, both thermostats
/// and motility v0* = 10 on.
pub fn bench_config(n_particles: usize, density: f64) -> Config {
    let mut cfg = Config::default();
    let area = n_particles as f64 / (2.0 * density);
    cfg.geometry.kind = GeometryKind::Bulk;
    cfg.geometry.lx = area.sqrt();
    cfg.geometry.ly = area.sqrt();
    cfg.init.kind = InitKind::Fill;
    cfg.init.density = density;
    cfg.model.v0 = 10.0;
    cfg
}

/// A benchmark box narrower than the interaction range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxTooSmall {
    /// The box side, σ.
    pub side: f64,
    /// 3·(R_PP + skin), σ.
    pub min_side: f64,
    /// The fewest particles whose box at `density` is wide enough.
    pub min_particles: usize,
}

/// Whether the periodic box of `cfg` (a [`bench_config`] at `density`) is narrower than
/// 3·(R_PP + skin); `None` when it is wide enough, or when the config has another error
/// (reported by `cfg.params()` in its own terms).
pub fn box_too_small(cfg: &Config, density: f64) -> Option<BoxTooSmall> {
    // The interaction range, from the same config in a box surely large enough.
    let mut probe = cfg.clone();
    probe.geometry.lx = 1e3;
    probe.geometry.ly = 1e3;
    let p = probe.params().ok()?;
    let min_side = 3.0 * (p.r_pp + p.skin);
    let side = cfg.geometry.lx;
    (side < min_side).then(|| BoxTooSmall {
        side,
        min_side,
        min_particles: (2.0 * density * min_side * min_side).ceil() as usize,
    })
}

/// One timed measurement: `steps` steps after `warmup` untimed ones.
#[derive(Clone, Debug)]
pub struct Timing {
    pub seconds: f64,
    /// Particles when the timed steps started.
    pub particles: usize,
    pub neighbor_builds: u64,
    /// The phases of the timed steps (all zero on a device backend, which runs a step as
    /// one submission).
    pub timers: Timers,
}

impl Timing {
    pub fn particle_steps_per_s(&self, steps: u64) -> f64 {
        self.particles as f64 * steps as f64 / self.seconds
    }
}

/// Times `steps` steps of `state0` on `backend` with the pair kernel `isa`, in the current
/// rayon pool.
pub fn time_steps(
    params: &Params,
    state0: &State,
    backend: BackendKind,
    isa: Isa,
    warmup: u64,
    steps: u64,
) -> colony_core::Result<Timing> {
    let mut sim = Simulation::with_kind(params.clone(), state0.clone(), backend)?;
    sim.set_isa(isa);
    // advance: a device backend keeps the state on the device throughout.
    sim.advance(warmup)?;
    let b0 = sim.stats().neighbor_builds;
    sim.reset_timers();
    let particles = sim.state().particles.len();
    let t0 = Instant::now();
    sim.advance(steps)?;
    let seconds = t0.elapsed().as_secs_f64();
    let stats = sim.stats();
    Ok(Timing {
        seconds,
        particles,
        neighbor_builds: stats.neighbor_builds - b0,
        timers: stats.timers,
    })
}

/// The CPU model, where the system says it.
pub fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("model name"))?;
    Some(line.split(':').nth(1)?.trim().to_string())
}

/// The pair kernel `name` asks for (the value of `COLONY_ISA`): that one when this CPU
/// runs it, else the fastest it runs with why `name` was not taken. A speed choice only:
/// every kernel gives the same bits.
pub fn isa_named(name: Option<&str>) -> (Isa, Option<String>) {
    match name {
        None => (Isa::detect(), None),
        Some(name) => match Isa::from_name(name) {
            Some(isa) => (isa, None),
            None => {
                let avail: Vec<_> = Isa::available().iter().map(|i| i.name()).collect();
                (
                    Isa::detect(),
                    Some(format!(
                        "COLONY_ISA={name} ignored: this CPU runs {}",
                        avail.join(", ")
                    )),
                )
            }
        },
    }
}

/// [`isa_named`] of the `COLONY_ISA` environment variable.
pub fn isa_from_env() -> (Isa, Option<String>) {
    isa_named(std::env::var("COLONY_ISA").ok().as_deref())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bench_box_holds_the_particles_at_the_density() {
        let c = bench_config(20_000, 0.6);
        let area = c.geometry.lx * c.geometry.ly;
        assert!((area * 2.0 * 0.6 - 20_000.0).abs() < 1e-6);
        assert_eq!(c.geometry.kind, GeometryKind::Bulk);
        assert_eq!(c.model.v0, 10.0);
        assert!(box_too_small(&c, 0.6).is_none());
    }

    #[test]
    fn a_box_narrower_than_the_range_names_the_fewest_particles() {
        let c = bench_config(8, 0.6);
        let b = box_too_small(&c, 0.6).expect("8 particles make a tiny box");
        assert!(b.side < b.min_side);
        // The suggested count makes a box at least as wide.
        let ok = bench_config(b.min_particles, 0.6);
        assert!(ok.geometry.lx >= b.min_side - 1e-9, "{b:?}");
        assert!(box_too_small(&ok, 0.6).is_none());
    }

    #[test]
    fn an_unknown_kernel_falls_back_with_a_reason() {
        assert_eq!(isa_named(None), (Isa::detect(), None));
        let (isa, why) = isa_named(Some("reference"));
        assert_eq!((isa.name(), why), ("reference", None));
        let (isa, why) = isa_named(Some("z80"));
        assert_eq!(isa, Isa::detect());
        assert!(
            why.unwrap()
                .starts_with("COLONY_ISA=z80 ignored: this CPU runs ")
        );
    }

    #[test]
    fn timing_counts_the_timed_steps_only() {
        let cfg = bench_config(400, 0.6);
        let p = cfg.params().unwrap();
        let st = colony_core::init::initial_state(&cfg, &p).unwrap();
        let t = time_steps(&p, &st, BackendKind::Cpu, Isa::Reference, 2, 3).unwrap();
        assert_eq!(t.particles, st.particles.len());
        assert!(t.seconds > 0.0 && t.timers.total() > 0.0, "{t:?}");
        assert!(t.particle_steps_per_s(3) > 0.0);
    }
}
