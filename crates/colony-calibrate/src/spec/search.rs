//! The `[search]`, `[screen]` and `[refine]` tables.

use super::*;

pub(super) fn search_param(
    path: &str,
    v: &toml::Value,
) -> std::result::Result<SearchParam, String> {
    let toml::Value::Table(t) = v else {
        return Err("give a table { min = .., max = .. } (optionally log = true, grid = 3)".into());
    };
    if t.contains_key("values") {
        return categorical_param(path, t);
    }
    known_keys(t, &["min", "max", "log", "grid"])?;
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
pub(super) const OPTIONAL_KEYS: [&str; 2] = ["model.D_R", "model.R_ELJ"];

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

pub(super) fn screen(v: Option<&toml::Value>) -> std::result::Result<Option<Screen>, String> {
    let Some(t) = section(v)? else {
        return Ok(None);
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

pub(super) fn refine(v: Option<&toml::Value>) -> std::result::Result<Refine, String> {
    let mut r = Refine::default();
    let Some(t) = section(v)? else {
        return Ok(r);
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
