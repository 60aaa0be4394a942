//! `colony theory`: continuum-theory predictions (MODEL.md §10) from the bulk numbers of
//! `colony bulk` (bulk.json), optionally overlaid on a run's analysis directory.
//!
//! Everything is computed in simulation units (those of bulk.json); tables and plots are
//! written in reduced units (lengths σ, velocities σ·k_a, stresses ε/σ²) like the paper,
//! and on request in physical units.

use anyhow::{Context, Result, anyhow, bail};
use colony_theory::{
    BulkParams, ComparisonCurve, ComparisonFigure, DEFAULT_DX, DeltaStrip, FrontProfile,
    MeasuredProfile, Motility, PhysicalUnits, PiecewiseStrip, ProfileTable, RadialColony,
    StripFront, critical_pressure_piecewise, dk_dx_from_speed, dk_dx_from_speed_finite,
    dk_dx_from_speed_motile, dk_from_speed_piecewise, fit_polarization_profile, profile_table,
    steady_size, write_csv,
};
use serde_json::{Value, json};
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

/// The bulk numbers the theory needs, in simulation units, with errors where known.
#[derive(Clone, Debug)]
struct Bulk {
    p_h: f64,
    p_h_err: f64,
    rho: f64,
    rho_err: f64,
    kappa: f64,
    kappa_err: f64,
    gamma: f64,
    v0: f64,
    k_a: f64,
    label: String,
}

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    let mut x = v;
    for k in path {
        x = x.get(k)?;
    }
    x.as_f64()
}

fn read_bulk(path: &Path) -> Result<Bulk> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the bulk numbers {}", path.display()))?;
    let v: Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", path.display()))?;
    let problems = v
        .get("problems")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(Value::as_str)
                .collect::<Vec<_>>()
                .join("; ")
        })
        .filter(|s| !s.is_empty());
    let ti = v.get("theory_input");
    // Either the theory_input table, or the full measurement's fields.
    // With a theory_input table every value comes from it: a value missing or not a
    // number there is an error, never silently replaced by one from elsewhere.
    let from_ti = |name: &str| -> Result<Option<f64>> {
        let Some(t) = ti else { return Ok(None) };
        match t.get(name) {
            None => Ok(None),
            Some(x) => match x.as_f64() {
                Some(f) if f.is_finite() => Ok(Some(f)),
                _ => Err(anyhow!(
                    "{}: `theory_input.{name}` = {x} is not a finite number",
                    path.display()
                )),
            },
        }
    };
    let field = |name: &str, alt: &[&str]| -> Result<f64> {
        if ti.is_some() {
            return from_ti(name)?.ok_or_else(|| {
                anyhow!(
                    "{}: missing `theory_input.{name}` (a number; the theory_input table must give it)",
                    path.display()
                )
            });
        }
        num(&v, alt).ok_or_else(|| {
            anyhow!(
                "{}: missing `theory_input.{name}` (or `{}`){}",
                path.display(),
                alt.join("."),
                problems
                    .as_ref()
                    .map(|p| format!("; the bulk measurement reported: {p}"))
                    .unwrap_or_default()
            )
        })
    };
    let opt = |name: &str, alt: &[&str]| -> Result<f64> {
        if ti.is_some() {
            return Ok(from_ti(name)?.unwrap_or(0.0));
        }
        Ok(num(&v, alt).unwrap_or(0.0))
    };
    let b = Bulk {
        p_h: field("p_h", &["homeostatic", "p_h", "value"])?,
        p_h_err: opt("p_h_error", &["homeostatic", "p_h", "error"])?,
        rho: field("rho", &["homeostatic", "rho_h", "value"])?,
        rho_err: opt("rho_error", &["homeostatic", "rho_h", "error"])?,
        kappa: field("kappa", &["fit", "kappa", "value"])?,
        kappa_err: opt("kappa_error", &["fit", "kappa", "error"])?,
        gamma: field("gamma", &["params_simulation_units", "gamma_b"])?,
        v0: opt("v0", &["params_simulation_units", "v0"])?,
        k_a: field("k_a", &["params_simulation_units", "k_a"])?,
        label: v
            .get("label")
            .and_then(Value::as_str)
            .unwrap_or("bulk")
            .to_string(),
    };
    if !(b.k_a.is_finite() && b.k_a > 0.0) {
        bail!(
            "{}: k_a = {} must be > 0 (it sets the reduced time unit)",
            path.display(),
            b.k_a
        );
    }
    if !(b.v0.is_finite() && b.v0 >= 0.0) {
        bail!("{}: v0 = {} must be finite and >= 0", path.display(), b.v0);
    }
    Ok(b)
}

impl Bulk {
    fn params(&self) -> Result<BulkParams> {
        Ok(BulkParams::new(self.p_h, self.rho, self.kappa, self.gamma)?)
    }
    /// The same with one input moved by δ (for error propagation).
    fn shifted(&self, which: usize, d: f64) -> Result<BulkParams> {
        let (mut p, mut r, mut k) = (self.p_h, self.rho, self.kappa);
        match which {
            0 => p += d,
            1 => r += d,
            _ => k += d,
        }
        Ok(BulkParams::new(p, r, k, self.gamma)?)
    }
    fn errors(&self) -> [f64; 3] {
        [self.p_h_err, self.rho_err, self.kappa_err]
            .map(|e| if e.is_finite() { e.abs() } else { 0.0 })
    }
}

/// One measured profile in the front frame (u = x − x0 ≤ 0), simulation units.
#[derive(Clone, Debug, Default)]
struct Profile {
    u: Vec<f64>,
    value: Vec<f64>,
    error: Vec<f64>,
}

/// What the analysis directory provides.
#[derive(Clone, Debug, Default)]
struct Measured {
    geometry: String,
    /// Expansion speed (σ/τ) and error.
    speed: Option<(f64, f64)>,
    /// Half-width (strip) or radius (colony) at the end, σ.
    x0: Option<f64>,
    p_x: Option<Profile>,
    v: Option<Profile>,
    polarization: Option<Profile>,
    notes: Vec<String>,
    dir: PathBuf,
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
    let mut p = Profile::default();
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
            p.u.push(frame(c));
            p.value.push(v * scale);
            p.error
                .push(if e.is_finite() { e.abs() * scale } else { 0.0 });
        }
    }
    // Fits and plots want increasing u.
    let mut order: Vec<usize> = (0..p.u.len()).collect();
    order.sort_by(|&a, &b| p.u[a].total_cmp(&p.u[b]));
    Ok(Profile {
        u: order.iter().map(|&i| p.u[i]).collect(),
        value: order.iter().map(|&i| p.value[i]).collect(),
        error: order.iter().map(|&i| p.error[i]).collect(),
    })
}

fn read_analysis(dir: &Path, k_a: f64) -> Result<Measured> {
    let phases = dir.join("phases.json");
    let text = std::fs::read_to_string(&phases).with_context(|| {
        format!(
            "{} is not an analysis directory (no readable phases.json; run `colony analyze RUN` first)",
            dir.display()
        )
    })?;
    let v: Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", phases.display()))?;
    let mut m = Measured {
        geometry: v
            .get("geometry")
            .and_then(Value::as_str)
            .unwrap_or("strip")
            .to_string(),
        dir: dir.to_path_buf(),
        ..Measured::default()
    };
    if m.geometry == "bulk" {
        bail!(
            "{}: a periodic bulk run has no front to compare with",
            phases.display()
        );
    }
    // Output velocities are v·v_scale (v_scale = 1/k_a in reduced units).
    let v_scale = num(&v, &["units", "v_scale"]).unwrap_or_else(|| {
        if v.pointer("/units/system").and_then(Value::as_str) == Some("simulation") {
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
    match (
        num(&v, &["speed", "value", "value"]),
        num(&v, &["speed", "value", "error"]),
    ) {
        (Some(s), e) if s.is_finite() => {
            m.speed = Some((s / v_scale, e.unwrap_or(0.0) / v_scale));
        }
        _ => m.notes.push(format!(
            "{}: no expansion speed (speed.value is missing or null)",
            phases.display()
        )),
    }
    let radial = m.geometry == "colony";
    m.x0 = if radial {
        num(&v, &["final", "r0"])
    } else {
        match (
            num(&v, &["final", "x0_left"]),
            num(&v, &["final", "x0_right"]),
        ) {
            (Some(l), Some(r)) => Some(0.5 * (r - l).abs()),
            _ => None,
        }
    };
    // Strip profiles are folded onto the distance d from the front (positive inside):
    // u = −d. Colony profiles are radial: u = r − r0.
    let (prefix, names) = if radial {
        ("radial", ["P_r", "v_r", "polarization"])
    } else {
        ("front", ["P_x", "v_out", "polarization"])
    };
    let r0 = m.x0.unwrap_or(0.0);
    let frame = move |c: f64| if radial { c - r0 } else { -c };
    if radial && m.x0.is_none() {
        m.notes.push(
            "phases.json has no final.r0: radial profiles cannot be put in the front frame".into(),
        );
    }
    for (k, name) in names.iter().enumerate() {
        let path = dir.join(format!("{prefix}_{name}.csv"));
        if !path.exists() || (radial && m.x0.is_none()) {
            m.notes
                .push(format!("{} not found: not compared", path.display()));
            continue;
        }
        let scale = if k == 1 { 1.0 / v_scale } else { 1.0 };
        let p = read_profile(&path, scale, &frame)?;
        if p.u.is_empty() {
            m.notes.push(format!("{}: no rows", path.display()));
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

/// f at the central inputs and its error from one-σ shifts of P_H, ρ, κ (and an extra
/// input with its own error), added in quadrature.
fn propagate(
    b: &Bulk,
    extra: (f64, f64),
    f: &dyn Fn(&BulkParams, f64) -> Result<f64>,
) -> Result<(f64, f64)> {
    let bp = b.params()?;
    let v = f(&bp, extra.0)?;
    let mut var = 0.0;
    for (i, e) in b.errors().into_iter().enumerate() {
        if e > 0.0 {
            // A shift that leaves the domain (ρ or κ ≤ 0) falls back to a smaller one.
            let h = if i == 0 {
                e
            } else {
                e.min(0.5 * [b.p_h, b.rho, b.kappa][i].abs())
            };
            if let Ok(p) = b.shifted(i, h) {
                var += (f(&p, extra.0)? - v).powi(2) * (e / h).powi(2);
            }
        }
    }
    if extra.1 > 0.0 {
        var += (f(&bp, extra.0 + extra.1)? - v).powi(2);
    }
    Ok((v, var.sqrt()))
}

fn finite(name: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        bail!("{name} came out as {x}: the inputs are outside the theory's range")
    }
}

fn q(v: f64, e: f64, unit: &str) -> Value {
    json!({"value": v, "error": e, "unit": unit})
}

pub fn run(a: TheoryArgs) -> Result<()> {
    // Parse everything the user typed before any work, so a typo fails at once.
    let physical_units = a.physical.as_deref().map(parse_physical).transpose()?;
    let b = read_bulk(&a.bulk)?;
    let bp = b
        .params()
        .with_context(|| format!("bulk numbers of {}", a.bulk.display()))?;
    if !(a.dx.is_finite() && a.dx > 0.0) {
        bail!("--dx = {}: the growth-layer width must be > 0 (σ)", a.dx);
    }
    if a.points < 2 {
        bail!("--points = {}: need at least 2", a.points);
    }
    let ka = b.k_a;
    let red_v = |v: f64| v / ka;
    let mut notes = Vec::new();
    let measured = match &a.analysis {
        Some(d) => Some(read_analysis(d, ka)?),
        None => None,
    };
    if let Some(m) = &measured {
        notes.extend(m.notes.iter().cloned());
        check_run_matches(m, &a.bulk, &mut notes);
    }
    let radial = measured.as_ref().is_some_and(|m| m.geometry == "colony");
    // Measured speed: --speed (reduced) over the analysis (already in σ/τ).
    if let Some(&x) = a
        .speed
        .iter()
        .find(|x| !(x.is_finite() && x.abs() <= MAX_SPEED))
    {
        bail!("--speed = {x:e}: a speed V (and error) with |V| <= {MAX_SPEED:e} σ·k_a");
    }
    let speed: Option<(f64, f64)> = match a.speed.as_slice() {
        [] => measured.as_ref().and_then(|m| m.speed),
        [v] => Some((v * ka, 0.0)),
        [v, e] => Some((v * ka, e.abs() * ka)),
        more => bail!("--speed takes V or V,ERR, got {} values", more.len()),
    };
    let x0 = a.x0.or(measured.as_ref().and_then(|m| m.x0));
    if let Some(x) = x0
        && !(x.is_finite() && x > 0.0)
    {
        bail!("the half-width / radius x0 = {x} must be > 0 (σ)");
    }
    let lambda = bp.lambda();
    let s = bp.speed_scale();

    // Motility from the measured polarization profile.
    let mut motility: Option<Motility> = None;
    let mut motility_doc = Value::Null;
    if b.v0 > 0.0 {
        match measured.as_ref().and_then(|m| m.polarization.as_ref()) {
            Some(pol) => {
                let depth = (-pol.u.iter().copied().fold(0.0, f64::min)).max(1.0);
                let err = (pol.error.iter().all(|e| *e > 0.0)).then_some(pol.error.as_slice());
                match fit_polarization_profile(&bp, b.v0, &pol.u, &pol.value, err, depth) {
                    Ok(f) => {
                        motility = Some(f.motility()?);
                        motility_doc = json!({
                            "F": q(f.f, f.f_err, "ε/σ³"),
                            "lambda_m": q(f.lambda_m, f.lambda_m_err, "σ"),
                            "T": q(f.tension, f.tension_err, "ε/σ²"),
                            "points": f.n_used, "chi2_reduced": f.chi2_reduced,
                            "from": "exponential fit F·e^{(x−x0)/λm} to 2ργv0⟨p·outward⟩ of the measured polarization",
                        });
                    }
                    Err(e) => notes.push(format!(
                        "motile (v0 = {}) but the polarization fit failed ({e}); predicting without motility",
                        b.v0
                    )),
                }
            }
            None => notes.push(format!(
                "motile (v0 = {}) but no measured polarization profile: predicting without the motility tension",
                b.v0
            )),
        }
    }

    // Surface growth Δk·Δx: given, or inverted from the measured speed, or none.
    let dk_dx_of = |p: &BulkParams, v: f64| -> Result<f64> {
        Ok(if radial {
            let r = x0.unwrap_or(50.0 * p.lambda()).min(500.0 * p.lambda());
            v - RadialColony::new(*p, 0.0, r, motility)?
                .solve(2)?
                .edge_velocity
        } else if let Some(m) = &motility {
            dk_dx_from_speed_motile(p, m, v)?
        } else if let Some(x) = x0 {
            dk_dx_from_speed_finite(p, x, v)?
        } else {
            dk_dx_from_speed(p, v)?
        })
    };
    let (dk_dx, dk_dx_err, dk_dx_source) = match (a.dk_dx, speed) {
        (Some(d), _) => (d * ka, 0.0, "given (--dk-dx)".to_string()),
        (None, Some(v)) => {
            let (d, e) = propagate(&b, v, &dk_dx_of)?;
            (d, e, "from the measured expansion speed".to_string())
        }
        (None, None) => {
            notes.push(
                "no measured speed and no --dk-dx: predictions without surface growth (Δk·Δx = 0)"
                    .into(),
            );
            (0.0, 0.0, "none (0)".to_string())
        }
    };
    finite("Δk·Δx", dk_dx)?;
    let dk = dk_dx / a.dx;
    // Δk of the piecewise layer that reproduces the measured speed.
    let dk_piecewise = match speed {
        Some((v, e)) if !radial && motility.is_none() => Some(propagate(&b, (v, e), &|p, v| {
            Ok(dk_from_speed_piecewise(p, a.dx, x0, v)?)
        })?),
        _ => None,
    };

    // Models.
    let depth = a
        .depth
        .unwrap_or_else(|| {
            let m = measured
                .as_ref()
                .and_then(|m| m.p_x.as_ref())
                .map_or(0.0, |p| -p.u.iter().copied().fold(0.0, f64::min));
            m.max(6.0 * lambda)
        })
        .min(x0.unwrap_or(f64::INFINITY));
    if !(depth.is_finite() && depth > 0.0) {
        bail!("--depth = {depth}: must be > 0 (σ)");
    }
    let grid = colony_theory::front_grid(depth, a.points)?;
    let x0_large = x0.unwrap_or((30.0 * lambda).max(2.0 * depth));
    let delta: Box<dyn FrontProfile> = match (&motility, x0) {
        (Some(m), _) => Box::new(StripFront::motile(bp, dk_dx, *m)?),
        (None, Some(x)) => Box::new(DeltaStrip::new(bp, dk_dx, x)?),
        (None, None) => Box::new(StripFront::non_motile(bp, dk_dx)?),
    };
    let delta_table = profile_table(delta.as_ref(), &grid)?;
    let dk_pw = dk_piecewise.map_or(dk, |d| d.0);
    let piecewise = if motility.is_some() {
        None
    } else if a.dx >= x0_large {
        notes.push(format!(
            "piecewise form skipped: the growth layer Δx = {}σ is not thinner than the half-width x0 = {x0_large}σ",
            a.dx
        ));
        None
    } else {
        Some(PiecewiseStrip::new(bp, dk_pw, a.dx, x0_large)?)
    };
    let piecewise_table = match &piecewise {
        Some(p) => Some(profile_table(p, &grid)?),
        None => None,
    };
    let radial_sol = if radial {
        let r = x0.ok_or_else(|| anyhow!("a colony comparison needs its radius (--x0)"))?;
        Some(RadialColony::new(bp, dk_dx, r, motility)?.solve(a.points)?)
    } else {
        None
    };

    // Phase and critical pressure (large colony).
    let front = match &motility {
        Some(m) => StripFront::motile(bp, dk_dx, *m)?,
        None => StripFront::non_motile(bp, dk_dx)?,
    };
    let decision = front.classify();
    let p_h_c_pw = critical_pressure_piecewise(&bp, dk, a.dx);
    let size = match steady_size(&bp, dk_dx) {
        Ok(w) => {
            json!({"value": w, "unit": "σ", "meaning": "steady full width 2λ·atanh(P_H^C/P_H)"})
        }
        Err(e) => json!({"value": null, "reason": e.to_string()}),
    };
    let phase_name = match decision.phase {
        colony_theory::Phase::I => "I: finite size",
        colony_theory::Phase::II => "II: grows without bound under tension",
        colony_theory::Phase::III => "III: grows without bound under pressure",
    };
    // Speeds side by side (σ/τ); errors from P_H, ρ, κ (and Δk·Δx).
    let bulk_part = propagate(&b, (0.0, 0.0), &|p, _| {
        Ok(p.p_h() * p.speed_scale()
            + motility.map_or(0.0, |m| m.effective_tension(p.lambda()) * p.speed_scale()))
    })?;
    let v_delta = delta.front_speed();
    let v_pw = piecewise.as_ref().map(PiecewiseStrip::front_speed);
    let v_radial = radial_sol.as_ref().map(|r| r.front_speed);
    let v_theory = v_radial.or(v_pw).unwrap_or(v_delta);
    for (n, v) in [("delta speed", v_delta), ("theory speed", v_theory)] {
        finite(n, v)?;
    }

    let out = a.out.clone().unwrap_or_else(|| match &a.analysis {
        Some(d) => d.join("theory"),
        None => PathBuf::from("theory-out"),
    });
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    // Profiles CSV in reduced units.
    let mut headers = vec!["x_minus_x0", "p_x_delta", "v_delta"];
    let mut cols: Vec<Vec<f64>> = vec![
        delta_table.x_minus_x0.clone(),
        delta_table.p_x.clone(),
        delta_table.v.iter().map(|v| red_v(*v)).collect(),
    ];
    if let Some(t) = &piecewise_table {
        headers.extend(["p_x_piecewise", "v_piecewise"]);
        cols.push(t.p_x.clone());
        cols.push(t.v.iter().map(|v| red_v(*v)).collect());
    }
    if cols.iter().flatten().any(|x| !x.is_finite()) {
        bail!("a predicted profile is not finite: the bulk numbers are outside the theory's range");
    }
    let col_refs: Vec<&[f64]> = cols.iter().map(Vec::as_slice).collect();
    let csv_path = out.join("theory_profile.csv");
    write_table(&csv_path, &headers, &col_refs)?;
    let mut files = vec![csv_path];
    if let Some(r) = &radial_sol {
        let t = r.front_table();
        let v: Vec<f64> = t.v.iter().map(|v| red_v(*v)).collect();
        let p = out.join("theory_radial.csv");
        write_table(
            &p,
            &["x_minus_x0", "r", "p", "p_r", "sigma_tt", "v_r"],
            &[&t.x_minus_x0, &r.r, &r.p, &t.p_x, &r.sigma_tt, &v],
        )?;
        files.push(p);
    }

    // Comparison figure: measured solid with band, theory dashed, velocity dotted.
    let reduce = |t: &ProfileTable| ProfileTable {
        x_minus_x0: t.x_minus_x0.clone(),
        p_x: t.p_x.clone(),
        v: t.v.iter().map(|v| red_v(*v)).collect(),
    };
    let main_table = match (&radial_sol, &piecewise_table) {
        (Some(r), _) => reduce(&r.front_table()),
        (None, Some(p)) => reduce(p),
        (None, None) => reduce(&delta_table),
    };
    let main_label = if radial {
        "radial"
    } else if piecewise_table.is_some() {
        "piecewise"
    } else if motility.is_some() {
        "motile"
    } else {
        "delta"
    };
    let delta_red = reduce(&delta_table);
    let meas_p = measured.as_ref().and_then(|m| m.p_x.clone());
    // The measured velocity is drawn only where it was sampled at the pressure's bins.
    let meas_v: Option<Vec<f64>> = match (&meas_p, measured.as_ref().and_then(|m| m.v.as_ref())) {
        (Some(p), Some(v)) if p.u == v.u => Some(v.value.iter().map(|x| red_v(*x)).collect()),
        (Some(_), Some(_)) => {
            notes.push(
                "measured velocity bins differ from the pressure's: velocity not overlaid".into(),
            );
            None
        }
        _ => None,
    };
    let speed_red = speed.map(|(v, e)| (red_v(v), red_v(e)));
    let label_main = b.label.clone();
    let title = match main_label {
        "piecewise" => format!(
            "theory (growth layer Δx = {}σ) vs simulation — {}",
            a.dx, b.label
        ),
        m => format!("theory ({m}) vs simulation — {}", b.label),
    };
    let mut fig = ComparisonFigure::new(title)
        .labels("x − x0 [σ]", "P_x [ε/σ²]", "v [σ·k_a]")
        .curve(ComparisonCurve {
            label: &label_main,
            theory: &main_table,
            measured: meas_p.as_ref().map(|p| MeasuredProfile {
                x_minus_x0: &p.u,
                p_x: &p.value,
                p_x_err: Some(&p.error),
                v: meas_v.as_deref(),
            }),
            speed_theory: red_v(v_theory),
            speed_measured: speed_red,
        });
    let label_delta = "delta form".to_string();
    if main_label != "delta" && main_label != "motile" {
        fig = fig.curve(ComparisonCurve {
            label: &label_delta,
            theory: &delta_red,
            measured: None,
            speed_theory: red_v(v_delta),
            speed_measured: None,
        });
    }
    let png = out.join("comparison.png");
    fig.save_png(&png)
        .with_context(|| format!("drawing {}", png.display()))?;
    files.push(png);

    let mut speeds = serde_json::Map::new();
    speeds.insert(
        "measured".into(),
        speed.map_or(Value::Null, |(v, e)| q(red_v(v), red_v(e), "σ·k_a")),
    );
    speeds.insert(
        "bulk_part".into(),
        json!({"value": red_v(bulk_part.0), "error": red_v(bulk_part.1), "unit": "σ·k_a",
               "meaning": "(P_H + T/(1 + λm/λ))·sqrt(κ/(4ργ)): expansion without surface growth"}),
    );
    speeds.insert(
        "delta".into(),
        json!({"value": red_v(v_delta), "unit": "σ·k_a",
               "meaning": "v(x0) + Δk·Δx with the delta surface growth (equals the measured speed when Δk·Δx was inferred from it)"}),
    );
    if let Some(v) = v_pw {
        speeds.insert(
            "piecewise".into(),
            json!({"value": red_v(v), "unit": "σ·k_a", "meaning": format!("growth layer of width Δx = {}σ with Δk = {}/τ", a.dx, dk_pw)}),
        );
    }
    if let Some(v) = v_radial {
        speeds.insert(
            "radial".into(),
            json!({"value": red_v(v), "unit": "σ·k_a", "meaning": "2D disk of the measured radius, dr0/dt"}),
        );
    }
    let mut doc = json!({
        "colony_version": env!("CARGO_PKG_VERSION"),
        "bulk_file": a.bulk.display().to_string(),
        "analysis": a.analysis.as_ref().map(|p| p.display().to_string()),
        "geometry": if radial { "colony" } else { "strip" },
        "units": "simulation units (σ = ε = m = 1, τ) unless marked; reduced: velocities σ·k_a, rates k_a, κ* = κ/k_a",
        "bulk": {
            "p_h": q(b.p_h, b.p_h_err, "ε/σ²"),
            "rho": q(b.rho, b.rho_err, "cells/σ²"),
            "kappa": q(b.kappa, b.kappa_err, "σ²/(ε·τ)"),
            "kappa_reduced": q(b.kappa / ka, b.kappa_err / ka, "κ*"),
            "gamma": q(b.gamma, 0.0, "ε·τ/σ²"),
            "v0": b.v0, "k_a": ka,
        },
        "lambda": q(lambda, propagate(&b, (0.0, 0.0), &|p, _| Ok(p.lambda()))?.1, "σ"),
        "speed_scale": q(red_v(s), red_v(propagate(&b, (0.0, 0.0), &|p, _| Ok(p.speed_scale()))?.1), "σ·k_a per ε/σ²"),
        "dk_dx": {"value": red_v(dk_dx), "error": red_v(dk_dx_err), "unit": "σ·k_a", "source": dk_dx_source},
        "dx": {"value": a.dx, "unit": "σ"},
        "dk": {"value": dk / ka, "error": dk_dx_err / a.dx / ka, "unit": "k_a", "meaning": "Δk = Δk·Δx / Δx"},
        "dk_piecewise": dk_piecewise.map(|(v, e)| json!({"value": v / ka, "error": e / ka, "unit": "k_a",
            "meaning": "Δk of a growth layer of width Δx that gives the measured speed (piecewise form)"})),
        "x0": x0.map(|x| json!({"value": x, "unit": "σ", "from": if a.x0.is_some() { "--x0" } else { "analysis" }})),
        "motility": motility_doc,
        "phase": {
            "phase": format!("{:?}", decision.phase),
            "name": phase_name,
            "p_h": decision.p_h,
            "p_h_critical": decision.p_h_c,
            "p_h_critical_piecewise": p_h_c_pw,
            "large_colony_front_speed": red_v(decision.front_speed),
            "steady_size": size,
            "reason": "I if P_H ≤ P_H^C = −Δk·Δx·sqrt(4ργ/κ) − T/(1 + λm/λ), else III if P_H > 0, else II",
        },
        "speeds": speeds,
        "notes": notes,
    });
    if let Some(pu) = &physical_units {
        doc["physical"] = physical(pu, &b, lambda, s, dk_dx, dk, speed, v_theory, &decision)?;
        let csv = out.join("theory_profile_physical.csv");
        let x: Vec<f64> = main_table
            .x_minus_x0
            .iter()
            .map(|x| pu.length_m(*x) * 1e6)
            .collect();
        let p: Vec<f64> = main_table
            .p_x
            .iter()
            .map(|x| pu.stress_2d_n_per_m(*x) * 1e3)
            .collect();
        let v: Vec<f64> = main_table
            .v
            .iter()
            .map(|x| pu.velocity_um_per_h(*x))
            .collect();
        write_table(
            &csv,
            &["x_minus_x0_um", "p_x_mN_per_m", "v_um_per_h"],
            &[&x, &p, &v],
        )?;
        files.push(csv);
    }
    let names: Vec<String> = files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .chain(["theory.json".to_string()])
        .collect();
    doc["files"] = json!(names);
    let path = out.join("theory.json");
    colony_core::run::write_atomic(&path, &serde_json::to_vec_pretty(&doc)?)?;

    println!(
        "{}: λ = {:.3} σ, s = {:.4} σ·k_a per ε/σ², Δk·Δx = {:.4} ± {:.4} σ·k_a ({}), Δk = {:.4} k_a (Δx = {}σ)",
        b.label,
        lambda,
        red_v(s),
        red_v(dk_dx),
        red_v(dk_dx_err),
        doc["dk_dx"]["source"].as_str().unwrap_or_default(),
        dk / ka,
        a.dx
    );
    println!(
        "phase {} (P_H = {:.4}, P_H^C = {:.4} ε/σ²)",
        phase_name, decision.p_h, decision.p_h_c
    );
    let fmt = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:.4}", red_v(v)));
    println!(
        "expansion speed [σ·k_a]: measured {}{}, theory {} ({main_label}), delta {}, bulk part {:.4} ± {:.4}",
        fmt(speed.map(|s| s.0)),
        speed.map_or(String::new(), |s| format!(" ± {:.4}", red_v(s.1))),
        fmt(Some(v_theory)),
        fmt(Some(v_delta)),
        red_v(bulk_part.0),
        red_v(bulk_part.1)
    );
    for n in &notes {
        println!("note: {n}");
    }
    println!("wrote {}", out.display());
    Ok(())
}

/// Warns when the analysed run was made at other parameters than the bulk numbers.
fn check_run_matches(m: &Measured, bulk: &Path, notes: &mut Vec<String>) {
    let run = m.dir.parent().map(|d| d.join("summary.json"));
    let (Some(run), Ok(btext)) = (run, std::fs::read_to_string(bulk)) else {
        return;
    };
    let (Ok(rtext), Ok(bv)) = (
        std::fs::read_to_string(&run),
        serde_json::from_str::<Value>(&btext),
    ) else {
        return;
    };
    let Ok(rv) = serde_json::from_str::<Value>(&rtext) else {
        return;
    };
    for k in [
        "g", "epsilon", "v0", "gamma_b", "k_a", "gamma_c", "gamma_t", "kbt",
    ] {
        let (Some(a), Some(b)) = (
            num(&rv, &["params_simulation_units", k]),
            num(&bv, &["params_simulation_units", k]),
        ) else {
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

#[allow(clippy::too_many_arguments)]
fn physical(
    pu: &PhysicalUnits,
    b: &Bulk,
    lambda: f64,
    s: f64,
    dk_dx: f64,
    dk: f64,
    speed: Option<(f64, f64)>,
    v_theory: f64,
    d: &colony_theory::PhaseDecision,
) -> Result<Value> {
    let ka = b.k_a;
    let stress = |p: f64| pu.stress_2d_n_per_m(p) * 1e3;
    let mut v = json!({
        "scales": {"sigma_m": pu.sigma_m(), "inv_ka_s": pu.inv_ka_s(), "epsilon_j": pu.epsilon_j(), "height_m": pu.height_m()},
        "p_h": q(stress(b.p_h), stress(b.p_h_err), "mN/m"),
        "p_h_critical": {"value": stress(d.p_h_c), "unit": "mN/m"},
        "rho": q(pu.density_per_m2(b.rho) * 1e-6, pu.density_per_m2(b.rho_err) * 1e-6, "cells/mm²"),
        "kappa": q(pu.kappa_m_per_n_s(b.kappa / ka), pu.kappa_m_per_n_s(b.kappa_err / ka), "m/(N·s)"),
        "gamma": {"value": pu.friction_n_s_per_m(b.gamma * ka), "unit": "N·s/m"},
        "lambda": {"value": pu.length_m(lambda) * 1e6, "unit": "µm"},
        "speed_scale": {"value": pu.velocity_um_per_h(s / ka) / (stress(1.0)), "unit": "µm/h per mN/m"},
        "dk_dx": {"value": pu.velocity_um_per_h(dk_dx / ka), "unit": "µm/h"},
        "dk": {"value": dk / ka / pu.time_h(1.0), "unit": "1/h"},
        "speed_theory": {"value": pu.velocity_um_per_h(v_theory / ka), "unit": "µm/h"},
        "speed_measured": speed.map(|(v, e)| q(pu.velocity_um_per_h(v / ka), pu.velocity_um_per_h(e / ka), "µm/h")),
    });
    if pu.height_m().is_some() {
        v["p_h_3d"] = json!({"value": pu.stress_3d_pa(b.p_h)?, "unit": "Pa"});
    }
    Ok(v)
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
