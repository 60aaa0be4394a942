//! `colony calibrate` refuses bad specs before any run and never scores a missing value:
//! real processes on tiny runs of free cells (a second or two each).

mod common;
use common::{colony_in as colony, free_cells};
use std::path::Path;

/// A spec over γ_b (grid of 2) with one target on `free.toml`.
fn spec(target: &str) -> String {
    format!(
        "[search]\n\"model.gamma_b\" = {{ min = 0.5, max = 2.0, grid = 2 }}\n\
         [refine]\nrounds = 1\npoints = 1\nreplicas = 1\n\
         [[target]]\nname = \"t\"\nbase = \"free.toml\"\n{target}\n"
    )
}

fn setup(target: &str) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("free.toml"), free_cells(400, 6.0, 100, 100)).unwrap();
    std::fs::write(d.path().join("spec.toml"), spec(target)).unwrap();
    d
}

/// A target every finished run meets.
const FINAL_N: &str = "observable = \"final_N\"\nrange = [0, 1e6]";

/// Calibrates in `d`, asserts the exit code `code` (`case` names the case in the
/// message) and returns stdout and stderr.
fn calibrate(d: &Path, code: i32, case: &str) -> (String, String) {
    let o = colony(&["calibrate", "spec.toml", "--out", "cal", "--quiet"], d);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(code), "{case}: {out}\n{err}");
    (out, err)
}

/// The last line of stderr `err` holds `want`.
fn assert_last_line(err: &str, want: &str) {
    let last = err.lines().last().unwrap_or("");
    assert!(last.contains(want), "{err}");
}

#[test]
fn bad_specs_are_refused_before_any_run() {
    let cases = [
        (
            "observable = \"sped\"\nrange = [0, 1]",
            "observable = \"sped\" is unknown (did you mean `speed`?)",
        ),
        (
            "observable = \"speed\"\nvalue = nan\ntolerance = 0.1",
            "`value` = NaN: must be a finite number",
        ),
        (
            "observable = \"speed\"\nvalue = 1\ntolerance = inf",
            "`tolerance` = inf: must be a finite number",
        ),
        (
            "observable = \"speed\"\nrange = [0, inf]",
            "both ends must be finite",
        ),
    ];
    for (target, want) in cases {
        let d = setup(target);
        let (_, err) = calibrate(d.path(), 1, target);
        let first = err.lines().next().unwrap_or("");
        assert!(first.contains(want), "`{first}` lacks `{want}`");
        assert!(!d.path().join("cal").exists(), "{target}: something ran");
    }
    // Zero points, replicas and rounds are refused, not raised to 1; an integer key
    // under min/max is refused before the grid.
    for (from, to, want) in [
        (
            "points = 1",
            "points = 0",
            "[refine]: `points` = 0: must be an integer in 1..=100",
        ),
        ("replicas = 1", "replicas = 0", "[refine]: `replicas` = 0"),
        ("rounds = 1", "rounds = 0", "[refine]: `rounds` = 0"),
        (
            "\"model.gamma_b\" = { min = 0.5, max = 2.0, grid = 2 }",
            "\"run.max_cells\" = { min = 10, max = 20, grid = 2 }",
            "search `run.max_cells`: an integer key",
        ),
    ] {
        let d = setup(FINAL_N);
        let text = spec(FINAL_N).replace(from, to);
        std::fs::write(d.path().join("spec.toml"), text).unwrap();
        let (_, err) = calibrate(d.path(), 1, to);
        assert!(err.lines().next().unwrap_or("").contains(want), "{err}");
        assert!(!d.path().join("cal").exists());
    }
    // A NaN in a reference CSV's error column names the line.
    let d = setup(
        "observable = \"profile\"\nprofile = \"front_P_x\"\nreference = \"ref.csv\"\nrange = [0, 1]",
    );
    std::fs::write(d.path().join("ref.csv"), "x,y,err\n1,0.5,0.1\n2,0.7,nan\n").unwrap();
    let (_, err) = calibrate(d.path(), 1, "");
    assert!(
        err.contains("ref.csv: line 3: error `nan` is not a finite number"),
        "{err}"
    );
}

#[test]
fn a_target_without_a_value_makes_its_points_invalid_not_z_3() {
    // summary.message is empty for a completed run: no point has a value.
    let d = setup("observable = \"summary.message\"\nrange = [0, 1]");
    let (out, err) = calibrate(d.path(), 1, "");
    assert_last_line(
        &err,
        "none of the 2 point(s) has a value for every target, so there is no best point; e.g. c000: target t: 1 of 1 run(s) gave no value: c000-s0: column `summary.message` is empty for this run",
    );
    assert!(!out.contains("best point"), "{out}");
    assert!(!d.path().join("cal/calibration.json").exists());
    let csv = std::fs::read_to_string(d.path().join("cal/points.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .ends_with(",t.value,t.error,t.z,loss,invalid")
    );
    for l in lines {
        // No value, no z, no loss: the reason instead.
        assert!(
            l.contains(",,,,,target t: 1 of 1 run(s) gave no value"),
            "{l}"
        );
    }

    // A column that no run has stops the calibration with the closest ones.
    let d = setup("observable = \"summary.cels\"\nrange = [0, 1e6]");
    let (_, err) = calibrate(d.path(), 1, "");
    assert_last_line(
        &err,
        "target `t`: observable `summary.cels`: no finished run has this results column; the closest are summary.cells",
    );
}

#[test]
fn results_are_written_before_the_plots_and_survive_a_plot_failure() {
    let d = setup(FINAL_N);
    let (out, _) = calibrate(d.path(), 0, "");
    assert!(out.contains("every target met"), "{out}");
    let cal = d.path().join("cal");
    assert!(cal.join("plots/t__gamma_b.png").exists());
    // plots/ becomes a file: the plots cannot be drawn, the results are still written.
    std::fs::remove_dir_all(cal.join("plots")).unwrap();
    std::fs::remove_file(cal.join("calibration.json")).unwrap();
    std::fs::write(cal.join("plots"), "not a directory").unwrap();
    let (_, err) = calibrate(d.path(), 0, "");
    assert!(err.contains("warning: plot not drawn"), "{err}");
    let j = common::json(&cal.join("calibration.json"));
    assert_eq!(j["result"]["all_met"], true);
    assert_eq!(j["points"].as_array().unwrap().len(), 2);
    assert!(cal.join("points.csv").exists());
}

#[test]
fn out_naming_a_file_is_said_so() {
    let d = setup(FINAL_N);
    std::fs::write(d.path().join("cal.txt"), "x").unwrap();
    let o = colony(&["calibrate", "spec.toml", "--out", "cal.txt"], d.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        err.starts_with("error: --out cal.txt: is a file, not a directory"),
        "{err}"
    );
}
