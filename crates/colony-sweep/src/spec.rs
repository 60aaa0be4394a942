//! The sweep spec (TOML): a base config, fixed overrides, axes over dotted parameter paths, and
//! the analyses to run on each result.
//!
//! ```toml
//! name = "G-v0"                 # optional; defaults to the spec's file stem
//! base = "colony.toml"          # a config file (relative to this spec), or an inline [base] table
//! analyze = true                # run `colony analyze` on each point after its run
//! # analysis = ["analyze", "bulk"]   # or any list of `colony` subcommands taking the run dir
//! threads = 1                   # threads per point
//!
//! [set]                         # fixed overrides for every point
//! "run.steps" = 20000
//!
//! [axes]                        # the cartesian product of all axes, in this order
//! "model.G" = [14.0, 16.4, 18.0]
//! "model.v0" = { start = 0, stop = 40, num = 3 }     # or step = 20; log = true for geometric
//! "run.seed" = { replicas = 2 }                      # seeds 1, 2
//! ```

use crate::error::{Result, SweepError};
use colony_core::Config;
use serde::Deserialize;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

/// More points than this is almost surely a typo in a range (a step too small).
pub const MAX_POINTS: usize = 100_000;

/// A parsed, resolved and checked sweep spec.
#[derive(Clone, Debug)]
pub struct Spec {
    pub name: String,
    /// Where the spec came from (for messages and the plan record).
    pub source: String,
    /// The spec text as given (kept in the sweep directory).
    pub text: String,
    /// The full base config (all defaults filled in) with the `[set]` overrides applied.
    pub base: toml::Table,
    pub axes: Vec<Axis>,
    /// `colony` subcommands run on each finished point, e.g. `["analyze"]`.
    pub analysis: Vec<String>,
    /// Threads per point.
    pub threads: usize,
    /// Points given one by one instead of the product of the axes (e.g. by `colony
    /// calibrate`); the axes then only name the parameters the points set.
    pub explicit: Option<Vec<PointSpec>>,
}

/// One axis: a parameter by dotted path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub path: String,
    /// Short name used in point names (`G` for `model.G`).
    pub label: String,
    pub values: Vec<toml::Value>,
}

/// One point of the product: its name and parameter values (axis order).
#[derive(Clone, Debug, PartialEq)]
pub struct PointSpec {
    pub name: String,
    pub params: Vec<(String, toml::Value)>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    name: Option<String>,
    base: Option<toml::Value>,
    #[serde(default)]
    set: toml::Table,
    #[serde(default)]
    axes: toml::Table,
    analyze: Option<bool>,
    analysis: Option<Vec<String>>,
    threads: Option<usize>,
}

const RANGE_KEYS: [&str; 7] = ["start", "stop", "num", "step", "log", "values", "replicas"];

impl Spec {
    /// Reads a spec file; a relative `base` path is taken relative to the spec's directory.
    pub fn from_file(path: &Path) -> Result<Spec> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::io(path, e))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sweep");
        Spec::parse(&text, dir, &path.display().to_string(), stem)
    }

    /// Parses spec text. `base_dir` resolves a relative base path; `default_name` is used
    /// when the spec has no `name`.
    pub fn parse(text: &str, base_dir: &Path, source: &str, default_name: &str) -> Result<Spec> {
        let err = |msg: String| SweepError::Spec {
            path: source.to_string(),
            msg,
        };
        let raw: RawSpec = toml::from_str(text).map_err(|e| err(last_line(&e.to_string())))?;

        let base_cfg_text = match raw.base {
            None => {
                return Err(err(
                    "no `base`: give a config file (base = \"colony.toml\") or an inline [base] table"
                        .into(),
                ));
            }
            Some(toml::Value::String(p)) => {
                let p = resolve(base_dir, &p);
                std::fs::read_to_string(&p)
                    .map_err(|e| err(format!("base config {}: {e}", p.display())))?
            }
            Some(toml::Value::Table(t)) => {
                toml::to_string(&t).map_err(|e| err(format!("base: {e}")))?
            }
            Some(other) => {
                return Err(err(format!(
                    "`base` must be a file path or a table, not a {}",
                    other.type_str()
                )));
            }
        };
        let cfg = Config::from_toml_str(&base_cfg_text)
            .map_err(|e| err(format!("base {}", last_line(&e.to_string()))))?;
        // Fill in every default, so that two specs meaning the same config compare equal.
        let mut base: toml::Table = toml::from_str(&cfg.to_toml_string())
            .map_err(|e| err(format!("base config does not round-trip: {e}")))?;

        let mut sets = Vec::new();
        flatten_set(&raw.set, "", &mut sets);
        for (path, v) in sets {
            let mut trial = base.clone();
            set_path(&mut trial, &path, v).map_err(|m| err(format!("set `{path}`: {m}")))?;
            parse_config(&trial).map_err(|m| err(format!("set `{path}`: {m}")))?;
            base = trial;
        }

        let order = key_order(text);
        let mut axes = Vec::new();
        collect_axes(&raw.axes, "", &mut axes)?;
        if axes.is_empty() {
            return Err(err(
                "no axes: add at least one under [axes], e.g. \"model.G\" = [14.0, 16.4]".into(),
            ));
        }
        axes.sort_by_key(|a| order.get(&a.path).copied().unwrap_or(usize::MAX));
        let labels = labels(&axes);
        for (a, l) in axes.iter_mut().zip(labels) {
            a.label = l;
        }
        for a in &axes {
            // Unknown parameters and wrong types show up on the first value already.
            let mut trial = base.clone();
            set_path(&mut trial, &a.path, a.values[0].clone())
                .map_err(|m| SweepError::axis(&a.path, m))?;
            parse_config(&trial).map_err(|m| {
                SweepError::axis(&a.path, format!("unknown parameter or wrong type: {m}"))
            })?;
        }
        let n: usize = axes
            .iter()
            .map(|a| a.values.len())
            .try_fold(1usize, |acc, n| acc.checked_mul(n))
            .unwrap_or(usize::MAX);
        if n > MAX_POINTS {
            return Err(err(format!(
                "{n} points is more than {MAX_POINTS}; check the axis ranges"
            )));
        }

        let mut analysis = raw.analysis.unwrap_or_default();
        if raw.analyze == Some(true)
            && !analysis
                .iter()
                .any(|a| a.split_whitespace().next() == Some("analyze"))
        {
            analysis.insert(0, "analyze".into());
        }
        for a in &analysis {
            let sub = a.split_whitespace().next().unwrap_or("");
            if !matches!(sub, "analyze" | "bulk" | "theory") {
                return Err(err(format!(
                    "analysis `{a}`: give a `colony` subcommand that takes a run directory: analyze, bulk or theory"
                )));
            }
        }
        let threads = raw.threads.unwrap_or(1);
        if threads == 0 {
            return Err(err("`threads` must be >= 1".into()));
        }
        let name = raw.name.unwrap_or_else(|| default_name.to_string());
        Ok(Spec {
            name,
            source: source.to_string(),
            text: text.to_string(),
            base,
            axes,
            analysis,
            threads,
            explicit: None,
        })
    }

    /// All points (the first axis varies slowest). Names are unique.
    pub fn points(&self) -> Vec<PointSpec> {
        if let Some(p) = &self.explicit {
            return p.clone();
        }
        let mut out = vec![PointSpec {
            name: String::new(),
            params: Vec::new(),
        }];
        for a in &self.axes {
            let mut next = Vec::with_capacity(out.len() * a.values.len());
            for p in &out {
                for v in &a.values {
                    let mut q = p.clone();
                    q.params.push((a.path.clone(), v.clone()));
                    next.push(q);
                }
            }
            out = next;
        }
        for p in &mut out {
            p.name = point_name(&self.axes, &p.params);
        }
        out
    }

    /// The full, validated config of one point.
    pub fn point_config(&self, p: &PointSpec) -> Result<Config> {
        point_config(&self.base, p)
    }
}

/// Builds and validates (`Config::params`) the config of point `p` on `base`.
pub fn point_config(base: &toml::Table, p: &PointSpec) -> Result<Config> {
    let perr = |msg: String| SweepError::Point {
        point: p.name.clone(),
        msg,
    };
    let mut t = base.clone();
    for (path, v) in &p.params {
        set_path(&mut t, path, v.clone()).map_err(|m| perr(format!("`{path}`: {m}")))?;
    }
    let cfg = parse_config(&t).map_err(perr)?;
    cfg.params().map_err(|e| perr(e.to_string()))?;
    Ok(cfg)
}

fn parse_config(t: &toml::Table) -> std::result::Result<Config, String> {
    let text = toml::to_string(t).map_err(|e| e.to_string())?;
    Config::from_toml_str(&text).map_err(|e| last_line(&e.to_string()))
}

/// toml errors quote the offending line over several lines; the last one says what is wrong.
fn last_line(s: &str) -> String {
    let lines: Vec<&str> = s.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    match lines.as_slice() {
        [] => s.to_string(),
        [one] => one.to_string(),
        [first, .., last] => {
            // Keep the "config:" style prefix of the first line when it carries the field name.
            if first.contains("TOML parse error") {
                last.to_string()
            } else {
                format!("{first} {last}")
            }
        }
    }
}

/// A path relative to `dir` unless absolute.
pub fn resolve(dir: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

/// `prefix.key`, or `key` at the top level.
fn dotted(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Flattens nested tables into (dotted path, value) pairs.
pub fn flatten_set(t: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in t {
        let path = dotted(prefix, k);
        match v {
            toml::Value::Table(sub) => flatten_set(sub, &path, out),
            _ => out.push((path, v.clone())),
        }
    }
}

/// Sets `path` (dotted) in `t`, creating tables on the way. A value of the other numeric kind
/// than the one already there is converted (16 for a float field, 2.0 for an integer one).
pub fn set_path(
    t: &mut toml::Table,
    path: &str,
    v: toml::Value,
) -> std::result::Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err("empty segment in the dotted path".into());
    }
    let (leaf, dirs) = parts.split_last().ok_or("empty path")?;
    let mut cur = t;
    for (i, d) in dirs.iter().enumerate() {
        let entry = cur
            .entry(d.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = match entry {
            toml::Value::Table(sub) => sub,
            _ => {
                return Err(format!(
                    "`{}` is a value, not a table",
                    parts[..=i].join(".")
                ));
            }
        };
    }
    let v = match (cur.get(*leaf), v) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (Some(toml::Value::Integer(_)), toml::Value::Float(f))
            if f.fract() == 0.0 && f.abs() < 9e15 =>
        {
            toml::Value::Integer(f as i64)
        }
        (_, v) => v,
    };
    cur.insert(leaf.to_string(), v);
    // A run length is either steps or a duration; the one set last wins.
    if dirs == ["run"] {
        match *leaf {
            "steps" => {
                cur.remove("duration");
            }
            "duration" => {
                cur.remove("steps");
            }
            _ => {}
        }
    }
    Ok(())
}

/// Reads a dotted path.
pub fn get_path<'a>(t: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    let mut parts = path.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

fn collect_axes(t: &toml::Table, prefix: &str, out: &mut Vec<Axis>) -> Result<()> {
    for (k, v) in t {
        let path = dotted(prefix, k);
        match v {
            toml::Value::Array(a) => out.push(axis_from_list(&path, a)?),
            toml::Value::Table(sub) if sub.keys().any(|k| RANGE_KEYS.contains(&k.as_str())) => {
                out.push(axis_from_range(&path, sub)?)
            }
            // Only scalars inside: a range table with misspelled keys, not nested dotted paths.
            toml::Value::Table(sub)
                if !sub.is_empty() && sub.values().all(|v| !v.is_table() && !v.is_array()) =>
            {
                let keys: Vec<&str> = sub.keys().map(String::as_str).collect();
                return Err(SweepError::axis(
                    &path,
                    format!(
                        "unknown range key `{}`; use start, stop, num or step, log, values, replicas",
                        keys.join("`, `")
                    ),
                ));
            }
            toml::Value::Table(sub) => collect_axes(sub, &path, out)?,
            other => {
                return Err(SweepError::axis(
                    &path,
                    format!(
                        "{other} is a single value: give a list ([a, b]) or a range ({{ start, stop, num }} or {{ start, stop, step }}); fixed values go under [set]"
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn axis_from_list(path: &str, a: &[toml::Value]) -> Result<Axis> {
    if a.is_empty() {
        return Err(SweepError::axis(
            path,
            "the axis is empty: give at least one value",
        ));
    }
    for v in a {
        match v {
            toml::Value::Float(f) if !f.is_finite() => {
                return Err(SweepError::axis(path, format!("value {f} is not finite")));
            }
            toml::Value::Array(_) | toml::Value::Table(_) | toml::Value::Datetime(_) => {
                return Err(SweepError::axis(
                    path,
                    format!("value {v} is not a number, string or boolean"),
                ));
            }
            _ => {}
        }
    }
    let mut seen = HashSet::new();
    for v in a {
        if !seen.insert(value_text(v)) {
            return Err(SweepError::axis(path, format!("value {v} appears twice")));
        }
    }
    Ok(Axis {
        path: path.to_string(),
        label: String::new(),
        values: a.to_vec(),
    })
}

fn axis_from_range(path: &str, t: &toml::Table) -> Result<Axis> {
    let e = |m: String| SweepError::axis(path, m);
    if let Some(k) = t.keys().find(|k| !RANGE_KEYS.contains(&k.as_str())) {
        return Err(e(format!(
            "unknown range key `{k}`; use start, stop, num or step, log, values, replicas"
        )));
    }
    if let Some(v) = t.get("values") {
        if t.len() > 1 {
            return Err(e("`values` stands alone in a range table".into()));
        }
        let a = v
            .as_array()
            .ok_or_else(|| e("`values` must be a list".into()))?;
        return axis_from_list(path, a);
    }
    if let Some(r) = t.get("replicas") {
        if t.len() > 1 {
            return Err(e(
                "`replicas` stands alone: { replicas = 3 } gives 1, 2, 3".into()
            ));
        }
        let n = r
            .as_integer()
            .filter(|n| *n >= 1)
            .ok_or_else(|| e(format!("replicas = {r}: must be an integer >= 1")))?;
        let vals = (1..=n).map(toml::Value::Integer).collect::<Vec<_>>();
        return axis_from_list(path, &vals);
    }
    let num_of = |k: &str| -> Result<Option<f64>> {
        match t.get(k) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(toml::Value::Float(f)) if f.is_finite() => Ok(Some(*f)),
            Some(v) => Err(e(format!("`{k}` = {v}: must be a finite number"))),
        }
    };
    let start = num_of("start")?.ok_or_else(|| e("a range needs `start`".into()))?;
    let stop = num_of("stop")?.ok_or_else(|| e("a range needs `stop`".into()))?;
    let log = match t.get("log") {
        None => false,
        Some(toml::Value::Boolean(b)) => *b,
        Some(v) => return Err(e(format!("`log` = {v}: must be true or false"))),
    };
    let values: Vec<toml::Value> = match (t.get("num"), t.get("step")) {
        (Some(_), Some(_)) => return Err(e("give `num` or `step`, not both".into())),
        (None, None) => return Err(e("a range needs `num` (number of values) or `step`".into())),
        (Some(n), None) => {
            let n = n
                .as_integer()
                .filter(|n| *n >= 1)
                .ok_or_else(|| e(format!("num = {n}: must be an integer >= 1")))?;
            if n as usize > MAX_POINTS {
                return Err(e(format!("num = {n} is more than {MAX_POINTS}")));
            }
            if log && (start <= 0.0 || stop <= 0.0) {
                return Err(e("log = true needs start > 0 and stop > 0".into()));
            }
            (0..n)
                .map(|i| {
                    let f = if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    let x = if log {
                        (start.ln() + f * (stop.ln() - start.ln())).exp()
                    } else {
                        start + f * (stop - start)
                    };
                    toml::Value::Float(round_sig(x))
                })
                .collect()
        }
        (None, Some(_)) => {
            if log {
                return Err(e("log = true goes with `num`, not `step`".into()));
            }
            let step = num_of("step")?.unwrap_or(0.0);
            if step == 0.0 || (stop - start) * step < 0.0 {
                return Err(e(format!(
                    "step = {step} does not lead from {start} to {stop}"
                )));
            }
            let count = ((stop - start) / step + 1e-9).floor() as usize + 1;
            if count > MAX_POINTS {
                return Err(e(format!("{count} values is more than {MAX_POINTS}")));
            }
            let ints = ["start", "stop", "step"]
                .iter()
                .all(|k| t.get(*k).is_some_and(|v| v.is_integer()));
            (0..count)
                .map(|i| {
                    if ints {
                        toml::Value::Integer((start + i as f64 * step).round() as i64)
                    } else {
                        toml::Value::Float(round_sig(start + i as f64 * step))
                    }
                })
                .collect()
        }
    };
    axis_from_list(path, &values)
}

/// Rounds to 12 significant digits, so that 0.1·3 names a point `0.3`.
fn round_sig(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Short labels: the last path segment, or the whole path where two axes share it.
fn labels(axes: &[Axis]) -> Vec<String> {
    let last = |p: &str| p.rsplit('.').next().unwrap_or(p).to_string();
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for a in axes {
        *count.entry(last(&a.path)).or_default() += 1;
    }
    axes.iter()
        .map(|a| {
            let l = last(&a.path);
            if count[&l] > 1 { a.path.clone() } else { l }
        })
        .collect()
}

/// The text of a value as it appears in point names and CSV cells.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(f) => f.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// `s` with every character but ASCII letters, digits and those in `keep` replaced by `-`,
/// for file and job names.
pub fn name_safe(s: &str, keep: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || keep.contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// `G=16.4_v0=42.1_seed=1`: stable, readable, safe as a file name.
fn point_name(axes: &[Axis], params: &[(String, toml::Value)]) -> String {
    let name = axes
        .iter()
        .zip(params)
        .map(|(a, (_, v))| format!("{}={}", a.label, name_safe(&value_text(v), "+-.")))
        .collect::<Vec<_>>()
        .join("_");
    // File names are limited to 255 bytes; keep long names unique with a hash.
    if name.len() > 200 {
        let mut cut = 180;
        while !name.is_char_boundary(cut) {
            cut -= 1;
        }
        format!("{}-{:016x}", &name[..cut], fnv1a(name.as_bytes()))
    } else {
        name
    }
}

pub(crate) fn fnv1a(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
        (h ^ x as u64).wrapping_mul(0x100000001b3)
    })
}

/// Position in the spec text of each key under [axes], by dotted path: a TOML table is sorted
/// by key, but the user's axis order names the points.
fn key_order(text: &str) -> BTreeMap<String, usize> {
    let mut out = BTreeMap::new();
    let Ok(doc) = toml::de::DeTable::parse(text) else {
        return out;
    };
    fn walk(t: &toml::de::DeTable<'_>, prefix: &str, out: &mut BTreeMap<String, usize>) {
        for (k, v) in t.iter() {
            let path = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            out.insert(path.clone(), k.span().start);
            if let toml::de::DeValue::Table(sub) = v.get_ref() {
                walk(sub, &path, out);
            }
        }
    }
    if let Some(toml::de::DeValue::Table(axes)) = doc.get_ref().get("axes").map(|v| v.get_ref()) {
        walk(axes, "", &mut out);
    }
    out
}

/// The first dotted path at which two tables differ, with both values.
pub fn first_difference(a: &toml::Table, b: &toml::Table) -> Option<(String, String, String)> {
    fn walk(a: &toml::Table, b: &toml::Table, prefix: &str) -> Option<(String, String, String)> {
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        for k in keys {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match (a.get(k), b.get(k)) {
                (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                    if let Some(d) = walk(x, y, &path) {
                        return Some(d);
                    }
                }
                (x, y) if x != y => {
                    let show = |v: Option<&toml::Value>| {
                        v.map_or("(unset)".to_string(), |v| v.to_string())
                    };
                    return Some((path, show(x), show(y)));
                }
                _ => {}
            }
        }
        None
    }
    walk(a, b, "")
}
