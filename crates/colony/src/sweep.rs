//! `colony sweep`: plan, run (locally or through SLURM), watch, collect and plot parameter sweeps.

use crate::slurm_args::SlurmArgs;
use anyhow::{Context, Result, bail};
use colony_sweep::local::{Event, LocalOptions};
use colony_sweep::point::{PointOptions, PointOutcome};
use colony_sweep::slurm::SlurmOptions;
use colony_sweep::status::Kind;
use colony_sweep::{PlotOptions, Spec, summary};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(subcommand)]
    cmd: SweepCmd,
}

#[derive(clap::Subcommand)]
enum SweepCmd {
    /// Make (or extend) a sweep directory from a spec: one directory per point with its config.
    Plan {
        /// Sweep spec (TOML): base config, [set], [axes], analysis.
        spec: PathBuf,
        /// The sweep directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run the pending points here, N at a time; finished points are skipped.
    Run {
        dir: PathBuf,
        /// Points at once (default: cores / threads per point).
        #[arg(long, short)]
        jobs: Option<usize>,
        /// Threads per point (default: the spec's `threads`).
        #[arg(long)]
        threads: Option<usize>,
        /// Also rerun points whose last attempt failed.
        #[arg(long)]
        retry_failed: bool,
    },
    /// Run one point (what `sweep run` and each SLURM array task call).
    RunPoint {
        dir: PathBuf,
        /// Point index (as in sweep.json) or point name.
        point: String,
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long)]
        retry_failed: bool,
    },
    /// Write an sbatch job array for the pending points and submit it.
    Slurm(SweepSlurmArgs),
    /// Show pending, queued, running, done and failed points.
    Status {
        dir: PathBuf,
        /// List every point, not only failed, damaged and running ones.
        #[arg(long)]
        all: bool,
        /// Exit with an error unless every point is done (naming those that are not).
        #[arg(long)]
        complete: bool,
    },
    /// One CSV row per point: parameters and scalar results (default DIR/results.csv).
    Collect {
        dir: PathBuf,
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit with an error unless every point is done (the table is written either way).
        #[arg(long)]
        complete: bool,
    },
    /// Phase diagram over two axes (default DIR/phase-diagram.png), or results columns
    /// against one axis with error bars (with --column, or when one axis varies; default
    /// DIR/sweep-AXIS.png).
    Plot {
        dir: PathBuf,
        /// Axis on x (a dotted parameter path, e.g. model.G).
        #[arg(long)]
        x: Option<String>,
        /// Axis on y of a phase diagram.
        #[arg(long)]
        y: Option<String>,
        /// Results column against x, one panel each (repeatable): a full name
        /// (phases.speed.value), without `.value`, or a unique last segment (speed, P_H).
        /// Default final_N.
        #[arg(long = "column", value_name = "COLUMN")]
        columns: Vec<String>,
        /// Log x axis (curves only).
        #[arg(long)]
        log_x: bool,
        /// Log y axes (curves only).
        #[arg(long)]
        log_y: bool,
        /// Fix another varying axis: PATH=VALUE (repeatable).
        #[arg(long = "where", value_name = "PATH=VALUE")]
        fixed: Vec<String>,
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// `colony sweep slurm`: the options it shares with `calibrate --slurm` and `paper --slurm`
/// (worded for sweep points), and those only it has.
#[derive(clap::Args)]
#[command(
    mut_arg("time", |a| a.help("Time limit per point (sbatch --time, e.g. 02:00:00)")),
    mut_arg("dry_run", |a| a.help("Only write the script(s) and print the sbatch command")),
)]
struct SweepSlurmArgs {
    dir: PathBuf,
    #[command(flatten)]
    shared: SlurmArgs,
    /// CPUs per array task (default: the spec's threads per point).
    #[arg(long)]
    cpus_per_task: Option<usize>,
    /// Memory per array task (sbatch --mem, e.g. 4G).
    #[arg(long)]
    mem: Option<String>,
    #[arg(long)]
    qos: Option<String>,
    /// At most this many array tasks at once.
    #[arg(long)]
    max_running: Option<usize>,
    #[arg(long)]
    job_name: Option<String>,
    /// Another #SBATCH option, verbatim (repeatable), e.g. --sbatch-arg=--constraint=avx2.
    #[arg(long = "sbatch-arg", allow_hyphen_values = true)]
    sbatch_arg: Vec<String>,
    /// Threads per point (default: cpus per task).
    #[arg(long)]
    threads: Option<usize>,
    #[arg(long)]
    retry_failed: bool,
    /// The colony binary the tasks run (default: this one; it must be visible on the nodes).
    #[arg(long)]
    colony: Option<PathBuf>,
    /// Submit with sbatch (the default).
    #[arg(long, conflicts_with = "dry_run")]
    submit: bool,
}

fn exe() -> Result<PathBuf> {
    std::env::current_exe().context("cannot find the path of this colony binary")
}

/// The sweep's plan, with the directory held shared: runners share the sweep (each point
/// has its own lock); a replan waits.
fn open_shared(dir: &std::path::Path) -> Result<(colony_sweep::Plan, colony_core::lock::DirLock)> {
    let plan = colony_sweep::Plan::load(dir)?;
    let lock = colony_core::lock::lock_dir_shared(dir)?;
    Ok((plan, lock))
}

pub fn run(a: SweepArgs) -> Result<()> {
    match a.cmd {
        SweepCmd::Plan { spec, out } => {
            let s = Spec::from_file(&spec)?;
            // (Re)planning rewrites sweep.json: not while runners work on the points.
            let _lock = colony_core::lock::lock_dir(&out)?;
            let r = colony_sweep::plan(&s, &out)?;
            let axes: Vec<String> = s
                .axes
                .iter()
                .map(|a| format!("{} ({} values)", a.path, a.values.len()))
                .collect();
            println!(
                "planned {} points over {} in {}",
                r.points,
                axes.join(" × "),
                out.display()
            );
            if r.kept > 0 {
                println!(
                    "kept {} existing points ({} done), added {}",
                    r.kept, r.kept_done, r.new_points
                );
            }
            Ok(())
        }
        SweepCmd::Run {
            dir,
            jobs,
            threads,
            retry_failed,
        } => {
            let (plan, _lock) = open_shared(&dir)?;
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            let jobs = jobs.unwrap_or(summary::default_jobs(threads, plan.threads, cores));
            let opts = LocalOptions {
                jobs,
                threads,
                retry_failed,
                exe: exe()?,
            };
            let total = plan.points.len();
            let mut finished = 0;
            let rep = colony_sweep::local::run_local(&dir, &opts, &mut |e| match e {
                Event::Started { name, .. } => eprintln!("start {name}"),
                Event::Done {
                    name,
                    status,
                    seconds,
                    ..
                } => {
                    finished += 1;
                    eprintln!("[{finished} this run] {name}: {status} in {seconds:.1} s");
                }
                Event::Failed { name, error, .. } => {
                    finished += 1;
                    eprintln!("[{finished} this run] {name}: FAILED: {error}");
                }
                Event::Busy { name, .. } => eprintln!("{name}: running elsewhere, skipped"),
            })?;
            println!(
                "{total} points: {} done now, {} were done, {} failed, {} skipped as failed before, {} running elsewhere",
                rep.done, rep.already_done, rep.failed, rep.skipped_failed, rep.busy
            );
            if rep.failed + rep.skipped_failed > 0 {
                bail!(
                    "{} points failed; `colony sweep status {}` shows why, --retry-failed runs them again",
                    rep.failed + rep.skipped_failed,
                    dir.display()
                );
            }
            Ok(())
        }
        SweepCmd::RunPoint {
            dir,
            point,
            threads,
            retry_failed,
        } => {
            let (plan, _lock) = open_shared(&dir)?;
            let index = plan.find(&point)?;
            let name = &plan.points[index].name;
            let opts = PointOptions {
                exe: exe()?,
                threads,
                retry_failed,
            };
            match colony_sweep::point::run_point(&dir, index, &opts)? {
                PointOutcome::Done {
                    attempt,
                    status,
                    simulated,
                } => {
                    let what = if simulated { "run" } else { "analysed" };
                    eprintln!("{name}: {status} ({what}, attempt {attempt})");
                }
                PointOutcome::AlreadyDone => eprintln!("{name}: already done"),
                PointOutcome::Busy => eprintln!("{name}: another process is running it; skipped"),
                PointOutcome::SkippedFailed(e) => {
                    bail!("{name} failed before ({e}); give --retry-failed to run it again")
                }
                PointOutcome::Failed {
                    attempt,
                    stage,
                    error,
                } => {
                    bail!("{name}: attempt {attempt} failed in {stage}: {error}")
                }
            }
            Ok(())
        }
        SweepCmd::Slurm(s) => {
            let exe = match s.colony {
                Some(p) => p,
                None => exe()?,
            };
            let opts = SlurmOptions {
                cpus_per_task: s.cpus_per_task,
                mem: s.mem,
                qos: s.qos,
                max_running: s.max_running,
                job_name: s.job_name,
                extra: s.sbatch_arg,
                threads: s.threads,
                retry_failed: s.retry_failed,
                ..s.shared.options(exe)
            };
            let _ = s.submit;
            let _lock = s
                .dir
                .is_dir()
                .then(|| colony_core::lock::lock_dir_shared(&s.dir))
                .transpose()?;
            let r = colony_sweep::slurm::submit(&s.dir, &opts)?;
            for n in &r.notes {
                eprintln!("note: {n}");
            }
            println!(
                "{} points to run; {} done, {} running, {} already queued, {} failed (not resubmitted without --retry-failed)",
                r.to_run, r.done, r.running, r.queued, r.failed_skipped
            );
            for sub in &r.submissions {
                match &sub.job_id {
                    Some(id) => println!(
                        "submitted job array {id}: {} tasks, script {}",
                        sub.points.len(),
                        sub.script
                    ),
                    None => println!(
                        "wrote {} ({} tasks), not submitted",
                        sub.script,
                        sub.points.len()
                    ),
                }
            }
            for c in &r.commands {
                println!("submit with: {c}");
            }
            Ok(())
        }
        SweepCmd::Status { dir, all, complete } => {
            let r = colony_sweep::status(&dir)?;
            let counts: Vec<String> = summary::status_counts(&r)
                .iter()
                .map(|(k, n)| format!("{n} {}", k.label()))
                .collect();
            println!(
                "{}: {} points: {}",
                r.name,
                r.points.len(),
                counts.join(", ")
            );
            if let Some(n) = &r.slurm_note {
                println!("note: {n}");
            }
            for p in &r.points {
                if all || summary::needs_attention(p.kind) {
                    println!(
                        "  [{}] {:<11} {}  (attempts {}) {}",
                        p.index,
                        p.kind.label(),
                        p.name,
                        p.attempts,
                        p.detail
                    );
                }
            }
            if complete {
                let left: Vec<String> = r
                    .points
                    .iter()
                    .filter(|p| p.kind != Kind::Done)
                    .map(|p| match p.kind {
                        Kind::Damaged | Kind::Failed => {
                            format!("{} ({}: {})", p.name, p.kind.label(), p.detail)
                        }
                        _ => format!("{} ({})", p.name, p.kind.label()),
                    })
                    .collect();
                incomplete(&dir, r.points.len(), &left)?;
            }
            Ok(())
        }
        SweepCmd::Collect { dir, out, complete } => {
            let t = colony_sweep::collect(&dir)?;
            let path = colony_sweep::collect::write_results(&dir, &t, out.as_deref())?;
            let (done, others) = summary::result_counts(&t);
            let others: Vec<String> = others.iter().map(|(k, n)| format!(", {n} {k}")).collect();
            println!(
                "{} rows ({done} done{}), {} columns: {}",
                t.rows.len(),
                others.concat(),
                t.columns.len(),
                path.display()
            );
            // Damaged points are named: their rows hold no results although they ran.
            let left: Vec<String> = summary::results_not_done(&t)
                .iter()
                .map(|p| match (p.state, p.error) {
                    ("damaged", Some(e)) => {
                        println!("  {}: {e}", p.name);
                        format!("{} ({e})", p.name)
                    }
                    ("failed", Some(e)) => format!("{} (failed: {e})", p.name),
                    (st, _) => format!("{} ({st})", p.name),
                })
                .collect();
            if complete {
                incomplete(&dir, t.rows.len(), &left)?;
            }
            Ok(())
        }
        SweepCmd::Plot {
            dir,
            x,
            y,
            columns,
            log_x,
            log_y,
            fixed,
            out,
        } => {
            let fixed = fixed
                .iter()
                .map(|w| {
                    w.split_once('=')
                        .map(|(p, v)| (p.trim().to_string(), v.trim().to_string()))
                        .with_context(|| {
                            format!("--where `{w}`: write PATH=VALUE, e.g. model.epsilon=1")
                        })
                })
                .collect::<Result<Vec<_>>>()?;
            let one_axis = y.is_none()
                && (!columns.is_empty()
                    || colony_sweep::plot1d::varying_axes(&colony_sweep::Plan::load(&dir)?).len()
                        == 1);
            if one_axis {
                return plot_curves(&dir, x, columns, fixed, log_x, log_y, out);
            }
            if log_x || log_y {
                bail!("--log-x and --log-y apply to curves (--column), not to a phase diagram");
            }
            let r = colony_sweep::plot(&dir, &PlotOptions { x, y, fixed, out })?;
            let counts: Vec<String> = r.counts.iter().map(|(p, n)| format!("{p}: {n}")).collect();
            println!(
                "phase diagram over ({}, {}): {} points at {} positions ({}) -> {}",
                r.x,
                r.y,
                r.points,
                r.positions,
                counts.join(", "),
                r.path.display()
            );
            for n in &r.notes {
                println!("note: {n}");
            }
            Ok(())
        }
    }
}

/// `colony sweep plot` over one axis: prints what was drawn, one line per panel.
fn plot_curves(
    dir: &std::path::Path,
    x: Option<String>,
    columns: Vec<String>,
    fixed: Vec<(String, String)>,
    log_x: bool,
    log_y: bool,
    out: Option<PathBuf>,
) -> Result<()> {
    let r = colony_sweep::plot_1d(
        dir,
        &colony_sweep::Plot1dOptions {
            x,
            columns,
            fixed,
            log_x,
            log_y,
            out,
        },
    )?;
    for p in &r.panels {
        let n: usize = p.curves.iter().map(|c| c.x.len()).sum();
        println!(
            "{} against {}: {} curve(s), {n} positions, error bars from {} -> {}",
            p.column,
            r.x,
            p.curves.len(),
            p.error_column
                .as_deref()
                .map_or("the replicas".to_string(), |c| format!(
                    "{c} and the replicas"
                )),
            r.path.display()
        );
    }
    for n in &r.notes {
        println!("note: {n}");
    }
    Ok(())
}

/// The error of `--complete` when points are not done.
fn incomplete(dir: &std::path::Path, total: usize, left: &[String]) -> Result<()> {
    if left.is_empty() {
        return Ok(());
    }
    let shown: Vec<&str> = left.iter().take(10).map(String::as_str).collect();
    bail!(
        "--complete: {} of {total} point(s) of {} are not done: {}{}",
        left.len(),
        dir.display(),
        shown.join(", "),
        if left.len() > 10 { ", ..." } else { "" }
    )
}
