//! `colony sweep collect`: one row per point with its parameters and every scalar result.
//!
//! A point's results are whatever JSON files its run directory holds: `summary.json` always,
//! `analysis/phases.json` (from `colony analyze`), `bulk.json` and any others once their tools
//! write them. Each file's scalar fields become columns `STEM.path.to.field` (small arrays
//! `STEM.field.0`, `.1`, ...), so new results show up without changing this code.
//!
//! Leading columns: `index, name, state, <axis paths>, phase, phase_uncertain, phase_source, final_N, status,
//! wall_time_s, cpu_s, particle_steps, attempts, error`. `phase` is phases.json's when present,
//! else a provisional one from the run summary and timeseries (`phase_source` says which);
//! a damaged phases.json leaves it open (no phase from another file). `state` is done,
//! failed, running, interrupted, pending or damaged; `error` says why a point failed or
//! which file of it is damaged.

use crate::error::{Result, SweepError};
use crate::plan::Plan;
use crate::point::{self, PointState};
use crate::spec::value_text;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const RESULTS: &str = "results.csv";

/// Summary fields that are not results (the config is in the point's config.toml).
const SKIP_SUMMARY: [&str; 3] = ["config", "params_simulation_units", "units"];
/// JSON files larger than this are profiles or data, not scalar results.
const MAX_JSON_BYTES: u64 = 4 << 20;

/// The four phases of MODEL.md §8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Phase {
    I,
    II,
    III,
    IV,
}

impl Phase {
    pub const ALL: [Phase; 4] = [Phase::I, Phase::II, Phase::III, Phase::IV];
    pub fn code(self) -> &'static str {
        match self {
            Phase::I => "I",
            Phase::II => "II",
            Phase::III => "III",
            Phase::IV => "IV",
        }
    }
    pub fn description(self) -> &'static str {
        match self {
            Phase::I => "I finite",
            Phase::II => "II growing under tension",
            Phase::III => "III growing under pressure",
            Phase::IV => "IV scattered",
        }
    }
    /// Reads "II", "phase II", "2", "tension", "I_finite", "scattered", ...
    pub fn parse(s: &str) -> Option<Phase> {
        let l = s.trim().to_ascii_lowercase();
        let l = l
            .strip_prefix("phase")
            .unwrap_or(&l)
            .trim_start_matches([' ', '_', '-', ':']);
        let word: String = l
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric())
            .collect();
        match word.as_str() {
            "i" | "1" => return Some(Phase::I),
            "ii" | "2" => return Some(Phase::II),
            "iii" | "3" => return Some(Phase::III),
            "iv" | "4" => return Some(Phase::IV),
            _ => {}
        }
        if l.contains("scatter") {
            Some(Phase::IV)
        } else if l.contains("pressure") {
            Some(Phase::III)
        } else if l.contains("tension") {
            Some(Phase::II)
        } else if l.contains("finite") || l.contains("extinct") {
            Some(Phase::I)
        } else {
            None
        }
    }
}

/// A table of strings with named columns (empty cell: no value).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    pub fn get(&self, row: usize, col: &str) -> Option<&str> {
        let c = self.column(col)?;
        self.rows
            .get(row)?
            .get(c)
            .map(String::as_str)
            .filter(|s| !s.is_empty())
    }
    pub fn get_f64(&self, row: usize, col: &str) -> Option<f64> {
        self.get(row, col)?.parse().ok()
    }

    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        let line = |cells: &[String], s: &mut String| {
            let q: Vec<String> = cells.iter().map(|c| csv_field(c)).collect();
            s.push_str(&q.join(","));
            s.push('\n');
        };
        line(&self.columns, &mut s);
        for r in &self.rows {
            line(r, &mut s);
        }
        s
    }

    /// Parses CSV as written by [`Table::to_csv`] (quoted fields, doubled quotes).
    pub fn from_csv(text: &str) -> Table {
        let mut rows = parse_csv(text);
        if rows.is_empty() {
            return Table::default();
        }
        let columns = rows.remove(0);
        Table { columns, rows }
    }
}

pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    field.push('"');
                    chars.next();
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' => quoted = true,
            ',' => row.push(std::mem::take(&mut field)),
            '\r' => {}
            '\n' => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
                any = false;
            }
            _ => field.push(c),
        }
    }
    if any {
        row.push(field);
        rows.push(row);
    }
    rows
}

/// Flattens the scalar leaves of `v` into `out` under `prefix`.
pub fn flatten_json(prefix: &str, v: &serde_json::Value, out: &mut BTreeMap<String, String>) {
    use serde_json::Value as J;
    match v {
        J::Object(m) => {
            // `meaning` fields document a result; they are the same in every row.
            for (k, x) in m.iter().filter(|(k, _)| k.as_str() != "meaning") {
                flatten_json(&format!("{prefix}.{k}"), x, out);
            }
        }
        J::Array(a) if a.len() <= 4 && a.iter().all(|x| !x.is_object() && !x.is_array()) => {
            for (i, x) in a.iter().enumerate() {
                flatten_json(&format!("{prefix}.{i}"), x, out);
            }
        }
        J::Array(_) => {}
        J::Null => {
            out.insert(prefix.to_string(), String::new());
        }
        J::Bool(b) => {
            out.insert(prefix.to_string(), b.to_string());
        }
        J::Number(n) => {
            out.insert(prefix.to_string(), n.to_string());
        }
        J::String(s) => {
            // A cell, not a document: one line, bounded.
            let mut s = s.replace(['\n', '\r'], " ");
            if s.len() > 300 {
                let mut cut = 300;
                while !s.is_char_boundary(cut) {
                    cut -= 1;
                }
                s.truncate(cut);
                s.push('…');
            }
            out.insert(prefix.to_string(), s);
        }
    }
}

/// The JSON result files of a run directory (and its subdirectories one level down), each with
/// its column prefix: the file stem, or `subdir.stem` where two files share a stem.
pub fn result_files(run_dir: &Path) -> Vec<(String, PathBuf)> {
    let mut found: Vec<(String, Option<String>, PathBuf)> = Vec::new();
    let mut scan = |d: &Path, sub: Option<String>| {
        let Ok(rd) = std::fs::read_dir(d) else { return };
        let mut entries: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        entries.sort();
        for p in entries {
            let is_json = p.extension().is_some_and(|e| e == "json");
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let small =
                std::fs::metadata(&p).is_ok_and(|m| m.is_file() && m.len() <= MAX_JSON_BYTES);
            if is_json && small && !name.starts_with('.') {
                let stem = p
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .unwrap_or("")
                    .to_string();
                found.push((stem, sub.clone(), p));
            }
        }
    };
    scan(run_dir, None);
    if let Ok(rd) = std::fs::read_dir(run_dir) {
        let mut subs: Vec<PathBuf> = rd
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.is_dir())
            .collect();
        subs.sort();
        for s in subs {
            let name = s
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            scan(&s, Some(name));
        }
    }
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for (stem, _, _) in &found {
        *count.entry(stem.clone()).or_default() += 1;
    }
    found
        .into_iter()
        .map(|(stem, sub, p)| {
            let prefix = match sub {
                Some(s) if count[&stem] > 1 => format!("{s}.{stem}"),
                _ => stem,
            };
            (prefix, p)
        })
        .collect()
}

/// A phase from the run alone, for when no `colony analyze` result exists: extinct or N
/// stalled → I; N growing → II or III by the sign of the mean colony virial pressure over the
/// second half of the run. Scattered (IV) needs the cluster analysis. None when too few cells.
pub fn provisional_phase(run_dir: &Path, summary: &serde_json::Value) -> Option<(Phase, String)> {
    let status = summary.get("status")?.as_str()?;
    if status == "extinct" {
        return Some((Phase::I, "extinct".into()));
    }
    let text = std::fs::read_to_string(run_dir.join("timeseries.csv")).ok()?;
    let t = Table::from_csv(&text);
    let cells: Vec<f64> = (0..t.rows.len())
        .filter_map(|r| t.get_f64(r, "cells"))
        .collect();
    let pressure: Vec<f64> = (0..t.rows.len())
        .filter_map(|r| t.get_f64(r, "pressure"))
        .filter(|p| p.is_finite())
        .collect();
    if cells.len() < 4 {
        return None;
    }
    let n_max = cells.iter().cloned().fold(0.0, f64::max);
    if n_max < 8.0 && status != "max_cells" {
        return None;
    }
    let half = cells.len() / 2;
    let (n_half, n_end) = (cells[half], cells[cells.len() - 1]);
    if status != "max_cells" && n_end <= 1.05 * n_half {
        return Some((
            Phase::I,
            format!("N stopped growing ({n_half} → {n_end} over the second half)"),
        ));
    }
    let late = &pressure[pressure.len() / 2..];
    if late.is_empty() {
        return None;
    }
    let p = late.iter().sum::<f64>() / late.len() as f64;
    let ph = if p < 0.0 { Phase::II } else { Phase::III };
    Some((
        ph,
        format!("N grows ({n_half} → {n_end}), mean colony virial pressure {p:.3}"),
    ))
}

/// The phase field of a phases.json: `phase` as a string or number, or an object with
/// `phase`, `label`, `name` or `code` in it.
fn phase_of(v: &serde_json::Value) -> Option<Phase> {
    let p = v.get("phase")?;
    let from = |x: &serde_json::Value| match x {
        serde_json::Value::String(s) => Phase::parse(s),
        serde_json::Value::Number(n) => Phase::parse(&n.to_string()),
        _ => None,
    };
    from(p).or_else(|| {
        ["phase", "label", "name", "code"]
            .iter()
            .find_map(|k| p.get(*k).and_then(from))
    })
}

/// Builds the results table of the sweep in `dir`.
pub fn collect(dir: &Path) -> Result<Table> {
    let plan = Plan::load(dir)?;
    let axis_cols: Vec<String> = plan.axes.iter().map(|a| a.path.clone()).collect();
    let fixed: Vec<String> = ["index", "name", "state"]
        .iter()
        .map(|s| s.to_string())
        .chain(axis_cols.iter().cloned())
        .chain(
            [
                "phase",
                "phase_uncertain",
                "phase_source",
                "final_N",
                "status",
                "wall_time_s",
                "cpu_s",
                "particle_steps",
                "attempts",
                "error",
            ]
            .iter()
            .map(|s| s.to_string()),
        )
        .collect();

    let mut records: Vec<BTreeMap<String, String>> = Vec::new();
    // Result columns in order of first appearance of their source file, each source sorted.
    let mut sources: Vec<String> = Vec::new();
    let mut cols_by_source: BTreeMap<String, std::collections::BTreeSet<String>> = BTreeMap::new();
    for p in &plan.points {
        let pd = plan.point_dir(dir, p.index);
        let mut r: BTreeMap<String, String> = BTreeMap::new();
        r.insert("index".into(), p.index.to_string());
        r.insert("name".into(), p.name.clone());
        for prm in &p.params {
            r.insert(prm.path.clone(), value_text(&prm.value));
        }
        let st = point::state(&pd, &plan.analysis);
        let damaged = crate::status::damage(&pd, &st);
        r.insert(
            "state".into(),
            if damaged.is_some() {
                "damaged"
            } else {
                st.label()
            }
            .into(),
        );
        r.insert("attempts".into(), point::attempts(&pd).to_string());
        if let PointState::Failed(f) = &st {
            r.insert(
                "error".into(),
                format!("{}: {}", f.stage, f.error).replace(['\n', '\r'], " "),
            );
        }
        if let Some(why) = &damaged {
            r.insert(
                "error".into(),
                format!("damaged: {why}").replace(['\n', '\r'], " "),
            );
        }
        let run_dir = pd.join(point::RUN_DIR);
        // Results count only for a published run (run/ appears by rename once finished).
        let summary = point::summary_ok(&run_dir);
        if let Some(s) = &summary {
            let num = |k: &str| s.get(k).map(|v| v.to_string()).unwrap_or_default();
            r.insert("final_N".into(), num("cells"));
            r.insert(
                "status".into(),
                s.get("status")
                    .and_then(|v| v.as_str())
                    .unwrap_or("")
                    .into(),
            );
            r.insert("wall_time_s".into(), num("wall_time_s"));
            r.insert("particle_steps".into(), num("particle_steps"));
            let wall = s.get("wall_time_s").and_then(|v| v.as_f64());
            let thr = s.get("threads").and_then(|v| v.as_f64());
            if let (Some(w), Some(t)) = (wall, thr) {
                r.insert("cpu_s".into(), format!("{:.3}", w * t));
            }
            let mut phase = None;
            for (prefix, file) in result_files(&run_dir) {
                let v = match std::fs::read_to_string(&file)
                    .map_err(|e| e.to_string())
                    .and_then(|t| {
                        serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string())
                    }) {
                    Ok(v) => v,
                    Err(e) => {
                        // A damaged file may be the one that decides the phase: the phase
                        // stays open rather than coming from another file.
                        if phase.is_none() && file.file_stem().is_some_and(|s| s == "phases") {
                            let rel = file.strip_prefix(&pd).unwrap_or(&file).display();
                            phase = Some((
                                None,
                                format!("{rel} is damaged ({e}): no phase from another file"),
                            ));
                        }
                        continue;
                    }
                };
                let mut flat = BTreeMap::new();
                match (&v, prefix.as_str()) {
                    (serde_json::Value::Object(m), "summary") => {
                        for (k, x) in m {
                            if !SKIP_SUMMARY.contains(&k.as_str()) {
                                flatten_json(&format!("summary.{k}"), x, &mut flat);
                            }
                        }
                    }
                    _ => flatten_json(&prefix, &v, &mut flat),
                }
                // The first result file with a `phase` decides, even when it leaves it open.
                if phase.is_none() && prefix != "summary" && v.get("phase").is_some() {
                    let file = file
                        .strip_prefix(&pd)
                        .unwrap_or(&file)
                        .display()
                        .to_string();
                    phase = Some(match phase_of(&v) {
                        Some(ph) => {
                            // `uncertain`: the deciding number is close to its threshold.
                            if let Some(u) = v["phase"].get("uncertain").and_then(|u| u.as_bool()) {
                                r.insert("phase_uncertain".into(), u.to_string());
                            }
                            (Some(ph), format!("analysis ({file})"))
                        }
                        None => {
                            let why = v["phase"]
                                .get("reason")
                                .and_then(|r| r.as_str())
                                .unwrap_or("no reason given");
                            (None, format!("analysis ({file}): undecided: {why}"))
                        }
                    });
                }
                if !sources.contains(&prefix) {
                    sources.push(prefix.clone());
                }
                cols_by_source
                    .entry(prefix)
                    .or_default()
                    .extend(flat.keys().cloned());
                r.extend(flat);
            }
            let phase = phase.or_else(|| {
                provisional_phase(&run_dir, s)
                    .map(|(ph, why)| (Some(ph), format!("provisional: {why}")))
            });
            if let Some((ph, src)) = phase {
                r.insert("phase".into(), ph.map_or("", |p| p.code()).into());
                r.insert("phase_source".into(), src.replace(['\n', '\r'], " "));
            }
        }
        records.push(r);
    }
    // summary first, then the rest in order of appearance.
    sources.sort_by_key(|s| s != "summary");
    let mut columns = fixed.clone();
    for s in &sources {
        for c in &cols_by_source[s] {
            if !columns.contains(c) {
                columns.push(c.clone());
            }
        }
    }
    let rows = records
        .into_iter()
        .map(|r| {
            columns
                .iter()
                .map(|c| r.get(c).cloned().unwrap_or_default())
                .collect()
        })
        .collect();
    Ok(Table { columns, rows })
}

/// Writes the table as CSV (default `DIR/results.csv`) and returns the path.
pub fn write_results(dir: &Path, table: &Table, out: Option<&Path>) -> Result<PathBuf> {
    let path = out.map_or_else(|| dir.join(RESULTS), Path::to_path_buf);
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
        && !parent.is_dir()
    {
        return Err(SweepError::io(
            parent,
            std::io::Error::new(std::io::ErrorKind::NotFound, "directory does not exist"),
        ));
    }
    point::write_atomic(&path, table.to_csv().as_bytes())?;
    Ok(path)
}
