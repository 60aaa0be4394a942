use super::search::OPTIONAL_KEYS;
use super::*;

/// One searched parameter, for the specs that test another section.
const KNOB: &str = "[search]\n\"model.gamma_b\" = { min = 0.01, max = 1 }\n";
const TARGET: &str = "[[target]]\nbase = {}\nobservable = \"speed\"\nrange = [0, 1]\n";

fn parse(text: &str) -> Result<CalSpec> {
    CalSpec::parse(text, Path::new("."), "test.toml", "test")
}

fn refused(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn keys_whose_default_is_absent_can_be_searched() {
    for key in OPTIONAL_KEYS {
        let s = parse(&format!(
            "[search]\n\"{key}\" = {{ min = 1.5, max = 2.0, grid = 2 }}\n{TARGET}"
        ))
        .unwrap();
        assert_eq!(s.params[0].path, key);
    }
}

#[test]
fn a_screening_spec_reads_its_design_and_categorical_knobs() {
    let s = parse(&format!(
        "[search]\n\"model.gamma_b\" = {{ min = 0.01, max = 1, log = true, grid = 50 }}\n\
         \"model.r_c\" = {{ min = 1.15, max = 1.4, grid = 50 }}\n\
         \"model.polarity\" = {{ values = [\"inherit\", \"redraw\"] }}\n\
         [screen]\ndesign = \"lhs\"\npoints = 8\nseed = 5\n{TARGET}"
    ))
    .unwrap();
    // `grid` is ignored: 50·50·2 grid points would be refused in a calibration.
    assert_eq!(
        s.screen,
        Some(Screen {
            design: "lhs".into(),
            points: 8,
            seed: 5
        })
    );
    let p = s
        .params
        .iter()
        .find(|p| p.path == "model.polarity")
        .unwrap();
    assert!(p.is_categorical());
    assert_eq!((p.min, p.max), (0.0, 1.0));
    assert_eq!(p.config_value(1.0), toml::Value::String("redraw".into()));
    assert_eq!(p.label(0.0), "inherit");
    assert_eq!(p.value(0.4), 0.0);
    assert_eq!(p.value(0.6), 1.0);
    let d = parse(&format!(
        "[search]\n\"model.gamma_b\" = {{ min = 0.01, max = 1 }}\n[screen]\n{TARGET}"
    ))
    .unwrap();
    assert_eq!(d.screen.unwrap().points, 24);
}

#[test]
fn bad_screening_specs_name_the_field() {
    let cases = [
        (
            format!("{KNOB}[screen]\npoints = 8\nrepeats = 2\n{TARGET}"),
            "[screen]: unknown key `repeats` (allowed: design, points, seed)",
        ),
        (
            format!("{KNOB}[screen]\npoints = 3\n{TARGET}"),
            "[screen]: `points` = 3: must be an integer in 4..=",
        ),
        (
            format!("{KNOB}[screen]\npoints = 0\n{TARGET}"),
            "[screen]: `points` = 0",
        ),
        (
            format!("{KNOB}[screen]\ndesign = \"sobol\"\n{TARGET}"),
            "[screen]: `design` = \"sobol\": the only design is \"lhs\"",
        ),
        (
            format!("{KNOB}[screen]\nseed = -1\n{TARGET}"),
            "[screen]: `seed` = -1",
        ),
        (
            format!("screen = 3\n{KNOB}{TARGET}"),
            "[screen]: must be a table",
        ),
        (
            format!(
                "[search]\n\"model.polarity\" = {{ values = [\"inherit\"] }}\n[screen]\n{TARGET}"
            ),
            "search `model.polarity`: `values` has 1 value(s): a categorical parameter needs at least 2",
        ),
        (
            format!(
                "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"inherit\"] }}\n[screen]\n{TARGET}"
            ),
            "search `model.polarity`: `values`: \"inherit\" is given twice",
        ),
        (
            format!("[search]\n\"model.polarity\" = {{ values = [1, 2] }}\n[screen]\n{TARGET}"),
            "search `model.polarity`: `values`: 1 is not a string",
        ),
        (
            format!(
                "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"redraw\"], grid = 2 }}\n[screen]\n{TARGET}"
            ),
            "search `model.polarity`: unknown key `grid` next to `values`",
        ),
        (
            format!(
                "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"sideways\"] }}\n[screen]\n{TARGET}"
            ),
            "search `model.polarity` = \"sideways\": config:",
        ),
        (
            format!(
                "[search]\n\"model.polarity\" = {{ values = [\"inherit\", \"redraw\"] }}\n{TARGET}"
            ),
            "search `model.polarity`: categorical `values` are only searched by a screening ([screen])",
        ),
    ];
    for (text, want) in &cases {
        let e = refused(text);
        assert!(e.contains(want), "`{e}` lacks `{want}`");
    }
}
#[test]
fn bad_goals_keys_and_rounds_are_refused_before_any_run() {
    let t = |goal: &str| format!("{KNOB}[[target]]\nbase = {{}}\n{goal}\n");
    let cases = [
        (
            t("observable = \"sped\"\nrange = [0, 1]"),
            "observable = \"sped\" is unknown (did you mean `speed`?)",
        ),
        (
            t("observable = \"velocity\"\nrange = [0, 1]"),
            "observable = \"velocity\" is unknown: give one of speed",
        ),
        (t("observable = \"phases.speed\"\nrange = [0, 1]"), ""),
        (t("observable = \"final_N\"\nrange = [0, 1]"), ""),
        (
            t("observable = \"speed\"\nvalue = nan\ntolerance = 0.1"),
            "`value` = NaN: must be a finite number",
        ),
        (
            t("observable = \"speed\"\nvalue = 1\ntolerance = inf"),
            "`tolerance` = inf: must be a finite number",
        ),
        (
            t("observable = \"speed\"\nvalue = 1\ntolerance = -0.1"),
            "tolerance = -0.1: must be > 0",
        ),
        (
            t("observable = \"speed\"\nvalue = 1\nfactor = inf"),
            "`factor` = inf: must be a finite number",
        ),
        (
            t("observable = \"speed\"\nrange = [0, inf]"),
            "both ends must be finite",
        ),
        (
            t("observable = \"speed\"\nrange = [nan, 1]"),
            "both ends must be finite",
        ),
        (
            t("observable = \"speed\"\nrange = [0, 1]\ntolerance = nan"),
            "`tolerance` = NaN",
        ),
        (
            t("observable = \"speed\"\nrange = [0, 1]\nweight = inf"),
            "`weight` = inf",
        ),
        (
            format!("{KNOB}[refine]\npoints = 0\n{TARGET}"),
            "[refine]: `points` = 0: must be an integer in 1..=100",
        ),
        (
            format!("{KNOB}[refine]\nreplicas = 0\n{TARGET}"),
            "[refine]: `replicas` = 0",
        ),
        (
            format!("{KNOB}[refine]\nrounds = 0\n{TARGET}"),
            "[refine]: `rounds` = 0",
        ),
        (
            format!("[search]\n\"run.max_cells\" = {{ min = 100, max = 1000 }}\n{TARGET}"),
            "search `run.max_cells`: an integer key (default",
        ),
        (
            format!("[search]\n\"model.polarity\" = {{ min = 0, max = 1 }}\n{TARGET}"),
            "search `model.polarity`: a string key",
        ),
    ];
    for (text, want) in &cases {
        if want.is_empty() {
            parse(text).unwrap_or_else(|e| panic!("refused: {e}\n{text}"));
            continue;
        }
        let e = refused(text);
        assert!(e.contains(want), "`{e}` lacks `{want}`");
    }
}

#[test]
fn unknown_keys_and_sections_that_are_no_tables_name_what_is_allowed() {
    let physical = "[physical]\nsigma = \"20um\"\ninv_ka = \"120h\"\nepsilon = \"2e-12J\"\n";
    let cases = [
        (
            format!("stray = 1\n{KNOB}{TARGET}"),
            "unknown key `stray` (allowed: name, threads, search, set, refine, screen, physical, target)",
        ),
        (
            format!("[search]\n\"model.gamma_b\" = {{ min = 0.01, max = 1, steps = 2 }}\n{TARGET}"),
            "search `model.gamma_b`: unknown key `steps` (allowed: min, max, log, grid)",
        ),
        (
            format!("{KNOB}[refine]\nsteps = 2\n{TARGET}"),
            "[refine]: unknown key `steps` (allowed: rounds, points, replicas)",
        ),
        (
            format!("refine = 2\n{KNOB}{TARGET}"),
            "[refine]: must be a table",
        ),
        (
            format!("{KNOB}{physical}mass = \"1kg\"\n{TARGET}"),
            "[physical]: unknown key `mass` (allowed: sigma, inv_ka, epsilon)",
        ),
        (
            format!("physical = \"SI\"\n{KNOB}{TARGET}"),
            "[physical]: must be a table",
        ),
        (
            format!("{KNOB}{TARGET}wieght = 2\n"),
            "target `target0`: unknown key `wieght` (allowed: name, base, set, observable, error, value, tolerance, factor, range, phase, weight, profile, reference, x_unit, y_unit)",
        ),
        (
            format!("{KNOB}{TARGET}weight = nan\n"),
            "target `target0`: `weight` = NaN: must be a finite number",
        ),
    ];
    for (text, want) in cases {
        let got = refused(&text);
        assert!(got.contains(want), "{got}\n  does not say\n{want}");
    }
}
