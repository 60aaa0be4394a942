//! `colony run`.

use crate::progress::ProgressReporter;
use anyhow::{Context, Result, bail};
use colony_core::gsd_io::Trajectory;
use colony_core::run::{self, CONFIG, TRAJECTORY};
use colony_core::{Config, Simulation, init};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct RunArgs {
    /// Config file (TOML); without it, the built-in default colony runs.
    pub config: Option<PathBuf>,
    /// Output directory [default: colony-out; with --restart DIR: DIR itself]. One that
    /// already holds a run is refused unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the run already in --out (its trajectory, series, summary, analysis and plots).
    #[arg(long)]
    pub force: bool,
    /// Worker threads (results are identical for any number; 0: one per core).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub threads: usize,
    /// Random seed (overrides run.seed; recorded in config.toml and summary.json).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: Option<u32>,
    /// What runs the steps: cpu or gpu (overrides run.backend).
    #[arg(long, value_parser = parse_backend)]
    pub backend: Option<colony_core::config::BackendKind>,
    /// Override the run length in steps (counted from step 0, also on a restart).
    #[arg(long, allow_hyphen_values = true)]
    pub steps: Option<u64>,
    /// Continue the run in this directory (or start from the last complete frame of
    /// this GSD file). With --out X, DIR is left as it is and the continued run goes to X.
    #[arg(long)]
    pub restart: Option<PathBuf>,
    /// Let a restart change the physics ([model], [geometry], [barostat], run.dt) of the
    /// run it continues; each change and its step are recorded in summary.json.
    #[arg(long, requires = "restart")]
    pub allow_changes: bool,
}

/// Files and folders a run writes into its directory.
const RUN_FILES: [&str; 7] = [
    TRAJECTORY,
    colony_core::run::TIMESERIES,
    colony_core::run::SUMMARY,
    CONFIG,
    colony_core::run::CHANGES,
    colony_measure::observer::ANALYSIS_DIR,
    "plots",
];

/// `--seed`: an integer in 0..=2^32 − 1, said with the range when out of it.
pub fn parse_seed(s: &str) -> std::result::Result<u32, String> {
    match s.trim().parse::<i128>() {
        Ok(n) => u32::try_from(n).map_err(|_| {
            format!(
                "{n} is out of range: a seed is an integer in 0..={}",
                u32::MAX
            )
        }),
        Err(_) => {
            let digits = s.trim().trim_start_matches('-');
            let what = if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
                "is out of range"
            } else {
                "is not an integer"
            };
            Err(format!(
                "`{s}` {what}: a seed is an integer in 0..={}",
                u32::MAX
            ))
        }
    }
}

/// `--backend`: cpu or gpu.
pub fn parse_backend(s: &str) -> std::result::Result<colony_core::config::BackendKind, String> {
    use colony_core::config::BackendKind;
    match s {
        "cpu" => Ok(BackendKind::Cpu),
        "gpu" => Ok(BackendKind::Gpu),
        _ => Err(format!("`{s}`: the backends are cpu and gpu")),
    }
}

pub fn threads_or_default(t: usize) -> usize {
    if t == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        t
    }
}

/// Refuses `--threads` far above the machine's cores (a typo, or oversubscription).
pub fn check_threads(t: usize) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if t > 4 * cores.max(16) {
        bail!(
            "--threads = {t}: at most {} (four times the {cores} cores, or 64); 0 uses one per core",
            4 * cores.max(16)
        );
    }
    if t > cores {
        log::warn!("--threads {t} is more than the {cores} cores here: threads will share cores");
    }
    Ok(())
}

pub fn run(a: RunArgs) -> Result<()> {
    check_threads(a.threads)?;
    let threads = threads_or_default(a.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| run_in_pool(a, threads))
}

/// Whether `dir` holds (part of) a run.
fn holds_run(dir: &Path) -> Option<&'static str> {
    RUN_FILES.into_iter().find(|f| dir.join(f).exists())
}

/// Makes `out` ready for a new run: refused when it holds one, unless `force`.
fn claim_out(out: &Path, force: bool) -> Result<()> {
    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a directory", out.display());
    }
    if let Some(f) = holds_run(out) {
        if !force {
            bail!(
                "--out {} already holds a run ({f}): give another --out, --force to replace it, or --restart {} to continue it",
                out.display(),
                out.display()
            );
        }
        for f in RUN_FILES {
            let p = out.join(f);
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else if p.exists() {
                std::fs::remove_file(&p)
            } else {
                Ok(())
            };
            r.with_context(|| format!("--force: removing {}", p.display()))?;
        }
    }
    Ok(())
}

/// Opens a trajectory to restart from, saying which frame is used when its tail is damaged.
fn open_restart(path: &Path) -> Result<Trajectory> {
    let t = Trajectory::open(path)?;
    if let Some(d) = t.damage() {
        if d.complete_frames == 0 {
            bail!(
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

fn t_frames(path: &Path) -> Result<u64> {
    Ok(Trajectory::open(path)?.n_frames())
}

/// The last frame whose state reads and validates, saying so when it is not the last.
fn last_readable(t: &Trajectory, path: &Path) -> Result<(colony_core::State, u64)> {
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

fn run_in_pool(a: RunArgs, threads: usize) -> Result<()> {
    // A run directory has one writer: a restart in place holds it before reading and
    // trimming its trajectory, a new run before it clears (--force) or fills --out.
    let mut lock = None;
    // The physics the restarted frames were made with, and the restart step.
    let mut recorded = None;
    let (mut cfg, state, out, resume) = match &a.restart {
        Some(r) => {
            // Continue in place unless another --out is named.
            let resume = r.is_dir() && a.out.as_ref().is_none_or(|o| same_dir(o, r));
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
            let cfg = match &a.config {
                Some(p) => Config::from_file(p)?,
                None if dir.join(CONFIG).exists() => Config::from_file(&dir.join(CONFIG))?,
                None => Config::from_toml_str(
                    &t.config()
                        .context("the trajectory holds no config; give one")?,
                )?,
            };
            drop(t);
            let out = if resume {
                r.clone()
            } else {
                a.out.clone().unwrap_or_else(|| PathBuf::from("colony-out"))
            };
            if resume && last + 1 < t_frames(&traj)? {
                colony_core::gsd_io::keep_frames(&traj, Some(last + 1))?;
            }
            (cfg, Some(state), out, resume)
        }
        None => {
            let cfg = crate::load_config(a.config.as_ref())?;
            (
                cfg,
                None,
                a.out.clone().unwrap_or_else(|| PathBuf::from("colony-out")),
                false,
            )
        }
    };
    if let Some(s) = a.seed {
        cfg.run.seed = s;
    }
    if let Some(b) = a.backend {
        cfg.run.backend = b;
    }
    if let Some(n) = a.steps {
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
        let src = a.restart.as_deref().unwrap_or(Path::new("?"));
        bail!(
            "--restart {}: its frame is at step {}, and the run length is {total} steps (counted from step 0), so nothing is left to run; give --steps N with N > {} to go on",
            src.display(),
            state.step,
            state.step
        );
    }
    let changes = match recorded {
        Some((rec, step)) => Some(check_changes(&cfg, rec, step, a.allow_changes)?),
        None => None,
    };
    if cfg.output.trajectory_every == 0 {
        log::warn!("output.trajectory_every = 0: only the first and the last frame are written");
    }
    if !resume {
        if out.exists() && !out.is_dir() {
            bail!("--out {}: exists and is not a directory", out.display());
        }
        lock = Some(colony_core::lock::lock_dir(&out)?);
        claim_out(&out, a.force)?;
    }
    if let Some(c) = &changes {
        let path = out.join(run::CHANGES);
        if c.is_empty() {
            if path.exists() {
                std::fs::remove_file(&path)
                    .with_context(|| format!("removing {}", path.display()))?;
            }
        } else {
            let json = serde_json::to_vec_pretty(c)?;
            run::write_atomic(&path, &json)?;
        }
    }
    if !resume {
    } else if cfg.measure.is_some() {
        // The resumed part is measured alone: keep the earlier measurement beside it.
        let dir = out.join(colony_measure::observer::ANALYSIS_DIR);
        if dir.exists() {
            let keep = out.join(format!(
                "{}.until-step-{}",
                colony_measure::observer::ANALYSIS_DIR,
                state.step
            ));
            if keep.exists() {
                std::fs::remove_dir_all(&keep)
                    .with_context(|| format!("removing {}", keep.display()))?;
            }
            std::fs::rename(&dir, &keep)
                .with_context(|| format!("keeping {} as {}", dir.display(), keep.display()))?;
            log::warn!(
                "the earlier measurement (up to step {}) is kept in {}; {} will cover steps {}..{total} only",
                state.step,
                keep.display(),
                dir.display(),
                state.step
            );
        }
    }
    let _lock = lock;
    let mut sim = Simulation::with_kind(params, state, cfg.run.backend)?;
    if let Some(d) = sim.backend_device() {
        eprintln!("backend: gpu on {}", d.describe());
        if d.cpu_implementation {
            log::warn!(
                "{} is a CPU implementation of Vulkan, not a GPU: the GPU backend runs on it many times slower (about 100× for the default colony) than --backend cpu",
                d.name
            );
        }
    }
    sim.set_isa(crate::bench::isa_from_env());
    let mut prog = ProgressReporter::new(total, sim.state().step);
    // In-run measurements when the config has a [measure] section; checked before the run.
    let mut measure = match cfg.measure {
        Some(_) => Some(colony_measure::MeasureObserver::new(
            &cfg,
            &sim,
            sim.state().step,
            total,
        )?),
        None => None,
    };
    let res = match measure.as_mut() {
        Some(m) => {
            let mut both = colony_measure::FanOut {
                first: &mut prog,
                second: m,
            };
            run::run(&cfg, &mut sim, &out, total, resume, threads, &mut both)
        }
        None => run::run(&cfg, &mut sim, &out, total, resume, threads, &mut prog),
    };
    prog.finish();
    let s = res?;
    if let Err(e) =
        colony_measure::runplots::write(&out, sim.params().k_a, sim.params().dt, sim.params().kbt)
    {
        log::warn!("plots not written: {e:#}");
    }
    eprintln!(
        "{}: {} steps to t·k_a = {:.3}, {} cells, {:.2e} particle-steps/s on {threads} thread{}, {:.1} s; outputs in {}",
        s.status,
        s.final_step - s.start_step,
        s.t_ka_final,
        s.cells,
        s.particle_steps_per_s,
        if threads == 1 { "" } else { "s" },
        s.wall_time_s,
        out.display()
    );
    if let Some(m) = s.message {
        eprintln!("{m}");
    }
    if let Some(m) = measure {
        let dir = out.join(colony_measure::observer::ANALYSIS_DIR);
        let files = m.finish(&mut sim, &out).with_context(|| {
            format!(
                "the run finished, but its measurements for {} failed",
                dir.display()
            )
        })?;
        eprintln!("measurements: {} files in {}", files.len(), dir.display());
    }
    Ok(())
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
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

/// The config a run's frames were made with, as JSON: the one its trajectory carries
/// (written by the first part; config.toml beside it may have been edited), with the
/// changes allowed at earlier restarts (`DIR/config-changes.json`) applied. `None` for a
/// trajectory without a config (another program's).
fn recorded_config(t: &Trajectory, dir: &Path) -> Result<Option<(serde_json::Value, Vec<Change>)>> {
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
    let path = dir.join(run::CHANGES);
    let changes: Vec<Change> = match std::fs::read(&path) {
        Ok(b) => serde_json::from_slice(&b)
            .with_context(|| format!("{}: not a list of config changes", path.display()))?,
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
fn check_changes(
    cfg: &Config,
    recorded: Option<(serde_json::Value, Vec<Change>)>,
    step: u64,
    allow: bool,
) -> Result<Vec<Change>> {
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
        bail!(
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
