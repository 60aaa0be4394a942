//! A `[[target]]` (its base config, observable and goal) and the `[physical]` units of
//! its reference profiles.

use super::*;

pub(super) fn physical(v: Option<&toml::Value>) -> std::result::Result<Option<Physical>, String> {
    let Some(t) = section(v)? else {
        return Ok(None);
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
    known_keys(t, &["sigma", "inv_ka", "epsilon"])?;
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

pub(super) fn target(
    t: &toml::Table,
    name: &str,
    dir: &Path,
    set: &[(String, toml::Value)],
    params: &[SearchParam],
    ph: Option<&Physical>,
) -> std::result::Result<Target, String> {
    known_keys(
        t,
        &[
            "name",
            "base",
            "set",
            "observable",
            "error",
            "value",
            "tolerance",
            "factor",
            "range",
            "phase",
            "weight",
            "profile",
            "reference",
            "x_unit",
            "y_unit",
        ],
    )?;
    let base = base_config(t, dir, set, params)?;
    let observable = observable(t, dir, ph)?;
    let goal = goal(t, &observable)?;
    if observable == Observable::Phase && !matches!(goal, Goal::Phase { .. }) {
        return Err("observable = \"phase\" needs a `phase` goal".into());
    }
    let weight = finite(t, "weight")?.unwrap_or(1.0);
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

/// The full config of a target's runs: its base with the spec's and its own `set`s and
/// the searched keys, checked (every categorical level too) before anything runs.
fn base_config(
    t: &toml::Table,
    dir: &Path,
    set: &[(String, toml::Value)],
    params: &[SearchParam],
) -> std::result::Result<toml::Table, String> {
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
    Ok(base)
}

fn observable(
    t: &toml::Table,
    dir: &Path,
    ph: Option<&Physical>,
) -> std::result::Result<Observable, String> {
    let obs_name = match t.get("observable") {
        Some(toml::Value::String(s)) => s.clone(),
        _ => return Err("needs `observable` (speed, retrograde, bulk_pressure, growth, alpha, phase, diffusion, profile, or a results column)".into()),
    };
    Ok(match obs_name.as_str() {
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
    })
}

/// A number of a goal, if given. Every one is finite: NaN compares false everywhere (a
/// NaN goal gives a NaN loss) and an infinite tolerance would call every point a match.
fn finite(t: &toml::Table, k: &str) -> std::result::Result<Option<f64>, String> {
    t.get(k)
        .map(|v| match num(v) {
            Some(x) if x.is_finite() => Ok(x),
            Some(x) => Err(format!("`{k}` = {x}: must be a finite number")),
            None => Err(format!("`{k}` must be a number")),
        })
        .transpose()
}

fn goal(t: &toml::Table, observable: &Observable) -> std::result::Result<Goal, String> {
    Ok(match (t.get("value"), t.get("range"), t.get("phase")) {
        (Some(_), None, None) => {
            let value = finite(t, "value")?.unwrap_or(0.0);
            match (finite(t, "tolerance")?, finite(t, "factor")?) {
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
            let tolerance = finite(t, "tolerance")?.unwrap_or(((hi - lo) * 0.1).min(1.0));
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
            if *observable != Observable::Phase {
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
