//! Restarts and init frames are checked against the config, a run that keeps failing its
//! own health check ends `blew_up`, and a closed stdout ends a command quietly.

mod common;
use common::{colony_in, json};
use std::path::Path;

const RUN: &str = "[run]\nsteps = 400\n[init]\nkind = \"disk\"\nradius = 3.0\n[output]\ntrajectory_every = 100\ntimeseries_every = 100\n";

fn first_line(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr)
        .lines()
        .next()
        .unwrap_or("")
        .to_string()
}

fn base_run(d: &Path) {
    std::fs::write(d.join("c.toml"), RUN).unwrap();
    let o = colony_in(&["run", "c.toml", "--out", "r", "--threads", "1"], d);
    assert!(o.status.success(), "{}", first_line(&o));
}

#[test]
fn an_edited_config_is_refused_unless_allowed_and_then_recorded() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    base_run(d);
    // G edited in the run's own config.toml.
    let cfg = std::fs::read_to_string(d.join("r/config.toml")).unwrap();
    let edited = cfg.replacen("G = 16.4", "G = 20.0", 1);
    assert_ne!(cfg, edited, "the recorded config names G");
    std::fs::write(d.join("r/config.toml"), &edited).unwrap();
    let o = colony_in(&["run", "--restart", "r", "--steps", "600"], d);
    assert_eq!(o.status.code(), Some(1));
    let f = first_line(&o);
    assert!(
        f.contains("changes the run's physics: model.G = 16.4 -> 20.0")
            && f.contains("--allow-changes"),
        "{f}"
    );
    // Nothing was written: the run still ends at step 400.
    assert_eq!(json(&d.join("r/summary.json"))["final_step"], 400);

    let o = colony_in(
        &["run", "--restart", "r", "--steps", "600", "--allow-changes"],
        d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = json(&d.join("r/summary.json"));
    assert_eq!(s["status"], "completed");
    assert_eq!(
        s["config_changes"],
        serde_json::json!([{"field": "model.G", "old": 16.4, "new": 20.0, "step": 400}])
    );
    // Going on with the changed physics is no change any more; the record stays.
    let o = colony_in(&["run", "--restart", "r", "--steps", "700"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        json(&d.join("r/summary.json"))["config_changes"][0]["step"],
        400
    );
    // But going back to 16.4 is one.
    std::fs::write(d.join("r/config.toml"), &cfg).unwrap();
    let o = colony_in(&["run", "--restart", "r", "--steps", "800"], d);
    assert!(
        first_line(&o).contains("model.G = 20.0 -> 16.4"),
        "{}",
        first_line(&o)
    );
}

#[test]
fn another_config_on_restart_is_refused_but_seed_and_length_are_not_physics() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    base_run(d);
    std::fs::write(
        d.join("other.toml"),
        format!("{RUN}[model]\nepsilon = 3.0\nR_PP = 2.5\n"),
    )
    .unwrap();
    let o = colony_in(
        &[
            "run",
            "other.toml",
            "--restart",
            "r/trajectory.gsd",
            "--out",
            "x",
            "--steps",
            "500",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1));
    let f = first_line(&o);
    assert!(
        f.contains("model.R_PP = 2.8 -> 2.5, model.epsilon = 2.0 -> 3.0"),
        "{f}"
    );
    assert!(
        !d.join("x").exists(),
        "a refused restart leaves no directory"
    );
    let o = colony_in(
        &["run", "--restart", "r", "--steps", "500", "--seed", "9"],
        d,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A frame written with `write` into `path`: positions (x, y, z) and a box.
fn hoomd_frame(path: &Path, pos: &[[f32; 3]], bx: [f32; 6]) {
    use hoomd_gsd::file_layer::GsdFile;
    let mut f = GsdFile::create(path, "other", "hoomd", (1, 4)).unwrap();
    f.write_scalars("configuration/box", bx).unwrap();
    f.write_scalars("particles/N", [pos.len() as u32]).unwrap();
    f.write_arrays("particles/position", pos.iter().copied())
        .unwrap();
    f.end_frame().unwrap();
    f.sync_all().unwrap();
}

fn pairs(n: usize, z: f32) -> Vec<[f32; 3]> {
    (0..2 * n)
        .map(|i| {
            let c = (i / 2) as f32;
            [
                (c % 4.0) * 2.5 - 4.0 + (i % 2) as f32,
                (c / 4.0).floor() * 2.5 - 4.0,
                z,
            ]
        })
        .collect()
}

#[test]
fn init_frames_are_checked() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let cfg = |geo: &str, extra: &str| {
        format!(
            "[run]\nsteps = 10\n{geo}\n[init]\nkind = \"frame\"\nfile = \"f.gsd\"\n{extra}\n[output]\ntrajectory_every = 10\n"
        )
    };
    let strip = "[geometry]\nkind = \"strip\"\nLy = 20.0";
    // (positions, box, config, expected message)
    type Case<'a> = (Vec<[f32; 3]>, [f32; 6], String, &'a str);
    let cases: Vec<Case> = vec![
        (
            pairs(8, 0.5),
            [20.0, 20.0, 20.0, 0.0, 0.0, 0.0],
            cfg("", ""),
            "z = 0.5: a 3D frame",
        ),
        (
            pairs(8, 0.0),
            [20.0, 10.0, 1.0, 0.0, 0.0, 0.0],
            cfg(strip, ""),
            "is 10, but geometry.Ly = 20",
        ),
        (
            pairs(8, 0.0),
            [20.0, f32::NAN, 1.0, 0.0, 0.0, 0.0],
            cfg(strip, ""),
            "Ly = NaN",
        ),
        (
            {
                let mut p = pairs(8, 0.0);
                p[3][1] = 15.0;
                p
            },
            [20.0, 20.0, 1.0, 0.0, 0.0, 0.0],
            cfg(strip, ""),
            "outside the box",
        ),
        (
            {
                let mut p = pairs(8, 0.0);
                p[5][0] = 1e30;
                p
            },
            [20.0, 20.0, 1.0, 0.0, 0.0, 0.0],
            cfg("", ""),
            "outside the 1e8σ an open axis allows",
        ),
        (
            {
                let mut p = pairs(8, 0.0);
                p[5][0] = 9.0;
                p
            },
            [20.0, 20.0, 1.0, 0.0, 0.0, 0.0],
            cfg("", ""),
            "cannot form cells: particles 4 and 5",
        ),
    ];
    for (k, (pos, bx, c, want)) in cases.iter().enumerate() {
        hoomd_frame(&d.join("f.gsd"), pos, *bx);
        std::fs::write(d.join("c.toml"), c).unwrap();
        let out = format!("o{k}");
        let o = colony_in(&["run", "c.toml", "--out", &out], d);
        assert_eq!(o.status.code(), Some(1), "case {k}: {}", first_line(&o));
        assert!(
            first_line(&o).contains(want),
            "case {k}: {} lacks {want}",
            first_line(&o)
        );
    }
    // Asked for, the frame's box is taken.
    hoomd_frame(
        &d.join("f.gsd"),
        &pairs(8, 0.0),
        [20.0, 10.0, 1.0, 0.0, 0.0, 0.0],
    );
    std::fs::write(d.join("c.toml"), cfg(strip, "keep_frame_box = true")).unwrap();
    let o = colony_in(&["run", "c.toml", "--out", "kept"], d);
    assert!(o.status.success(), "{}", first_line(&o));
    let st = colony_core::gsd_io::read_state(&d.join("kept/trajectory.gsd"), -1).unwrap();
    assert_eq!(st.sim_box.l, [None, Some(10.0)]);
}

#[test]
fn a_run_that_keeps_failing_its_health_check_blows_up() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    // G* = 1e4: k_BT runs to hundreds against 0.1 without one step moving past the skin.
    std::fs::write(
        d.join("g.toml"),
        "[run]\nsteps = 3000\n[model]\nG = 1e4\ndivision = false\n[init]\nkind = \"disk\"\nradius = 3.0\n[output]\ntrajectory_every = 100\ntimeseries_every = 100\n",
    )
    .unwrap();
    let o = colony_in(&["run", "g.toml", "--out", "g", "--threads", "1"], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("failed the run's health check"), "{err}");
    let s = json(&d.join("g/summary.json"));
    assert_eq!(s["status"], "blew_up");
    assert!(s["final_step"].as_u64().unwrap() < 3000, "{s}");
}

#[test]
fn a_closed_stdout_ends_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut c = Command::new(env!("CARGO_BIN_EXE_colony"))
        .args(["paper", "list"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one line, then close the pipe, as `| head -1` does.
    // Closed before it prints (as `| head -0` does): every write meets a closed pipe.
    drop(c.stdout.take());
    let mut err = String::new();
    c.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let st = c.wait().unwrap();
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    use std::os::unix::process::ExitStatusExt;
    assert!(st.success() || st.signal() == Some(13), "{st:?}");
}
