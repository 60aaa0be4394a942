//! Where a run starts: a new state from its config, or the last complete frame of an
//! earlier run (`colony run --restart`), continued in place or into another directory.
//! A restart may not change the physics its frames were made with unless allowed; the
//! changes it makes are recorded with their step.

use crate::dir::{Existing, same_dir};
use crate::error::{Result, RunError, refuse};
use crate::{Job, Prepared};
use colony_core::config::BackendKind;
use colony_core::gsd_io::Trajectory;
use colony_core::run::{CHANGES, CONFIG, TRAJECTORY};
use colony_core::{Config, State, init};
use std::path::{Path, PathBuf};

/// The directory a run writes when none is named.
pub const DEFAULT_OUT: &str = "colony-out";

/// What a run starts from.
pub enum Source {
    /// A new run of this config.
    New(Box<Config>),
    /// A run directory (continued in place unless another `out` is named) or a GSD
    /// file; the config is `config`, else the directory's config.toml, else the one the
    /// trajectory carries.
    Restart {
        from: PathBuf,
        config: Option<PathBuf>,
    },
}

/// A run as `colony run` is asked for it.
pub struct Request {
    pub source: Source,
    /// The run directory ([`DEFAULT_OUT`]; a restart of a directory: that directory).
    pub out: Option<PathBuf>,
    /// Replace the run already in `out`.
    pub force: bool,
    /// Let a restart change the physics of the run it continues.
    pub allow_changes: bool,
    /// Overrides of `run.seed`, `run.backend` and the run length in steps.
    pub seed: Option<u32>,
    pub backend: Option<BackendKind>,
    pub steps: Option<u64>,
}

/// Checks a request and reads what it starts from: the config with its overrides, the
/// parameters, the first state and the run directory (locked now when a restart continues
/// it in place, before its trajectory is read and trimmed to the last readable frame).
pub fn prepare(req: &Request) -> Result<Prepared> {
    let mut lock = None;
    // The physics the restarted frames were made with, and the restart step.
    let mut recorded = None;
    let (mut cfg, state, out, resume) = match &req.source {
        Source::Restart { from: r, config } => {
            let resume = r.is_dir() && req.out.as_ref().is_none_or(|o| same_dir(o, r));
            if resume {
                lock = Some(colony_core::lock::lock_dir(r)?);
            }
            let (dir, traj) = if r.is_dir() {
                (r.clone(), r.join(TRAJECTORY))
            } else {
                (
                    r.parent().map_or(PathBuf::from("."), Path::to_path_buf),
                    r.clone(),
                )
            };
            let t = open_restart(&traj)?;
            let (state, last) = last_readable(&t, &traj)?;
            recorded = Some((recorded_config(&t, &dir)?, state.step));
            let cfg = match config {
                Some(p) => Config::from_file(p)?,
                None if dir.join(CONFIG).exists() => Config::from_file(&dir.join(CONFIG))?,
                None => match t.config() {
                    Some(text) => Config::from_toml_str(&text)?,
                    None => refuse!("the trajectory holds no config; give one"),
                },
            };
            let frames = t.n_frames();
            drop(t);
            let out = if resume {
                r.clone()
            } else {
                req.out.clone().unwrap_or_else(|| DEFAULT_OUT.into())
            };
            if resume && last + 1 < frames {
                colony_core::gsd_io::keep_frames(&traj, Some(last + 1))?;
            }
            (cfg, Some(state), out, resume)
        }
        Source::New(cfg) => (
            (**cfg).clone(),
            None,
            req.out.clone().unwrap_or_else(|| DEFAULT_OUT.into()),
            false,
        ),
    };
    if let Some(s) = req.seed {
        cfg.run.seed = s;
    }
    if let Some(b) = req.backend {
        cfg.run.backend = b;
    }
    if let Some(n) = req.steps {
        cfg.run.steps = Some(n);
        cfg.run.duration = None;
    }
    let params = cfg.params()?;
    let total = cfg.total_steps()?;
    let state = match state {
        Some(s) => {
            cfg.check_state_box(&s)?;
            s
        }
        None => init::initial_state(&cfg, &params)?,
    };
    if state.step >= total {
        let src = match &req.source {
            Source::Restart { from, .. } => from.as_path(),
            Source::New(_) => Path::new("?"),
        };
        refuse!(
            "--restart {}: its frame is at step {}, and the run length is {total} steps (counted from step 0), so nothing is left to run; give --steps N with N > {} to go on",
            src.display(),
            state.step,
            state.step
        );
    }
    let changes = match recorded {
        Some((rec, step)) => Some(check_changes(&cfg, rec, step, req.allow_changes)?),
        None => None,
    };
    if cfg.output.trajectory_every == 0 {
        log::warn!("output.trajectory_every = 0: only the first and the last frame are written");
    }
    let existing = if req.force {
        Existing::Replace
    } else {
        Existing::Refuse
    };
    Ok(Prepared {
        job: Job {
            cfg,
            out,
            total,
            resume,
            existing,
            changes,
        },
        params,
        state,
        lock,
    })
}

/// Opens a trajectory to restart from, saying which frame is used when its tail is damaged.
fn open_restart(path: &Path) -> Result<Trajectory> {
    let t = Trajectory::open(path)?;
    if let Some(d) = t.damage() {
        if d.complete_frames == 0 {
            refuse!(
                "trajectory {}: damaged and holds no complete frame ({}): nothing to restart from",
                path.display(),
                d.reason
            );
        }
        let step = t.step(d.complete_frames - 1)?;
        log::warn!(
            "{} is damaged ({}): restarting from its last complete frame, {} (step {step})",
            path.display(),
            d.reason,
            d.complete_frames - 1
        );
    }
    Ok(t)
}

/// The last frame whose state reads and validates, saying so when it is not the last.
fn last_readable(t: &Trajectory, path: &Path) -> Result<(State, u64)> {
    let n = t.n_frames();
    let first_err = match t.read(-1) {
        Ok(s) => return Ok((s, n.saturating_sub(1))),
        Err(e) => e,
    };
    if !t.is_colony() || n < 2 {
        return Err(first_err.into());
    }
    for f in (0..n - 1).rev() {
        if let Ok(s) = t.read(f as i64) {
            log::warn!(
                "{}: the last frame is unreadable ({first_err}); restarting from frame {f} (step {}), later frames are dropped",
                path.display(),
                s.step
            );
            return Ok((s, f));
        }
    }
    Err(first_err.into())
}

/// One change of the physics at a restart, as recorded in summary.json.
#[derive(serde::Serialize, serde::Deserialize, Clone, Debug, PartialEq)]
pub struct Change {
    pub field: String,
    pub old: serde_json::Value,
    pub new: serde_json::Value,
    pub step: u64,
}

/// Parts of a config that are physics: a restart may not change them silently.
const PHYSICS: [&str; 4] = ["model", "geometry", "barostat", "run.dt"];

/// A config as JSON with the changes of earlier restarts, and those changes.
type Recorded = Option<(serde_json::Value, Vec<Change>)>;

/// The config a run's frames were made with, as JSON: the one its trajectory carries
/// (written by the first part; config.toml beside it may have been edited), with the
/// changes allowed at earlier restarts (`DIR/config-changes.json`) applied. `None` for a
/// trajectory without a config (another program's).
fn recorded_config(t: &Trajectory, dir: &Path) -> Result<Recorded> {
    let Some(text) = t.config() else {
        return Ok(None);
    };
    let Ok(cfg) = Config::from_toml_str(&text) else {
        log::warn!(
            "the trajectory's own config does not parse: the restart's physics is not checked against it"
        );
        return Ok(None);
    };
    let mut v = serde_json::to_value(&cfg)?;
    let path = dir.join(CHANGES);
    let changes: Vec<Change> = match std::fs::read(&path) {
        Ok(b) => serde_json::from_slice(&b).map_err(|source| RunError::Json {
            what: format!("{}: not a list of config changes", path.display()),
            source,
        })?,
        Err(_) => Vec::new(),
    };
    for c in &changes {
        set_path(&mut v, &c.field, c.new.clone());
    }
    Ok(Some((v, changes)))
}

fn set_path(v: &mut serde_json::Value, path: &str, new: serde_json::Value) {
    let mut at = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, p) in parts.iter().enumerate() {
        if !at.is_object() {
            *at = serde_json::Value::Object(Default::default());
        }
        let obj = at.as_object_mut().expect("an object");
        if k + 1 == parts.len() {
            if new.is_null() {
                obj.remove(*p);
            } else {
                obj.insert(p.to_string(), new);
            }
            return;
        }
        at = obj.entry(p.to_string()).or_insert(serde_json::Value::Null);
    }
}

fn get_path<'a>(v: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    path.split('.')
        .try_fold(v, |v, p| v.get(p))
        .unwrap_or(&serde_json::Value::Null)
}

/// The leaves where two JSON values differ, as (dotted path, old, new); a missing
/// table (no [barostat]) compares as an empty one.
fn diff(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    out: &mut Vec<(String, serde_json::Value, serde_json::Value)>,
) {
    use serde_json::Value::Null;
    let empty = serde_json::Map::new();
    fn table<'a>(
        v: &'a serde_json::Value,
        empty: &'a serde_json::Map<String, serde_json::Value>,
    ) -> Option<&'a serde_json::Map<String, serde_json::Value>> {
        v.as_object().or(v.is_null().then_some(empty))
    }
    match (table(a, &empty), table(b, &empty)) {
        (Some(x), Some(y)) if a.is_object() || b.is_object() => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let (va, vb) = (x.get(k).unwrap_or(&Null), y.get(k).unwrap_or(&Null));
                diff(&format!("{path}.{k}"), va, vb, out);
            }
        }
        _ if a != b => out.push((path.to_string(), a.clone(), b.clone())),
        _ => {}
    }
}

/// Compares a restart's physics with the recorded one: refused when they differ unless
/// `allow`; returns the list of changes to record (earlier ones up to `step`, and these).
fn check_changes(cfg: &Config, recorded: Recorded, step: u64, allow: bool) -> Result<Vec<Change>> {
    let Some((old, earlier)) = recorded else {
        return Ok(Vec::new());
    };
    let new = serde_json::to_value(cfg)?;
    let mut found = Vec::new();
    for sec in PHYSICS {
        diff(sec, get_path(&old, sec), get_path(&new, sec), &mut found);
    }
    // Changes of a part now redone (after the restart step) no longer hold.
    let mut out: Vec<Change> = earlier.into_iter().filter(|c| c.step <= step).collect();
    if found.is_empty() {
        return Ok(out);
    }
    let list = found
        .iter()
        .map(|(f, o, n)| format!("{f} = {o} -> {n}"))
        .collect::<Vec<_>>()
        .join(", ");
    if !allow {
        refuse!(
            "the restart changes the run's physics: {list} (against the config its trajectory was made with); give --allow-changes to continue with the change (recorded with step {step} in summary.json), or start a new run from the frame with init.kind = \"frame\""
        );
    }
    log::warn!("--allow-changes: from step {step} on, {list}");
    out.extend(found.into_iter().map(|(field, old, new)| Change {
        field,
        old,
        new,
        step,
    }));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_missing_table_compares_as_an_empty_one() {
        let mut found = Vec::new();
        diff("barostat", &json!(null), &json!({"p0": 1.0}), &mut found);
        assert_eq!(found, vec![("barostat.p0".into(), json!(null), json!(1.0))]);
        found.clear();
        diff("model", &json!({"g": 1}), &json!({"g": 1}), &mut found);
        assert!(found.is_empty());
    }

    #[test]
    fn recorded_changes_apply_by_dotted_path() {
        let mut v = json!({"model": {"g": 1}});
        set_path(&mut v, "model.g", json!(2));
        set_path(&mut v, "barostat.p0", json!(3));
        assert_eq!(get_path(&v, "model.g"), &json!(2));
        assert_eq!(get_path(&v, "barostat.p0"), &json!(3));
        set_path(&mut v, "barostat.p0", json!(null));
        assert_eq!(get_path(&v, "barostat.p0"), &json!(null));
    }

    #[test]
    fn a_physics_change_is_refused_unless_allowed() {
        let cfg = Config::default();
        let mut old = serde_json::to_value(&cfg).unwrap();
        old["model"]["G"] = json!(1.5);
        let earlier = vec![Change {
            field: "run.dt".into(),
            old: json!(1),
            new: json!(2),
            step: 900,
        }];
        let e = check_changes(&cfg, Some((old.clone(), earlier.clone())), 500, false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the restart changes the run's physics: model.G"),
            "{e}"
        );
        let c = check_changes(&cfg, Some((old, earlier)), 500, true).unwrap();
        // The change of the redone part (step 900 > 500) is dropped.
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].field.as_str(), c[0].step), ("model.G", 500));
    }
}
