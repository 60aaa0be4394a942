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

mod search;
mod target;
#[cfg(test)]
mod tests;

pub use target::{OBSERVABLES, unit_factor};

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
        known_keys(
            &raw,
            &[
                "name", "threads", "search", "set", "refine", "screen", "physical", "target",
            ],
        )
        .map_err(err)?;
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
            params.push(
                search::search_param(path, v).map_err(|m| err(format!("search `{path}`: {m}")))?,
            );
        }
        let screen =
            search::screen(raw.get("screen")).map_err(|m| err(format!("[screen]: {m}")))?;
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
        let refine =
            search::refine(raw.get("refine")).map_err(|m| err(format!("[refine]: {m}")))?;
        let physical =
            target::physical(raw.get("physical")).map_err(|m| err(format!("[physical]: {m}")))?;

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
            let tt = target::target(t, &tname, dir, &set, &params, physical.as_ref())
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

/// Refuses the first key of `t` not in `allowed`, naming those allowed.
fn known_keys(t: &toml::Table, allowed: &[&str]) -> std::result::Result<(), String> {
    match t.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(format!(
            "unknown key `{k}` (allowed: {})",
            allowed.join(", ")
        )),
        None => Ok(()),
    }
}

/// An optional section (`[screen]`, `[refine]`, `[physical]`), which must be a table.
fn section(v: Option<&toml::Value>) -> std::result::Result<Option<&toml::Table>, String> {
    match v {
        None => Ok(None),
        Some(toml::Value::Table(t)) => Ok(Some(t)),
        Some(_) => Err("must be a table".into()),
    }
}

fn num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn last_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .rfind(|l| !l.is_empty())
        .unwrap_or(s)
        .to_string()
}
