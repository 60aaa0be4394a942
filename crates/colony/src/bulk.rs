//! `colony bulk`: homeostatic pressure and density, growth response κ and screening
//! length λ of a bulk tissue (MODEL.md §9), for one parameter point or a list of them.

use anyhow::{Result, bail};
use colony_bulk::report::{self, Invocation};
use colony_bulk::runner::ProgressEvent;
use colony_bulk::{BulkInput, PointSpec, batch, measure_points};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

#[derive(clap::Args)]
pub struct BulkArgs {
    /// Config file (TOML). [model] and run.dt, run.seed, run.skin give the parameter point;
    /// an optional [bulk] table the measurement (box, run lengths, offsets, ...); geometry,
    /// init, barostat and run length are set by the measurement. A run directory stands
    /// for its config.toml (as a sweep analysis: `analysis = ["bulk --p-h-only"]`).
    pub config: PathBuf,
    /// Output directory: bulk.json, time series and k_vs_p.png; with several points one
    /// subdirectory per point plus bulk_table.csv, bulk_summary.json and p_h.png
    /// (default bulk-out, or DIR/bulk for a run directory DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads in all (0: all cores); points and pressure runs share them.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Random seed (overrides run.seed).
    #[arg(long)]
    pub seed: Option<u32>,
    /// What runs the steps: cpu or gpu (overrides run.backend).
    #[arg(long, value_parser = crate::runcmd::parse_backend)]
    pub backend: Option<colony_core::config::BackendKind>,
    /// G values, one point each (in model.units of the file, reduced by default).
    #[arg(long = "G", value_delimiter = ',', allow_hyphen_values = true)]
    pub g: Vec<f64>,
    /// ε values, combined with every G and v0.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub epsilon: Vec<f64>,
    /// Motility v0 values, combined with every G and ε.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub v0: Vec<f64>,
    /// Box side in σ, or Lx,Ly (overrides bulk.box).
    #[arg(long = "box", value_delimiter = ',', allow_hyphen_values = true)]
    pub box_size: Vec<f64>,
    /// Averaging window of the fixed-area run in t·k_a (bulk.measure).
    #[arg(long, allow_hyphen_values = true)]
    pub measure: Option<f64>,
    /// Longest relaxation allowed in t·k_a (bulk.relax_max).
    #[arg(long, allow_hyphen_values = true)]
    pub relax_max: Option<f64>,
    /// Counting window of each barostat run in t·k_a (bulk.baro_measure).
    #[arg(long, allow_hyphen_values = true)]
    pub baro_measure: Option<f64>,
    /// Relaxation of each barostat run in t·k_a (bulk.baro_relax).
    #[arg(long, allow_hyphen_values = true)]
    pub baro_relax: Option<f64>,
    /// Imposed pressures as offsets from P_H, ε/σ² (bulk.offsets).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub offsets: Vec<f64>,
    /// Imposed pressures as absolute values, ε/σ² (bulk.pressures; replaces offsets).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub pressures: Vec<f64>,
    /// Only the fixed-area runs (P_H, ρ_H; no κ, λ): cheap scans such as P_H(v0).
    #[arg(long)]
    pub p_h_only: bool,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Exit successfully when a point is only partly measured (e.g. κ not resolved in a
    /// short run): its numbers and problems are written all the same. Used by `colony paper`,
    /// whose claims turn inconclusive instead of the whole figure failing.
    #[arg(long)]
    pub allow_partial: bool,
}

/// Refuses a value given twice in a list: both points would run into one folder.
fn no_repeats(name: &str, v: &[f64]) -> Result<()> {
    for (i, x) in v.iter().enumerate() {
        if v[..i].contains(x) {
            bail!(
                "--{name} lists {x} twice: each value is one point (and one output folder), give it once"
            );
        }
    }
    Ok(())
}

pub fn run(mut a: BulkArgs) -> Result<()> {
    let t0 = Instant::now();
    let out = match (&a.out, a.config.is_dir()) {
        (Some(o), _) => o.clone(),
        (None, true) => a.config.join("bulk"),
        (None, false) => PathBuf::from("bulk-out"),
    };
    if a.config.is_dir() {
        a.config = a.config.join("config.toml");
    }
    no_repeats("G", &a.g)?;
    no_repeats("epsilon", &a.epsilon)?;
    no_repeats("v0", &a.v0)?;
    crate::runcmd::check_threads(a.threads)?;
    let mut input = BulkInput::from_file(&a.config)?;
    if let Some(b) = a.backend {
        input.config.run.backend = b;
    }
    if let Some(s) = a.seed {
        input.config.run.seed = s;
    }
    let o = &mut input.options;
    match a.box_size.as_slice() {
        [] => {}
        [l] => o.box_size = [*l, *l],
        [lx, ly] => o.box_size = [*lx, *ly],
        more => bail!("--box takes one side or Lx,Ly, got {} values", more.len()),
    }
    if let Some(v) = a.measure {
        o.measure = v;
    }
    if let Some(v) = a.relax_max {
        o.relax_max = v;
    }
    if let Some(v) = a.baro_measure {
        o.baro_measure = v;
    }
    if let Some(v) = a.baro_relax {
        o.baro_relax = v;
    }
    if !a.offsets.is_empty() {
        o.offsets = a.offsets.clone();
    }
    if !a.pressures.is_empty() {
        o.pressures = Some(a.pressures.clone());
    }
    o.p_h_only |= a.p_h_only;
    let specs = PointSpec::grid(&a.g, &a.epsilon, &a.v0);
    batch::check_points(&input.config, &specs, &input.options)
        .map_err(|p| anyhow::Error::from(p.error).context(format!("point {}", p.label)))?;
    for sec in &input.overridden {
        eprintln!(
            "note: [{sec}] of {} is ignored: the bulk measurement sets it",
            a.config.display()
        );
    }
    let threads = crate::runcmd::threads_or_default(a.threads);
    let o = &input.options;
    if !a.quiet {
        let n_runs = specs.len() * batch::runs_per_point(o);
        eprintln!(
            "colony bulk: {} point(s), {} runs on {threads} thread(s); box {}×{}σ, fixed area ≤ {} + {} t·k_a, \
             barostat {} + {} t·k_a each",
            specs.len(),
            n_runs,
            o.box_size[0],
            o.box_size[1],
            o.relax_max,
            o.measure,
            o.baro_relax,
            o.baro_measure
        );
    }
    let last: Mutex<HashMap<String, Instant>> = Mutex::new(HashMap::new());
    let quiet = a.quiet;
    let progress = move |e: &ProgressEvent| {
        if quiet {
            return;
        }
        let Ok(mut m) = last.lock() else { return };
        let now = Instant::now();
        let due = m
            .get(e.run)
            .is_none_or(|t| now.duration_since(*t).as_secs_f64() > 15.0);
        if due {
            m.insert(e.run.to_string(), now);
            eprintln!(
                "  [{}] t·k_a = {:.2}, N = {}, P = {:.3}, {:.2e} particle-steps/s",
                e.run, e.t_ka, e.cells, e.pressure, e.particle_steps_per_s
            );
        }
    };
    let points = measure_points(&input.config, &specs, o, threads, &progress);
    let inv = Invocation {
        command: batch::portable_command(std::env::args(), std::env::current_dir().ok().as_deref()),
        threads,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    let written = batch::write_all(&out, &points, o, &inv)?;
    let mut bad = Vec::new();
    for (p, (_, notes)) in points.iter().zip(&written.points) {
        println!("{}", report::headline(p));
        println!("    cost: {}", report::cost_line(&p.cost));
        for w in p.warnings.iter().chain(notes) {
            println!("    warning: {w}");
        }
        for pr in &p.problems {
            println!("    problem: {pr}");
        }
        if p.status != "ok" && !(a.allow_partial && p.status == "partial") {
            bad.push(format!("{} ({})", p.label, p.status));
        }
    }
    for n in &written.summary_notes {
        println!("note: {n}");
    }
    println!(
        "wrote {} ({:.0} s wall on {threads} thread(s))",
        out.display(),
        inv.wall_s
    );
    if !bad.is_empty() {
        bail!(
            "not every bulk number was measured for {}; the partial results and the reasons are in {}",
            bad.join(", "),
            out.display()
        );
    }
    Ok(())
}
