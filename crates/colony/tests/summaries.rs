//! Summaries say what is missing: `sweep status/collect` name damaged points with the file
//! and the reason (and fail with --complete), a damaged phases.json leaves the phase open
//! instead of taking another file's, and `paper report` names a figure whose runs stopped.

mod common;
use common::{colony_in as colony, g_sweep, small_disk, stdout_ok as run_ok};
use std::path::Path;

fn table(d: &Path) -> colony_sweep::Table {
    colony_sweep::Table::from_csv(&std::fs::read_to_string(d.join("sw/results.csv")).unwrap())
}

/// The first point's phase came from (or was left open because of) `source`.
fn assert_phase_source(t: &colony_sweep::Table, source: &str) {
    let got = t.get(0, "phase_source");
    assert!(got.is_some_and(|s| s.starts_with(source)), "{got:?}");
}

#[test]
fn damaged_points_are_named_and_rerun() {
    let d = tempfile::tempdir().unwrap();
    let d = d.path();
    g_sweep(d, &small_disk(300, 100, 100, Some(50)));
    run_ok(&["sweep", "status", "sw", "--complete"], d);
    let p10 = d.join("sw/points/G=10/run");
    // A point also analysed from its frames: two phases.json, the in-run one first.
    run_ok(&["analyze", p10.to_str().unwrap()], d);
    run_ok(&["sweep", "collect", "sw"], d);
    let t = table(d);
    assert_phase_source(&t, "analysis (run/analysis/phases.json)");

    // Truncated in-run phases.json: damaged, the phase stays open (not the frames').
    let ph = p10.join("analysis/phases.json");
    let text = std::fs::read_to_string(&ph).unwrap();
    std::fs::write(&ph, &text[..text.len() / 2]).unwrap();
    let o = colony(&["sweep", "collect", "sw", "--complete"], d);
    assert_eq!(o.status.code(), Some(1));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("1 damaged"), "{out}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("G=10 (damaged: run/analysis/phases.json is damaged (EOF while parsing"),
        "{err}"
    );
    let t = table(d);
    assert_eq!(t.get(0, "state"), Some("damaged"));
    assert_eq!(t.get(0, "phase"), None);
    assert_phase_source(&t, "run/analysis/phases.json is damaged");
    assert_eq!(t.get(1, "state"), Some("done"));

    // A truncated summary.json: damaged in status too (never "pending").
    std::fs::write(
        d.join("sw/points/G=12/run/summary.json"),
        "{\"status\": \"comp",
    )
    .unwrap();
    let o = colony(&["sweep", "status", "sw"], d);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("0 pending") && out.contains("2 damaged"),
        "{out}"
    );
    assert!(
        out.contains(
            "damaged     G=12  (attempts 1) run/summary.json is damaged (EOF while parsing"
        ),
        "{out}"
    );

    // `sweep run` runs the damaged points again; then the table is complete.
    std::fs::write(&ph, text).unwrap();
    run_ok(&["sweep", "run", "sw", "--jobs", "2"], d);
    run_ok(&["sweep", "status", "sw", "--complete"], d);
    run_ok(&["sweep", "collect", "sw", "--complete"], d);
}

#[test]
fn paper_report_names_a_figure_whose_runs_stopped() {
    let d = tempfile::tempdir().unwrap();
    let d = d.path();
    // Planned (SLURM scripts written, nothing run): the state an interrupted figure leaves.
    run_ok(
        &[
            "paper",
            "1ab",
            "--scale",
            "test",
            "--slurm",
            "--dry-run",
            "--out",
            "p",
        ],
        d,
    );
    let o = colony(&["paper", "report", "p"], d);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.lines()
            .next()
            .unwrap()
            .contains("no evaluated figure; 1ab: interrupted:"),
        "{err}"
    );
    assert!(err.contains("run(s) not done, e.g. "), "{err}");
    for args in [
        &["paper", "list", "1ab"][..],
        &["paper", "report", "p", "q"],
    ] {
        let o = colony(args, d);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("takes"),
            "{args:?}"
        );
    }
}
