//! `colony theory`: continuum-theory predictions (docs/model.md §10) from the bulk numbers
//! of `colony bulk` (bulk.json), optionally overlaid on a run's analysis directory.
//!
//! The computation is [`colony_theory::predict`]; this file parses the arguments, reads
//! the files into its typed inputs, and writes the tables, the figure and theory.json.

use anyhow::{Context, Result, anyhow, bail};
use colony_stats::Estimate;
use colony_theory::predict::Profile;
use colony_theory::{
    BulkFile, ComparisonCurve, ComparisonFigure, DEFAULT_DX, Geometry, MeasuredProfile,
    MeasuredRun, MeasuredX0, PhysicalUnits, RunParams, TheoryInput, TheoryReport, TheoryRequest,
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

/// The parts of phases.json the theory reads.
#[derive(Deserialize, Default)]
struct Phases {
    geometry: Option<String>,
    #[serde(default)]
    units: PhasesUnits,
    #[serde(default)]
    speed: PhasesSpeed,
    #[serde(rename = "final")]
    last: Option<FrontPositions>,
    window: Option<Window>,
    fit_window: Option<Window>,
    #[serde(default)]
    profiles: PhasesProfiles,
}

#[derive(Deserialize, Default)]
struct PhasesUnits {
    system: Option<String>,
    v_scale: Option<f64>,
}

#[derive(Deserialize, Default)]
struct PhasesSpeed {
    value: Option<Estimate>,
}

/// Front positions: of the final frame, or averaged over a window.
#[derive(Deserialize, Default, Clone)]
struct FrontPositions {
    x0_left: Option<f64>,
    x0_right: Option<f64>,
    half_width: Option<f64>,
    r0: Option<f64>,
    rows: Option<usize>,
}

impl FrontPositions {
    fn x0(&self, radial: bool) -> Option<f64> {
        if radial {
            self.r0
        } else {
            self.half_width.or(match (self.x0_left, self.x0_right) {
                (Some(l), Some(r)) => Some(0.5 * (r - l).abs()),
                _ => None,
            })
        }
    }
}

#[derive(Deserialize, Default)]
struct Window {
    t: Option<[f64; 2]>,
    front_mean: Option<FrontPositions>,
}

impl Window {
    fn mean_x0(&self, radial: bool) -> Option<(f64, String)> {
        let m = self.front_mean.as_ref()?;
        let x = m.x0(radial)?;
        let t = self
            .t
            .map_or(String::new(), |t| format!(" t = {}..{}", t[0], t[1]));
        Some((x, format!("{t}, {} rows", m.rows.unwrap_or(0))))
    }
}

#[derive(Deserialize, Default)]
struct PhasesProfiles {
    front: Option<ProfileDoc>,
}

#[derive(Deserialize, Default)]
struct ProfileDoc {
    edge_mean: Option<f64>,
}

fn read_profile(path: &Path, scale: f64, frame: &dyn Fn(f64) -> f64) -> Result<Profile> {
    let text = std::fs::read_to_string(path)?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let idx = |n: &str| {
        cols.iter()
            .position(|c| *c == n)
            .ok_or_else(|| anyhow!("{}: no `{n}` column in `{header}`", path.display()))
    };
    let (ic, iv, ie) = (idx("bin_centre")?, idx("value")?, idx("error")?);
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let get = |i: usize| -> Result<f64> {
            f.get(i)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .ok_or_else(|| {
                    anyhow!(
                        "{}: line {}: not a number in column {i}",
                        path.display(),
                        k + 2
                    )
                })
        };
        let (c, v, e) = (get(ic)?, get(iv)?, get(ie)?);
        if c.is_finite() && v.is_finite() {
            let e = if e.is_finite() { e.abs() * scale } else { 0.0 };
            rows.push((frame(c), v * scale, e));
        }
    }
    // Fits and plots want increasing u.
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Profile {
        u: rows.iter().map(|r| r.0).collect(),
        value: rows.iter().map(|r| r.1).collect(),
        error: rows.iter().map(|r| r.2).collect(),
    })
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
    let v: Phases = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a phases.json", phases.display()))?;
    let radial = match v.geometry.as_deref().unwrap_or("strip") {
        "bulk" => bail!(
            "{}: a periodic bulk run has no front to compare with",
            phases.display()
        ),
        "colony" => true,
        _ => false,
    };
    // Output velocities are v·v_scale (v_scale = 1/k_a in reduced units).
    let v_scale = v.units.v_scale.unwrap_or_else(|| {
        if v.units.system.as_deref() == Some("simulation") {
            1.0
        } else {
            1.0 / k_a
        }
    });
    if !(v_scale.is_finite() && v_scale > 0.0) {
        bail!(
            "{}: units.v_scale = {v_scale} is not usable",
            phases.display()
        );
    }
    let speed = match &v.speed.value {
        Some(s) if s.value.is_finite() => Some((s.value / v_scale, s.err_or_zero() / v_scale)),
        _ => {
            notes.push(format!(
                "{}: no expansion speed (speed.value is missing or null)",
                phases.display()
            ));
            None
        }
    };
    // x0 belongs with the speed: its mean over the fit window, not the final frame (the
    // width can change a lot over the window).
    let what = if radial { "radius r0" } else { "half width" };
    let last = v.last.as_ref().and_then(|f| f.x0(radial));
    let final_note = last.map_or(String::new(), |x| format!(" (final frame: {x:.3}σ)"));
    let x0 = if let Some((x, how)) = v.fit_window.as_ref().and_then(|w| w.mean_x0(radial)) {
        Some(MeasuredX0 {
            value: x,
            how: format!("mean {what} over the fit window (the speed's){how}{final_note}"),
        })
    } else if let (false, Some(x)) = (radial, v.profiles.front.as_ref().and_then(|p| p.edge_mean)) {
        Some(MeasuredX0 {
            value: x,
            how: format!(
                "mean half width over the front profile's samples (the profile window){final_note}"
            ),
        })
    } else {
        last.map(|x| MeasuredX0 {
            value: x,
            how: format!("{what} of the final frame (phases.json has no window means)"),
        })
    };
    // Radial profiles are put in the front frame with r0 of their own window.
    let r0 = v
        .window
        .as_ref()
        .and_then(|w| w.mean_x0(true))
        .map(|m| m.0)
        .or(x0.as_ref().map(|x| x.value));
    let mut m = MeasuredRun {
        geometry: if radial {
            Geometry::Colony
        } else {
            Geometry::Strip
        },
        speed,
        x0,
        p_x: None,
        v: None,
        polarization: None,
    };
    // Strip profiles are folded onto the distance d from the front (positive inside):
    // u = −d. Colony profiles are radial: u = r − r0.
    let (prefix, names) = if radial {
        ("radial", ["P_r", "v_r", "polarization"])
    } else {
        ("front", ["P_x", "v_out", "polarization"])
    };
    let r0v = r0.unwrap_or(0.0);
    let frame = move |c: f64| if radial { c - r0v } else { -c };
    if radial && r0.is_none() {
        notes.push(
            "phases.json has no r0 (final or window mean): radial profiles cannot be put in the front frame".into(),
        );
    }
    for (k, name) in names.iter().enumerate() {
        let path = dir.join(format!("{prefix}_{name}.csv"));
        if !path.exists() || (radial && r0.is_none()) {
            notes.push(format!("{} not found: not compared", path.display()));
            continue;
        }
        let scale = if k == 1 { 1.0 / v_scale } else { 1.0 };
        let p = read_profile(&path, scale, &frame)?;
        if p.u.is_empty() {
            notes.push(format!("{}: no rows", path.display()));
            continue;
        }
        match k {
            0 => m.p_x = Some(p),
            1 => m.v = Some(p),
            _ => m.polarization = Some(p),
        }
    }
    Ok(m)
}

/// Physical scales from `sigma=20um,inv_ka=120h,epsilon=2e-12J[,height=5um]`.
fn parse_physical(s: &str) -> Result<PhysicalUnits> {
    let mut sigma = None;
    let mut inv_ka = None;
    let mut eps = None;
    let mut height = None;
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| anyhow!("--physical: `{part}` is not key=value"))?;
        // The unit starts at the first letter that is not an exponent (2e-12J).
        let b = v.as_bytes();
        let split = (0..b.len())
            .find(|&i| {
                let c = b[i];
                let exponent = (c == b'e' || c == b'E')
                    && i > 0
                    && b[i - 1].is_ascii_digit()
                    && b.get(i + 1)
                        .is_some_and(|n| n.is_ascii_digit() || *n == b'-' || *n == b'+');
                !(c.is_ascii_digit() || c == b'.' || c == b'-' || c == b'+' || exponent)
            })
            .unwrap_or(v.len());
        let (n, unit) = v.split_at(split);
        let x: f64 = n
            .parse()
            .map_err(|_| anyhow!("--physical: `{n}` in `{part}` is not a number"))?;
        let len = |u: &str| -> Result<f64> {
            Ok(match u {
                "m" => 1.0,
                "mm" => 1e-3,
                "um" | "µm" => 1e-6,
                "nm" => 1e-9,
                _ => bail!("--physical {k}: unknown length unit `{u}` (m, mm, um, nm)"),
            })
        };
        match k {
            "sigma" => sigma = Some(x * len(unit)?),
            "height" => height = Some(x * len(unit)?),
            "inv_ka" => {
                let f = match unit {
                    "s" => 1.0,
                    "min" => 60.0,
                    "h" => 3600.0,
                    "d" => 86400.0,
                    _ => bail!("--physical inv_ka: unknown time unit `{unit}` (s, min, h, d)"),
                };
                inv_ka = Some(x * f);
            }
            "epsilon" => {
                if !(unit == "J" || unit.is_empty()) {
                    bail!("--physical epsilon: give the energy in J, e.g. 2e-12J");
                }
                eps = Some(x);
            }
            _ => bail!("--physical: unknown key `{k}` (sigma, inv_ka, epsilon, height)"),
        }
    }
    let need = |o: Option<f64>, k: &str| {
        o.ok_or_else(|| {
            anyhow!("--physical needs {k}= (e.g. sigma=20um,inv_ka=120h,epsilon=2e-12J)")
        })
    };
    Ok(PhysicalUnits::new(
        need(sigma, "sigma")?,
        need(inv_ka, "inv_ka")?,
        need(eps, "epsilon")?,
        height,
    )?)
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
    let bk = b.known();
    for (k, a) in r.known() {
        let Some(&(_, b)) = bk.iter().find(|(n, _)| *n == k) else {
            continue;
        };
        if (a - b).abs() > 1e-9 * a.abs().max(b.abs()).max(1.0) {
            notes.push(format!(
                "the run ({}) has {k} = {a} but the bulk numbers were measured at {k} = {b}",
                run.display()
            ));
        }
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
    let physical_units = a.physical.as_deref().map(parse_physical).transpose()?;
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
    if let Some(m) = &measured
        && let (Some(p), Some(v)) = (&m.p_x, &m.v)
        && p.u != v.u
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
    // The measured velocity is drawn only where it was sampled at the pressure's bins
    // (`velocity_overlaid`).
    let meas_v: Option<(Vec<f64>, Vec<f64>)> = match (meas_p, measured.and_then(|m| m.v.as_ref())) {
        (Some(p), Some(v)) if p.u == v.u => Some((
            v.value.iter().map(|x| x / ka).collect(),
            v.error.iter().map(|x| x / ka).collect(),
        )),
        _ => None,
    };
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
        let m = &t.main;
        let x: Vec<f64> = m.x_minus_x0.iter().map(|x| pu.length_m(*x) * 1e6).collect();
        let p: Vec<f64> = m
            .p_x
            .iter()
            .map(|x| pu.stress_2d_n_per_m(*x) * 1e3)
            .collect();
        let v: Vec<f64> = m.v.iter().map(|x| pu.velocity_um_per_h(*x)).collect();
        write_table(
            &csv,
            &["x_minus_x0_um", "p_x_mN_per_m", "v_um_per_h"],
            &[&x, &p, &v],
        )?;
        files.push(csv);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_scales_parse_with_units_and_exponents() {
        let p = parse_physical("sigma=20um,inv_ka=120h,epsilon=2e-12J,height=5um").unwrap();
        assert!((p.sigma_m() - 20e-6).abs() < 1e-18);
        assert!((p.inv_ka_s() - 432000.0).abs() < 1e-6);
        assert!((p.epsilon_j() - 2e-12).abs() < 1e-24);
        assert!((p.height_m().unwrap() - 5e-6).abs() < 1e-18);
        assert!(parse_physical("sigma=20um,inv_ka=120h").is_err());
        let e = parse_physical("sigma=20parsec,inv_ka=1h,epsilon=1J").unwrap_err();
        assert!(e.to_string().contains("unknown length unit"), "{e}");
    }
}
