//! The SLURM options that `colony sweep slurm`, `colony calibrate --slurm` and `colony paper
//! --slurm` share, written once and flattened into each command.
//!
//! The help texts are those of `calibrate` and `paper`; a command that words one otherwise
//! overrides it with `mut_arg` (its users' `--help` stays as it was). `calibrate` and
//! `paper` also make each of these options require their `--slurm` ([`requires_slurm`]).

use clap::Arg;
use colony_sweep::slurm::SlurmOptions;
use std::path::PathBuf;

#[derive(clap::Args, Clone, Debug, Default)]
pub struct SlurmArgs {
    /// SLURM time limit per run (sbatch --time).
    #[arg(long)]
    pub time: Option<String>,
    #[arg(long)]
    pub partition: Option<String>,
    #[arg(long)]
    pub account: Option<String>,
    /// Only write the SLURM scripts.
    #[arg(long)]
    pub dry_run: bool,
}

/// Where `calibrate` and `paper` run their runs: on this machine, `jobs` at once, or as
/// SLURM job arrays.
#[derive(clap::Args, Clone, Debug)]
pub struct Launch {
    /// Runs at once on this machine.
    #[arg(long, short, default_value_t = 2)]
    pub jobs: usize,
    /// Submit the runs as SLURM job arrays and return; call again when they are done to
    /// go on (the next stage, or the evaluation).
    #[arg(long)]
    pub slurm: bool,
    #[command(flatten)]
    pub slurm_options: SlurmArgs,
}

/// The ids of the [`SlurmArgs`] options.
const IDS: [&str; 4] = ["time", "partition", "account", "dry_run"];

/// For `Command::mut_args`: the shared options require the command's `--slurm` flag.
pub fn requires_slurm(a: Arg) -> Arg {
    if IDS.contains(&a.get_id().as_str()) {
        a.requires("slurm")
    } else {
        a
    }
}

impl SlurmArgs {
    /// The sweep's SLURM options with these set and the rest at their defaults; `exe` is
    /// the colony binary the tasks run.
    pub fn options(&self, exe: PathBuf) -> SlurmOptions {
        SlurmOptions {
            time: self.time.clone(),
            partition: self.partition.clone(),
            account: self.account.clone(),
            dry_run: self.dry_run,
            exe,
            ..Default::default()
        }
    }
}

/// `--jobs` of `calibrate` and `paper`: runs at once on this machine, 1..=1024.
pub fn check_jobs(jobs: usize) -> anyhow::Result<()> {
    if jobs == 0 || jobs > 1024 {
        anyhow::bail!("--jobs {jobs}: must be in 1..=1024");
    }
    Ok(())
}
