//! `colony sweep slurm` against a real SLURM cluster: the throwaway one-node cluster of
//! scripts/slurm/start-local-slurm.sh (or any cluster `sinfo` reaches). Without one the test
//! says why on the terminal and passes as skipped; COLONY_REQUIRE_SLURM=1 makes that a failure.

mod sweep_common;

use colony_sweep::Table;
use colony_sweep::status::Kind;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use sweep_common::*;

/// The cluster's config: $SLURM_CONF, else the local cluster's default place.
fn slurm_conf() -> Option<PathBuf> {
    if let Ok(c) = std::env::var("SLURM_CONF") {
        return Some(PathBuf::from(c));
    }
    let dir = std::env::var("COLONY_SLURM_DIR").unwrap_or_else(|_| "/tmp/colony-slurm".into());
    let c = Path::new(&dir).join("slurm.conf");
    if c.exists() {
        return Some(c);
    }
    Path::new("/etc/slurm/slurm.conf")
        .exists()
        .then(|| PathBuf::from("/etc/slurm/slurm.conf"))
}

/// Why SLURM cannot be used here, or None when a node answers.
fn unavailable(conf: &Option<PathBuf>) -> Option<String> {
    let Some(conf) = conf else {
        return Some("no SLURM config ($SLURM_CONF unset, no /tmp/colony-slurm/slurm.conf)".into());
    };
    if !conf.exists() {
        return Some(format!(
            "the SLURM config {} does not exist",
            conf.display()
        ));
    }
    let on_path = |p: &str| {
        std::env::var_os("PATH")
            .is_some_and(|path| std::env::split_paths(&path).any(|d| d.join(p).is_file()))
    };
    if let Some(missing) = ["sinfo", "sbatch", "squeue"]
        .into_iter()
        .find(|p| !on_path(p))
    {
        return Some(format!("`{missing}` is not installed"));
    }
    let out = Command::new("timeout")
        .args(["5", "sinfo", "--noheader", "--format=%T"])
        .env("SLURM_CONF", conf)
        .output();
    match out {
        Err(e) => Some(format!("cannot run sinfo: {e}")),
        Ok(o) if o.status.code() == Some(124) => Some(format!(
            "no slurmctld answered within 5 s (config {}; is the cluster stopped?)",
            conf.display()
        )),
        Ok(o) if !o.status.success() => Some(format!(
            "sinfo failed ({}): {}",
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Ok(o) => {
            let states = String::from_utf8_lossy(&o.stdout).to_string();
            if states.lines().any(|l| {
                ["idle", "mixed", "allocated"]
                    .iter()
                    .any(|s| l.trim().starts_with(s))
            }) {
                None
            } else {
                Some(format!("no usable node (sinfo says: {})", states.trim()))
            }
        }
    }
}

fn skip(why: &str) {
    if std::env::var("COLONY_REQUIRE_SLURM").is_ok_and(|v| v == "1") {
        panic!("COLONY_REQUIRE_SLURM=1 but SLURM is unavailable: {why}");
    }
    // Straight to the terminal: the test harness captures println! of passing tests.
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED sweep_slurm: {why}. Start a local cluster with `sudo scripts/slurm/start-local-slurm.sh` and export SLURM_CONF."
    );
}

fn colony_in(conf: &Path, args: &[&str]) -> String {
    let o = Command::new(colony())
        .args(args)
        .env("SLURM_CONF", conf)
        .output()
        .unwrap();
    all_text_ok(&o, args)
}

/// Columns that depend only on the parameters (the simulation is deterministic).
const SAME: [&str; 12] = [
    "index",
    "name",
    "state",
    "model.G",
    "run.seed",
    "final_N",
    "status",
    "summary.final_step",
    "summary.cells",
    "summary.particles",
    "summary.divisions",
    "summary.apoptoses",
];

fn project(t: &Table) -> Vec<Vec<String>> {
    (0..t.rows.len())
        .map(|r| {
            SAME.iter()
                .map(|c| t.get(r, c).unwrap_or("").to_string())
                .collect()
        })
        .collect()
}

#[test]
fn slurm_job_array_runs_the_sweep_and_collects_the_same_table_as_a_local_run() {
    let conf = slurm_conf();
    if let Some(why) = unavailable(&conf) {
        skip(&why);
        return;
    }
    let conf = conf.unwrap();
    // SAFETY: the only test of this binary, and nothing else reads the environment meanwhile;
    // `colony_sweep::status` asks squeue, which needs the cluster's config.
    unsafe { std::env::set_var("SLURM_CONF", &conf) };
    let tmp = tempfile::tempdir().unwrap();
    let axes = "\"model.G\" = [14.0, 16.4]\n\"run.seed\" = { replicas = 2 }";
    let spec = write_spec(tmp.path(), "slurm", 2000, axes, "");
    let on_slurm = tmp.path().join("on-slurm");
    let local = tmp.path().join("local");
    ok(&["sweep", "plan", s(&spec), "--out", s(&on_slurm)]);
    ok(&["sweep", "plan", s(&spec), "--out", s(&local)]);

    let out = colony_in(
        &conf,
        &[
            "sweep",
            "slurm",
            s(&on_slurm),
            "--time",
            "00:05:00",
            "--cpus-per-task",
            "1",
            "--mem",
            "500M",
            "--job-name",
            "colony-test",
        ],
    );
    assert!(out.contains("submitted job array"), "{out}");
    let script = std::fs::read_to_string(on_slurm.join("slurm/array-001.sbatch")).unwrap();
    for opt in [
        "--array=0-3",
        "--time=00:05:00",
        "--cpus-per-task=1",
        "--mem=500M",
        "--job-name=colony-test",
        "sweep run-point",
    ] {
        assert!(script.contains(opt), "no {opt} in the script:\n{script}");
    }
    // The local path meanwhile.
    ok(&["sweep", "run", s(&local), "--jobs", "2"]);

    let t0 = Instant::now();
    loop {
        let st = colony_sweep::status(&on_slurm).unwrap();
        if st.all_done() {
            break;
        }
        if t0.elapsed() > Duration::from_secs(150)
            || st.count(Kind::Failed) > 0
            || (st.idle() && t0.elapsed() > Duration::from_secs(20))
        {
            let logs: Vec<String> = std::fs::read_dir(on_slurm.join("slurm/logs"))
                .map(|rd| {
                    rd.flatten()
                        .map(|e| {
                            format!(
                                "{}: {}",
                                e.path().display(),
                                std::fs::read_to_string(e.path()).unwrap_or_default()
                            )
                        })
                        .collect()
                })
                .unwrap_or_default();
            let q = Command::new("squeue")
                .env("SLURM_CONF", &conf)
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
                .unwrap_or_default();
            panic!(
                "the job array did not finish: {:?}\nsqueue:\n{q}\nlogs:\n{}",
                st.points,
                logs.join("\n")
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    // Every point ran once, inside an array task.
    for p in point_dirs(&on_slurm) {
        assert_eq!(attempt_counts(&p), (1, 1), "{}", p.display());
        let log = std::fs::read_to_string(p.join("attempts.log")).unwrap();
        assert!(!log.contains("job=-"), "not run by SLURM: {log}");
    }
    // Nothing left to submit.
    let out = colony_in(&conf, &["sweep", "slurm", s(&on_slurm)]);
    assert!(out.contains("0 points to run; 4 done"), "{out}");
    let status = colony_in(&conf, &["sweep", "status", s(&on_slurm)]);
    assert!(status.contains("4 done, 0 failed"), "{status}");

    colony_in(&conf, &["sweep", "collect", s(&on_slurm)]);
    ok(&["sweep", "collect", s(&local)]);
    let a = Table::from_csv(&std::fs::read_to_string(on_slurm.join("results.csv")).unwrap());
    let b = Table::from_csv(&std::fs::read_to_string(local.join("results.csv")).unwrap());
    assert_eq!(a.columns, b.columns);
    assert_eq!(a.rows.len(), 4);
    assert_eq!(project(&a), project(&b));
}
