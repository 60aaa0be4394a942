//! `colony analyze`: the measurements of a saved run (MODEL.md section 8), written to
//! DIR/analysis-frames/ (beside the in-run DIR/analysis/, never over it).

use anyhow::{Context, Result};
use colony_measure::options::{KineticReference, ProfileKind, StressAssignment};
use colony_measure::{MeasureOptions, TrajectoryRequest};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// Run directory (with trajectory.gsd and config.toml) or a GSD file.
    pub input: PathBuf,
    /// Output directory (default: DIR/analysis-frames, beside the in-run DIR/analysis).
    /// A directory holding an in-run measurement is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write into --out even when it holds an in-run measurement (it is replaced).
    #[arg(long)]
    pub force: bool,
    /// First frame (negative counts from the end).
    #[arg(long, allow_hyphen_values = true)]
    pub from: Option<i64>,
    /// Last frame (negative counts from the end).
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<i64>,
    /// Use every n-th frame (at least 1).
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
    /// A TOML file whose [measure] table replaces the run's.
    #[arg(long)]
    pub measure: Option<PathBuf>,
    /// Profile window START,END in t·k_a (default: [measure].window, else the second half).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub window: Option<Vec<f64>>,
    /// Fit window START,END in t·k_a for speed and exponents (default: the profile window).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub fit_window: Option<Vec<f64>>,
    /// Bin width in σ.
    #[arg(long, allow_hyphen_values = true)]
    pub bin_width: Option<f64>,
    /// Blocks for the error bars.
    #[arg(long)]
    pub blocks: Option<usize>,
    /// Profiles: lab, front (strip), radial (colony).
    #[arg(long, value_delimiter = ',')]
    pub profiles: Option<Vec<String>>,
    /// Stress of a bin: "particle" (MODEL.md: W_i in its particle's bin) or "bond"
    /// (Irving–Kirkwood: each pair's virial spread along the pair).
    #[arg(long)]
    pub stress_assignment: Option<String>,
    /// Drop the zero-mean pair random forces from the virial (smaller error bars).
    #[arg(long)]
    pub no_virial_noise: bool,
    /// Kinetic stress about the global mean velocity instead of the bin's.
    #[arg(long)]
    pub global_kinetic: bool,
    /// Skip the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
    /// Worker threads.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

fn window(name: &str, v: &Option<Vec<f64>>) -> Result<Option<[f64; 2]>> {
    match v.as_deref() {
        None => Ok(None),
        Some([a, b]) => Ok(Some([*a, *b])),
        Some(w) => Err(anyhow::anyhow!(
            "--{name} takes START,END in t·k_a (two numbers), got {} value(s)",
            w.len()
        )),
    }
}

pub fn run(a: AnalyzeArgs) -> Result<()> {
    let threads = crate::runcmd::threads_or_default(a.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| run_in_pool(a))
}

fn run_in_pool(a: AnalyzeArgs) -> Result<()> {
    if a.stride == 0 {
        anyhow::bail!("--stride = 0: at least 1 (1 analyses every frame, n every n-th)");
    }
    let (dir, _) = colony_measure::trajectory::locate(&a.input)?;
    let out = match &a.out {
        Some(o) => o.clone(),
        None => colony_measure::trajectory::default_out(&a.input)?,
    };
    if colony_measure::trajectory::holds_in_run_analysis(&out) && !a.force {
        anyhow::bail!(
            "--out {} holds the run's in-run measurement: give another --out (the default is {}), or --force to replace it",
            out.display(),
            colony_measure::trajectory::FRAMES_ANALYSIS_DIR
        );
    }
    // Options: --measure file, else the run's [measure], then command-line overrides.
    let base = match &a.measure {
        Some(p) => {
            let cfg = colony_core::Config::from_file(p)?;
            Some(MeasureOptions::from_config(&cfg)?)
        }
        None => {
            let cfg_path = dir.join(colony_core::run::CONFIG);
            if cfg_path.exists() {
                Some(MeasureOptions::from_config(
                    &colony_core::Config::from_file(&cfg_path)?,
                )?)
            } else {
                None
            }
        }
    };
    let mut o = base.unwrap_or_default();
    if let Some(w) = window("window", &a.window)? {
        o.window = Some(w);
    }
    if let Some(w) = window("fit-window", &a.fit_window)? {
        o.fit_window = Some(w);
    }
    if let Some(b) = a.bin_width {
        o.bin_width = b;
    }
    if let Some(b) = a.blocks {
        o.blocks = b;
    }
    if let Some(p) = &a.profiles {
        let kinds = p
            .iter()
            .map(|s| {
                ProfileKind::from_name(s).ok_or_else(|| {
                    anyhow::anyhow!("unknown profile `{s}`: choose lab, front or radial")
                })
            })
            .collect::<Result<Vec<_>>>()?;
        o.profiles = Some(kinds);
    }
    if let Some(sa) = &a.stress_assignment {
        o.stress_assignment = StressAssignment::from_name(sa).ok_or_else(|| {
            anyhow::anyhow!("unknown --stress-assignment `{sa}`: choose particle or bond")
        })?;
    }
    if a.no_virial_noise {
        o.virial_noise = false;
    }
    if a.global_kinetic {
        o.kinetic_reference = KineticReference::Global;
    }
    if a.no_plots {
        o.plots = false;
    }
    o.validate()?;
    let req = TrajectoryRequest {
        from: a.from,
        to: a.to,
        stride: a.stride,
        options: Some(o),
        config: None,
    };
    let t0 = std::time::Instant::now();
    let (an, files) = colony_measure::analyze_and_write(&a.input, &req, Some(&out))
        .with_context(|| format!("analysing {}", a.input.display()))?;
    let u = &an.ctx.units;
    eprintln!(
        "analysed {} frame(s) in {:.1} s: phase {} ({}); {} files in {}",
        an.series.len(),
        t0.elapsed().as_secs_f64(),
        an.phase.phase.as_deref().unwrap_or("undecided"),
        an.phase.reason,
        files.len(),
        out.display()
    );
    if let Some(s) = &an.fits.speed {
        eprintln!(
            "expansion speed {:.5}{} {}",
            s.value,
            s.error.map_or(String::new(), |e| format!(" ± {e:.5}")),
            u.v_label
        );
    }
    for (p, b) in &an.profiles {
        if let Some(d) = b.as_ref().and_then(|b| b.max_deviation.as_ref()) {
            eprintln!(
                "{} traction balance: largest deviation {:.4} ± {:.4} {} at {:.2} σ ({:.1} errors at most)",
                p.kind.name(),
                d.value,
                d.error,
                u.stress_label,
                d.at,
                d.max_sigma
            );
        }
    }
    Ok(())
}
