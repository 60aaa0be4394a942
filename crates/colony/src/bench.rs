//! `colony bench`: particle-steps per second on bulk tissue with all forces on.

use anyhow::Result;
use colony_core::forces::Isa;
use colony_core::init;
use colony_runner::bench::{Timing, bench_config, box_too_small, cpu_model, time_steps};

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
fn check_box_size(n: usize, a: &BenchArgs, cfg: &colony_core::Config) -> Result<()> {
    let Some(b) = box_too_small(cfg, a.density) else {
        return Ok(());
    };
    anyhow::bail!(
        "--particles {n} at --density {}: the periodic box would be {:.2}σ wide, narrower than 3·(R_PP + skin) = {:.2}σ; give --particles >= {}{}",
        a.density,
        b.side,
        b.min_side,
        b.min_particles,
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
    *CHOSEN.get_or_init(|| {
        let (isa, why) = colony_runner::bench::isa_from_env();
        if let Some(w) = why {
            eprintln!("warning: {w}");
        }
        isa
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
            let mut best: Option<Timing> = None;
            for _ in 0..a.repeat {
                let r = pool.install(|| {
                    time_steps(
                        &params,
                        &state0,
                        a.backend,
                        isa_from_env(),
                        a.warmup,
                        a.steps,
                    )
                })?;
                // The device runs a step as one submission: it has no phase split.
                if !gpu {
                    let tm = &r.timers;
                    eprintln!(
                        "#   {} particles, {t} thread(s): forces(all) {:.0}%, forces(dissipative) {:.0}%, neighbour list {:.0}%, integrate {:.0}%, events {:.0}%, other {:.0}%",
                        r.particles,
                        100.0 * tm.forces_all / tm.total(),
                        100.0 * tm.forces_dissipative / tm.total(),
                        100.0 * tm.neighbor / tm.total(),
                        100.0 * tm.integrate / tm.total(),
                        100.0 * tm.events / tm.total(),
                        100.0 * tm.other / tm.total()
                    );
                }
                if best.as_ref().is_none_or(|b| r.seconds < b.seconds) {
                    best = Some(r);
                }
            }
            let b = best.expect("at least one repetition");
            println!(
                "{},{t},{},{:.3},{:.3e},{}",
                b.particles,
                a.steps,
                b.seconds,
                b.particle_steps_per_s(a.steps),
                b.neighbor_builds
            );
        }
    }
    Ok(())
}
