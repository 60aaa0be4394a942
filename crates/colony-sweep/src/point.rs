//! One point: its files, its state, and `run-point` (the only thing that ever runs a point,
//! locally or in a SLURM array task).
//!
//! ```text
//! points/NAME/config.toml     full config (from the plan)
//! points/NAME/.lock           flock held by whoever runs the point (no two runs at once)
//! points/NAME/attempts.log    one `start` and (unless killed) one `end` line per attempt
//! points/NAME/running.json    who runs it now (pid, host, SLURM job); stale after a kill
//! points/NAME/work-K/         the simulation of attempt K while it runs
//! points/NAME/run/            the finished simulation: work-K renamed once summary.json is good
//! points/NAME/analyses.json   analyses finished on run/
//! points/NAME/done.json       written last: the point is done
//! points/NAME/failed.json     the error of the last failed attempt; failed-run/ is its output
//! ```
//! Only a rename publishes `run/`, and only `done.json` (checked against run/summary.json) marks
//! a point done, so a killed attempt leaves at most a `work-K/`. The next attempt continues it
//! from its last complete frame (`resume`), or deletes it when it holds none.

use crate::error::{Result, SweepError};
use crate::plan::Plan;
use crate::resume;
pub use colony_core::lock::hostname;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub const CONFIG: &str = "config.toml";
pub const RUN_DIR: &str = "run";
pub const SUMMARY: &str = "summary.json";
pub const DONE: &str = "done.json";
pub const FAILED: &str = "failed.json";
pub const FAILED_RUN: &str = "failed-run";
pub const RUNNING: &str = "running.json";
pub const ATTEMPTS: &str = "attempts.log";
pub const ANALYSES: &str = "analyses.json";
pub const LOCK: &str = ".lock";
pub(crate) const WORK_PREFIX: &str = "work-";

/// Run statuses after which a point's simulation counts as finished.
pub const OK_STATUSES: [&str; 3] = ["completed", "extinct", "max_cells"];

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DoneRecord {
    pub attempt: u32,
    pub status: String,
    pub final_step: u64,
    pub cells: u64,
    pub wall_time_s: f64,
    pub analysis: Vec<String>,
    pub finished_unix: f64,
    pub host: String,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FailedRecord {
    pub attempt: u32,
    /// `run`, or the analysis that failed.
    pub stage: String,
    pub error: String,
    pub log: Option<String>,
    pub finished_unix: f64,
    pub host: String,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunningRecord {
    pub attempt: u32,
    pub pid: u32,
    pub host: String,
    pub started_unix: f64,
    pub slurm_job: Option<String>,
}

#[derive(Clone, Debug)]
pub enum PointState {
    Done(DoneRecord),
    Failed(FailedRecord),
    /// Someone holds the point's lock (the record, when readable).
    Running(Option<RunningRecord>),
    /// An attempt started and was killed; the next one continues from its last frame.
    Interrupted(RunningRecord),
    Pending,
}

impl PointState {
    pub fn label(&self) -> &'static str {
        match self {
            PointState::Done(_) => "done",
            PointState::Failed(_) => "failed",
            PointState::Running(_) => "running",
            PointState::Interrupted(_) => "interrupted",
            PointState::Pending => "pending",
        }
    }
}

/// Writes through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<()> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("file");
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let res = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(data)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(|e| SweepError::io(path, e))
}

fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<()> {
    let s = serde_json::to_string_pretty(v).map_err(|e| SweepError::parse(path, e))?;
    write_atomic(path, s.as_bytes())
}

pub(crate) fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    let s = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&s).ok()
}

/// `run/summary.json` (or any run directory's), when its status is a finished one.
pub fn summary_ok(run_dir: &Path) -> Option<serde_json::Value> {
    let v: serde_json::Value = read_json(&run_dir.join(SUMMARY))?;
    let st = v.get("status")?.as_str()?;
    OK_STATUSES.contains(&st).then_some(v)
}

pub fn read_done(pd: &Path) -> Option<DoneRecord> {
    read_json(&pd.join(DONE))
}

pub fn read_failed(pd: &Path) -> Option<FailedRecord> {
    read_json(&pd.join(FAILED))
}

/// Done: done.json is there, run/summary.json says finished, and every requested analysis ran.
pub fn is_done(pd: &Path, analysis: &[String]) -> bool {
    done_record(pd, analysis).is_some()
}

fn done_record(pd: &Path, analysis: &[String]) -> Option<DoneRecord> {
    let d = read_done(pd)?;
    summary_ok(&pd.join(RUN_DIR))?;
    analysis.iter().all(|a| d.analysis.contains(a)).then_some(d)
}

/// Whether another process holds the point's lock (without waiting).
pub fn is_locked(pd: &Path) -> bool {
    let Ok(f) = File::open(pd.join(LOCK)) else {
        return false;
    };
    matches!(f.try_lock_shared(), Err(std::fs::TryLockError::WouldBlock))
}

/// The state of one point, from its files and its lock.
pub fn state(pd: &Path, analysis: &[String]) -> PointState {
    if let Some(d) = done_record(pd, analysis) {
        return PointState::Done(d);
    }
    let running: Option<RunningRecord> = read_json(&pd.join(RUNNING));
    if is_locked(pd) {
        return PointState::Running(running);
    }
    if let Some(f) = read_failed(pd) {
        return PointState::Failed(f);
    }
    match running {
        Some(r) => PointState::Interrupted(r),
        None => PointState::Pending,
    }
}

/// Takes the point's lock, retrying for a second (a `status` call may hold it for a moment);
/// `None` when another run holds it.
fn lock(pd: &Path) -> Result<Option<File>> {
    let path = pd.join(LOCK);
    let f = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| SweepError::io(&path, e))?;
    let t0 = Instant::now();
    loop {
        match f.try_lock() {
            Ok(()) => return Ok(Some(f)),
            Err(std::fs::TryLockError::WouldBlock) if t0.elapsed() < Duration::from_secs(1) => {
                std::thread::sleep(Duration::from_millis(50))
            }
            Err(std::fs::TryLockError::WouldBlock) => return Ok(None),
            Err(std::fs::TryLockError::Error(e)) => return Err(SweepError::io(&path, e)),
        }
    }
}

pub fn now_unix() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// Attempts so far, from the `start` lines of the attempt log.
pub fn attempts(pd: &Path) -> u32 {
    std::fs::read_to_string(pd.join(ATTEMPTS))
        .map(|s| {
            s.lines()
                .filter(|l| l.split_whitespace().nth(1) == Some("start"))
                .count() as u32
        })
        .unwrap_or(0)
}

fn log_attempt(pd: &Path, line: &str) -> Result<()> {
    let path = pd.join(ATTEMPTS);
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| SweepError::io(&path, e))?;
    // One write per line: appends of a single short write do not interleave.
    let line = format!("{}\n", line.replace('\n', " "));
    f.write_all(line.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| SweepError::io(&path, e))
}

/// Spawns `cmd` so that it dies with this process: a killed sweep leaves no orphan simulations
/// that would race with the rerun.
pub fn spawn_tied(cmd: &mut Command) -> std::io::Result<Child> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::process::CommandExt;
        let parent = std::process::id() as libc::pid_t;
        // SAFETY: the closure runs between fork and exec and only makes async-signal-safe
        // system calls (prctl, getppid), allocating nothing.
        unsafe {
            cmd.pre_exec(move || {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                // The parent may have died before prctl took effect.
                if libc::getppid() != parent {
                    return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
                }
                Ok(())
            });
        }
    }
    cmd.spawn()
}

/// Options of `run-point`.
#[derive(Clone, Debug)]
pub struct PointOptions {
    /// The `colony` binary to run `colony run` and the analyses with.
    pub exe: PathBuf,
    /// Threads of the simulation (None: the plan's).
    pub threads: Option<usize>,
    /// Run a point again whose last attempt failed.
    pub retry_failed: bool,
}

#[derive(Clone, Debug)]
pub enum PointOutcome {
    /// Finished now; `simulated` is false when only analyses had to be run.
    Done {
        attempt: u32,
        status: String,
        simulated: bool,
    },
    AlreadyDone,
    /// Another process runs it.
    Busy,
    /// Its last attempt failed and `retry_failed` is off.
    SkippedFailed(String),
    Failed {
        attempt: u32,
        stage: String,
        error: String,
    },
}

/// Runs point `index` of the sweep in `dir` to completion: the simulation (unless already
/// published in run/) and then each analysis of the plan not yet done.
pub fn run_point(dir: &Path, index: usize, opts: &PointOptions) -> Result<PointOutcome> {
    let plan = Plan::load(dir)?;
    if index >= plan.points.len() {
        return Err(SweepError::Usage(format!(
            "point index {index} out of range: the sweep has {} points",
            plan.points.len()
        )));
    }
    let pd = plan.point_dir(dir, index);
    let cfg_path = pd.join(CONFIG);
    plan.check_point_config(dir, &plan.base_table()?, index, "")?;

    let Some(_lock) = lock(&pd)? else {
        return Ok(PointOutcome::Busy);
    };
    if is_done(&pd, &plan.analysis) {
        return Ok(PointOutcome::AlreadyDone);
    }
    if !opts.retry_failed
        && let Some(f) = read_failed(&pd)
    {
        return Ok(PointOutcome::SkippedFailed(f.error));
    }

    let attempt = attempts(&pd) + 1;
    let host = hostname();
    let job = slurm_job_id();
    log_attempt(
        &pd,
        &format!(
            "attempt={attempt} start unix={:.3} host={host} pid={} job={}",
            now_unix(),
            std::process::id(),
            job.as_deref().unwrap_or("-")
        ),
    )?;
    write_json(
        &pd.join(RUNNING),
        &RunningRecord {
            attempt,
            pid: std::process::id(),
            host: host.clone(),
            started_unix: now_unix(),
            slurm_job: job,
        },
    )?;
    // A killed attempt's work directory with a frame to continue from survives the clean-up.
    let resume = summary_ok(&pd.join(RUN_DIR))
        .is_none()
        .then(|| resume::find(&pd))
        .flatten();
    clean_leftovers(&pd, resume.as_ref().map(|r| r.dir.as_path()))?;

    let fail = |stage: &str,
                error: String,
                log: Option<PathBuf>,
                work: Option<&Path>|
     -> Result<PointOutcome> {
        if let Some(w) = work {
            let keep = pd.join(FAILED_RUN);
            remove_dir(&keep)?;
            std::fs::rename(w, &keep).map_err(|e| SweepError::io(w, e))?;
        }
        let log = log.map(|l| match work {
            // The log moved with the work directory.
            Some(w) => pd.join(FAILED_RUN).join(l.strip_prefix(w).unwrap_or(&l)),
            None => l,
        });
        write_json(
            &pd.join(FAILED),
            &FailedRecord {
                attempt,
                stage: stage.to_string(),
                error: error.clone(),
                log: log.map(|l| l.display().to_string()),
                finished_unix: now_unix(),
                host: hostname(),
            },
        )?;
        log_attempt(
            &pd,
            &format!("attempt={attempt} end failed stage={stage} error={error}"),
        )?;
        remove_file(&pd.join(RUNNING))?;
        Ok(PointOutcome::Failed {
            attempt,
            stage: stage.to_string(),
            error,
        })
    };

    let run_dir = pd.join(RUN_DIR);
    let threads = opts.threads.unwrap_or(plan.threads).max(1);
    let mut simulated = false;
    if summary_ok(&run_dir).is_none()
        && let Some(r) = resume.as_ref().filter(|r| summary_ok(&r.dir).is_some())
    {
        // Killed after its simulation finished but before publishing it.
        remove_dir(&run_dir)?;
        remove_file(&pd.join(ANALYSES))?;
        std::fs::rename(&r.dir, &run_dir).map_err(|e| SweepError::io(&r.dir, e))?;
        log_attempt(
            &pd,
            &format!(
                "attempt={attempt} publishes the finished run of attempt={}",
                r.attempt
            ),
        )?;
        simulated = true;
    }
    if summary_ok(&run_dir).is_none() {
        remove_dir(&run_dir)?;
        remove_file(&pd.join(ANALYSES))?;
        let work = pd.join(format!("{WORK_PREFIX}{attempt}"));
        let log = work.join("run.log");
        let mut cmd = Command::new(&opts.exe);
        cmd.arg("run").arg(&cfg_path);
        match &resume {
            Some(r) => {
                std::fs::rename(&r.dir, &work).map_err(|e| SweepError::io(&r.dir, e))?;
                write_json(&work.join(resume::RESUMED), &r.segments)?;
                log_attempt(
                    &pd,
                    &format!(
                        "attempt={attempt} resumes attempt={} from step={}",
                        r.attempt, r.step
                    ),
                )?;
                // In place: the run keeps its frames up to the restart step and goes on.
                cmd.arg("--restart").arg(&work);
            }
            None => {
                std::fs::create_dir_all(&work).map_err(|e| SweepError::io(&work, e))?;
                cmd.arg("--out").arg(&work);
            }
        }
        cmd.arg("--threads").arg(threads.to_string());
        let code = run_logged(&mut cmd, &log, resume.is_some())?;
        match summary_ok(&work) {
            Some(_) => {
                std::fs::rename(&work, &run_dir).map_err(|e| SweepError::io(&work, e))?;
                simulated = true;
            }
            None => {
                let why = match read_json::<serde_json::Value>(&work.join(SUMMARY)) {
                    Some(s) => format!(
                        "run ended `{}`: {}",
                        s.get("status").and_then(|v| v.as_str()).unwrap_or("?"),
                        s.get("message")
                            .and_then(|v| v.as_str())
                            .unwrap_or("no message")
                    ),
                    None => format!(
                        "`colony run` exited with {code} and wrote no summary: {}",
                        log_excerpt(&log)
                    ),
                };
                return fail("run", why, Some(log), Some(&work));
            }
        }
    }

    let mut done_analyses: Vec<String> = read_json(&pd.join(ANALYSES)).unwrap_or_default();
    for a in &plan.analysis {
        if done_analyses.contains(a) {
            continue;
        }
        let mut words = a.split_whitespace();
        let sub = words.next().unwrap_or("analyze");
        let log = run_dir.join(format!("{sub}.log"));
        let mut cmd = Command::new(&opts.exe);
        cmd.arg(sub).arg(&run_dir).args(words);
        let code = run_logged(&mut cmd, &log, false)?;
        if !code.success() {
            return fail(
                sub,
                format!("`colony {a}` exited with {code}: {}", log_excerpt(&log)),
                Some(log),
                None,
            );
        }
        done_analyses.push(a.clone());
        write_json(&pd.join(ANALYSES), &done_analyses)?;
    }

    let summary = summary_ok(&run_dir).unwrap_or_default();
    let status = summary
        .get("status")
        .and_then(|v| v.as_str())
        .unwrap_or("?")
        .to_string();
    let rec = DoneRecord {
        attempt,
        status: status.clone(),
        final_step: summary
            .get("final_step")
            .and_then(|v| v.as_u64())
            .unwrap_or(0),
        cells: summary.get("cells").and_then(|v| v.as_u64()).unwrap_or(0),
        wall_time_s: summary
            .get("wall_time_s")
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN),
        analysis: done_analyses,
        finished_unix: now_unix(),
        host,
    };
    // done.json last: it is the commit point, so a kill before it only means redoing this
    // (cheap) finishing step; a done point never keeps a stale running.json.
    log_attempt(
        &pd,
        &format!("attempt={attempt} end done status={status} simulated={simulated}"),
    )?;
    remove_file(&pd.join(RUNNING))?;
    write_json(&pd.join(DONE), &rec)?;
    Ok(PointOutcome::Done {
        attempt,
        status,
        simulated,
    })
}

fn slurm_job_id() -> Option<String> {
    let job = std::env::var("SLURM_ARRAY_JOB_ID")
        .or_else(|_| std::env::var("SLURM_JOB_ID"))
        .ok()?;
    Some(match std::env::var("SLURM_ARRAY_TASK_ID") {
        Ok(t) => format!("{job}_{t}"),
        Err(_) => job,
    })
}

/// Removes what a killed or failed attempt left: work directories (but `keep`, the one to
/// continue), the old failure.
fn clean_leftovers(pd: &Path, keep: Option<&Path>) -> Result<()> {
    let entries = std::fs::read_dir(pd).map_err(|e| SweepError::io(pd, e))?;
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if keep == Some(e.path().as_path()) {
            continue;
        }
        if name.starts_with(WORK_PREFIX) || name == FAILED_RUN {
            remove_dir(&e.path())?;
        } else if name.starts_with('.') && name.ends_with(".tmp") {
            remove_file(&e.path())?;
        }
    }
    remove_file(&pd.join(FAILED))?;
    remove_file(&pd.join(DONE))
}

fn remove_dir(p: &Path) -> Result<()> {
    match std::fs::remove_dir_all(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(p, e)),
        _ => Ok(()),
    }
}

fn remove_file(p: &Path) -> Result<()> {
    match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(p, e)),
        _ => Ok(()),
    }
}

/// Runs `cmd` to its end with stdout and stderr into `log`.
fn run_logged(cmd: &mut Command, log: &Path, append: bool) -> Result<std::process::ExitStatus> {
    let f = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .append(append)
        .truncate(!append)
        .open(log)
        .map_err(|e| SweepError::io(log, e))?;
    let f2 = f.try_clone().map_err(|e| SweepError::io(log, e))?;
    cmd.stdin(Stdio::null()).stdout(f).stderr(f2);
    let mut child = spawn_tied(cmd).map_err(|e| SweepError::io(cmd.get_program(), e))?;
    child
        .wait()
        .map_err(|e| SweepError::io(cmd.get_program(), e))
}

/// The `error:` line of a log, or its last lines.
pub fn log_excerpt(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    if let Some(l) = text
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with("error"))
    {
        return l.trim().to_string();
    }
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let tail = &lines[lines.len().saturating_sub(3)..];
    if tail.is_empty() {
        format!("(nothing in {})", log.display())
    } else {
        tail.join(" | ")
    }
}
