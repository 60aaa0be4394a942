//! `colony run`.

use crate::progress::ProgressReporter;
use anyhow::{Context, Result, bail};
use colony_core::gsd_io::Trajectory;
use colony_core::run::{self, CONFIG, TRAJECTORY};
use colony_core::{Config, Simulation, init};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct RunArgs {
    /// Config file (TOML); without it, the built-in default colony runs.
    pub config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "colony-out")]
    pub out: PathBuf,
    /// Worker threads (results are identical for any number).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Random seed (overrides run.seed).
    #[arg(long)]
    pub seed: Option<u32>,
    /// Override the run length in steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Continue the run in this directory (or from the last frame of this GSD file).
    #[arg(long)]
    pub restart: Option<PathBuf>,
}

pub fn threads_or_default(t: usize) -> usize {
    if t == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        t
    }
}

pub fn run(a: RunArgs) -> Result<()> {
    let threads = threads_or_default(a.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| run_in_pool(a, threads))
}

fn run_in_pool(a: RunArgs, threads: usize) -> Result<()> {
    let (mut cfg, state, out, resume) = match &a.restart {
        Some(r) => {
            let (dir, traj) = if r.is_dir() {
                (r.clone(), r.join(TRAJECTORY))
            } else {
                (
                    r.parent().map_or(PathBuf::from("."), Path::to_path_buf),
                    r.clone(),
                )
            };
            let t = Trajectory::open(&traj)?;
            let cfg = match &a.config {
                Some(p) => Config::from_file(p)?,
                None if dir.join(CONFIG).exists() => Config::from_file(&dir.join(CONFIG))?,
                None => Config::from_toml_str(
                    &t.config()
                        .context("the trajectory holds no config; give one")?,
                )?,
            };
            let state = t.read(-1)?;
            let resume = r.is_dir();
            (
                cfg,
                Some(state),
                if resume { dir } else { a.out.clone() },
                resume,
            )
        }
        None => {
            let cfg = crate::load_config(a.config.as_ref())?;
            (cfg, None, a.out.clone(), false)
        }
    };
    if let Some(s) = a.seed {
        cfg.run.seed = s;
    }
    if let Some(n) = a.steps {
        cfg.run.steps = Some(n);
        cfg.run.duration = None;
    }
    let params = cfg.params()?;
    let total = cfg.total_steps()?;
    let state = match state {
        Some(s) => s,
        None => init::initial_state(&cfg, &params)?,
    };
    if resume && state.step >= total {
        bail!(
            "the run in {} is already at step {} of {total}; give --steps to extend it",
            out.display(),
            state.step
        );
    }
    let mut sim = Simulation::new(params, state)?;
    let mut prog = ProgressReporter::new(total);
    // In-run measurements when the config has a [measure] section; checked before the run.
    let mut measure = match cfg.measure {
        Some(_) => Some(colony_measure::MeasureObserver::new(
            &cfg,
            &sim,
            sim.state.step,
            total,
        )?),
        None => None,
    };
    let res = match measure.as_mut() {
        Some(m) => {
            let mut both = colony_measure::FanOut {
                first: &mut prog,
                second: m,
            };
            run::run(&cfg, &mut sim, &out, total, resume, threads, &mut both)
        }
        None => run::run(&cfg, &mut sim, &out, total, resume, threads, &mut prog),
    };
    prog.finish();
    let s = res?;
    if let Err(e) = crate::runplots::write(&out, sim.params.k_a, sim.params.dt, sim.params.kbt) {
        log::warn!("plots not written: {e:#}");
    }
    eprintln!(
        "{}: {} steps to t·k_a = {:.3}, {} cells, {:.2e} particle-steps/s on {} threads, {:.1} s; outputs in {}",
        s.status,
        s.final_step - s.start_step,
        s.t_ka_final,
        s.cells,
        s.particle_steps_per_s,
        threads,
        s.wall_time_s,
        out.display()
    );
    if let Some(m) = s.message {
        eprintln!("{m}");
    }
    if let Some(m) = measure {
        let dir = out.join(colony_measure::observer::ANALYSIS_DIR);
        let files = m.finish(&mut sim, &out).with_context(|| {
            format!(
                "the run finished, but its measurements for {} failed",
                dir.display()
            )
        })?;
        eprintln!("measurements: {} files in {}", files.len(), dir.display());
    }
    Ok(())
}
