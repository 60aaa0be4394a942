//! `colony run`.

use crate::progress::ProgressReporter;
use anyhow::{Result, bail};
use colony_core::run::{Observer, Progress, RunSummary};
use colony_runner::{Events, Request, Source};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct RunArgs {
    /// Config file (TOML); without it, the built-in default colony runs.
    pub config: Option<PathBuf>,
    /// Output directory [default: colony-out; with --restart DIR: DIR itself]. One that
    /// already holds a run is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the run already in --out (its trajectory, series, summary, analysis and plots).
    #[arg(long)]
    pub force: bool,
    /// Worker threads (results are identical for any number; 0: one per core).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub threads: usize,
    /// Random seed (overrides run.seed; recorded in config.toml and summary.json).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: Option<u32>,
    /// What runs the steps: cpu or gpu (overrides run.backend).
    #[arg(long, value_parser = parse_backend)]
    pub backend: Option<colony_core::config::BackendKind>,
    /// Override the run length in steps (counted from step 0, also on a restart).
    #[arg(long, allow_hyphen_values = true)]
    pub steps: Option<u64>,
    /// Continue the run in this directory (or start from the last complete frame of
    /// this GSD file). With --out X, DIR is left as it is and the continued run goes to X.
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// Let a restart change the physics ([model], [geometry], [barostat], run.dt) of the
    /// run it continues; each change and its step are recorded in summary.json.
    #[arg(long, requires = "restart")]
    pub allow_changes: bool,
}

/// `--seed`: an integer in 0..=2^32 − 1, said with the range when out of it.
pub fn parse_seed(s: &str) -> std::result::Result<u32, String> {
    match s.trim().parse::<i128>() {
        Ok(n) => u32::try_from(n).map_err(|_| {
            format!(
                "{n} is out of range: a seed is an integer in 0..={}",
                u32::MAX
            )
        }),
        Err(_) => {
            let digits = s.trim().trim_start_matches('-');
            let what = if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
                "is out of range"
            } else {
                "is not an integer"
            };
            Err(format!(
                "`{s}` {what}: a seed is an integer in 0..={}",
                u32::MAX
            ))
        }
    }
}

/// `--backend`: cpu or gpu.
pub fn parse_backend(s: &str) -> std::result::Result<colony_core::config::BackendKind, String> {
    use colony_core::config::BackendKind;
    match s {
        "cpu" => Ok(BackendKind::Cpu),
        "gpu" => Ok(BackendKind::Gpu),
        _ => Err(format!("`{s}`: the backends are cpu and gpu")),
    }
}

pub fn threads_or_default(t: usize) -> usize {
    if t == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        t
    }
}

/// Refuses `--threads` far above the machine's cores (a typo, or oversubscription).
pub fn check_threads(t: usize) -> Result<()> {
    let (max, cores) = colony_runner::thread_limit();
    if t > max {
        bail!(
            "--threads = {t}: at most {max} (four times the {cores} cores, or 64); 0 uses one per core"
        );
    }
    if t > cores {
        log::warn!("--threads {t} is more than the {cores} cores here: threads will share cores");
    }
    Ok(())
}

pub fn run(a: RunArgs) -> Result<()> {
    check_threads(a.threads)?;
    let threads = threads_or_default(a.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| run_in_pool(a, threads))
}

/// The progress bar, and the summary line when the run ends.
struct Cli {
    prog: ProgressReporter,
    threads: usize,
    out: PathBuf,
}

impl Observer for Cli {
    fn next_wanted(&self, step: u64) -> u64 {
        self.prog.next_wanted(step)
    }
    fn progress(&mut self, p: &Progress) {
        self.prog.progress(p);
    }
}

impl Events for Cli {
    fn ran(&mut self, s: &RunSummary) {
        self.prog.finish();
        let threads = self.threads;
        eprintln!(
            "{}: {} steps to t·k_a = {:.3}, {} cells, {:.2e} particle-steps/s on {threads} thread{}, {:.1} s; outputs in {}",
            s.status,
            s.final_step - s.start_step,
            s.t_ka_final,
            s.cells,
            s.particle_steps_per_s,
            if threads == 1 { "" } else { "s" },
            s.wall_time_s,
            self.out.display()
        );
        if let Some(m) = &s.message {
            eprintln!("{m}");
        }
    }
}

fn run_in_pool(a: RunArgs, threads: usize) -> Result<()> {
    let source = match a.restart {
        Some(from) => Source::Restart {
            from,
            config: a.config,
        },
        None => Source::New(Box::new(crate::load_config(a.config.as_ref())?)),
    };
    let req = Request {
        source,
        out: a.out,
        force: a.force,
        allow_changes: a.allow_changes,
        seed: a.seed,
        backend: a.backend,
        steps: a.steps,
    };
    let (job, mut sim, _lock) = colony_runner::prepare(&req)?.start()?;
    if let Some(d) = sim.backend_device() {
        eprintln!("backend: gpu on {}", d.describe());
        if d.cpu_implementation {
            log::warn!(
                "{} is a CPU implementation of Vulkan, not a GPU: the GPU backend runs on it many times slower (about 100× for the default colony) than --backend cpu",
                d.name
            );
        }
    }
    sim.set_isa(crate::bench::isa_from_env());
    let mut cli = Cli {
        prog: ProgressReporter::new(job.total, sim.state().step),
        threads,
        out: job.out.clone(),
    };
    let res = job.run(&mut sim, threads, true, &mut cli);
    cli.prog.finish();
    let done = res?;
    if job.cfg.measure.is_some() {
        let dir = job.out.join(colony_measure::observer::ANALYSIS_DIR);
        eprintln!(
            "measurements: {} files in {}",
            done.measurements.len(),
            dir.display()
        );
    }
    Ok(())
}
