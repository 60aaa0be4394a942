//! `colony sweep slurm`: one sbatch job array per submission, one array task per pending point.
//!
//! Array task k reads line k+1 of its point list (`slurm/array-NNN.points`: plan indices) and
//! runs `colony sweep run-point DIR INDEX`, the same code a local `sweep run` uses. The list
//! keeps task ids small (SLURM's MaxArraySize bounds the largest task id, not the count).

use crate::error::{Result, SweepError};
use crate::plan::Plan;
use crate::point::{self, PointState};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const SLURM_DIR: &str = "slurm";
pub const SUBMISSIONS: &str = "submissions.json";

#[derive(Clone, Debug, Default)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    /// Wall-time limit per point, in any sbatch --time form (e.g. 01:00:00).
    pub time: Option<String>,
    /// CPUs per array task (default: the plan's threads per point).
    pub cpus_per_task: Option<usize>,
    /// Memory per array task (e.g. 2G).
    pub mem: Option<String>,
    pub account: Option<String>,
    pub qos: Option<String>,
    /// At most this many array tasks at once (`--array=...%N`).
    pub max_running: Option<usize>,
    pub job_name: Option<String>,
    /// More `#SBATCH` options, verbatim (e.g. `--constraint=avx2`).
    pub extra: Vec<String>,
    /// Threads per point (default: cpus per task).
    pub threads: Option<usize>,
    pub retry_failed: bool,
    /// Write the scripts without calling sbatch.
    pub dry_run: bool,
    /// The `colony` binary the tasks run (must be reachable from the compute nodes).
    pub exe: PathBuf,
    /// Submit only these point indices (default: every pending point).
    pub only: Option<Vec<usize>>,
}

impl SlurmOptions {
    /// The one-word options passed to sbatch as `#SBATCH --FLAG=VALUE`, by flag.
    fn word_options(&self) -> [(&'static str, &Option<String>); 5] {
        [
            ("partition", &self.partition),
            ("time", &self.time),
            ("mem", &self.mem),
            ("account", &self.account),
            ("qos", &self.qos),
        ]
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Submission {
    pub seq: usize,
    /// None for a dry run.
    pub job_id: Option<String>,
    pub script: String,
    pub list: String,
    /// Plan indices; array task k runs `points[k]`.
    pub points: Vec<usize>,
    pub submitted_unix: f64,
}

#[derive(Clone, Debug, Default)]
pub struct SlurmReport {
    /// Written now (submitted unless dry run).
    pub submissions: Vec<Submission>,
    pub to_run: usize,
    pub done: usize,
    pub running: usize,
    pub queued: usize,
    pub failed_skipped: usize,
    /// The sbatch command for each script of a dry run.
    pub commands: Vec<String>,
    pub notes: Vec<String>,
}

pub fn read_submissions(dir: &Path) -> Vec<Submission> {
    std::fs::read_to_string(dir.join(SLURM_DIR).join(SUBMISSIONS))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or_default()
}

/// Array tasks of this sweep's submissions still known to squeue: plan index → (task, state).
/// None when squeue cannot be asked.
pub fn queued_tasks(dir: &Path) -> Option<HashMap<usize, (String, String)>> {
    let subs: Vec<Submission> = read_submissions(dir)
        .into_iter()
        .filter(|s| s.job_id.is_some())
        .collect();
    let mut out = HashMap::new();
    if subs.is_empty() {
        return Some(out);
    }
    let ids: Vec<String> = subs.iter().filter_map(|s| s.job_id.clone()).collect();
    let mut lines = Vec::new();
    match squeue(&ids.join(",")) {
        Some(l) => lines = l,
        None => {
            // squeue refuses the whole list when one job id is gone; ask one by one.
            let mut any = false;
            for id in &ids {
                if let Some(l) = squeue(id) {
                    any = true;
                    lines.extend(l);
                }
            }
            if !any && which("squeue").is_none() {
                return None;
            }
        }
    }
    let by_job: HashMap<&str, &Submission> = subs
        .iter()
        .filter_map(|s| Some((s.job_id.as_deref()?, s)))
        .collect();
    for l in lines {
        let f: Vec<&str> = l.split('|').collect();
        let &[job, task, state] = f.as_slice() else {
            continue;
        };
        let (Some(sub), Ok(k)) = (by_job.get(job), task.parse::<usize>()) else {
            continue;
        };
        if let Some(&idx) = sub.points.get(k) {
            out.insert(idx, (format!("{job}_{task}"), state.to_string()));
        }
    }
    Some(out)
}

/// `squeue` lines `ARRAYJOB|TASK|STATE`, one per array task; None if squeue fails.
fn squeue(jobs: &str) -> Option<Vec<String>> {
    let out = Command::new("squeue")
        .args(["--noheader", "--array", "--format=%F|%K|%T"])
        .arg(format!("--jobs={jobs}"))
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| l.trim().to_string())
            .filter(|l| !l.is_empty())
            .collect(),
    )
}

fn which(prog: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(prog))
        .find(|p| p.is_file())
}

/// `'...'` for bash, safe for any path.
fn sh_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

fn max_array_size() -> usize {
    let Ok(out) = Command::new("scontrol").args(["show", "config"]).output() else {
        return 1001;
    };
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| {
            let (k, v) = l.split_once('=')?;
            (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
        })
        .unwrap_or(1001)
}

/// Writes the job-array script(s) for every pending point and submits them (unless dry run).
pub fn submit(dir: &Path, opts: &SlurmOptions) -> Result<SlurmReport> {
    let plan = Plan::load(dir)?;
    plan.validate_points(dir)?;
    let dir = std::fs::canonicalize(dir).map_err(|e| SweepError::io(dir, e))?;
    let exe = std::fs::canonicalize(&opts.exe).map_err(|e| SweepError::io(&opts.exe, e))?;
    for (flag, v) in opts
        .word_options()
        .into_iter()
        .chain([("job-name", &opts.job_name)])
    {
        if let Some(v) = v
            && (v.trim().is_empty() || v.contains(char::is_whitespace))
        {
            return Err(SweepError::Usage(format!(
                "--{flag} `{v}`: must be one word"
            )));
        }
    }
    if opts.cpus_per_task == Some(0) || opts.threads == Some(0) || opts.max_running == Some(0) {
        return Err(SweepError::Usage(
            "--cpus-per-task, --threads and --max-running must be >= 1".into(),
        ));
    }
    if !opts.dry_run && which("sbatch").is_none() {
        return Err(SweepError::Slurm("sbatch not found on PATH: run this on a SLURM login node, or use --dry-run to only write the script".into()));
    }
    let mut rep = SlurmReport::default();
    let queued = queued_tasks(&dir);
    if queued.is_none() {
        rep.notes.push("squeue unavailable: points queued by earlier submissions may be submitted again (they run once: run-point skips finished and running points)".into());
    }
    let queued = queued.unwrap_or_default();
    let mut todo = Vec::new();
    let wanted = |i: usize| opts.only.as_ref().is_none_or(|o| o.contains(&i));
    for p in plan.points.iter().filter(|p| wanted(p.index)) {
        match point::state(&plan.point_dir(&dir, p.index), &plan.analysis) {
            PointState::Done(_) => rep.done += 1,
            PointState::Running(_) => rep.running += 1,
            PointState::Failed(_) if !opts.retry_failed => rep.failed_skipped += 1,
            _ if queued.contains_key(&p.index) => rep.queued += 1,
            _ => todo.push(p.index),
        }
    }
    rep.to_run = todo.len();
    if todo.is_empty() {
        return Ok(rep);
    }

    let sdir = dir.join(SLURM_DIR);
    let logs = sdir.join("logs");
    std::fs::create_dir_all(&logs).map_err(|e| SweepError::io(&logs, e))?;
    let mut subs = read_submissions(&dir);
    let cpus = opts.cpus_per_task.unwrap_or(plan.threads).max(1);
    let threads = opts.threads.unwrap_or(cpus);
    let chunk = max_array_size().max(2) - 1;
    let job_name = opts.job_name.clone().unwrap_or_else(|| {
        let n: String = plan
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                    c
                } else {
                    '-'
                }
            })
            .collect();
        format!("colony-sweep-{n}")
    });
    let first_seq = subs.iter().map(|s| s.seq).max().unwrap_or(0) + 1;
    for (k, part) in todo.chunks(chunk).enumerate() {
        let seq = first_seq + k;
        let list = sdir.join(format!("array-{seq:03}.points"));
        let script = sdir.join(format!("array-{seq:03}.sbatch"));
        let mut list_text = String::new();
        for i in part {
            list_text.push_str(&format!("{i}\n"));
        }
        point::write_atomic(&list, list_text.as_bytes())?;
        let mut array = format!("0-{}", part.len() - 1);
        if let Some(m) = opts.max_running {
            array.push_str(&format!("%{m}"));
        }
        let mut s = String::from("#!/bin/bash\n");
        s.push_str(&format!("#SBATCH --job-name={job_name}\n"));
        s.push_str(&format!("#SBATCH --array={array}\n"));
        s.push_str(&format!("#SBATCH --output={}/%A_%a.out\n", logs.display()));
        s.push_str("#SBATCH --ntasks=1\n");
        s.push_str(&format!("#SBATCH --cpus-per-task={cpus}\n"));
        for (flag, v) in opts.word_options() {
            if let Some(v) = v {
                s.push_str(&format!("#SBATCH --{flag}={v}\n"));
            }
        }
        for e in &opts.extra {
            s.push_str(&format!("#SBATCH {e}\n"));
        }
        s.push_str(&format!(
            "# Written by `colony sweep slurm` for the sweep in {}.\n\
             # Array task k runs the point on line k+1 of the list; finished or running points are skipped.\n\
             set -eu\n\
             LIST={}\n\
             INDEX=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" \"$LIST\")\n\
             if [ -z \"$INDEX\" ]; then echo \"no point for array task $SLURM_ARRAY_TASK_ID in $LIST\" >&2; exit 2; fi\n\
             exec {} sweep run-point {} \"$INDEX\" --threads {threads}{}\n",
            dir.display(),
            sh_quote(&list.display().to_string()),
            sh_quote(&exe.display().to_string()),
            sh_quote(&dir.display().to_string()),
            if opts.retry_failed { " --retry-failed" } else { "" }
        ));
        point::write_atomic(&script, s.as_bytes())?;
        let mut sub = Submission {
            seq,
            job_id: None,
            script: script.display().to_string(),
            list: list.display().to_string(),
            points: part.to_vec(),
            submitted_unix: point::now_unix(),
        };
        if opts.dry_run {
            rep.commands.push(format!(
                "sbatch {}",
                sh_quote(&script.display().to_string())
            ));
        } else {
            let out = Command::new("sbatch")
                .arg("--parsable")
                .arg(&script)
                .output()
                .map_err(|e| SweepError::Slurm(format!("cannot run sbatch: {e}")))?;
            if !out.status.success() {
                return Err(SweepError::Slurm(format!(
                    "sbatch {} failed ({}): {}",
                    script.display(),
                    out.status,
                    String::from_utf8_lossy(&out.stderr).trim()
                )));
            }
            let id = String::from_utf8_lossy(&out.stdout)
                .trim()
                .split(';')
                .next()
                .unwrap_or("")
                .to_string();
            if id.is_empty() {
                return Err(SweepError::Slurm(format!(
                    "sbatch {} printed no job id",
                    script.display()
                )));
            }
            sub.job_id = Some(id);
            subs.push(sub.clone());
            let json = serde_json::to_string_pretty(&subs)
                .map_err(|e| SweepError::Usage(e.to_string()))?;
            point::write_atomic(&sdir.join(SUBMISSIONS), json.as_bytes())?;
        }
        rep.submissions.push(sub);
    }
    Ok(rep)
}
