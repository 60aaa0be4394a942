//! The calibration spec (TOML): the parameters to search, fixed overrides, the targets and
//! how far to refine.
//!
//! ```toml
//! name = "defaults"               # optional; defaults to the spec's file stem
//! threads = 1                     # threads per run
//!
//! [search]                        # parameters searched, with their ranges
//! "model.gamma_b" = { min = 0.01, max = 0.3, log = true, grid = 4 }
//! "model.r_c" = { min = 1.15, max = 1.40, grid = 3 }
//! "model.polarity" = { values = ["inherit", "redraw"] }   # categorical: [screen] only
//!
//! [set]                           # fixed for every run of every target
//! "model.kBT" = 0.1
//!
//! [refine]
//! rounds = 2                      # refinement rounds after the grid (1..=100)
//! points = 3                      # new points per round (1..=100)
//! replicas = 3                    # seeds of the best point at the end (1..=100)
//!
//! [screen]                        # optional: screening instead of grid and refinement
//! design = "lhs"                  # Latin hypercube (the only design)
//! points = 24                     # design points (>= 4)
//! seed = 1                        # design seed
//!
//! [physical]                      # only for profile targets in physical units
//! sigma = "20um"
//! inv_ka = "120h"
//! epsilon = "2e-12J"
//!
//! [[target]]
//! name = "strip-speed"
//! base = "strip.toml"             # a run config (relative to this file) or an inline table
//! set = { "model.G" = 16.4 }      # overrides for this target's runs
//! observable = "speed"            # see `Observable`
//! value = 0.6                     # with tolerance = 0.2 (absolute) or factor = 1.5
//! # range = [0.3, 1e9]            # or a range (tolerance softens its edges)
//! # phase = "II"                  # or a phase (observable = "phase")
//! weight = 1.0
//! ```
//!
//! With `[screen]` every target is run at the points of a Latin hypercube over the
//! `[search]` ranges (`grid` is ignored, `log = true` ranges are sampled uniformly in log,
//! categorical values as evenly as the design allows) and each parameter is ranked by its
//! partial rank correlation with each target (see [`crate::screen`]); `[refine]` is unused.

use crate::error::{CalError, Result};
use colony_core::Config;
use colony_sweep::spec::{get_path, resolve, set_path};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// More grid points than this is almost surely a typo.
pub const MAX_GRID: usize = 400;
/// Screening points above this are almost surely a typo too.
pub const MAX_SCREEN: usize = 5000;

#[derive(Clone, Debug)]
pub struct CalSpec {
    pub name: String,
    pub source: String,
    pub text: String,
    pub params: Vec<SearchParam>,
    pub targets: Vec<Target>,
    pub refine: Refine,
    pub threads: usize,
    /// Screening design; when set it replaces grid and refinement.
    pub screen: Option<Screen>,
}

/// The `[screen]` table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Screen {
    /// Always "lhs" (Latin hypercube).
    pub design: String,
    pub points: usize,
    pub seed: u64,
}

/// One searched parameter: a dotted config path and its range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchParam {
    pub path: String,
    pub min: f64,
    pub max: f64,
    /// Searched on a logarithmic scale.
    pub log: bool,
    /// Grid points along this axis in the first round.
    pub grid: usize,
    /// Values of a categorical parameter (screening only); then min = 0, max = k − 1 and a
    /// point's value is the index of its level.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub levels: Vec<toml::Value>,
}

impl SearchParam {
    pub fn is_categorical(&self) -> bool {
        !self.levels.is_empty()
    }
    /// Unit coordinate u in [0, 1] to the parameter value (a categorical level's index).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.is_categorical() {
            (u * self.max).round()
        } else if self.log {
            (self.min.ln() + u * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + u * (self.max - self.min)
        }
    }
    /// Parameter value to its unit coordinate.
    pub fn unit(&self, v: f64) -> f64 {
        if self.is_categorical() {
            v / self.max
        } else if self.log {
            (v.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        }
    }
    /// What a run's config gets for value `v`.
    pub fn config_value(&self, v: f64) -> toml::Value {
        match self.levels.get(v.round().max(0.0) as usize) {
            Some(l) if self.is_categorical() => l.clone(),
            _ => toml::Value::Float(v),
        }
    }
    /// `v` as written in tables: the level for a categorical parameter.
    pub fn label(&self, v: f64) -> String {
        match self.config_value(v) {
            toml::Value::String(s) => s,
            other => other.to_string(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refine {
    pub rounds: usize,
    pub points: usize,
    pub replicas: usize,
}

impl Default for Refine {
    fn default() -> Self {
        Refine {
            rounds: 2,
            points: 3,
            replicas: 3,
        }
    }
}

/// What a target measures in each of its runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Observable {
    /// A scalar result column of the run's sweep point (`colony sweep collect` naming, e.g.
    /// `phases.speed.value.value`), with its error column if it has one.
    Column {
        value: String,
        error: Option<String>,
    },
    /// The growth phase (I–IV) of the run's analysis.
    Phase,
    /// Diffusion constant of cell centres from the trajectory (σ²/τ).
    Diffusion,
    /// Distance of a measured profile from a reference: RMS of the differences in units of
    /// their combined errors over the reference points inside the measured range.
    Profile {
        /// `analysis/NAME.csv` of the run (e.g. `front_P_x`).
        profile: String,
        reference: PathBuf,
        /// Units the reference file is in.
        x_unit: String,
        y_unit: String,
        /// The reference (x, y, error) in reduced units.
        #[serde(skip)]
        points: Vec<(f64, f64, f64)>,
    },
}

impl Observable {
    pub fn describe(&self) -> String {
        match self {
            Observable::Column { value, .. } => match value.as_str() {
                "phases.speed.value.value" => "expansion speed (σ·k_a)".into(),
                "phases.retrograde.value.value" => "largest retrograde flow (σ·k_a)".into(),
                "phases.bulk_pressure.value" => "bulk pressure (ε/σ²)".into(),
                "phases.growth.value.value" => "dN/dt (cells per t·k_a)".into(),
                "phases.alpha.value.value" => "exponent α of N ∝ t^α".into(),
                other => other.to_string(),
            },
            Observable::Phase => "phase".into(),
            Observable::Diffusion => "cell diffusion constant D (σ²/τ)".into(),
            Observable::Profile { profile, .. } => {
                format!("RMS distance of {profile} from reference (errors)")
            }
        }
    }
}

/// How close a measured value must be.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Goal {
    /// |m − value| within `tolerance` (added in quadrature to the measurement error).
    Value { value: f64, tolerance: f64 },
    /// m/value within a factor (log scale); m must be positive.
    Factor { value: f64, factor: f64 },
    /// lo <= m <= hi; `tolerance` sets how steeply leaving the range costs.
    Range { lo: f64, hi: f64, tolerance: f64 },
    /// One of these phases.
    Phase { phases: Vec<String> },
}

#[derive(Clone, Debug)]
pub struct Target {
    pub name: String,
    /// The full config of the target's runs (defaults filled in, `set`s applied).
    pub base: toml::Table,
    pub observable: Observable,
    pub goal: Goal,
    pub weight: f64,
}

impl CalSpec {
    pub fn from_file(path: &Path) -> Result<CalSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| CalError::io(path, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("calibration");
        CalSpec::parse(&text, dir, &path.display().to_string(), stem)
    }

    pub fn parse(text: &str, dir: &Path, source: &str, default_name: &str) -> Result<CalSpec> {
        let err = |msg: String| CalError::Spec {
            path: source.to_string(),
            msg,
        };
        let raw: toml::Table = toml::from_str(text).map_err(|e| err(last_line(&e.to_string())))?;
        for k in raw.keys() {
            if !matches!(
                k.as_str(),
                "name" | "threads" | "search" | "set" | "refine" | "screen" | "physical" | "target"
            ) {
                return Err(err(format!(
                    "unknown key `{k}` (allowed: name, threads, search, set, refine, screen, physical, target)"
                )));
            }
        }
        let name = match raw.get("name") {
            None => default_name.to_string(),
            Some(toml::Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(_) => return Err(err("`name` must be a non-empty string".into())),
        };
        let threads = match raw.get("threads") {
            None => 1,
            Some(toml::Value::Integer(n)) if (1..=1024).contains(n) => *n as usize,
            Some(v) => {
                return Err(err(format!(
                    "`threads` = {v}: must be an integer in 1..=1024"
                )));
            }
        };

        let search = table(&raw, "search").map_err(err)?;
        if search.is_empty() {
            return Err(err(
                "no [search]: name at least one parameter, e.g. \"model.gamma_b\" = { min = 0.01, max = 0.3, log = true }".into(),
            ));
        }
        let mut params = Vec::new();
        for (path, v) in &search {
            params.push(search_param(path, v).map_err(|m| err(format!("search `{path}`: {m}")))?);
        }
        let screen = screen(raw.get("screen")).map_err(|m| err(format!("[screen]: {m}")))?;
        if screen.is_none()
            && let Some(p) = params.iter().find(|p| p.is_categorical())
        {
            return Err(err(format!(
                "search `{}`: categorical `values` are only searched by a screening ([screen]); give min and max for a calibration",
                p.path
            )));
        }
        let grid: usize = params
            .iter()
            .map(|p| p.grid)
            .try_fold(1usize, |a, g| a.checked_mul(g))
            .unwrap_or(usize::MAX);
        // A screening ignores `grid`.
        if screen.is_none() && grid > MAX_GRID {
            return Err(err(format!(
                "the first-round grid has {grid} points, more than {MAX_GRID}: lower `grid` of the searched parameters"
            )));
        }

        let set = flat(&table(&raw, "set").map_err(err)?);
        let refine = refine(raw.get("refine")).map_err(|m| err(format!("[refine]: {m}")))?;
        let physical =
            physical(raw.get("physical")).map_err(|m| err(format!("[physical]: {m}")))?;

        let targets_raw = match raw.get("target") {
            Some(toml::Value::Array(a)) if !a.is_empty() => a.clone(),
            None => {
                return Err(err(
                    "no [[target]]: give at least one target (observable and goal)".into(),
                ));
            }
            Some(_) => return Err(err("`target` must be an array of tables [[target]]".into())),
        };
        let mut targets = Vec::new();
        for (i, t) in targets_raw.iter().enumerate() {
            let toml::Value::Table(t) = t else {
                return Err(err(format!("target {i} is not a table")));
            };
            let tname = match t.get("name") {
                Some(toml::Value::String(s)) if valid_name(s) => s.clone(),
                Some(_) => {
                    return Err(err(format!(
                        "target {i}: `name` must be letters, digits, '-' or '_'"
                    )));
                }
                None => format!("target{i}"),
            };
            if targets.iter().any(|x: &Target| x.name == tname) {
                return Err(err(format!("two targets are named `{tname}`")));
            }
            let tt = target(t, &tname, dir, &set, &params, physical.as_ref())
                .map_err(|m| err(format!("target `{tname}`: {m}")))?;
            targets.push(tt);
        }
        Ok(CalSpec {
            name,
            source: source.to_string(),
            text: text.to_string(),
            params,
            targets,
            refine,
            threads,
            screen,
        })
    }
}

/// Physical units of a reference profile: σ in m, 1/k_a in s, ε in J.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physical {
    pub sigma_m: f64,
    pub inv_ka_s: f64,
    pub epsilon_j: f64,
}

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 64
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

fn table(raw: &toml::Table, key: &str) -> std::result::Result<toml::Table, String> {
    match raw.get(key) {
        None => Ok(toml::Table::new()),
        Some(toml::Value::Table(t)) => Ok(t.clone()),
        Some(v) => Err(format!("`{key}` must be a table, not a {}", v.type_str())),
    }
}

/// `[set]` tables may be written nested (`[set.model]`) or dotted (`"model.kBT"`).
fn flat(t: &toml::Table) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    colony_sweep::spec::flatten_set(t, "", &mut out);
    out
}

fn num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn search_param(path: &str, v: &toml::Value) -> std::result::Result<SearchParam, String> {
    let toml::Value::Table(t) = v else {
        return Err("give a table { min = .., max = .. } (optionally log = true, grid = 3)".into());
    };
    if t.contains_key("values") {
        return categorical_param(path, t);
    }
    for k in t.keys() {
        if !matches!(k.as_str(), "min" | "max" | "log" | "grid") {
            return Err(format!("unknown key `{k}` (allowed: min, max, log, grid)"));
        }
    }
    let min = t.get("min").and_then(num).ok_or("needs a numeric `min`")?;
    let max = t.get("max").and_then(num).ok_or("needs a numeric `max`")?;
    let log = match t.get("log") {
        None => false,
        Some(toml::Value::Boolean(b)) => *b,
        Some(_) => return Err("`log` must be true or false".into()),
    };
    let grid = match t.get("grid") {
        None => 3,
        Some(toml::Value::Integer(g)) if (1..=50).contains(g) => *g as usize,
        Some(g) => return Err(format!("`grid` = {g}: must be an integer in 1..=50")),
    };
    if !(min.is_finite() && max.is_finite() && min < max) {
        return Err(format!("min = {min}, max = {max}: need finite min < max"));
    }
    if log && min <= 0.0 {
        return Err(format!("min = {min}: a log-scaled range needs min > 0"));
    }
    // The parameter must exist in the config and take any real value of its range: an
    // integer key would take the grid's whole values and fail at the first fractional one.
    match default_value(path) {
        Some(toml::Value::Integer(i)) => {
            return Err(format!(
                "an integer key (default {i}): a calibration searches real-valued keys only, as its points fall between integers; fix it in [set] or vary it with `colony sweep`"
            ));
        }
        Some(v @ (toml::Value::String(_) | toml::Value::Boolean(_))) => {
            return Err(format!(
                "a {} key (default {v}): min/max search a real-valued key; list its values with `values = [...]` in a screening ([screen])",
                v.type_str()
            ));
        }
        _ => {}
    }
    probe_config(path, toml::Value::Float(min))?;
    Ok(SearchParam {
        path: path.to_string(),
        min,
        max,
        log,
        grid,
        levels: Vec::new(),
    })
}

/// Config keys whose default is "not given" (absent from the defaults table).
const OPTIONAL_KEYS: [&str; 2] = ["model.D_R", "model.R_ELJ"];

/// The default value of a config key (None for optional keys and unknown ones).
fn default_value(path: &str) -> Option<toml::Value> {
    let t: toml::Table = toml::from_str(&Config::default().to_toml_string()).ok()?;
    get_path(&t, path).cloned()
}

/// A config table with the defaults, to check that a key exists and takes a value.
fn probe_config(path: &str, v: toml::Value) -> std::result::Result<(), String> {
    let mut probe: toml::Table =
        toml::from_str(&Config::default().to_toml_string()).map_err(|e| e.to_string())?;
    if get_path(&probe, path).is_none() && !OPTIONAL_KEYS.contains(&path) {
        return Err(
            "not a config parameter (use the dotted path of a config key, e.g. model.gamma_b)"
                .into(),
        );
    }
    set_path(&mut probe, path, v)
}

/// `{ values = ["a", "b"] }`: a knob with a list of strings (or booleans).
fn categorical_param(path: &str, t: &toml::Table) -> std::result::Result<SearchParam, String> {
    if let Some(k) = t.keys().find(|k| k.as_str() != "values") {
        return Err(format!(
            "unknown key `{k}` next to `values` (a categorical parameter has only `values`)"
        ));
    }
    let Some(toml::Value::Array(vals)) = t.get("values") else {
        return Err("`values` must be a list, e.g. values = [\"inherit\", \"redraw\"]".into());
    };
    if vals.len() < 2 {
        return Err(format!(
            "`values` has {} value(s): a categorical parameter needs at least 2",
            vals.len()
        ));
    }
    for (i, v) in vals.iter().enumerate() {
        if !matches!(v, toml::Value::String(_) | toml::Value::Boolean(_)) {
            return Err(format!("`values`: {v} is not a string (or boolean)"));
        }
        if vals[..i].contains(v) {
            return Err(format!("`values`: {v} is given twice"));
        }
    }
    probe_config(path, vals[0].clone())?;
    Ok(SearchParam {
        path: path.to_string(),
        min: 0.0,
        max: (vals.len() - 1) as f64,
        log: false,
        grid: vals.len(),
        levels: vals.clone(),
    })
}

fn screen(v: Option<&toml::Value>) -> std::result::Result<Option<Screen>, String> {
    let Some(v) = v else { return Ok(None) };
    let toml::Value::Table(t) = v else {
        return Err("must be a table".into());
    };
    let mut s = Screen {
        design: "lhs".into(),
        points: 24,
        seed: 1,
    };
    for (k, v) in t {
        match (k.as_str(), v) {
            ("design", toml::Value::String(d)) if d == "lhs" => s.design = d.clone(),
            ("design", _) => {
                return Err(format!(
                    "`design` = {v}: the only design is \"lhs\" (Latin hypercube)"
                ));
            }
            ("points", toml::Value::Integer(n)) if (4..=MAX_SCREEN as i64).contains(n) => {
                s.points = *n as usize
            }
            ("points", _) => {
                return Err(format!(
                    "`points` = {v}: must be an integer in 4..={MAX_SCREEN}"
                ));
            }
            ("seed", toml::Value::Integer(n)) if *n >= 0 => s.seed = *n as u64,
            ("seed", _) => return Err(format!("`seed` = {v}: must be an integer >= 0")),
            _ => {
                return Err(format!("unknown key `{k}` (allowed: design, points, seed)"));
            }
        }
    }
    Ok(Some(s))
}

fn refine(v: Option<&toml::Value>) -> std::result::Result<Refine, String> {
    let mut r = Refine::default();
    let Some(v) = v else { return Ok(r) };
    let toml::Value::Table(t) = v else {
        return Err("must be a table".into());
    };
    for (k, v) in t {
        let slot = match k.as_str() {
            "rounds" => &mut r.rounds,
            "points" => &mut r.points,
            "replicas" => &mut r.replicas,
            _ => {
                return Err(format!(
                    "unknown key `{k}` (allowed: rounds, points, replicas)"
                ));
            }
        };
        // Zero is refused, not raised to 1: a spec that says 0 means something else.
        *slot = match v {
            toml::Value::Integer(n) if (1..=100).contains(n) => *n as usize,
            _ => return Err(format!("`{k}` = {v}: must be an integer in 1..=100")),
        };
    }
    Ok(r)
}

fn physical(v: Option<&toml::Value>) -> std::result::Result<Option<Physical>, String> {
    let Some(v) = v else { return Ok(None) };
    let toml::Value::Table(t) = v else {
        return Err("must be a table".into());
    };
    let get = |k: &str| -> std::result::Result<String, String> {
        match t.get(k) {
            Some(toml::Value::String(s)) => Ok(s.trim().to_string()),
            _ => Err(format!(
                "needs `{k}` as a string with its unit, e.g. sigma = \"20um\""
            )),
        }
    };
    let sigma = parse_unit(
        &get("sigma")?,
        &[("um", 1e-6), ("mm", 1e-3), ("nm", 1e-9), ("m", 1.0)],
    )
    .map_err(|m| format!("sigma: {m}"))?;
    let inv_ka = parse_unit(
        &get("inv_ka")?,
        &[("min", 60.0), ("h", 3600.0), ("d", 86400.0), ("s", 1.0)],
    )
    .map_err(|m| format!("inv_ka: {m}"))?;
    let eps = parse_unit(&get("epsilon")?, &[("J", 1.0)]).map_err(|m| format!("epsilon: {m}"))?;
    for k in t.keys() {
        if !matches!(k.as_str(), "sigma" | "inv_ka" | "epsilon") {
            return Err(format!(
                "unknown key `{k}` (allowed: sigma, inv_ka, epsilon)"
            ));
        }
    }
    Ok(Some(Physical {
        sigma_m: sigma,
        inv_ka_s: inv_ka,
        epsilon_j: eps,
    }))
}

fn parse_unit(s: &str, units: &[(&str, f64)]) -> std::result::Result<f64, String> {
    for (u, f) in units {
        if let Some(n) = s.strip_suffix(u) {
            let x: f64 = n
                .trim()
                .parse()
                .map_err(|_| format!("`{s}`: `{n}` is not a number"))?;
            if !(x.is_finite() && x > 0.0) {
                return Err(format!("`{s}`: must be > 0"));
            }
            return Ok(x * f);
        }
    }
    let names: Vec<&str> = units.iter().map(|u| u.0).collect();
    Err(format!(
        "`{s}`: give a number with a unit ({})",
        names.join(", ")
    ))
}

/// Stress and velocity units a reference profile may use, with the factor that turns a
/// reduced value into one in that unit.
pub fn unit_factor(
    unit: &str,
    ph: Option<&Physical>,
    axis: &str,
) -> std::result::Result<f64, String> {
    let need = |u: &str| {
        ph.copied().ok_or_else(|| {
            format!(
                "{axis} unit `{u}` is physical: add a [physical] table (sigma, inv_ka, epsilon)"
            )
        })
    };
    Ok(match unit {
        "reduced" | "sigma" => 1.0,
        "um" => need(unit)?.sigma_m * 1e6,
        "mm" => need(unit)?.sigma_m * 1e3,
        "um/h" => {
            let p = need(unit)?;
            p.sigma_m * 1e6 / (p.inv_ka_s / 3600.0)
        }
        "N/m" | "mN/m" => {
            let p = need(unit)?;
            let f = p.epsilon_j / (p.sigma_m * p.sigma_m);
            if unit == "mN/m" { f * 1e3 } else { f }
        }
        _ => {
            return Err(format!(
                "{axis} unit `{unit}`: allowed reduced, sigma, um, mm (lengths), um/h (velocity), N/m, mN/m (2D stress)"
            ));
        }
    })
}

fn target(
    t: &toml::Table,
    name: &str,
    dir: &Path,
    set: &[(String, toml::Value)],
    params: &[SearchParam],
    ph: Option<&Physical>,
) -> std::result::Result<Target, String> {
    for k in t.keys() {
        if !matches!(
            k.as_str(),
            "name"
                | "base"
                | "set"
                | "observable"
                | "error"
                | "value"
                | "tolerance"
                | "factor"
                | "range"
                | "phase"
                | "weight"
                | "profile"
                | "reference"
                | "x_unit"
                | "y_unit"
        ) {
            return Err(format!(
                "unknown key `{k}` (allowed: name, base, set, observable, error, value, tolerance, factor, range, phase, weight, profile, reference, x_unit, y_unit)"
            ));
        }
    }
    let base_text = match t.get("base") {
        None => return Err("no `base`: give a run config file or an inline table".into()),
        Some(toml::Value::String(p)) => {
            let p = resolve(dir, p);
            std::fs::read_to_string(&p).map_err(|e| format!("base config {}: {e}", p.display()))?
        }
        Some(toml::Value::Table(b)) => toml::to_string(b).map_err(|e| e.to_string())?,
        Some(v) => {
            return Err(format!(
                "`base` must be a path or a table, not a {}",
                v.type_str()
            ));
        }
    };
    let cfg = Config::from_toml_str(&base_text).map_err(|e| format!("base: {e}"))?;
    let mut base: toml::Table =
        toml::from_str(&cfg.to_toml_string()).map_err(|e| format!("base: {e}"))?;
    let mut sets = set.to_vec();
    sets.extend(flat(&table(t, "set")?));
    for (path, v) in sets {
        if params.iter().any(|p| p.path == path) {
            return Err(format!("`{path}` is searched; it cannot also be set"));
        }
        set_path(&mut base, &path, v).map_err(|m| format!("set `{path}`: {m}"))?;
    }
    // A searched key is set by every run; pinning it here keeps the target's identity (and
    // a resumed calibration) independent of that key's default in this version.
    for p in params {
        set_path(&mut base, &p.path, p.config_value(p.min))?;
    }
    let probe = toml::to_string(&base).map_err(|e| e.to_string())?;
    let cfg = Config::from_toml_str(&probe).map_err(|e| format!("config: {e}"))?;
    cfg.params().map_err(|e| format!("config: {e}"))?;
    // Every value of a categorical knob must make a valid run, before anything runs.
    for p in params.iter().filter(|p| p.is_categorical()) {
        for l in &p.levels[1..] {
            let mut b = base.clone();
            set_path(&mut b, &p.path, l.clone())?;
            let text = toml::to_string(&b).map_err(|e| e.to_string())?;
            Config::from_toml_str(&text)
                .map_err(|e| e.to_string())
                .and_then(|c| c.params().map(|_| ()).map_err(|e| e.to_string()))
                .map_err(|e| format!("search `{}` = {l}: config: {e}", p.path))?;
        }
    }

    let obs_name = match t.get("observable") {
        Some(toml::Value::String(s)) => s.clone(),
        _ => return Err("needs `observable` (speed, retrograde, bulk_pressure, growth, alpha, phase, diffusion, profile, or a results column)".into()),
    };
    let observable = match obs_name.as_str() {
        "phase" => Observable::Phase,
        "diffusion" => Observable::Diffusion,
        "profile" => {
            let s = |k: &str| match t.get(k) {
                Some(toml::Value::String(s)) => Ok(s.clone()),
                _ => Err(format!("a profile target needs `{k}` (a string)")),
            };
            let x_unit = t
                .get("x_unit")
                .and_then(|v| v.as_str())
                .unwrap_or("sigma")
                .to_string();
            let y_unit = t
                .get("y_unit")
                .and_then(|v| v.as_str())
                .unwrap_or("reduced")
                .to_string();
            unit_factor(&x_unit, ph, "x")?;
            unit_factor(&y_unit, ph, "y")?;
            let reference = resolve(dir, &s("reference")?);
            let points = crate::observe::read_reference(&reference, &x_unit, &y_unit, ph)?;
            Observable::Profile {
                profile: s("profile")?,
                reference,
                x_unit,
                y_unit,
                points,
            }
        }
        other => {
            let value = match other {
                "speed" => "phases.speed.value.value",
                "retrograde" => "phases.retrograde.value.value",
                "bulk_pressure" => "phases.bulk_pressure.value",
                "growth" => "phases.growth.value.value",
                "alpha" => "phases.alpha.value.value",
                col => check_column(col)?,
            }
            .to_string();
            let error = match t.get("error") {
                Some(toml::Value::String(e)) => Some(e.clone()),
                Some(_) => return Err("`error` must be a column name".into()),
                None => value.strip_suffix(".value").map(|p| format!("{p}.error")),
            };
            Observable::Column { value, error }
        }
    };
    // Every number of a goal is finite: NaN compares false everywhere (a NaN goal gives a
    // NaN loss) and an infinite tolerance would call every point a match.
    let f = |k: &str| {
        t.get(k).map(|v| match num(v) {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(format!("`{k}` = {x}: must be a finite number")),
            None => Err(format!("`{k}` must be a number")),
        })
    };
    let goal = match (t.get("value"), t.get("range"), t.get("phase")) {
        (Some(_), None, None) => {
            let value = f("value").transpose()?.unwrap_or(0.0);
            match (f("tolerance").transpose()?, f("factor").transpose()?) {
                (Some(tol), None) if tol > 0.0 => Goal::Value {
                    value,
                    tolerance: tol,
                },
                (None, Some(fa)) if fa > 1.0 && value > 0.0 => Goal::Factor { value, factor: fa },
                (None, Some(fa)) => {
                    return Err(format!(
                        "factor = {fa} with value = {value}: need factor > 1 and value > 0"
                    ));
                }
                (Some(tol), None) => return Err(format!("tolerance = {tol}: must be > 0")),
                _ => {
                    return Err(
                        "give `value` with either `tolerance` (absolute) or `factor`".into(),
                    );
                }
            }
        }
        (None, Some(toml::Value::Array(r)), None) if r.len() == 2 => {
            let lo = num(&r[0]).ok_or("`range` needs two numbers")?;
            let hi = num(&r[1]).ok_or("`range` needs two numbers")?;
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(format!(
                    "range = [{lo}, {hi}]: both ends must be finite numbers (for a one-sided range give a far end, e.g. [0.3, 1e9])"
                ));
            }
            if lo >= hi {
                return Err(format!("range = [{lo}, {hi}]: need lo < hi"));
            }
            let tolerance = f("tolerance")
                .transpose()?
                .unwrap_or(((hi - lo) * 0.1).min(1.0));
            if tolerance <= 0.0 {
                return Err(format!("tolerance = {tolerance}: must be > 0"));
            }
            Goal::Range { lo, hi, tolerance }
        }
        (None, None, Some(p)) => {
            let list: Vec<String> = match p {
                toml::Value::String(s) => vec![s.clone()],
                toml::Value::Array(a) => a
                    .iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect(),
                _ => Vec::new(),
            };
            if list.is_empty()
                || list
                    .iter()
                    .any(|s| !matches!(s.as_str(), "I" | "II" | "III" | "IV"))
            {
                return Err("`phase` must be one of I, II, III, IV or a list of them".into());
            }
            if observable != Observable::Phase {
                return Err("a `phase` goal needs observable = \"phase\"".into());
            }
            Goal::Phase { phases: list }
        }
        (None, None, None) => {
            return Err(
                "no goal: give `value` (with tolerance or factor), `range`, or `phase`".into(),
            );
        }
        _ => return Err("give exactly one goal: `value`, `range` or `phase`".into()),
    };
    if observable == Observable::Phase && !matches!(goal, Goal::Phase { .. }) {
        return Err("observable = \"phase\" needs a `phase` goal".into());
    }
    let weight = f("weight").transpose()?.unwrap_or(1.0);
    if !(weight > 0.0 && weight.is_finite()) {
        return Err(format!("weight = {weight}: must be > 0"));
    }
    Ok(Target {
        name: name.to_string(),
        base,
        observable,
        goal,
        weight,
    })
}

/// The observables known by name (a results column otherwise).
pub const OBSERVABLES: [&str; 8] = [
    "speed",
    "retrograde",
    "bulk_pressure",
    "growth",
    "alpha",
    "phase",
    "diffusion",
    "profile",
];

/// Leading columns of `colony sweep collect` that hold a number of a finished run.
const RUN_COLUMNS: [&str; 4] = ["final_N", "wall_time_s", "cpu_s", "particle_steps"];

/// Files a run's results come from, as the first part of their column names.
const RESULT_FILES: [&str; 4] = ["summary", "phases", "bulk", "analysis"];

/// A results column as `colony sweep collect` names it: one of the run columns, or
/// `FILE.path` of a result file; anything else (a misspelt observable) is refused here,
/// before a run, rather than found missing in every run afterwards.
fn check_column(col: &str) -> std::result::Result<&str, String> {
    let file = col.split('.').next().unwrap_or("");
    let dotted = col.contains('.') && !col.split('.').any(str::is_empty);
    if RUN_COLUMNS.contains(&col) || (dotted && RESULT_FILES.contains(&file)) {
        return Ok(col);
    }
    let near = OBSERVABLES
        .iter()
        .chain(&RUN_COLUMNS)
        .copied()
        .min_by_key(|o| strsim::levenshtein(o, col))
        .filter(|o| strsim::levenshtein(o, col) <= 2)
        .map(|o| format!(" (did you mean `{o}`?)"))
        .unwrap_or_default();
    Err(format!(
        "observable = \"{col}\" is unknown{near}: give one of {}, or a results column of `colony sweep collect` ({}, or FILE.path with FILE one of {})",
        OBSERVABLES.join(", "),
        RUN_COLUMNS.join(", "),
        RESULT_FILES.join(", ")
    ))
}

fn last_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .rfind(|l| !l.is_empty())
        .unwrap_or(s)
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TARGET: &str = "[[target]]\nbase = {}\nobservable = \"speed\"\nrange = [0, 1]\n";

    fn parse(text: &str) -> Result<CalSpec> {
        CalSpec::parse(text, Path::new("."), "test.toml", "test")
    }

    fn refused(text: &str) -> String {
        match parse(text) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn keys_whose_default_is_absent_can_be_searched() {
        for key in OPTIONAL_KEYS {
            let s = parse(&format!(
                "[search]\n\"{key}\" = {{ min = 1.5, max = 2.0, grid = 2 }}\n{TARGET}"
            ))
            .unwrap();
            assert_eq!(s.params[0].path, key);
        }
    }

    #[test]
    fn a_screening_spec_reads_its_design_and_categorical_knobs() {
        let s = parse(&format!(
            "[search]\n\"model.gamma_b\" = {{ min = 0.01, max = 1, log = true, grid = 50 }}\n\
             \"model.r_c\" = {{ min = 1.15, max = 1.4, grid = 50 }}\n\
             \"model.polarity\" = {{ values = [\"inherit\", \"redraw\"] }}\n\
             [screen]\ndesign = \"lhs\"\npoints = 8\nseed = 5\n{TARGET}"
        ))
        .unwrap();
        // `grid` is ignored: 50·50·2 grid points would be refused in a calibration.
        assert_eq!(
            s.screen,
            Some(Screen {
                design: "lhs".into(),
                points: 8,
                seed: 5
            })
        );
        let p = s
            .params
            .iter()
            .find(|p| p.path == "model.polarity")
            .unwrap();
        assert!(p.is_categorical());
        assert_eq!((p.min, p.max), (0.0, 1.0));
        assert_eq!(p.config_value(1.0), toml::Value::String("redraw".into()));
        assert_eq!(p.label(0.0), "inherit");
        assert_eq!(p.value(0.4), 0.0);
        assert_eq!(p.value(0.6), 1.0);
        let d = parse(&format!(
            "[search]\n\"model.gamma_b\" = {{ min = 0.01, max = 1 }}\n[screen]\n{TARGET}"
        ))
        .unwrap();
        assert_eq!(d.screen.unwrap().points, 24);
    }

    #[test]
    fn bad_screening_specs_name_the_field() {
        let knob = "[search]\n\"model.gamma_b\" = { min = 0.01, max = 1 }\n";
        let cases = [
            (
                format!("{knob}[screen]\npoints = 8\nrepeats = 2\n{TARGET}"),
                "[screen]: unknown key `repeats` (allowed: design, points, seed)",
            ),
            (
                format!("{knob}[screen]\npoints = 3\n{TARGET}"),
                "[screen]: `points` = 3: must be an integer in 4..=",
            ),
            (
                format!("{knob}[screen]\npoints = 0\n{TARGET}"),
                "[screen]: `points` = 0",
            ),
            (
                format!("{knob}[screen]\ndesign = \"sobol\"\n{TARGET}"),
                "[screen]: `design` = \"sobol\": the only design is \"lhs\"",
            ),
            (
                format!("{knob}[screen]\nseed = -1\n{TARGET}"),
                "[screen]: `seed` = -1",
            ),
            (
                format!("screen = 3\n{knob}{TARGET}"),
                "[screen]: must be a table",
            ),
            (
                format!(
                    "[search]\n\"model.polarity\" = {{ values = [\"inherit\"] }}\n[screen]\n{TARGET}"
                ),
                "search `model.polarity`: `values` has 1 value(s): a categorical parameter needs at least 2",
            ),
            (
                format!(
                    "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"inherit\"] }}\n[screen]\n{TARGET}"
                ),
                "search `model.polarity`: `values`: \"inherit\" is given twice",
            ),
            (
                format!("[search]\n\"model.polarity\" = {{ values = [1, 2] }}\n[screen]\n{TARGET}"),
                "search `model.polarity`: `values`: 1 is not a string",
            ),
            (
                format!(
                    "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"redraw\"], grid = 2 }}\n[screen]\n{TARGET}"
                ),
                "search `model.polarity`: unknown key `grid` next to `values`",
            ),
            (
                format!(
                    "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"sideways\"] }}\n[screen]\n{TARGET}"
                ),
                "search `model.polarity` = \"sideways\": config:",
            ),
            (
                format!(
                    "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"redraw\"] }}\n{TARGET}"
                ),
                "search `model.polarity`: categorical `values` are only searched by a screening ([screen])",
            ),
        ];
        for (text, want) in &cases {
            let e = refused(text);
            assert!(e.contains(want), "`{e}` lacks `{want}`");
        }
    }
    #[test]
    fn bad_goals_keys_and_rounds_are_refused_before_any_run() {
        let knob = "[search]\n\"model.gamma_b\" = { min = 0.01, max = 1 }\n";
        let t = |goal: &str| format!("{knob}[[target]]\nbase = {{}}\n{goal}\n");
        let cases = [
            (
                t("observable = \"sped\"\nrange = [0, 1]"),
                "observable = \"sped\" is unknown (did you mean `speed`?)",
            ),
            (
                t("observable = \"velocity\"\nrange = [0, 1]"),
                "observable = \"velocity\" is unknown: give one of speed",
            ),
            (t("observable = \"phases.speed\"\nrange = [0, 1]"), ""),
            (t("observable = \"final_N\"\nrange = [0, 1]"), ""),
            (
                t("observable = \"speed\"\nvalue = nan\ntolerance = 0.1"),
                "`value` = NaN: must be a finite number",
            ),
            (
                t("observable = \"speed\"\nvalue = 1\ntolerance = inf"),
                "`tolerance` = inf: must be a finite number",
            ),
            (
                t("observable = \"speed\"\nvalue = 1\ntolerance = -0.1"),
                "tolerance = -0.1: must be > 0",
            ),
            (
                t("observable = \"speed\"\nvalue = 1\nfactor = inf"),
                "`factor` = inf: must be a finite number",
            ),
            (
                t("observable = \"speed\"\nrange = [0, inf]"),
                "both ends must be finite",
            ),
            (
                t("observable = \"speed\"\nrange = [nan, 1]"),
                "both ends must be finite",
            ),
            (
                t("observable = \"speed\"\nrange = [0, 1]\ntolerance = nan"),
                "`tolerance` = NaN",
            ),
            (
                t("observable = \"speed\"\nrange = [0, 1]\nweight = inf"),
                "`weight` = inf",
            ),
            (
                format!("{knob}[refine]\npoints = 0\n{TARGET}"),
                "[refine]: `points` = 0: must be an integer in 1..=100",
            ),
            (
                format!("{knob}[refine]\nreplicas = 0\n{TARGET}"),
                "[refine]: `replicas` = 0",
            ),
            (
                format!("{knob}[refine]\nrounds = 0\n{TARGET}"),
                "[refine]: `rounds` = 0",
            ),
            (
                format!("[search]\n\"run.max_cells\" = {{ min = 100, max = 1000 }}\n{TARGET}"),
                "search `run.max_cells`: an integer key (default",
            ),
            (
                format!("[search]\n\"model.polarity\" = {{ min = 0, max = 1 }}\n{TARGET}"),
                "search `model.polarity`: a string key",
            ),
        ];
        for (text, want) in &cases {
            if want.is_empty() {
                parse(text).unwrap_or_else(|e| panic!("refused: {e}\n{text}"));
                continue;
            }
            let e = refused(text);
            assert!(e.contains(want), "`{e}` lacks `{want}`");
        }
    }
}
