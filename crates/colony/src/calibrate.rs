//! `colony calibrate SPEC`: search unstated parameters against run and bulk targets (grid,
//! then surrogate refinement, then replicas of the best point), through the sweep machinery.
//! A spec with `[screen]` instead runs a Latin hypercube and ranks every searched knob by
//! its partial rank correlation with each target.

use crate::slurm_args::{self, Launch};
use anyhow::{Context, Result, bail};
use colony_calibrate::screen_report::ScreenReport;
use colony_calibrate::{CalSpec, Outcome, Progress, Runner, calibrate};
use std::path::PathBuf;

#[derive(clap::Args)]
#[command(
    mut_args(slurm_args::requires_slurm),
    mut_arg("dry_run", |a| a.help("Only write the SLURM scripts (with --slurm)")),
)]
pub struct CalibrateArgs {
    /// Calibration spec (TOML): [search], [set], [refine] or [screen], [[target]] (see the README).
    pub spec: PathBuf,
    /// Output directory; calling again with the same spec continues where it stopped.
    #[arg(long, default_value = "calibration")]
    pub out: PathBuf,
    #[command(flatten)]
    pub launch: Launch,
    /// No per-run progress lines.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(a: CalibrateArgs) -> Result<()> {
    slurm_args::check_jobs(a.launch.jobs)?;
    if a.out.exists() && !a.out.is_dir() {
        bail!(
            "--out {}: is a file, not a directory; give a new directory (or the one this calibration started in)",
            a.out.display()
        );
    }
    let spec = CalSpec::from_file(&a.spec)?;
    let exe = std::env::current_exe().context("cannot find the path of this colony binary")?;
    let runner = if a.launch.slurm {
        Runner::Slurm(Box::new(a.launch.slurm_options.options(exe)))
    } else {
        Runner::Local {
            jobs: a.launch.jobs,
            exe,
        }
    };
    // One writer per calibration directory, for the whole command.
    let _lock = colony_core::lock::lock_dir(&a.out)?;
    let quiet = a.quiet;
    let t0 = std::time::Instant::now();
    let mut on = |p: Progress| match p {
        Progress::Stage {
            round,
            new_points,
            what,
        } => eprintln!(
            "[{:>6.0} s] round {round} ({what}): {new_points} new run(s) per target",
            t0.elapsed().as_secs_f64()
        ),
        Progress::Point { target, event } if !quiet => {
            eprintln!("[{:>6.0} s] {target}: {event}", t0.elapsed().as_secs_f64())
        }
        Progress::Point { .. } => {}
    };
    match calibrate(&spec, &a.out, &runner, &mut on)? {
        Outcome::Waiting { pending, note } => {
            println!(
                "{pending} run(s) not finished yet{}; run the same command again when they are",
                if note.is_empty() {
                    String::new()
                } else {
                    format!(" ({note})")
                }
            );
        }
        Outcome::Screened(r) => print_screen(&r, &a.out),
        Outcome::Done(r) => {
            println!(
                "calibration `{}`: best point c{:03} (loss {:.3}), {} candidates, {} runs, {:.0} CPU s",
                r.name, r.best_candidate, r.loss, r.candidates, r.runs, r.cpu_s
            );
            for p in &r.parameters {
                println!(
                    "  {} = {}   (compatible {} .. {}, searched {} .. {})",
                    p.path, p.value, p.compatible[0], p.compatible[1], p.searched[0], p.searched[1]
                );
            }
            for t in &r.targets {
                let v = if t.phases.is_empty() {
                    match (t.measured.value, t.measured.error) {
                        (Some(v), Some(e)) => format!("{v:.4} ± {e:.4}"),
                        _ => "no value".into(),
                    }
                } else {
                    t.phases.join(", ")
                };
                println!(
                    "  target {}: {} = {v}  z = {:.2}  {}",
                    t.name,
                    t.observable,
                    t.z,
                    if t.met { "met" } else { "NOT met" }
                );
            }
            if let Some((id, why)) = r.invalid.first() {
                println!(
                    "  {} point(s) invalid (a target without a value; never chosen), e.g. c{id:03}: {why}; all in points.csv",
                    r.invalid.len()
                );
            }
            for e in &r.plot_errors {
                eprintln!("warning: plot not drawn: {e}");
            }
            println!(
                "{}; results in {}/calibration.json, points.csv, plots/",
                if r.all_met {
                    "every target met"
                } else {
                    "not every target met"
                },
                a.out.display()
            );
        }
    }
    Ok(())
}

/// Knobs listed per target; the rest are in screen-ranking.csv.
const TOP: usize = 10;

fn print_screen(r: &ScreenReport, out: &std::path::Path) {
    println!(
        "screening `{}`: {} points (Latin hypercube, seed {}), {} knobs",
        r.name,
        r.points,
        r.seed,
        r.knobs.len()
    );
    let w = r
        .knobs
        .iter()
        .map(|k| k.chars().count())
        .max()
        .unwrap_or(4)
        .max(4);
    let f = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:+.3}"));
    for t in &r.targets {
        println!(
            "  target {} ({}): {} of {} points with a value",
            t.name, t.observable, t.n, r.points
        );
        if let Some(n) = &t.note {
            println!("    {n}");
        }
        if let Some((id, why)) = t.missing.first() {
            println!(
                "    {} point(s) without a value, e.g. c{id:03}: {why}",
                t.missing.len()
            );
        }
        println!(
            "    rank  {:<w$}  {:>7}  {:>8}  {:>8}",
            "knob", "PRCC", "t", "Spearman"
        );
        for k in t.knobs.iter().take(TOP) {
            let tt = k.t.map_or("n/a".to_string(), |v| format!("{v:.2}"));
            println!(
                "    {:>4}  {:<w$}  {:>7}  {:>7}{}  {:>8}",
                k.rank,
                k.knob,
                f(k.prcc),
                tt,
                if k.significant { "*" } else { " " },
                f(k.spearman)
            );
        }
        if t.knobs.len() > TOP {
            println!("    ... {} more in screen-ranking.csv", t.knobs.len() - TOP);
        }
    }
    println!("  * |t| > 2: significant");
    for e in &r.plot_errors {
        eprintln!("warning: plot not drawn: {e}");
    }
    println!(
        "results in {0}/screen.csv, {0}/screen-ranking.csv, {0}/screen.json, {0}/plots/",
        out.display()
    );
}
