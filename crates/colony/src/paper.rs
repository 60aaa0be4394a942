//! `colony paper`: the paper's figures, one command each, with their claims checked. Every
//! run is a `colony sweep` point (resumable, run once), locally or through SLURM.

use crate::slurm_args::{self, Launch};
use anyhow::{Context, Result, bail};
use colony_paper::figure::{self, EST_RATE};
use colony_paper::session::{self, PoolEvent, core_hours};
use colony_paper::{Scale, report};
use colony_sweep::slurm::{SlurmOptions, submit};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
#[command(mut_args(slurm_args::requires_slurm))]
pub struct PaperArgs {
    /// `list`, `report DIR`, or figure ids (1ab 2a 2b 3 6 ...; `all` for every implemented one).
    #[arg(required = true)]
    pub what: Vec<String>,
    /// test (seconds per figure), quick (≤ about 20 min per figure on 2 cores), paper (the 2D
    /// colony figures 1ab 1cd 2a 6 at the paper's colony sizes, about 3 h on 2 cores), full
    /// (every figure at the paper's sizes, for a cluster).
    #[arg(long, default_value = "quick")]
    pub scale: String,
    /// Run every figure under this model preset instead of the one it names (see `colony
    /// paper list`): to compare a claim's verdict across presets, one --out per preset.
    #[arg(long)]
    pub preset: Option<String>,
    /// Output directory (default paper-SCALE); rerunning skips the runs that are done.
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub launch: Launch,
    /// With `report`: exit with an error when a figure started in DIR is not in the
    /// report (its runs or its evaluation were interrupted, or its figure.json is damaged).
    #[arg(long)]
    pub complete: bool,
}

/// Names the figures started in `dir` that the report lacks; an error with `complete`.
fn unfinished_figures(dir: &Path, complete: bool) -> Result<()> {
    let left = report::unfinished(dir, colony_paper::figure::dir_scale(dir)?);
    for u in &left {
        eprintln!("warning: fig {} is not in the report: {}", u.id, u.why);
    }
    if complete && !left.is_empty() {
        let ids: Vec<&str> = left.iter().map(|u| u.id.as_str()).collect();
        bail!(
            "--complete: {} figure(s) started in {} are not in the report: {}",
            left.len(),
            dir.display(),
            ids.join(", ")
        );
    }
    Ok(())
}

fn scale_of(s: &str) -> Result<Scale> {
    Scale::parse(s).with_context(|| format!("--scale {s}: choose test, quick, paper or full"))
}

fn list() {
    for f in colony_paper::figs::all() {
        let status = if f.implemented() {
            "implemented"
        } else {
            "not yet implemented"
        };
        println!("{:<5} {} [{status}]", f.id, f.title);
        println!("      {}", f.paper);
        if f.implemented() {
            println!("      {}", f.preset_note());
            for s in Scale::ALL.into_iter().filter(|s| f.has_scale(*s)) {
                let (n, ps) = f.cost(s);
                let pts: Vec<String> = f
                    .groups(s)
                    .iter()
                    .map(|g| {
                        let mut names: Vec<&str> =
                            g.points.iter().take(6).map(|p| p.name.as_str()).collect();
                        let more = g.points.len().saturating_sub(6);
                        if more > 0 {
                            names.push("…");
                        }
                        format!("{}: {}", g.name, names.join(", "))
                    })
                    .collect();
                println!(
                    "      {:<5} {n} runs, ~{ps:.1e} particle-steps, ~{:.1} core-h (estimate at {EST_RATE:.0e}/s); {}",
                    s.name(),
                    core_hours(ps),
                    pts.join("; ")
                );
            }
        }
        for (id, c) in f.claims {
            println!("      claim {id}: {c}");
        }
    }
    println!("all implemented figures (shared runs counted once; estimates until measured):");
    for s in Scale::ALL {
        let (n, ps) = figure::total_cost(s);
        println!(
            "      {:<5} {n} runs, ~{ps:.1e} particle-steps, ~{:.1} core-h, ~{:.1} h with --jobs 2",
            s.name(),
            core_hours(ps),
            core_hours(ps) / 2.0
        );
    }
}

pub fn run(a: PaperArgs) -> Result<()> {
    match a.what[0].as_str() {
        "list" => {
            if let Some(x) = a.what.get(1) {
                bail!(
                    "`colony paper list` takes no argument (got `{x}`); `colony paper {x}` runs a figure"
                );
            }
            list();
            return Ok(());
        }
        "report" => {
            let Some(dir) = a.what.get(1) else {
                bail!("`colony paper report DIR`: give the directory of the figures");
            };
            if let Some(x) = a.what.get(2) {
                bail!(
                    "`colony paper report DIR` takes one directory (got also `{x}`); run it once per directory"
                );
            }
            if !Path::new(dir).is_dir() {
                bail!(
                    "`colony paper report {dir}`: {}",
                    if Path::new(dir).exists() {
                        "is a file, not a directory of figures"
                    } else {
                        "no such directory"
                    }
                );
            }
            // The report is written into the figures' directory: not while they run.
            let dir = PathBuf::from(dir);
            let _lock = dir
                .is_dir()
                .then(|| colony_core::lock::lock_dir(&dir))
                .transpose()?;
            let (p, c) = report::write(&dir)?;
            println!(
                "wrote {}: {} claims agree, {} disagree, {} inconclusive",
                p.display(),
                c[0],
                c[1],
                c[2]
            );
            return unfinished_figures(&dir, a.complete);
        }
        _ => {}
    }
    slurm_args::check_jobs(a.launch.jobs)?;
    let scale = scale_of(&a.scale)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("paper-{}", scale.name())));
    if out.exists() && !out.is_dir() {
        bail!(
            "--out {}: is a file, not a directory; give a new directory (or one this scale's figures started in)",
            out.display()
        );
    }
    let mut figs = Vec::new();
    for w in &a.what {
        if w == "all" {
            figs.extend(
                colony_paper::figs::all()
                    .into_iter()
                    .filter(|f| f.implemented() && f.has_scale(scale)),
            );
        } else {
            let f = colony_paper::find(w)?;
            if !f.has_scale(scale) {
                bail!(
                    "figure {} has no scale `{}`; the figures with one: {}",
                    f.id,
                    scale.name(),
                    colony_paper::figs::PAPER_SCALE.join(", ")
                );
            }
            if !f.implemented() {
                bail!(
                    "figure {} is not yet implemented (`colony paper list` shows which are)",
                    f.id
                );
            }
            figs.push(f);
        }
    }
    if let Some(name) = &a.preset {
        let p = colony_core::Preset::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .with_context(|| {
                let names: Vec<&str> = colony_core::Preset::ALL.iter().map(|p| p.name()).collect();
                format!("--preset {name}: choose one of {}", names.join(", "))
            })?;
        for f in &mut figs {
            f.preset = Some((p, "chosen with --preset"));
        }
    }
    let exe = std::env::current_exe().context("cannot find the path of this colony binary")?;
    // One writer per paper directory, for the whole command.
    let _lock = colony_core::lock::lock_dir(&out)?;
    let t0 = std::time::Instant::now();
    // Plan every figure first, then run what any of them needs in one pool, so shared runs
    // run once and both cores stay busy across figures.
    let planned = session::plan_all(&figs, scale, &out)?;
    if a.launch.slurm {
        for d in &planned.dirs {
            let r = submit(
                d,
                &SlurmOptions {
                    // Only what a figure needs (not points no figure asks for any more).
                    only: Some(planned.indices_in(d)),
                    ..a.launch.slurm_options.options(exe.clone())
                },
            )?;
            for s in &r.submissions {
                println!(
                    "{} run(s) of {} {}",
                    s.points.len(),
                    d.display(),
                    match &s.job_id {
                        Some(id) => format!("submitted as job {id}"),
                        None => format!("written to {}, not submitted", s.script),
                    }
                );
            }
        }
    } else {
        let failed = session::run_pool(&planned.todo, a.launch.jobs, &exe, &|e| match e {
            PoolEvent::Started { label } => eprintln!("{label} started"),
            PoolEvent::Ended {
                label,
                what,
                done,
                total,
                seconds,
            } => eprintln!("[{done}/{total}] {label} {what} in {seconds:.1} s"),
        });
        if !failed.is_empty() {
            bail!(
                "{} run(s) failed: {}; `colony sweep status DIR` shows why, `colony sweep run-point DIR NAME --retry-failed` reruns one",
                failed.len(),
                failed.join("; ")
            );
        }
    }
    let mut waiting = 0;
    for f in &figs {
        let tf = std::time::Instant::now();
        let left = figure::unfinished(f, scale, &out)?;
        if !left.is_empty() {
            waiting += left.len();
            println!("fig {}: {} run(s) not done yet", f.id, left.len());
            continue;
        }
        let rec = figure::evaluate(f, scale, &out)?;
        let (wall, ps) = session::run_totals(&rec);
        println!(
            "fig {}: {} plot(s), {} run(s) with {wall:.1} s of run time and {ps:.2e} particle-steps; evaluated in {:.1} s",
            f.id,
            rec.plots.len(),
            rec.runs.len(),
            tf.elapsed().as_secs_f64()
        );
        for c in &rec.claims {
            println!(
                "  {:<13} {}: {} → {}",
                c.verdict.label(),
                c.claim,
                match (c.measured.value, c.measured.error) {
                    (Some(v), Some(e)) => format!("{v:.4} ± {e:.4}"),
                    (Some(v), None) => format!("{v:.4}"),
                    _ => "no value".into(),
                },
                c.target
            );
        }
    }
    if waiting > 0 {
        println!("{waiting} run(s) not done; run the same command again when they are");
        return Ok(());
    }
    let (p, c) = report::write(&out)?;
    println!(
        "wrote {} ({:.0} s): {} claims agree, {} disagree, {} inconclusive",
        p.display(),
        t0.elapsed().as_secs_f64(),
        c[0],
        c[1],
        c[2]
    );
    Ok(())
}
