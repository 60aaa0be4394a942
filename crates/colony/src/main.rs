//! `colony`: simulate growing cell colonies on a substrate and measure their mechanics.

mod analyze;
mod bench;
mod bulk;
mod calibrate;
mod movie;
mod paper;
mod progress;
mod runcmd;
mod slurm_args;
mod sweep;
mod theory;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "colony",
    version,
    about = "Growing two-particle-cell colonies: simulation, measurement, theory"
)]
struct Cli {
    /// More log output (-v info, -vv debug).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a simulation (built-in default: a small 2D colony from one cell).
    Run(runcmd::RunArgs),
    /// Print a commented example config: strip, colony, bulk or motile.
    Example {
        /// strip | colony | bulk | motile
        name: String,
    },
    /// Throughput benchmark on bulk tissue (particle-steps per second).
    Bench(bench::BenchArgs),
    /// Measure a saved run: profiles, traction balance, fronts, exponents, phase; writes DIR/analysis-frames/.
    Analyze(analyze::AnalyzeArgs),
    /// Parameter sweeps: plan, run locally or through SLURM, status, collect, plot.
    Sweep(sweep::SweepArgs),
    /// Bulk tissue properties: P_H, ρ_H, growth response κ, λ (fixed-area and barostat runs).
    Bulk(bulk::BulkArgs),
    /// Continuum-theory predictions from bulk.json, overlaid on a run's analysis.
    Theory(theory::TheoryArgs),
    /// Calibrate unstated parameters against targets (grid, surrogate refinement, replicas).
    Calibrate(calibrate::CalibrateArgs),
    /// The paper's figures with their claims checked: list, FIG... [--scale], report DIR.
    Paper(paper::PaperArgs),
    /// A movie of a run (MP4 with ffmpeg on the PATH, else GIF), coloured by age, pressure or polarity.
    Movie(movie::MovieArgs),
}

pub const EXAMPLES: [(&str, &str); 4] = [
    ("colony", include_str!("../configs/colony.toml")),
    ("strip", include_str!("../configs/strip.toml")),
    ("bulk", include_str!("../configs/bulk.toml")),
    ("motile", include_str!("../configs/motile.toml")),
];

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`colony paper list | head`)
    // would panic; with the default action the process ends quietly, like other tools.
    #[cfg(unix)]
    // SAFETY: called first thing, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    #[cfg(feature = "gpu")]
    colony_gpu::register();
    // Mesa's Vulkan drivers complain on stderr without XDG_RUNTIME_DIR (three lines on a
    // successful run); a private one is set for this process where it is unset.
    #[cfg(feature = "gpu")]
    // SAFETY: still single-threaded here (argument parsing starts no thread).
    let runtime_dir = unsafe { colony_gpu::ensure_runtime_dir() };
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    // Plain sentences ("warning: ..."), no timestamps: these lines are read by people.
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format(|f, r| {
            use std::io::Write;
            let l = match r.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                log::Level::Info => "info",
                _ => "debug",
            };
            writeln!(f, "{l}: {}", r.args())
        })
        .init();
    #[cfg(feature = "gpu")]
    if let Some(d) = runtime_dir {
        log::info!(
            "XDG_RUNTIME_DIR was unset: set to {} for the Vulkan driver",
            d.display()
        );
    }
    let res = match cli.cmd {
        Cmd::Run(a) => runcmd::run(a),
        Cmd::Example { name } => match EXAMPLES.iter().find(|(n, _)| *n == name) {
            Some((_, text)) => {
                print!("{text}");
                Ok(())
            }
            None => Err(anyhow::anyhow!(
                "unknown example `{name}`: choose one of {}",
                EXAMPLES
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
        },
        Cmd::Bench(a) => bench::run(a),
        Cmd::Analyze(a) => analyze::run(a),
        Cmd::Sweep(a) => sweep::run(a),
        Cmd::Bulk(a) => bulk::run(a),
        Cmd::Theory(a) => theory::run(a),
        Cmd::Calibrate(a) => calibrate::run(a),
        Cmd::Paper(a) => paper::run(a),
        Cmd::Movie(a) => movie::run(a),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Parses a config file, or the built-in default when none is given.
pub fn load_config(path: Option<&PathBuf>) -> anyhow::Result<colony_core::Config> {
    Ok(match path {
        Some(p) => colony_core::Config::from_file(p)?,
        None => colony_core::Config::from_toml_str(EXAMPLES[0].1)?,
    })
}
