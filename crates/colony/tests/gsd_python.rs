//! Our trajectories read by the `gsd` Python package (HOOMD schema), including one
//! from a run killed mid-way. Skipped with a message when Python or gsd is missing,
//! unless COLONY_REQUIRE_PYTHON_GSD=1 (CI sets it).

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

mod common;
use common::{colony, ok, write};

fn have_gsd() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import gsd.hoomd"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        assert!(
            std::env::var("COLONY_REQUIRE_PYTHON_GSD").is_err(),
            "COLONY_REQUIRE_PYTHON_GSD is set but `import gsd.hoomd` fails"
        );
        eprintln!("skipped: python3 with the gsd package is not available (pip install gsd)");
    }
    ok
}

/// A temporary directory with the run config `c.toml` = `cfg`; None (the test is
/// skipped) without python's gsd.
fn with_config(cfg: &str) -> Option<(tempfile::TempDir, PathBuf)> {
    if !have_gsd() {
        return None;
    }
    let out = tempfile::tempdir().unwrap();
    let cfg = write(out.path(), "c.toml", cfg);
    Some((out, cfg))
}

/// A strip of 2000 steps with a frame every 500.
const STRIP: &str = "[run]\nsteps = 2000\n[geometry]\nkind = \"strip\"\n[init]\nkind = \"band\"\n[output]\ntrajectory_every = 500\n";

/// A bulk run that does not end by itself, writing a frame every 20 steps.
const ENDLESS_BULK: &str = "[run]\nsteps = 100000000\n[geometry]\nkind = \"bulk\"\nLx = 40.0\nLy = 40.0\n[init]\nkind = \"fill\"\n[output]\ntrajectory_every = 20\n";

fn python(script: &str, arg: &std::path::Path) -> String {
    let o = Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(arg)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "python failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

const CHECK: &str = r#"
import sys, gsd.hoomd, numpy as np
with gsd.hoomd.open(sys.argv[1]) as t:
    for f in t:
        n = f.particles.N
        assert f.configuration.dimensions == 2
        assert f.particles.position.shape == (n, 3) and np.all(f.particles.position[:, 2] == 0)
        assert f.particles.velocity.shape == (n, 3)
        lg = f.log
        assert lg['particles/id'].shape == (n,)
        assert lg['particles/cell_id'].shape == (n,)
        assert lg['particles/polarity'].shape == (n,)
        # Open axes are not wrapped: the f32 positions equal the exact ones there.
        for k in range(2):
            if lg['colony/periodic'][k] == 0:
                assert np.allclose(lg['particles/position_f64'][:, k], f.particles.position[:, k], atol=1e-4)
        assert len(np.unique(lg['particles/id'])) == n
        assert 2 * len(lg['cells/id']) == n
    print(len(t), t[-1].configuration.step, t[-1].particles.N)
"#;

#[test]
fn python_gsd_reads_our_trajectory() {
    let Some((out, cfg)) = with_config(STRIP) else {
        return;
    };
    ok(colony().arg("run").arg(&cfg).arg("--out").arg(out.path()));
    let r = python(CHECK, &out.path().join("trajectory.gsd"));
    let v: Vec<&str> = r.split_whitespace().collect();
    assert_eq!(v[0], "5", "frames at 0, 500, ..., 2000");
    assert_eq!(v[1], "2000");
}

#[test]
fn a_killed_run_leaves_a_readable_trajectory() {
    let Some((out, cfg)) = with_config(ENDLESS_BULK) else {
        return;
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_colony"))
        .arg("run")
        .arg(&cfg)
        .arg("--out")
        .arg(out.path())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let traj = out.path().join("trajectory.gsd");
    // Kill while frames are being written.
    let t0 = std::time::Instant::now();
    while t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(300));
        if colony_core::gsd_io::Trajectory::open(&traj).is_ok_and(|t| t.n_frames() >= 5) {
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let ours = colony_core::gsd_io::Trajectory::open(&traj).unwrap();
    let n = ours.n_frames();
    assert!(n >= 5, "only {n} frames before the kill");
    ours.read(-1).unwrap();
    let r = python(CHECK, &traj);
    let frames: u64 = r.split_whitespace().next().unwrap().parse().unwrap();
    assert!(frames >= n, "python read {frames} frames, we read {n}");
    assert!(!out.path().join("summary.tmp").exists());
}
