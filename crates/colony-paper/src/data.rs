//! Reading what the runs wrote: summary.json, analysis/phases.json, profile and series CSVs,
//! bulk/bulk.json and trajectory frames.

use crate::error::{PaperError, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// One finished run (a sweep point's `run/` directory).
#[derive(Clone, Debug)]
pub struct Run {
    pub name: String,
    pub dir: PathBuf,
    pub summary: Value,
}

/// A value with its error.
pub type Est = (f64, f64);

/// One trajectory frame: t·k_a and the particle coordinates.
pub type Frame = (f64, Vec<f64>, Vec<f64>);

impl Run {
    pub fn load(name: &str, dir: &Path) -> Result<Run> {
        Ok(Run {
            name: name.to_string(),
            dir: dir.to_path_buf(),
            summary: read_json(&dir.join("summary.json"))?,
        })
    }

    pub fn phases(&self) -> Result<Value> {
        read_json(&self.dir.join("analysis").join("phases.json"))
    }

    /// An estimate `{value, error}` at a JSON path of phases.json.
    pub fn estimate(&self, path: &[&str]) -> Result<Option<Est>> {
        let p = self.phases()?;
        Ok(est_at(&p, path))
    }

    pub fn profile(&self, file: &str) -> Result<Vec<[f64; 3]>> {
        read_profile(&self.dir.join("analysis").join(file))
    }

    pub fn series(&self) -> Result<Table> {
        Table::read(&self.dir.join("analysis").join("series.csv"))
    }

    pub fn bulk(&self) -> Result<Value> {
        read_json(&self.dir.join("bulk").join("bulk.json"))
    }

    /// theory_input of bulk/bulk.json (simulation units).
    pub fn bulk_number(&self, key: &str) -> Result<Option<f64>> {
        let b = self.bulk()?;
        Ok(b.get("theory_input")
            .and_then(|t| t.get(key))
            .and_then(Value::as_f64))
    }

    pub fn num(&self, key: &str) -> Option<f64> {
        self.summary.get(key).and_then(Value::as_f64)
    }

    /// Wall seconds and particle-steps of the run (with the killed attempts it continued)
    /// plus its bulk measurement, if any.
    pub fn cost(&self) -> (f64, f64) {
        let (w0, ps0) = colony_sweep::resume::earlier_cost(&self.dir);
        let mut w = self.num("wall_time_s").unwrap_or(0.0) + w0;
        let mut ps = self.num("particle_steps").unwrap_or(0.0) + ps0;
        if let Ok(b) = self.bulk()
            && let Some(c) = b.get("cost")
        {
            w += c.get("wall_s").and_then(Value::as_f64).unwrap_or(0.0);
            ps += c
                .get("particle_steps")
                .and_then(Value::as_f64)
                .unwrap_or(0.0);
        }
        (w, ps)
    }

    /// Particle positions of every frame of the trajectory: (t·k_a, x, y).
    pub fn frames(&self) -> Result<Vec<Frame>> {
        let t = colony_core::gsd_io::Trajectory::open(&self.dir.join("trajectory.gsd"))?;
        let ka_dt = self.dt_ka();
        let mut out = Vec::new();
        for f in 0..t.n_frames() {
            let s = t.read(f as i64)?;
            let (x, y) = s.particles.pos.iter().map(|p| (p[0], p[1])).unzip();
            out.push((s.step as f64 * ka_dt, x, y));
        }
        Ok(out)
    }

    /// t·k_a per step.
    pub fn dt_ka(&self) -> f64 {
        let c = self.summary.get("config");
        let dt = c
            .and_then(|c| c.pointer("/run/dt"))
            .and_then(Value::as_f64)
            .unwrap_or(1e-3);
        let ka = c
            .and_then(|c| c.pointer("/model/k_a"))
            .and_then(Value::as_f64)
            .unwrap_or(0.01);
        dt * ka
    }
}

pub fn est_at(v: &Value, path: &[&str]) -> Option<Est> {
    let mut x = v;
    for k in path {
        x = x.get(k)?;
    }
    let val = x.get("value")?.as_f64()?;
    let err = x.get("error").and_then(Value::as_f64).unwrap_or(f64::NAN);
    Some((val, err))
}

/// The phase that `colony analyze` decided in a phases.json (`""`: undecided) and whether
/// it marked it uncertain (an undecided phase is).
pub fn phase_of(phases: &Value) -> (&str, bool) {
    let phase = phases
        .pointer("/phase/phase")
        .and_then(Value::as_str)
        .unwrap_or("");
    let uncertain = phases
        .pointer("/phase/uncertain")
        .and_then(Value::as_bool)
        .unwrap_or(true);
    (phase, uncertain)
}

/// The index of a decided phase: 0 = I … 3 = IV, 4 = uncertain; `None` where undecided.
pub fn phase_index(phases: &Value) -> Option<usize> {
    match phase_of(phases) {
        ("", _) => None,
        (_, true) => Some(4),
        ("I", _) => Some(0),
        ("II", _) => Some(1),
        ("III", _) => Some(2),
        _ => Some(3),
    }
}

/// A text at a JSON pointer of phases.json (`/phase/reason`, say), or `default`.
pub fn text_at<'a>(v: &'a Value, pointer: &str, default: &'a str) -> &'a str {
    v.pointer(pointer)
        .and_then(Value::as_str)
        .unwrap_or(default)
}

pub fn read_json(path: &Path) -> Result<Value> {
    let s = std::fs::read_to_string(path).map_err(|e| PaperError::io(path, e))?;
    serde_json::from_str(&s).map_err(|e| PaperError::parse(path, e))
}

/// A measured profile CSV: rows of (bin centre, value, error).
pub fn read_profile(path: &Path) -> Result<Vec<[f64; 3]>> {
    let t = Table::read(path)?;
    let (x, v, e) = (t.col("bin_centre"), t.col("value"), t.col("error"));
    match (x, v, e) {
        (Some(x), Some(v), Some(e)) => Ok((0..x.len()).map(|i| [x[i], v[i], e[i]]).collect()),
        _ => Err(PaperError::parse(
            path,
            "not a profile table (bin_centre, value, error)",
        )),
    }
}

/// A numeric CSV table; empty or unparsable cells are NaN.
#[derive(Clone, Debug, Default)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Table> {
        let s = std::fs::read_to_string(path).map_err(|e| PaperError::io(path, e))?;
        let mut lines = s.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or_else(|| PaperError::parse(path, "empty table"))?
            .split(',')
            .map(|c| c.trim().to_string())
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|c| c.trim().parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        Ok(Table { columns, rows })
    }

    pub fn col(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(
            self.rows
                .iter()
                .map(|r| r.get(i).copied().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}
