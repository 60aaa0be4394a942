//! `colony bench`: particle-steps per second on bulk tissue with all forces on.

use anyhow::Result;
use colony_core::forces::Isa;
use colony_core::{Config, Simulation, init};
use std::time::Instant;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Particle counts to time.
    #[arg(long, value_delimiter = ',', default_values_t = [20_000usize, 200_000])]
    pub particles: Vec<usize>,
    /// Thread counts to time (each at least 1).
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2])]
    pub threads: Vec<usize>,
    /// Timed steps per measurement (at least 1).
    #[arg(long, default_value_t = 300)]
    pub steps: u64,
    /// Untimed warm-up steps.
    #[arg(long, default_value_t = 100)]
    pub warmup: u64,
    /// Cell density of the bulk tissue (cells/σ²); the default is about the homeostatic
    /// density ρ_H measured by `colony bulk` at the default parameters (0.60 at ε* = 2).
    #[arg(long, default_value_t = 0.6)]
    pub density: f64,
    /// Neighbour-list skin in σ (default: that of `run.skin`).
    #[arg(long)]
    pub skin: Option<f64>,
    /// Timed repetitions per measurement; the table reports the fastest (the least
    /// disturbed by other load on the machine).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// What runs the steps: cpu or gpu (with gpu, --threads sets only the host's pool).
    #[arg(long, value_parser = crate::runcmd::parse_backend, default_value = "cpu")]
    pub backend: colony_core::config::BackendKind,
}

/// The device of the GPU backend, or why there is none.
fn gpu_device() -> Result<String> {
    #[cfg(feature = "gpu")]
    {
        Ok(colony_gpu::device()?)
    }
    #[cfg(not(feature = "gpu"))]
    {
        anyhow::bail!("--backend gpu: this colony was built without the gpu feature")
    }
}

/// The CPU model, where the system says it.
fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("model name"))?;
    Some(line.split(':').nth(1)?.trim().to_string())
}

/// The benchmark tissue: a periodic box at `density`, default parameters (ε* = 2,
/// G* = 16.4), growth, division, apoptosis, both thermostats and motility v0* = 10 on.
pub fn bench_config(n_particles: usize, density: f64) -> Config {
    let mut cfg = Config::default();
    let area = n_particles as f64 / (2.0 * density);
    cfg.geometry.kind = colony_core::config::GeometryKind::Bulk;
    cfg.geometry.lx = area.sqrt();
    cfg.geometry.ly = area.sqrt();
    cfg.init.kind = colony_core::config::InitKind::Fill;
    cfg.init.density = density;
    cfg.model.v0 = 10.0;
    cfg
}

/// Refuses what would time nothing or print NaN, naming the option and its range.
fn check(a: &BenchArgs) -> Result<()> {
    if a.steps == 0 {
        anyhow::bail!("--steps = 0: at least 1 timed step per measurement");
    }
    if let Some(&t) = a.threads.iter().find(|&&t| t == 0) {
        anyhow::bail!(
            "--threads = {t}: each thread count is at least 1 (a number of worker threads)"
        );
    }
    for &t in &a.threads {
        crate::runcmd::check_threads(t)?;
    }
    if let Some(&n) = a.particles.iter().find(|&&n| n < 2) {
        anyhow::bail!("--particles = {n}: at least 2 particles (one cell)");
    }
    if !(a.density.is_finite() && a.density > 0.0 && a.density <= 1.2) {
        anyhow::bail!(
            "--density = {}: 0 < density <= 1.2 cells/σ² (the bulk tissue of the benchmark)",
            a.density
        );
    }
    Ok(())
}

/// The benchmark's periodic box holds `n` particles at `--density`: too few make a box
/// narrower than the interaction range, which is said in the options' terms (the
/// smallest --particles), not as the config field the box size lands in.
fn check_box_size(n: usize, a: &BenchArgs, cfg: &Config) -> Result<()> {
    // The interaction range, from the same config in a box surely large enough.
    let mut probe = cfg.clone();
    probe.geometry.lx = 1e3;
    probe.geometry.ly = 1e3;
    let p = match probe.params() {
        Ok(p) => p,
        // Other errors are reported with their option below.
        Err(_) => return Ok(()),
    };
    let lmin = 3.0 * (p.r_pp + p.skin);
    let side = cfg.geometry.lx;
    if side >= lmin {
        return Ok(());
    }
    let n_min = (2.0 * a.density * lmin * lmin).ceil() as usize;
    anyhow::bail!(
        "--particles {n} at --density {}: the periodic box would be {side:.2}σ wide, narrower than 3·(R_PP + skin) = {lmin:.2}σ; give --particles >= {n_min}{}",
        a.density,
        if a.skin.is_some() {
            " or a smaller --skin"
        } else {
            ""
        }
    )
}

/// The pair kernel: the fastest this CPU runs, unless `COLONY_ISA` names another one it
/// runs (`reference`, `baseline`, `avx2`, `avx512`). A speed choice only: every kernel
/// gives the same bits.
pub fn isa_from_env() -> Isa {
    static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
    *CHOSEN.get_or_init(|| match std::env::var("COLONY_ISA") {
        Ok(name) => Isa::from_name(&name).unwrap_or_else(|| {
            let avail: Vec<_> = Isa::available().iter().map(|i| i.name()).collect();
            eprintln!(
                "warning: COLONY_ISA={name} ignored: this CPU runs {}",
                avail.join(", ")
            );
            Isa::detect()
        }),
        Err(_) => Isa::detect(),
    })
}

pub fn run(a: BenchArgs) -> Result<()> {
    check(&a)?;
    println!(
        "# colony {} bench: bulk tissue at {} cells/σ², growth+ELJ+DPD+substrate+motility+events, Δt = 1e-3",
        colony_core::VERSION,
        a.density
    );
    println!(
        "# machine: {}, {} logical CPUs available; pair kernel: {} (override with COLONY_ISA={})",
        cpu_model().unwrap_or_else(|| std::env::consts::ARCH.to_string()),
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        isa_from_env().name(),
        Isa::available()
            .iter()
            .map(|i| i.name())
            .collect::<Vec<_>>()
            .join("|"),
    );
    let gpu = a.backend == colony_core::config::BackendKind::Gpu;
    if gpu {
        println!("# backend: gpu on {}", gpu_device()?);
    }
    println!("particles,threads,steps,seconds,particle_steps_per_s,neighbor_builds");
    for &n in &a.particles {
        let mut cfg = bench_config(n, a.density);
        if let Some(skin) = a.skin {
            cfg.run.skin = skin;
        }
        check_box_size(n, &a, &cfg)?;
        // Errors name the benchmark's options, not the config fields they set.
        let params = cfg.params().map_err(|e| {
            anyhow::anyhow!(
                "--particles {n} at --density {}{}: {e}",
                a.density,
                a.skin.map_or(String::new(), |s| format!(" and --skin {s}"))
            )
        })?;
        let state0 = init::initial_state(&cfg, &params)?;
        for &t in &a.threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let mut best: Option<(f64, usize, u64)> = None;
            for _ in 0..a.repeat {
                let r = pool.install(|| -> Result<(f64, usize, u64)> {
                    let mut sim =
                        Simulation::with_kind(params.clone(), state0.clone(), a.backend)?;
                    sim.set_isa(isa_from_env());
                    // advance: a device backend keeps the state on the device throughout.
                    sim.advance(a.warmup)?;
                    let b0 = sim.stats().neighbor_builds;
                    sim.reset_timers();
                    let np = sim.state().particles.len();
                    let t0 = Instant::now();
                    sim.advance(a.steps)?;
                    let tm = sim.stats().timers;
                    // The device runs a step as one submission: it has no phase split.
                    if !gpu {
                        eprintln!(
                        "#   {np} particles, {t} thread(s): forces(all) {:.0}%, forces(dissipative) {:.0}%, neighbour list {:.0}%, integrate {:.0}%, events {:.0}%, other {:.0}%",
                        100.0 * tm.forces_all / tm.total(),
                        100.0 * tm.forces_dissipative / tm.total(),
                        100.0 * tm.neighbor / tm.total(),
                        100.0 * tm.integrate / tm.total(),
                        100.0 * tm.events / tm.total(),
                        100.0 * tm.other / tm.total()
                    );
                    }
                    Ok((t0.elapsed().as_secs_f64(), np, sim.stats().neighbor_builds - b0))
                })?;
                if best.is_none_or(|b| r.0 < b.0) {
                    best = Some(r);
                }
            }
            let (secs, np, builds) = best.expect("at least one repetition");
            println!(
                "{np},{t},{},{secs:.3},{:.3e},{builds}",
                a.steps,
                np as f64 * a.steps as f64 / secs
            );
        }
    }
    Ok(())
}
