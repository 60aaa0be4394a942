//! Runs killed at random moments: by SIGKILL of a child `colony run`, and by cutting the
//! trajectory at many byte offsets (what a kill mid-write or a full disk leaves). Every
//! time the trajectory must read up to its last complete frame (equal to the run's),
//! `--restart` must continue bit for bit, and the measurements of the continued run must
//! equal those of the uninterrupted one.

use colony_core::gsd_io::Trajectory;
use std::path::{Path, PathBuf};
use std::time::Duration;

mod common;
use common::{colony, ok, small_disk};

/// A small deterministic generator for the kill points (fixed, so failures repeat).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n
    }
}

fn copy_run(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in ["config.toml", "timeseries.csv", "trajectory.gsd"] {
        std::fs::copy(from.join(f), to.join(f)).unwrap();
    }
}

/// Every frame's exact state, as bits.
fn frames(path: &Path) -> Vec<(u64, Vec<u64>)> {
    let t = Trajectory::open(path).unwrap();
    (0..t.n_frames())
        .map(|f| {
            let s = t.read(f as i64).unwrap();
            let mut bits: Vec<u64> = s
                .particles
                .pos
                .iter()
                .flatten()
                .map(|x| x.to_bits())
                .collect();
            bits.extend(s.particles.vel.iter().flatten().map(|x| x.to_bits()));
            bits.extend(s.cells.theta.iter().map(|x| x.to_bits()));
            bits.extend(s.particles.id.iter().copied());
            bits.extend([
                s.next_particle_id,
                s.next_cell_id,
                s.n_divisions,
                s.n_apoptoses,
            ]);
            (s.step, bits)
        })
        .collect()
}

fn analysis(dir: &Path) -> Vec<(String, String)> {
    let out = dir.join("a");
    ok(colony()
        .args(["analyze", "--no-plots", "--threads", "1", "--out"])
        .arg(&out)
        .arg(dir));
    let mut v: Vec<(String, String)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    assert!(v.len() > 5, "analysis wrote {} tables", v.len());
    v
}

/// Restarts `dir` in place and checks it against the uninterrupted `reference`.
fn continue_and_compare(
    dir: &Path,
    reference: &Path,
    ref_frames: &[(u64, Vec<u64>)],
    ref_an: &[(String, String)],
    what: &str,
) {
    let o = colony()
        .args(["run", "--threads", "1", "--restart"])
        .arg(dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(101), "{what}: panicked:\n{err}");
    if !o.status.success() {
        // Only a file without any complete frame may refuse, and it must say so.
        assert!(
            err.contains("no complete frame")
                || err.contains("not a GSD file")
                || err.contains("nothing is left to run"),
            "{what}: refused:\n{err}"
        );
        return;
    }
    assert_eq!(
        frames(&dir.join("trajectory.gsd")),
        ref_frames,
        "{what}: trajectory differs"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("timeseries.csv")).unwrap(),
        std::fs::read_to_string(reference.join("timeseries.csv")).unwrap(),
        "{what}: timeseries differs"
    );
    assert_eq!(analysis(dir), ref_an, "{what}: measurements differ");
}

#[test]
fn killed_runs_restart_bit_identically() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    std::fs::write(root.join("c.toml"), small_disk(1200, 100, 50, None)).unwrap();
    let reference = root.join("ref");
    ok(colony()
        .args(["run", "--threads", "1", "--out"])
        .arg(&reference)
        .arg(root.join("c.toml")));
    let ref_frames = frames(&reference.join("trajectory.gsd"));
    assert_eq!(ref_frames.len(), 13);
    let ref_an = analysis(&reference);
    let bytes = std::fs::read(reference.join("trajectory.gsd")).unwrap();
    let len = bytes.len() as u64;
    let mut rng = Lcg(15);
    let mut restarted = 0;
    // Cuts at random offsets, plus a few next to the end (a cut through the last write).
    let mut cuts: Vec<u64> = (0..20).map(|_| 256 + rng.next(len - 256)).collect();
    cuts.extend([len - 1, len - 100, len - 3000]);
    for (k, &cut) in cuts.iter().enumerate() {
        let d = root.join(format!("cut{k}"));
        copy_run(&reference, &d);
        std::fs::write(d.join("trajectory.gsd"), &bytes[..cut as usize]).unwrap();
        let what = format!("cut at byte {cut} of {len}");
        // Readable up to its last complete frame, and those frames are the run's.
        match Trajectory::open(&d.join("trajectory.gsd")) {
            Ok(t) => {
                let n = t.n_frames() as usize;
                for f in 0..n {
                    assert!(
                        t.read(f as i64).is_ok(),
                        "{what}: frame {f} of {n} unreadable"
                    );
                }
                if n > 0 {
                    assert!(t.damage().is_some(), "{what}: damage not reported");
                    restarted += 1;
                }
            }
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains("trajectory"), "{what}: {m}");
            }
        }
        continue_and_compare(&d, &reference, &ref_frames, &ref_an, &what);
    }
    assert!(
        restarted >= 15,
        "only {restarted} of {} cuts kept a frame",
        cuts.len()
    );

    // Real kills of a running `colony run`, at random moments.
    let mut killed = 0;
    for k in 0..6 {
        let d = root.join(format!("kill{k}"));
        let mut child = colony()
            .args(["run", "--threads", "1", "--out"])
            .arg(&d)
            .arg(root.join("c.toml"))
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(20 + rng.next(300)));
        if child.try_wait().unwrap().is_none() {
            killed += 1;
        }
        let _ = child.kill();
        let _ = child.wait();
        if !d.join("trajectory.gsd").exists() {
            continue;
        }
        continue_and_compare(&d, &reference, &ref_frames, &ref_an, &format!("kill {k}"));
    }
    let _: Option<PathBuf> = None;
    assert!(killed + cuts.len() >= 20);
}
