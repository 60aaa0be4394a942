//! `colony calibrate` end to end on a problem with a known answer: free two-particle cells
//! (no adhesion, no growth, no events) whose centres diffuse with D = k_BT/(2γ_b). The
//! search must recover the γ_b that gives the target D from runs alone.

mod common;
use common::{
    assert_other_spec_refused, assert_spec_refused, colony_in as colony, free_cells, stdout_ok,
    write,
};

const SPEC: &str = r#"
name = "free-diffusion"
[search]
"model.gamma_b" = { min = 0.2, max = 5.0, log = true, grid = 4 }
[refine]
rounds = 2
points = 2
replicas = 2
[[target]]
name = "diffusion"
base = "free.toml"
observable = "diffusion"
value = 0.04          # k_BT/(2γ_b) = 0.04 at γ_b = 1.25
factor = 1.1
"#;

#[test]
fn recovers_the_friction_of_a_known_diffusion_constant() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "free.toml", &free_cells(20000, 25.0, 500, 1000));
    std::fs::write(d.path().join("spec.toml"), SPEC).unwrap();
    let out = stdout_ok(
        &["calibrate", "spec.toml", "--out", "cal", "--quiet"],
        d.path(),
    );
    assert!(out.contains("every target met"), "{out}");

    let j: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.path().join("cal/calibration.json")).unwrap(),
    )
    .unwrap();
    let p = &j["result"]["parameters"][0];
    let g = p["value"].as_f64().unwrap();
    let truth = 1.25;
    assert!(
        (g / truth - 1.0).abs() < 0.15,
        "best γ_b = {g}, the answer is {truth}"
    );
    let (lo, hi) = (
        p["compatible"][0].as_f64().unwrap(),
        p["compatible"][1].as_f64().unwrap(),
    );
    assert!(lo <= g && g <= hi, "{lo} <= {g} <= {hi}");
    // The compatible range is a tolerance region of the target (factor 1.1 on D ∝ 1/γ_b):
    // it must reach to within that factor of the answer and not span the whole search.
    assert!(
        lo < truth * 1.1 && hi > truth / 1.1,
        "[{lo}, {hi}] misses {truth}"
    );
    assert!(hi / lo < 2.0, "[{lo}, {hi}] is no constraint");
    // The grid spans 25× in γ_b; the refinement must not need many more runs than the grid.
    let runs = j["result"]["runs"].as_u64().unwrap();
    assert!(runs <= 10, "{runs} runs");
    let t = &j["result"]["targets"][0];
    assert_eq!(t["met"], true);
    assert!(
        t["runs"].as_u64().unwrap() >= 2,
        "the best point has replicas"
    );
    for f in [
        "points.csv",
        "plots/diffusion__gamma_b.png",
        "state.json",
        "spec.toml",
    ] {
        assert!(d.path().join("cal").join(f).exists(), "{f}");
    }

    // Again: nothing to run, the same answer.
    let before = std::fs::read_dir(d.path().join("cal/targets/diffusion/points"))
        .unwrap()
        .count();
    let o2 = colony(
        &["calibrate", "spec.toml", "--out", "cal", "--quiet"],
        d.path(),
    );
    assert!(o2.status.success());
    let after = std::fs::read_dir(d.path().join("cal/targets/diffusion/points"))
        .unwrap()
        .count();
    assert_eq!(before, after);
    let j2: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.path().join("cal/calibration.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(j2["result"]["parameters"], j["result"]["parameters"]);

    // Another spec into the same directory is refused, naming the reason.
    assert_other_spec_refused(d.path(), &SPEC.replace("factor = 1.1", "factor = 1.2"));
}

#[test]
fn bad_specs_name_the_key_and_what_is_allowed() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "free.toml", &free_cells(20000, 25.0, 500, 1000));
    let cases = [
        ("stray = 1\n", "unknown key `stray`"),
        (
            "[search]\n\"model.nope\" = { min = 0, max = 1 }\n",
            "search `model.nope`: not a config parameter",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 0, max = 1, log = true }\n",
            "a log-scaled range needs min > 0",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 2, max = 1 }\n",
            "need finite min < max",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n",
            "no [[target]]",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n[[target]]\nbase = \"free.toml\"\nobservable = \"speed\"\n",
            "no goal",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n[[target]]\nbase = \"free.toml\"\nobservable = \"speed\"\nphase = \"II\"\n",
            "a `phase` goal needs observable = \"phase\"",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n[[target]]\nbase = \"free.toml\"\nobservable = \"speed\"\nvalue = 1.0\nfactor = 0.5\n",
            "need factor > 1",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n[[target]]\nbase = \"free.toml\"\nset = { \"model.gamma_b\" = 1.0 }\nobservable = \"speed\"\nrange = [0, 1]\n",
            "`model.gamma_b` is searched; it cannot also be set",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2, grid = 30 }\n\"model.kBT\" = { min = 0.1, max = 2, grid = 30 }\n[[target]]\nbase = \"free.toml\"\nobservable = \"speed\"\nrange = [0, 1]\n",
            "the first-round grid has 900 points",
        ),
        (
            "[search]\n\"model.gamma_b\" = { min = 1, max = 2 }\n[[target]]\nbase = \"missing.toml\"\nobservable = \"speed\"\nrange = [0, 1]\n",
            "base config",
        ),
    ];
    for (i, (spec, want)) in cases.iter().enumerate() {
        assert_spec_refused(d.path(), i, spec, want);
    }
}
