//! `colony theory`: continuum-theory predictions (docs/model.md §10) from the bulk numbers
//! of `colony bulk` (bulk.json), optionally overlaid on a run's analysis directory.
//!
//! The computation is [`colony_theory::predict`]; this file parses the arguments, reads
//! the files into its typed inputs, and writes the tables, the figure and theory.json.

use anyhow::{Context, Result, anyhow, bail};
use colony_theory::{
    BulkFile, ComparisonCurve, ComparisonFigure, DEFAULT_DX, Geometry, MeasuredProfile,
    MeasuredRun, PhasesFile, PhysicalUnits, RunParams, TheoryInput, TheoryReport, TheoryRequest,
    predict, write_csv,
};
use serde::Deserialize;
use serde_json::json;
use std::path::{Path, PathBuf};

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

/// Reads bulk.json into the theory's typed input; returns it with the label and the
/// simulation parameters it was measured at.
fn read_bulk(path: &Path) -> Result<(TheoryInput, String, Option<RunParams>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the bulk numbers {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", path.display()))?;
    // A theory_input entry that is there but not a number is named with what it holds.
    if let Some(t) = v.get("theory_input").and_then(|t| t.as_object()) {
        const NUMBERS: [&str; 9] = [
            "p_h",
            "p_h_error",
            "rho",
            "rho_error",
            "kappa",
            "kappa_error",
            "gamma",
            "v0",
            "k_a",
        ];
        for (k, x) in t.iter().filter(|(k, _)| NUMBERS.contains(&k.as_str())) {
            if !x.as_f64().is_some_and(f64::is_finite) {
                bail!(
                    "{}: `theory_input.{k}` = {x} is not a finite number",
                    path.display()
                );
            }
        }
    }
    let f: BulkFile = serde_json::from_value(v)
        .with_context(|| format!("{} is not a bulk.json", path.display()))?;
    let ti = f
        .theory_input()
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let label = f.label.clone().unwrap_or_else(|| "bulk".into());
    Ok((ti, label, f.params_simulation_units))
}

/// Reads an analysis directory into the measured run (simulation units) and notes.
fn read_analysis(dir: &Path, k_a: f64, notes: &mut Vec<String>) -> Result<MeasuredRun> {
    let phases = dir.join("phases.json");
    let text = std::fs::read_to_string(&phases).with_context(|| {
        format!(
            "{} is not an analysis directory (no readable phases.json; run `colony analyze RUN` first)",
            dir.display()
        )
    })?;
    let v: PhasesFile = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a phases.json", phases.display()))?;
    let (mut m, folding) = v.measured_run(&phases.display().to_string(), k_a, notes)?;
    for (field, name) in folding.files() {
        let path = dir.join(name);
        if !path.exists() || !folding.placeable() {
            notes.push(format!("{} not found: not compared", path.display()));
            continue;
        }
        let text = std::fs::read_to_string(&path)?;
        let p = folding
            .fold(field, &text)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        if p.u.is_empty() {
            notes.push(format!("{}: no rows", path.display()));
            continue;
        }
        m.set_profile(field, p);
    }
    Ok(m)
}

/// Warns when the analysed run was made at other parameters than the bulk numbers.
fn check_run_matches(analysis: &Path, bulk: Option<&RunParams>, notes: &mut Vec<String>) {
    #[derive(Deserialize)]
    struct Summary {
        params_simulation_units: Option<RunParams>,
    }
    let Some(run) = analysis.parent().map(|d| d.join("summary.json")) else {
        return;
    };
    let Some(b) = bulk else { return };
    let Some(r) = std::fs::read_to_string(&run)
        .ok()
        .and_then(|t| serde_json::from_str::<Summary>(&t).ok())
        .and_then(|s| s.params_simulation_units)
    else {
        return;
    };
    for (k, a, b) in r.differences(b) {
        notes.push(format!(
            "the run ({}) has {k} = {a} but the bulk numbers were measured at {k} = {b}",
            run.display()
        ));
    }
}

fn write_table(path: &Path, headers: &[&str], cols: &[&[f64]]) -> Result<()> {
    let mut buf = Vec::new();
    write_csv(&mut buf, headers, cols)?;
    colony_core::run::write_atomic(path, &buf)?;
    Ok(())
}

pub fn run(a: TheoryArgs) -> Result<()> {
    // Parse everything the user typed before any work, so a typo fails at once.
    let physical_units = a
        .physical
        .as_deref()
        .map(|s| PhysicalUnits::parse(s, "--physical"))
        .transpose()?;
    let (bulk, label, bulk_params) = read_bulk(&a.bulk)?;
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
    let speed = match a.speed.as_slice() {
        [] => None,
        [v] => Some((v * ka, 0.0)),
        [v, e] => Some((v * ka, e.abs() * ka)),
        more => bail!("--speed takes V or V,ERR, got {} values", more.len()),
    };
    let mut notes = Vec::new();
    let measured = match &a.analysis {
        Some(d) => {
            let m = read_analysis(d, ka, &mut notes)?;
            check_run_matches(d, bulk_params.as_ref(), &mut notes);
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
        dk_dx: a.dk_dx.map(|d| d * ka),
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
    let files = write_outputs(&out, &req, &rep)?;

    let mut doc = serde_json::to_value(&rep)?;
    doc["colony_version"] = json!(env!("CARGO_PKG_VERSION"));
    doc["bulk_file"] = json!(a.bulk.display().to_string());
    doc["analysis"] = json!(a.analysis.as_ref().map(|p| p.display().to_string()));
    let names: Vec<String> = files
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

/// Profile CSVs (reduced units), the comparison figure, and the physical-unit CSV.
fn write_outputs(out: &Path, req: &TheoryRequest, rep: &TheoryReport) -> Result<Vec<PathBuf>> {
    let t = &rep.tables;
    let ka = req.bulk.k_a;
    let mut headers = vec!["x_minus_x0", "p_x_delta", "v_delta"];
    let mut cols: Vec<&[f64]> = vec![&t.delta.x_minus_x0, &t.delta.p_x, &t.delta.v];
    if let Some(p) = &t.piecewise {
        headers.extend(["p_x_piecewise", "v_piecewise"]);
        cols.extend([p.p_x.as_slice(), p.v.as_slice()]);
    }
    let csv_path = out.join("theory_profile.csv");
    write_table(&csv_path, &headers, &cols)?;
    let mut files = vec![csv_path];
    if let Some(r) = &t.radial {
        let p = out.join("theory_radial.csv");
        write_table(
            &p,
            &["x_minus_x0", "r", "p", "p_r", "sigma_tt", "v_r"],
            &[
                &r.front.x_minus_x0,
                &r.r,
                &r.p,
                &r.front.p_x,
                &r.sigma_tt,
                &r.front.v,
            ],
        )?;
        files.push(p);
    }

    // Comparison figure: measured solid with band, theory dashed, velocity dotted.
    let radial = rep.geometry == Geometry::Colony;
    let measured = req.measured.as_ref();
    let meas_p = measured.and_then(|m| m.p_x.as_ref());
    // The measured velocity is drawn only where it was sampled at the pressure's bins.
    let meas_v = measured.and_then(|m| m.velocity_reduced(ka));
    let title = match rep.main_model {
        "piecewise" => format!(
            "theory (growth layer Δx = {}σ) vs simulation — {}",
            req.dx, rep.label
        ),
        m => format!("theory ({m}) vs simulation — {}", rep.label),
    };
    let (xl, pl, vl) = if radial {
        ("r − r0 [σ]", "P_r [ε/σ²]", "v_r [σ·k_a]")
    } else {
        ("x − x0 [σ]", "P_x [ε/σ²]", "v [σ·k_a]")
    };
    let speed_measured = rep
        .speeds
        .measured
        .as_ref()
        .map(|s| (s.value, s.err_or_zero()));
    let mut fig = ComparisonFigure::new(title)
        .labels(xl, pl, vl)
        .speed_name(if radial { "dr0/dt" } else { "dx0/dt" })
        .curve(ComparisonCurve {
            label: &rep.label,
            theory: &t.main,
            measured: meas_p.map(|p| MeasuredProfile {
                x_minus_x0: &p.u,
                p_x: &p.value,
                p_x_err: Some(&p.error),
                v: meas_v.as_ref().map(|v| v.0.as_slice()),
                v_err: meas_v.as_ref().map(|v| v.1.as_slice()),
            }),
            speed_theory: rep.speed_theory,
            speed_measured,
        });
    if rep.main_model != "delta" && rep.main_model != "motile" {
        fig = fig.curve(ComparisonCurve {
            label: "delta form",
            theory: &t.delta,
            measured: None,
            speed_theory: rep.speeds.delta.value,
            speed_measured: None,
        });
    }
    let png = out.join("comparison.png");
    fig.save_png(&png)
        .with_context(|| format!("drawing {}", png.display()))?;
    files.push(png);

    if let Some(pu) = &req.physical {
        let csv = out.join("theory_profile_physical.csv");
        let [x, p, v] = t.main.physical_columns(pu);
        write_table(
            &csv,
            &["x_minus_x0_um", "p_x_mN_per_m", "v_um_per_h"],
            &[&x, &p, &v],
        )?;
        files.push(csv);
    }
    Ok(files)
}
