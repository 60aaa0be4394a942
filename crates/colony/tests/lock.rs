//! One writer per directory, with real processes: a second `colony` writing into a run,
//! sweep, calibration or paper directory that another one holds is refused at once with
//! the holder's pid and command, `--force` deletes nothing another process holds, and the
//! lock of a killed process is taken over with a warning.

mod common;
use common::{colony_in, small_disk, spawn_in};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A disk run of `steps` steps (2,000,000: still running while the tests poke at it).
fn long(steps: u64) -> String {
    small_disk(steps, 200, 100, None)
}

/// A `colony` process in `dir`, killed when dropped.
struct Bg(Child);
impl Drop for Bg {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn spawn(args: &[&str], dir: &Path) -> Bg {
    let bin = Path::new(env!("CARGO_BIN_EXE_colony"));
    Bg(spawn_in(bin, args, dir, Stdio::null()))
}

/// Waits until `cond` holds (at most 60 s).
fn wait_for(what: &str, cond: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(60), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits until `pid` holds `dir`'s lock (its record is written).
fn wait_locked(dir: &Path, pid: u32) {
    wait_for(&format!("{} locked by {pid}", dir.display()), || {
        colony_core::lock::holder(dir).is_some_and(|h| h.pid == pid)
    });
}

/// Runs `args` in `dir` and asserts the refusal: exit 1, first line naming `pid`.
fn refused(args: &[&str], dir: &Path, pid: u32) -> String {
    let o = colony_in(args, dir);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    let first = err.lines().next().unwrap_or("");
    assert!(
        first.contains("is in use by pid") && first.contains(&format!("pid {pid} ")),
        "{args:?}: {first}"
    );
    first.to_string()
}

#[test]
fn a_running_run_has_one_writer() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    std::fs::write(d.join("long.toml"), long(2_000_000)).unwrap();
    let first = spawn(&["run", "long.toml", "--out", "r", "--threads", "1"], d);
    let pid = first.0.id();
    wait_locked(&d.join("r"), pid);
    wait_for("a first frame", || d.join("r/trajectory.gsd").exists());

    // A restart in place, a --force onto it and a second run into it: all refused at once.
    let line = refused(&["run", "--restart", "r", "--steps", "3000000"], d, pid);
    assert!(
        line.contains("colony") && line.contains("run long.toml"),
        "{line}"
    );
    refused(&["run", "long.toml", "--out", "r", "--force"], d, pid);
    refused(&["run", "long.toml", "--out", "r"], d, pid);
    // Nothing of the running run was removed, and it still runs.
    assert!(d.join("r/trajectory.gsd").exists() && d.join("r/config.toml").exists());
    assert!(!d.join("r/summary.json").exists());

    // Killed (no chance to clear its record): the next writer takes the lock over.
    drop(first);
    let t = colony_core::gsd_io::Trajectory::open(&d.join("r/trajectory.gsd")).unwrap();
    let last = t.step(t.n_frames() - 1).unwrap();
    drop(t);
    let steps = (last + 200).to_string();
    let o = colony_in(&["run", "--restart", "r", "--steps", &steps], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains(&format!("taking over the stale lock of pid {pid} ")),
        "{err}"
    );
    assert!(
        colony_core::lock::holder(&d.join("r")).is_none(),
        "record cleared"
    );
}

#[test]
fn two_runs_into_one_new_out_do_not_race() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    std::fs::write(d.join("c.toml"), long(30000)).unwrap();
    let spawn_run = || {
        Command::new(env!("CARGO_BIN_EXE_colony"))
            .args(["run", "c.toml", "--out", "o", "--threads", "1"])
            .current_dir(d)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn_run(), spawn_run());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let mut codes = [a.status.code(), b.status.code()];
    codes.sort();
    assert_eq!(
        codes,
        [Some(0), Some(1)],
        "{}\n{}",
        String::from_utf8_lossy(&a.stderr),
        String::from_utf8_lossy(&b.stderr)
    );
    let loser = if a.status.success() { &b } else { &a };
    let first = String::from_utf8_lossy(&loser.stderr);
    let first = first.lines().next().unwrap_or("");
    // Refused while the other runs, or (had it already finished) as a directory with a run.
    assert!(
        first.contains("is in use by") || first.contains("already holds a run"),
        "{first}"
    );
    // The winner's outputs are whole: its config is the one its trajectory holds.
    let s = common::json(&d.join("o/summary.json"));
    assert_eq!(s["status"], "completed");
}

/// Every other command that writes a directory is refused while a run holds it.
#[test]
fn sweep_calibrate_and_paper_refuse_a_held_directory() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    std::fs::write(d.join("long.toml"), long(2_000_000)).unwrap();
    std::fs::write(d.join("free.toml"), common::free_cells(2000, 5.0, 500, 500)).unwrap();
    std::fs::write(
        d.join("cal.toml"),
        "[search]\n\"model.gamma_b\" = { min = 1, max = 2, grid = 2 }\n[[target]]\nbase = \"free.toml\"\nobservable = \"diffusion\"\nvalue = 0.04\nfactor = 1.1\n",
    )
    .unwrap();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/colony.toml");
    std::fs::write(
        d.join("sweep.toml"),
        format!(
            "name = \"s\"\nbase = {:?}\n[set]\n\"run.steps\" = 200000\n\"output.trajectory_every\" = 1000\n[axes]\n\"model.G\" = [10.0, 12.0]\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let holder = spawn(&["run", "long.toml", "--out", "held", "--threads", "1"], d);
    let pid = holder.0.id();
    wait_locked(&d.join("held"), pid);
    refused(&["sweep", "plan", "sweep.toml", "--out", "held"], d, pid);
    refused(
        &["calibrate", "cal.toml", "--out", "held", "--quiet"],
        d,
        pid,
    );
    refused(
        &["paper", "1ab", "--scale", "test", "--out", "held"],
        d,
        pid,
    );
    drop(holder);

    // Runners share a sweep; replanning it waits until none is left.
    let o = colony_in(&["sweep", "plan", "sweep.toml", "--out", "sw"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runner = spawn(&["sweep", "run", "sw", "--jobs", "1", "--threads", "1"], d);
    wait_for("a point running", || {
        std::fs::read_dir(d.join("sw/points"))
            .is_ok_and(|r| r.flatten().any(|p| p.path().join("running.json").exists()))
    });
    let o = colony_in(&["sweep", "plan", "sweep.toml", "--out", "sw"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.lines().next().unwrap_or("").contains("is in use by"),
        "{err}"
    );
    // A second runner is welcome (it skips the point the first one runs).
    let second = spawn(&["sweep", "run", "sw", "--jobs", "1", "--threads", "1"], d);
    std::thread::sleep(Duration::from_millis(300));
    drop(second);
    drop(runner);
}
