//! The figure definitions at every scale plan into valid sweep directories (every config is
//! checked by the engine's validation), so `quick` and `full` are known to start even
//! though the test suite only runs `test`.

use colony_paper::figure::{self, Scale};
use colony_paper::{Target, Verdict, judge};

#[test]
fn every_scale_plans_valid_configs() {
    for s in Scale::ALL {
        let t = tempfile::tempdir().unwrap();
        for f in colony_paper::figs::all() {
            if !f.implemented() {
                assert!(figure::plan(&f, s, t.path()).is_err());
                continue;
            }
            if !f.has_scale(s) {
                // `paper` covers the 2D colony figures only: the others plan nothing there.
                assert!(figure::plan(&f, s, t.path()).unwrap().is_empty());
                assert_eq!(f.cost(s).0, 0);
                continue;
            }
            let dirs = figure::plan(&f, s, t.path()).unwrap();
            assert!(!dirs.is_empty());
            for d in &dirs {
                colony_sweep::Plan::load(d)
                    .unwrap()
                    .validate_points(d)
                    .unwrap();
            }
            // Planning again keeps everything (rerunning skips what is done).
            assert_eq!(figure::plan(&f, s, t.path()).unwrap(), dirs);
            let (n, ps) = f.cost(s);
            assert!(n > 0 && ps > 0.0);
            assert_eq!(figure::unfinished(&f, s, t.path()).unwrap().len(), n);
        }
    }
    // Larger scales cost more.
    for f in colony_paper::figs::all().iter().filter(|f| f.implemented()) {
        assert!(f.cost(Scale::Test).1 < f.cost(Scale::Quick).1);
        assert!(f.cost(Scale::Quick).1 < f.cost(Scale::Full).1);
    }
}

#[test]
fn contradicting_numbers_disagree() {
    // The claims of the figures, fed numbers that contradict them.
    let tension = Target::Below(0.0);
    assert_eq!(judge(&tension, Some(2.4), Some(0.2)).0, Verdict::Disagrees);
    let t2 = Target::Equals {
        value: 2.0,
        tol: 0.15,
        resolution: 0.3,
    };
    assert_eq!(judge(&t2, Some(1.0), Some(0.05)).0, Verdict::Disagrees);
    let sqrt = Target::Equals {
        value: 0.5,
        tol: 0.05,
        resolution: 0.15,
    };
    assert_eq!(judge(&sqrt, Some(0.9), Some(0.05)).0, Verdict::Disagrees);
    assert_eq!(judge(&sqrt, Some(0.52), Some(0.05)).0, Verdict::Agrees);
    assert_eq!(
        judge(&Target::Fraction { n: 4 }, Some(0.25), None).0,
        Verdict::Disagrees
    );
}

#[test]
fn a_directory_keeps_its_scale() {
    let t = tempfile::tempdir().unwrap();
    figure::claim_dir(t.path(), Scale::Test).unwrap();
    assert!(figure::claim_dir(t.path(), Scale::Quick).is_err());
    assert_eq!(figure::dir_scale(t.path()).unwrap(), Scale::Test);
}

#[test]
fn a_point_no_figure_needs_any_more_stays_planned_and_is_not_run() {
    // A sweep directory planned when a figure had one more point (its definition changed
    // since): re-planning keeps the old point and its results, and nothing needs it.
    let t = tempfile::tempdir().unwrap();
    let f = colony_paper::figs::all()
        .into_iter()
        .find(|f| f.id == "6")
        .unwrap();
    let dirs = figure::plan(&f, Scale::Test, t.path()).unwrap();
    let d = dirs[0].clone();
    let path = d.join("sweep.json");
    let mut plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let pts = plan["points"].as_array_mut().unwrap();
    let mut extra = pts[0].clone();
    extra["name"] = "G99-eps2-v0".into();
    extra["index"] = pts.len().into();
    extra["params"][0]["value"] = 99.0.into();
    pts.push(extra);
    std::fs::write(&path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    let before = figure::unfinished(&f, Scale::Test, t.path()).unwrap().len();
    assert_eq!(figure::plan(&f, Scale::Test, t.path()).unwrap(), dirs);
    let p = colony_sweep::Plan::load(&d).unwrap();
    assert!(p.points.iter().any(|p| p.name == "G99-eps2-v0"));
    assert_eq!(
        figure::unfinished(&f, Scale::Test, t.path()).unwrap().len(),
        before
    );
}

#[test]
fn a_figure_preset_reaches_every_run_config_and_given_keys_still_win() {
    use colony_core::{Config, Preset};
    use colony_paper::figure::with_preset;
    let base = "[run]\nseed = 1\n[model]\nG = 12.0\n";
    let c = Config::from_toml_str(&with_preset(base, Preset::V0_1)).unwrap();
    assert_eq!(c.model.preset, Preset::V0_1);
    assert_eq!(c.model.g, 12.0, "a key the base gives overrides the preset");
    assert_eq!(
        c.model.gamma_b, 0.01,
        "a key it leaves out comes from the preset"
    );
    let c = Config::from_toml_str(&with_preset("[run]\nseed = 1\n", Preset::V0_1)).unwrap();
    assert_eq!(c.model.preset, Preset::V0_1);
    let mut f = colony_paper::find("1e").unwrap();
    f.preset = Some((Preset::V0_1, "test"));
    for g in f.groups(colony_paper::Scale::Test) {
        let c = Config::from_toml_str(&g.base).unwrap();
        assert_eq!(c.model.preset, Preset::V0_1, "group {}", g.name);
    }
    assert!(f.preset_note().contains("v0.1"));
}
