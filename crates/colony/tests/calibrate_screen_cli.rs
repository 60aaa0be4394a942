//! `colony calibrate` with `[screen]` end to end, with real tiny runs: free two-particle
//! cells whose diffusion constant D = k_BT/(2γ_b) depends on γ_b and k_BT, a categorical
//! knob, and a target no run can measure (its points are missing, with the reason).

mod common;
use common::{
    assert_other_spec_refused, assert_spec_refused, colony_in as colony, free_cells, stdout_ok,
};
use std::path::Path;

const SPEC: &str = r#"
name = "free-screen"
[search]
"model.gamma_b" = { min = 0.2, max = 5.0, log = true }
"model.kBT" = { min = 0.05, max = 0.2 }
"model.polarity" = { values = ["inherit", "redraw"] }
[screen]
design = "lhs"
points = 5
seed = 7
[[target]]
name = "diffusion"
base = "free.toml"
observable = "diffusion"
value = 0.04
factor = 1.1
[[target]]
name = "nothing"
base = "free.toml"
observable = "phases.nonexistent.value"
value = 1.0
tolerance = 1.0
"#;

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The design columns (id and knob values) of screen.csv.
fn design_columns(csv: &str) -> Vec<String> {
    csv.lines()
        .map(|l| l.split(',').take(4).collect::<Vec<_>>().join(","))
        .collect()
}

fn candidates(state: &Path) -> serde_json::Value {
    let j: serde_json::Value = serde_json::from_str(&read(state)).unwrap();
    j["candidates"].clone()
}

#[test]
fn screening_ranks_knobs_and_resumes_with_the_same_design() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("free.toml"), free_cells(2000, 10.0, 200, 200)).unwrap();
    std::fs::write(d.path().join("spec.toml"), SPEC).unwrap();
    let cal = d.path().join("cal");

    // Submitting without running (a SLURM dry run) writes the design and stops.
    let dry_run = [
        "calibrate",
        "spec.toml",
        "--out",
        "cal",
        "--slurm",
        "--dry-run",
    ];
    let out = stdout_ok(&dry_run, d.path());
    assert!(out.contains("not finished yet"), "{out}");
    let planned = candidates(&cal.join("state.json"));
    assert_eq!(planned.as_array().unwrap().len(), 5);
    assert!(!cal.join("screen.csv").exists());

    // Run it here: the same design, run to the end.
    let o = colony(
        &["calibrate", "spec.toml", "--out", "cal", "--quiet"],
        d.path(),
    );
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{out}\n{err}");
    assert!(
        err.contains("screening, Latin hypercube with seed 7"),
        "{err}"
    );
    assert!(out.contains("screening `free-screen`: 5 points"), "{out}");
    assert!(out.contains("target diffusion"), "{out}");
    assert!(out.contains("model.gamma_b"), "{out}");
    assert_eq!(candidates(&cal.join("state.json")), planned);

    let csv = read(&cal.join("screen.csv"));
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 6, "{csv}");
    assert_eq!(
        rows[0],
        "id,model.gamma_b,model.kBT,model.polarity,diffusion.value,diffusion.error,\
         diffusion.missing,nothing.value,nothing.error,nothing.missing"
    );
    for r in &rows[1..] {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f.len(), 10, "{r}");
        let g: f64 = f[1].parse().unwrap();
        assert!((0.2..=5.0).contains(&g), "{r}");
        assert!(["inherit", "redraw"].contains(&f[3]), "{r}");
        assert!(f[4].parse::<f64>().unwrap() > 0.0, "{r}");
        // The unmeasurable target: no value, and why.
        assert_eq!(f[7], "", "{r}");
        assert!(
            f[9].contains("have no column `phases.nonexistent.value`"),
            "{r}"
        );
    }
    // Both values of the categorical knob are used.
    assert!(
        csv.contains(",inherit,") && csv.contains(",redraw,"),
        "{csv}"
    );

    let rank = read(&cal.join("screen-ranking.csv"));
    let rows: Vec<&str> = rank.lines().collect();
    assert_eq!(rows[0], "target,knob,spearman,prcc,t,significant,rank,n");
    assert_eq!(rows.len(), 1 + 2 * 3, "{rank}");
    let diffusion: Vec<&str> = rows
        .iter()
        .copied()
        .filter(|r| r.starts_with("diffusion,"))
        .collect();
    assert_eq!(diffusion.len(), 3);
    for (i, r) in diffusion.iter().enumerate() {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f[6], (i + 1).to_string(), "{r}");
        assert_eq!(f[7], "5", "{r}");
        assert!(f[2].parse::<f64>().is_ok(), "{r}");
    }
    for r in rows.iter().filter(|r| r.starts_with("nothing,")) {
        assert!(
            r.ends_with(",0"),
            "no point counts for an unmeasured target: {r}"
        );
        assert!(r.contains(",,,,false,"), "{r}");
    }

    let j: serde_json::Value = serde_json::from_str(&read(&cal.join("screen.json"))).unwrap();
    assert_eq!(j["format"], "colony-screen/1");
    assert_eq!(j["seed"], 7);
    assert_eq!(j["design"], "lhs");
    assert_eq!(j["design_points"].as_array().unwrap().len(), 5);
    assert_eq!(j["ranking"][1]["missing"].as_array().unwrap().len(), 5);
    for f in ["plots/screen-prcc.png", "plots/screen-diffusion.png"] {
        assert!(cal.join(f).exists(), "{f}");
    }

    // Again: nothing new runs, the same tables.
    let points = cal.join("targets/diffusion/points");
    let before = std::fs::read_dir(&points).unwrap().count();
    let o = colony(
        &["calibrate", "spec.toml", "--out", "cal", "--quiet"],
        d.path(),
    );
    assert!(o.status.success());
    assert_eq!(std::fs::read_dir(&points).unwrap().count(), before);
    assert_eq!(
        design_columns(&read(&cal.join("screen.csv"))),
        design_columns(&csv)
    );

    // Another directory, another process: the same seed gives the same design.
    let o = colony(
        &["calibrate", "spec.toml", "--out", "cal2", "--quiet"],
        d.path(),
    );
    assert!(o.status.success());
    assert_eq!(
        design_columns(&read(&d.path().join("cal2/screen.csv"))),
        design_columns(&csv)
    );

    // Another seed is another spec: refused in the same directory.
    assert_other_spec_refused(d.path(), &SPEC.replace("seed = 7", "seed = 8"));
}

#[test]
fn bad_screen_tables_are_refused_before_any_run() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("free.toml"), free_cells(2000, 10.0, 200, 200)).unwrap();
    let cases = [
        ("points = 5", "points = 2", "`points` = 2"),
        (
            "design = \"lhs\"",
            "design = \"grid\"",
            "`design` = \"grid\"",
        ),
        (
            "seed = 7",
            "seed = 7\nreplicas = 2",
            "unknown key `replicas`",
        ),
        (
            "values = [\"inherit\", \"redraw\"]",
            "values = [\"inherit\"]",
            "search `model.polarity`: `values` has 1 value(s)",
        ),
        (
            "[screen]",
            "[refine]",
            "categorical `values` are only searched by a screening",
        ),
    ];
    for (i, (from, to, want)) in cases.iter().enumerate() {
        assert_spec_refused(d.path(), i, &SPEC.replace(from, to), want);
    }
}
