//! `colony sweep plan`: the sweep directory and its record `sweep.json`.
//!
//! ```text
//! DIR/sweep.json            the plan: resolved base config, axes, analyses, points (index, name, params)
//! DIR/spec.toml             the spec as given
//! DIR/points/NAME/          one directory per point (see `point`)
//! DIR/slurm/                job-array scripts, point lists, logs, submissions.json
//! DIR/results.csv           `collect`
//! DIR/phase-diagram.png     `plot`
//! ```
//! Point indices are stable: re-planning keeps every existing point (and its results) at its
//! index and appends new ones, so a job array submitted earlier still means the same points.

use crate::error::{Result, SweepError};
use crate::point;
use crate::spec::{self, PointSpec, Spec};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub const PLAN_FILE: &str = "sweep.json";
pub const SPEC_COPY: &str = "spec.toml";
pub const POINTS_DIR: &str = "points";
const FORMAT: &str = "colony-sweep/1";

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plan {
    pub format: String,
    pub name: String,
    pub spec_source: String,
    /// The resolved base config as TOML (all defaults, `[set]` applied).
    pub base: String,
    pub axes: Vec<PlanAxis>,
    pub analysis: Vec<String>,
    pub threads: usize,
    pub points: Vec<PlanPoint>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlanAxis {
    pub path: String,
    pub label: String,
    pub values: Vec<toml::Value>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlanPoint {
    pub index: usize,
    pub name: String,
    pub params: Vec<Param>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Param {
    pub path: String,
    pub value: toml::Value,
}

impl PlanPoint {
    pub fn spec(&self) -> PointSpec {
        PointSpec {
            name: self.name.clone(),
            params: self
                .params
                .iter()
                .map(|p| (p.path.clone(), p.value.clone()))
                .collect(),
        }
    }
    pub fn param(&self, path: &str) -> Option<&toml::Value> {
        self.params
            .iter()
            .find(|p| p.path == path)
            .map(|p| &p.value)
    }
}

impl Plan {
    /// Loads `DIR/sweep.json`.
    pub fn load(dir: &Path) -> Result<Plan> {
        let f = dir.join(PLAN_FILE);
        if !dir.is_dir() {
            return Err(SweepError::dir(
                dir,
                "does not exist; make it with `colony sweep plan SPEC --out DIR`",
            ));
        }
        let text = std::fs::read_to_string(&f).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                SweepError::dir(
                    dir,
                    format!(
                        "no {PLAN_FILE}: not a sweep directory (make one with `colony sweep plan`)"
                    ),
                )
            } else {
                SweepError::io(&f, e)
            }
        })?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| SweepError::parse(&f, e))?;
        check_format(PLAN_FILE, &plan.format, FORMAT).map_err(|m| SweepError::dir(dir, m))?;
        for (i, p) in plan.points.iter().enumerate() {
            if p.index != i {
                return Err(SweepError::parse(
                    &f,
                    format!("point {} has index {} at position {i}", p.name, p.index),
                ));
            }
        }
        Ok(plan)
    }

    pub fn base_table(&self) -> Result<toml::Table> {
        toml::from_str(&self.base).map_err(|e| SweepError::parse(PLAN_FILE, format!("base: {e}")))
    }

    pub fn point_dir(&self, dir: &Path, index: usize) -> PathBuf {
        dir.join(POINTS_DIR).join(&self.points[index].name)
    }

    pub fn axis_paths(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.path.clone()).collect()
    }

    /// Finds a point by index or by name.
    pub fn find(&self, key: &str) -> Result<usize> {
        if let Ok(i) = key.parse::<usize>() {
            if i < self.points.len() {
                return Ok(i);
            }
            return Err(SweepError::Usage(format!(
                "point index {i} out of range: the sweep has {} points",
                self.points.len()
            )));
        }
        self.points
            .iter()
            .position(|p| p.name == key)
            .ok_or_else(|| SweepError::Usage(format!("no point named `{key}` in this sweep")))
    }

    /// Checks every point: its config file exists, parses, validates (`Config::params`) and is
    /// the one the plan says (not edited by hand, not from another spec).
    pub fn validate_points(&self, dir: &Path) -> Result<()> {
        let base = self.base_table()?;
        let mut errors = Vec::new();
        for p in &self.points {
            let hint = "; re-plan with the spec or restore it";
            if let Err(e) = self.check_point_config(dir, &base, p.index, hint) {
                errors.push(e.to_string());
            }
        }
        many_errors(errors)
    }

    /// Reads point `index`'s config file and checks that it is the one the plan makes from
    /// `base` (the plan's [`Plan::base_table`]); `hint` ends the message when it is not.
    pub fn check_point_config(
        &self,
        dir: &Path,
        base: &toml::Table,
        index: usize,
        hint: &str,
    ) -> Result<()> {
        let expect = spec::point_config(base, &self.points[index].spec())?;
        let f = self.point_dir(dir, index).join(point::CONFIG);
        let text = std::fs::read_to_string(&f).map_err(|e| SweepError::io(&f, e))?;
        let have =
            colony_core::Config::from_toml_str(&text).map_err(|e| SweepError::parse(&f, e))?;
        if have != expect {
            return Err(SweepError::dir(
                dir,
                format!(
                    "{} differs from the plan (edited by hand, or from another spec){hint}",
                    f.display()
                ),
            ));
        }
        Ok(())
    }
}

/// Refuses a record `file` of another format than the `want` this colony reads (the
/// message, for the caller's directory error).
pub fn check_format(file: &str, have: &str, want: &str) -> std::result::Result<(), String> {
    if have == want {
        return Ok(());
    }
    Err(format!(
        "{file} has format `{have}`, this colony reads `{want}`"
    ))
}

/// Joins up to five errors into one; more are counted.
pub(crate) fn many_errors(errors: Vec<String>) -> Result<()> {
    if errors.is_empty() {
        return Ok(());
    }
    if errors.len() == 1 {
        return Err(SweepError::Usage(
            errors.into_iter().next().unwrap_or_default(),
        ));
    }
    let n = errors.len();
    let mut msg = format!("{n} points are invalid:");
    for e in errors.iter().take(5) {
        msg.push_str("\n  ");
        msg.push_str(e);
    }
    if n > 5 {
        msg.push_str(&format!("\n  ... and {} more", n - 5));
    }
    Err(SweepError::Usage(msg))
}

/// What `plan` did.
#[derive(Clone, Debug, Default)]
pub struct PlanReport {
    pub points: usize,
    pub new_points: usize,
    /// Existing points kept with their results.
    pub kept: usize,
    pub kept_done: usize,
}

/// Writes (or extends) the sweep directory `out` for `spec`. Every point is validated first;
/// nothing is written when any point is invalid or `out` holds a different sweep.
pub fn plan(spec: &Spec, out: &Path) -> Result<PlanReport> {
    let base_text =
        toml::to_string(&spec.base).map_err(|e| SweepError::Usage(format!("base: {e}")))?;
    let points = spec.points();
    let mut configs = Vec::with_capacity(points.len());
    let mut errors = Vec::new();
    for p in &points {
        match spec.point_config(p) {
            Ok(c) => configs.push(c.to_toml_string()),
            Err(e) => errors.push(e.to_string()),
        }
    }
    many_errors(errors)?;

    let axes: Vec<PlanAxis> = spec
        .axes
        .iter()
        .map(|a| PlanAxis {
            path: a.path.clone(),
            label: a.label.clone(),
            values: a.values.clone(),
        })
        .collect();

    let old = if out.join(PLAN_FILE).exists() {
        Some(Plan::load(out)?)
    } else {
        if out.is_dir() {
            // The planning command's own directory lock does not make it another's.
            let nonempty = std::fs::read_dir(out)
                .map_err(|e| SweepError::io(out, e))?
                .flatten()
                .any(|e| e.file_name() != colony_core::lock::LOCK_FILE);
            if nonempty {
                return Err(SweepError::dir(
                    out,
                    format!(
                        "exists, is not empty and has no {PLAN_FILE}: not a sweep directory; choose a new --out"
                    ),
                ));
            }
        } else if out.exists() {
            return Err(SweepError::dir(out, "exists and is not a directory"));
        }
        None
    };

    let mut report = PlanReport::default();
    let mut plan_points: Vec<PlanPoint> = Vec::new();
    if let Some(old) = &old {
        let old_base = old.base_table()?;
        if let Some((path, was, now)) = spec::first_difference(&old_base, &spec.base) {
            return Err(SweepError::dir(
                out,
                format!(
                    "was planned from another spec: the base config differs at `{path}` (planned {was}, now {now}); use a new --out"
                ),
            ));
        }
        if old.axis_paths() != spec.axes.iter().map(|a| a.path.clone()).collect::<Vec<_>>() {
            return Err(SweepError::dir(
                out,
                format!(
                    "was planned from another spec: its axes are [{}], the spec's are [{}]; use a new --out",
                    old.axis_paths().join(", "),
                    spec.axes
                        .iter()
                        .map(|a| a.path.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let new_names: HashMap<&str, usize> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (p.name.as_str(), i))
            .collect();
        let dropped: Vec<&str> = old
            .points
            .iter()
            .map(|p| p.name.as_str())
            .filter(|n| !new_names.contains_key(n))
            .collect();
        if !dropped.is_empty() {
            return Err(SweepError::dir(
                out,
                format!(
                    "the spec no longer has {} of its points (e.g. {}); re-planning only adds points, use a new --out",
                    dropped.len(),
                    dropped[0]
                ),
            ));
        }
        plan_points = old.points.clone();
        report.kept = plan_points.len();
    }
    let known: std::collections::HashSet<String> =
        plan_points.iter().map(|p| p.name.clone()).collect();
    for p in &points {
        if !known.contains(&p.name) {
            plan_points.push(PlanPoint {
                index: plan_points.len(),
                name: p.name.clone(),
                params: p
                    .params
                    .iter()
                    .map(|(path, value)| Param {
                        path: path.clone(),
                        value: value.clone(),
                    })
                    .collect(),
            });
            report.new_points += 1;
        }
    }
    let by_name: HashMap<&str, &String> = points
        .iter()
        .zip(&configs)
        .map(|(p, c)| (p.name.as_str(), c))
        .collect();
    let plan = Plan {
        format: FORMAT.into(),
        name: spec.name.clone(),
        spec_source: spec.source.clone(),
        base: base_text,
        axes,
        analysis: spec.analysis.clone(),
        threads: spec.threads,
        points: plan_points,
    };

    std::fs::create_dir_all(out.join(POINTS_DIR)).map_err(|e| SweepError::io(out, e))?;
    for p in &plan.points {
        let pd = plan.point_dir(out, p.index);
        std::fs::create_dir_all(&pd).map_err(|e| SweepError::io(&pd, e))?;
        let f = pd.join(point::CONFIG);
        let want = by_name[p.name.as_str()];
        let have = std::fs::read_to_string(&f).ok();
        let done = point::is_done(&pd, &plan.analysis);
        if done {
            report.kept_done += 1;
        }
        if have.as_deref() != Some(want.as_str()) {
            if done {
                return Err(SweepError::dir(
                    out,
                    format!(
                        "{} of a finished point differs from the plan; restore it or use a new --out",
                        f.display()
                    ),
                ));
            }
            point::write_atomic(&f, want.as_bytes())?;
        }
    }
    point::write_atomic(&out.join(SPEC_COPY), spec.text.as_bytes())?;
    let json = serde_json::to_string_pretty(&plan).map_err(|e| SweepError::Usage(e.to_string()))?;
    // The plan goes last: a directory with sweep.json is complete.
    point::write_atomic(&out.join(PLAN_FILE), json.as_bytes())?;
    report.points = plan.points.len();
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hand_edited_point_config_is_named_and_ends_with_the_hint() {
        let tmp = tempfile::tempdir().unwrap();
        let text = "name = \"t\"\n[base]\n[axes]\n\"model.G\" = [14.0, 16.0]\n";
        let spec = Spec::parse(text, tmp.path(), "t.toml", "t").unwrap();
        let dir = tmp.path().join("sweep");
        plan(&spec, &dir).unwrap();
        let plan = Plan::load(&dir).unwrap();
        let base = plan.base_table().unwrap();
        plan.validate_points(&dir).unwrap();
        let cfg = plan.point_dir(&dir, 1).join(point::CONFIG);
        let edited = std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("G = 16.0", "G = 15.0");
        std::fs::write(&cfg, edited).unwrap();
        plan.check_point_config(&dir, &base, 0, "; hint").unwrap();
        let e = plan
            .check_point_config(&dir, &base, 1, "; hint")
            .unwrap_err()
            .to_string();
        let want = format!(
            "{} differs from the plan (edited by hand, or from another spec); hint",
            cfg.display()
        );
        assert!(e.ends_with(&want), "{e}");
        let e = plan.validate_points(&dir).unwrap_err().to_string();
        assert!(e.ends_with("; re-plan with the spec or restore it"), "{e}");
    }
}
