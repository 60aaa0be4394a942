//! `colony theory`: continuum-theory predictions (docs/model.md §10) from the bulk numbers
//! of `colony bulk` (bulk.json), optionally overlaid on a run's analysis directory.
//!
//! The computation is [`colony_theory::predict`], the files read and written
//! [`colony_theory::files`]'s; this file parses the arguments and writes theory.json and
//! the summary.

use anyhow::{Context, Result, bail};
use colony_theory::files::{self, BulkNumbers};
use colony_theory::{
    DEFAULT_DX, MeasuredRun, PhysicalUnits, ReducedScale, TheoryReport, TheoryRequest, predict,
};
use serde_json::json;
use std::path::PathBuf;

/// Largest measured speed accepted, σ·k_a: colonies expand at a few σ·k_a.
const MAX_SPEED: f64 = 1e4;

#[derive(clap::Args)]
pub struct TheoryArgs {
    /// bulk.json written by `colony bulk` (or a hand-written one with a `theory_input`
    /// table: p_h, rho, kappa, gamma, v0, k_a in simulation units).
    pub bulk: PathBuf,
    /// A run's analysis directory (`colony analyze` output: phases.json and the front_*
    /// or radial_* profile CSVs): measured expansion speed and profiles to compare with.
    #[arg(long)]
    pub analysis: Option<PathBuf>,
    /// Output directory (default: ANALYSIS/theory, or theory-out without --analysis).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Growth-layer width Δx in σ for Δk (the paper's estimate is 0.7).
    #[arg(long, default_value_t = DEFAULT_DX, allow_hyphen_values = true)]
    pub dx: f64,
    /// Measured expansion speed in σ·k_a, as V or V,ERR (overrides the analysis).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub speed: Vec<f64>,
    /// Surface growth Δk·Δx in σ·k_a (instead of inferring it from a measured speed).
    #[arg(long, allow_hyphen_values = true)]
    pub dk_dx: Option<f64>,
    /// Strip half-width x0 (or colony radius) in σ; default: from the analysis, else a
    /// large colony (x0 ≫ λ).
    #[arg(long, allow_hyphen_values = true)]
    pub x0: Option<f64>,
    /// How deep into the colony to tabulate, σ (default: the measured extent, at least 6λ).
    #[arg(long, allow_hyphen_values = true)]
    pub depth: Option<f64>,
    /// Points of the predicted profiles.
    #[arg(long, default_value_t = 401)]
    pub points: usize,
    /// Physical units, e.g. sigma=20um,inv_ka=120h,epsilon=2e-12J[,height=5um].
    #[arg(long)]
    pub physical: Option<String>,
}

pub fn run(a: TheoryArgs) -> Result<()> {
    // Parse everything the user typed before any work, so a typo fails at once.
    let physical_units = a
        .physical
        .as_deref()
        .map(|s| PhysicalUnits::parse(s, "--physical"))
        .transpose()?;
    let BulkNumbers {
        input: bulk,
        label,
        params: bulk_params,
    } = files::read_bulk(&a.bulk)?;
    let ka = bulk.k_a;
    if !(ka.is_finite() && ka > 0.0) {
        bail!(
            "{}: k_a = {ka} must be > 0 (it sets the reduced time unit)",
            a.bulk.display()
        );
    }
    if let Some(&x) = a
        .speed
        .iter()
        .find(|x| !(x.is_finite() && x.abs() <= MAX_SPEED))
    {
        bail!("--speed = {x:e}: a speed V (and error) with |V| <= {MAX_SPEED:e} σ·k_a");
    }
    // --speed and --dk-dx are reduced (σ·k_a); the request is in simulation units.
    let scale = ReducedScale::new(ka)?;
    let speed = match a.speed.as_slice() {
        [] => None,
        [v] => Some((scale.velocity_from_reduced(*v), 0.0)),
        [v, e] => Some((
            scale.velocity_from_reduced(*v),
            scale.velocity_from_reduced(e.abs()),
        )),
        more => bail!("--speed takes V or V,ERR, got {} values", more.len()),
    };
    let mut notes = Vec::new();
    let measured = match &a.analysis {
        Some(d) => {
            let m = files::read_analysis(d, ka, &mut notes)?;
            files::check_run_matches(d, bulk_params.as_ref(), &mut notes);
            Some(m)
        }
        None => None,
    };
    if measured
        .as_ref()
        .and_then(MeasuredRun::velocity_on_pressure_bins)
        == Some(false)
    {
        notes.push(
            "measured velocity bins differ from the pressure's: velocity not overlaid".into(),
        );
    }
    let req = TheoryRequest {
        bulk,
        label,
        measured,
        speed,
        dx: a.dx,
        dk_dx: a.dk_dx.map(|d| scale.velocity_from_reduced(d)),
        x0: a.x0,
        depth: a.depth,
        points: a.points,
        physical: physical_units,
        notes,
    };
    let rep = predict(&req).with_context(|| format!("theory for {}", a.bulk.display()))?;

    let out = a.out.clone().unwrap_or_else(|| match &a.analysis {
        Some(d) => d.join("theory"),
        None => PathBuf::from("theory-out"),
    });
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let mut write = |p: &std::path::Path, bytes: &[u8]| {
        colony_core::run::write_atomic(p, bytes).map_err(|e| e.to_string())
    };
    let written = files::write_outputs(&out, &req, &rep, &mut write)?;

    let mut doc = serde_json::to_value(&rep)?;
    doc["colony_version"] = json!(env!("CARGO_PKG_VERSION"));
    doc["bulk_file"] = json!(a.bulk.display().to_string());
    doc["analysis"] = json!(a.analysis.as_ref().map(|p| p.display().to_string()));
    let names: Vec<String> = written
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .chain(["theory.json".to_string()])
        .collect();
    doc["files"] = json!(names);
    let path = out.join("theory.json");
    colony_core::run::write_atomic(&path, &serde_json::to_vec_pretty(&doc)?)?;
    print_summary(&rep, a.dx);
    println!("wrote {}", out.display());
    Ok(())
}

fn print_summary(r: &TheoryReport, dx: f64) {
    println!(
        "{}: λ = {:.3} σ, s = {:.4} σ·k_a per ε/σ², Δk·Δx = {:.4} ± {:.4} σ·k_a ({}), Δk = {:.4} k_a (Δx = {dx}σ)",
        r.label,
        r.lambda.value,
        r.speed_scale.value,
        r.dk_dx.value,
        r.dk_dx.err_or_zero(),
        r.dk_dx.source.as_deref().unwrap_or_default(),
        r.dk.value,
    );
    println!(
        "phase {} (P_H = {:.4}, P_H^C = {:.4} ε/σ²)",
        r.phase.name, r.phase.p_h, r.phase.p_h_critical
    );
    let m = r.speeds.measured.as_ref();
    println!(
        "expansion speed [σ·k_a]: measured {}{}, theory {:.4} ({}), delta {:.4}, bulk part {:.4} ± {:.4}",
        m.map_or("—".into(), |s| format!("{:.4}", s.value)),
        m.map_or(String::new(), |s| format!(" ± {:.4}", s.err_or_zero())),
        r.speed_theory,
        r.main_model,
        r.speeds.delta.value,
        r.speeds.bulk_part.value,
        r.speeds.bulk_part.err_or_zero()
    );
    for n in &r.notes {
        println!("note: {n}");
    }
}
