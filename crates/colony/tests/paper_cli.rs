//! `colony paper` end to end at `--scale test`: every implemented figure runs, writes its
//! plots, tables, claims and runs, the report gathers them, and a rerun runs nothing again.

mod common;
use common::{colony, fails, json, ok};

#[test]
fn every_figure_at_test_scale_then_rerun_skips() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("paper");
    let o = colony().args(["paper", "list"]).output().unwrap();
    let list = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success());
    for f in colony_paper::figs::all() {
        assert!(list.contains(f.id), "paper list lacks {}", f.id);
        if !f.implemented() {
            assert!(list.contains("not yet implemented"));
        }
    }

    let err = ok(colony()
        .args(["paper", "all", "--scale", "test", "--jobs", "2", "--out"])
        .arg(&out));
    assert!(err.contains("started"), "{err}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for f in colony_paper::figs::all().iter().filter(|f| f.implemented()) {
        let dir = out.join(f.id);
        let rec = json(&dir.join("figure.json"));
        let plots = rec["plots"].as_array().unwrap();
        assert!(!plots.is_empty(), "figure {} has no plot", f.id);
        for p in plots {
            let p = p.as_str().unwrap();
            assert!(dir.join(p).is_file(), "{} missing", p);
            assert!(
                report.contains(&format!("({}/{p})", f.id)),
                "report lacks {p}"
            );
        }
        for tb in rec["tables"].as_array().unwrap() {
            assert!(dir.join(tb.as_str().unwrap()).is_file());
        }
        // Every declared claim has at least one row with a verdict, in the report too.
        for (id, text) in f.claims {
            let rows: Vec<_> = rec["claims"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|c| c["id"] == *id)
                .collect();
            assert!(!rows.is_empty(), "figure {} claim {id} has no row", f.id);
            for r in rows {
                let v = r["verdict"].as_str().unwrap();
                assert!(["agrees", "disagrees", "inconclusive"].contains(&v));
            }
            assert!(report.contains(text), "report lacks claim {id}");
        }
        for r in rec["runs"].as_array().unwrap() {
            assert!(r["wall_s"].as_f64().unwrap() > 0.0);
            assert!(r["particle_steps"].as_f64().unwrap() > 0.0);
        }
    }

    // Runs of 0.1 t·k_a are far below min_phase_duration: no phase counts.
    let mut checked = 0;
    for d in std::fs::read_dir(out.join("runs")).unwrap().flatten() {
        let pts = d.path().join("points");
        for p in std::fs::read_dir(&pts).unwrap().flatten() {
            let f = p.path().join("run/analysis/phases.json");
            if !f.exists() {
                continue;
            }
            let ph = json(&f);
            assert!(ph["phase"]["numbers"]["phase_rule"].is_string(), "{f:?}");
            let extinct = ph["final"]["cells"] == 0;
            if ph["phase"]["phase"].is_string() && !extinct {
                assert_eq!(ph["phase"]["uncertain"], true, "{f:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 10);

    // A rerun finds every run done: nothing starts, the report is written again.
    let err = ok(colony()
        .args(["paper", "all", "--scale", "test", "--out"])
        .arg(&out));
    assert!(!err.contains("started"), "rerun ran something:\n{err}");
    ok(colony().args(["paper", "report"]).arg(&out));

    // Another scale in the same directory is refused.
    let err = fails(
        colony()
            .args(["paper", "2a", "--scale", "quick", "--out"])
            .arg(&out),
    );
    assert!(err.contains("scale"), "{err}");

    // A figure the paper does not have is refused with the way to list them.
    let err = fails(
        colony()
            .args(["paper", "7", "--scale", "test", "--out"])
            .arg(&out),
    );
    assert!(err.contains("paper list"), "{err}");
}
