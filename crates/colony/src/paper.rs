//! `colony paper`: the paper's figures, one command each, with their claims checked. Every
//! run is a `colony sweep` point (resumable, run once), locally or through SLURM.

use anyhow::{Context, Result, bail};
use colony_paper::figure::{self, EST_RATE};
use colony_paper::{Scale, report};
use colony_sweep::local::{Event, LocalOptions, run_local};
use colony_sweep::slurm::{SlurmOptions, submit};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct PaperArgs {
    /// `list`, `report DIR`, or figure ids (1ab 2a 2b 3 6 ...; `all` for every implemented one).
    #[arg(required = true)]
    pub what: Vec<String>,
    /// test (seconds per figure), quick (≤ about 20 min per figure on 2 cores), full (the paper's sizes).
    #[arg(long, default_value = "quick")]
    pub scale: String,
    /// Output directory (default paper-SCALE); rerunning skips the runs that are done.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at once on this machine.
    #[arg(long, short, default_value_t = 2)]
    pub jobs: usize,
    /// Submit the runs as SLURM job arrays (like `colony sweep slurm`) and return; call
    /// again when they are done to evaluate.
    #[arg(long)]
    pub slurm: bool,
    /// SLURM time limit per run (sbatch --time).
    #[arg(long, requires = "slurm")]
    pub time: Option<String>,
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
    #[arg(long, requires = "slurm")]
    pub account: Option<String>,
    /// Only write the SLURM scripts.
    #[arg(long, requires = "slurm")]
    pub dry_run: bool,
}

fn scale_of(s: &str) -> Result<Scale> {
    Scale::parse(s).with_context(|| format!("--scale {s}: choose test, quick or full"))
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
            for s in Scale::ALL {
                let (n, ps) = f.cost(s);
                let pts: Vec<String> = f
                    .groups(s)
                    .iter()
                    .map(|g| {
                        let names: Vec<&str> = g.points.iter().map(|p| p.name.as_str()).collect();
                        format!("{}: {}", g.name, names.join(", "))
                    })
                    .collect();
                println!(
                    "      {:<5} {n} runs, ~{ps:.1e} particle-steps, ~{:.1} core-h (estimate at {EST_RATE:.0e}/s); {}",
                    s.name(),
                    ps / EST_RATE / 3600.0,
                    pts.join("; ")
                );
            }
        }
        for (id, c) in f.claims {
            println!("      claim {id}: {c}");
        }
    }
}

pub fn run(a: PaperArgs) -> Result<()> {
    match a.what[0].as_str() {
        "list" => {
            list();
            return Ok(());
        }
        "report" => {
            let Some(dir) = a.what.get(1) else {
                bail!("`colony paper report DIR`: give the directory of the figures");
            };
            let (p, c) = report::write(&PathBuf::from(dir))?;
            println!(
                "wrote {}: {} claims agree, {} disagree, {} inconclusive",
                p.display(),
                c[0],
                c[1],
                c[2]
            );
            return Ok(());
        }
        _ => {}
    }
    if a.jobs == 0 || a.jobs > 1024 {
        bail!("--jobs {}: must be in 1..=1024", a.jobs);
    }
    let scale = scale_of(&a.scale)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("paper-{}", scale.name())));
    let mut figs = Vec::new();
    for w in &a.what {
        if w == "all" {
            figs.extend(
                colony_paper::figs::all()
                    .into_iter()
                    .filter(|f| f.implemented()),
            );
        } else {
            let f = colony_paper::find(w)?;
            if !f.implemented() {
                bail!(
                    "figure {} is not yet implemented (`colony paper list` shows which are)",
                    f.id
                );
            }
            figs.push(f);
        }
    }
    let exe = std::env::current_exe().context("cannot find the path of this colony binary")?;
    let t0 = std::time::Instant::now();
    let mut waiting = 0;
    for f in &figs {
        let tf = std::time::Instant::now();
        let dirs = figure::plan(f, scale, &out)?;
        for d in &dirs {
            if a.slurm {
                let r = submit(
                    d,
                    &SlurmOptions {
                        time: a.time.clone(),
                        partition: a.partition.clone(),
                        account: a.account.clone(),
                        dry_run: a.dry_run,
                        exe: exe.clone(),
                        ..Default::default()
                    },
                )?;
                for s in &r.submissions {
                    println!(
                        "fig {}: {} run(s) of {} {}",
                        f.id,
                        s.points.len(),
                        d.display(),
                        match &s.job_id {
                            Some(id) => format!("submitted as job {id}"),
                            None => format!("written to {}, not submitted", s.script),
                        }
                    );
                }
            } else {
                let id = f.id;
                let mut on = |e: &Event| match e {
                    Event::Started { name, .. } => eprintln!("fig {id}: {name} started"),
                    Event::Done {
                        name,
                        status,
                        seconds,
                        ..
                    } => {
                        eprintln!("fig {id}: {name} {status} in {seconds:.1} s")
                    }
                    Event::Failed { name, error, .. } => {
                        eprintln!("fig {id}: {name} FAILED: {error}")
                    }
                    Event::Busy { name, .. } => {
                        eprintln!("fig {id}: {name} is run by another process")
                    }
                };
                let opts = LocalOptions {
                    jobs: a.jobs,
                    threads: None,
                    retry_failed: false,
                    exe: exe.clone(),
                };
                let r = run_local(d, &opts, &mut on)?;
                if r.failed + r.skipped_failed > 0 {
                    bail!(
                        "fig {}: {} run(s) failed; `colony sweep status {}` shows why",
                        f.id,
                        r.failed + r.skipped_failed,
                        d.display()
                    );
                }
            }
        }
        let left = figure::unfinished(f, scale, &out)?;
        if !left.is_empty() {
            waiting += left.len();
            println!("fig {}: {} run(s) not done yet", f.id, left.len());
            continue;
        }
        let rec = figure::evaluate(f, scale, &out)?;
        println!(
            "fig {} ({} s): {} plot(s), {} run(s)",
            f.id,
            format_args!("{:.1}", tf.elapsed().as_secs_f64()),
            rec.plots.len(),
            rec.runs.len()
        );
        for c in &rec.claims {
            println!(
                "  {:<13} {}: {} → {}",
                c.verdict.label(),
                c.claim,
                match (c.value, c.error) {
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
