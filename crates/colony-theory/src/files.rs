//! The files of `colony theory`: bulk.json and a run's analysis directory read into the
//! typed inputs of [`crate::predict()`] (with notes for what is missing), and the outputs
//! written from its report (profile CSVs, the comparison figure, the physical-unit CSV).
//!
//! Messages name the file and what to do; the CSV writer is the caller's (the project
//! writes atomically), so this crate needs no engine.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::compare::{ComparisonCurve, ComparisonFigure, MeasuredProfile};
use crate::error::{Result, TheoryError};
use crate::input::{BulkFile, RunParams, TheoryInput};
use crate::predict::{Geometry, MeasuredRun, TheoryReport, TheoryRequest};
use crate::{PhasesFile, write_csv};

fn input(m: String) -> TheoryError {
    TheoryError::Input(m)
}

/// The bulk numbers of a bulk.json, with its label and the simulation parameters they
/// were measured at.
#[derive(Debug, Clone)]
pub struct BulkNumbers {
    pub input: TheoryInput,
    pub label: String,
    pub params: Option<RunParams>,
}

/// The `theory_input` entries that must be numbers.
const NUMBERS: [&str; 9] = [
    "p_h",
    "p_h_error",
    "rho",
    "rho_error",
    "kappa",
    "kappa_error",
    "gamma",
    "v0",
    "k_a",
];

/// Parses the text of bulk.json (`name` is its path, for messages).
pub fn parse_bulk(text: &str, name: &str) -> Result<BulkNumbers> {
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| input(format!("{name} is not valid JSON: {e}")))?;
    // A theory_input entry that is there but not a number is named with what it holds.
    if let Some(t) = v.get("theory_input").and_then(|t| t.as_object()) {
        for (k, x) in t.iter().filter(|(k, _)| NUMBERS.contains(&k.as_str())) {
            if !x.as_f64().is_some_and(f64::is_finite) {
                return Err(input(format!(
                    "{name}: `theory_input.{k}` = {x} is not a finite number"
                )));
            }
        }
    }
    let f: BulkFile =
        serde_json::from_value(v).map_err(|e| input(format!("{name} is not a bulk.json: {e}")))?;
    let ti = f
        .theory_input()
        .map_err(|e| input(format!("{name}: {e}")))?;
    Ok(BulkNumbers {
        input: ti,
        label: f.label.clone().unwrap_or_else(|| "bulk".into()),
        params: f.params_simulation_units,
    })
}

/// Reads bulk.json.
pub fn read_bulk(path: &Path) -> Result<BulkNumbers> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        input(format!(
            "cannot read the bulk numbers {}: {e}",
            path.display()
        ))
    })?;
    parse_bulk(&text, &path.display().to_string())
}

/// Reads an analysis directory (phases.json and the profile CSVs it names) into the
/// measured run in simulation units; notes the profiles it could not use.
pub fn read_analysis(dir: &Path, k_a: f64, notes: &mut Vec<String>) -> Result<MeasuredRun> {
    let phases = dir.join("phases.json");
    let text = std::fs::read_to_string(&phases).map_err(|e| {
        input(format!(
            "{} is not an analysis directory (no readable phases.json; run `colony analyze RUN` first): {e}",
            dir.display()
        ))
    })?;
    let v: PhasesFile = serde_json::from_str(&text)
        .map_err(|e| input(format!("{} is not a phases.json: {e}", phases.display())))?;
    let (mut m, folding) = v.measured_run(&phases.display().to_string(), k_a, notes)?;
    for (field, name) in folding.files() {
        let path = dir.join(name);
        if !path.exists() || !folding.placeable() {
            notes.push(format!("{} not found: not compared", path.display()));
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(|e| input(e.to_string()))?;
        let p = folding
            .fold(field, &text)
            .map_err(|e| input(format!("{}: {e}", path.display())))?;
        if p.u.is_empty() {
            notes.push(format!("{}: no rows", path.display()));
            continue;
        }
        m.set_profile(field, p);
    }
    Ok(m)
}

/// Notes where the analysed run (its summary.json beside the analysis directory) was made
/// at other parameters than the bulk numbers; nothing when either is unknown.
pub fn check_run_matches(analysis: &Path, bulk: Option<&RunParams>, notes: &mut Vec<String>) {
    #[derive(Deserialize)]
    struct Summary {
        params_simulation_units: Option<RunParams>,
    }
    let Some(run) = analysis.parent().map(|d| d.join("summary.json")) else {
        return;
    };
    let Some(b) = bulk else { return };
    let Some(r) = std::fs::read_to_string(&run)
        .ok()
        .and_then(|t| serde_json::from_str::<Summary>(&t).ok())
        .and_then(|s| s.params_simulation_units)
    else {
        return;
    };
    for (k, a, b) in r.differences(b) {
        notes.push(format!(
            "the run ({}) has {k} = {a} but the bulk numbers were measured at {k} = {b}",
            run.display()
        ));
    }
}

/// Writes `bytes` to a path; the message of a failure names the file.
pub type Writer<'a> = dyn FnMut(&Path, &[u8]) -> std::result::Result<(), String> + 'a;

fn write_table(
    write: &mut Writer<'_>,
    path: &Path,
    headers: &[&str],
    cols: &[&[f64]],
) -> Result<()> {
    let mut buf = Vec::new();
    write_csv(&mut buf, headers, cols)?;
    write(path, &buf).map_err(input)
}

/// Writes the outputs of a prediction into `out`: theory_profile.csv (reduced units),
/// theory_radial.csv for a colony, comparison.png, and theory_profile_physical.csv with
/// physical units; returns them in that order.
pub fn write_outputs(
    out: &Path,
    req: &TheoryRequest,
    rep: &TheoryReport,
    write: &mut Writer<'_>,
) -> Result<Vec<PathBuf>> {
    let t = &rep.tables;
    let ka = req.bulk.k_a;
    let mut headers = vec!["x_minus_x0", "p_x_delta", "v_delta"];
    let mut cols: Vec<&[f64]> = vec![&t.delta.x_minus_x0, &t.delta.p_x, &t.delta.v];
    if let Some(p) = &t.piecewise {
        headers.extend(["p_x_piecewise", "v_piecewise"]);
        cols.extend([p.p_x.as_slice(), p.v.as_slice()]);
    }
    let csv_path = out.join("theory_profile.csv");
    write_table(write, &csv_path, &headers, &cols)?;
    let mut files = vec![csv_path];
    if let Some(r) = &t.radial {
        let p = out.join("theory_radial.csv");
        write_table(
            write,
            &p,
            &["x_minus_x0", "r", "p", "p_r", "sigma_tt", "v_r"],
            &[
                &r.front.x_minus_x0,
                &r.r,
                &r.p,
                &r.front.p_x,
                &r.sigma_tt,
                &r.front.v,
            ],
        )?;
        files.push(p);
    }

    // Comparison figure: measured solid with band, theory dashed, velocity dotted.
    let radial = rep.geometry == Geometry::Colony;
    let measured = req.measured.as_ref();
    let meas_p = measured.and_then(|m| m.p_x.as_ref());
    // The measured velocity is drawn only where it was sampled at the pressure's bins.
    let meas_v = measured.and_then(|m| m.velocity_reduced(ka));
    let title = match rep.main_model {
        "piecewise" => format!(
            "theory (growth layer Δx = {}σ) vs simulation — {}",
            req.dx, rep.label
        ),
        m => format!("theory ({m}) vs simulation — {}", rep.label),
    };
    let (xl, pl, vl) = if radial {
        ("r − r0 [σ]", "P_r [ε/σ²]", "v_r [σ·k_a]")
    } else {
        ("x − x0 [σ]", "P_x [ε/σ²]", "v [σ·k_a]")
    };
    let speed_measured = rep
        .speeds
        .measured
        .as_ref()
        .map(|s| (s.value, s.err_or_zero()));
    let mut fig = ComparisonFigure::new(title)
        .labels(xl, pl, vl)
        .speed_name(if radial { "dr0/dt" } else { "dx0/dt" })
        .curve(ComparisonCurve {
            label: &rep.label,
            theory: &t.main,
            measured: meas_p.map(|p| MeasuredProfile {
                x_minus_x0: &p.u,
                p_x: &p.value,
                p_x_err: Some(&p.error),
                v: meas_v.as_ref().map(|v| v.0.as_slice()),
                v_err: meas_v.as_ref().map(|v| v.1.as_slice()),
            }),
            speed_theory: rep.speed_theory,
            speed_measured,
        });
    if rep.main_model != "delta" && rep.main_model != "motile" {
        fig = fig.curve(ComparisonCurve {
            label: "delta form",
            theory: &t.delta,
            measured: None,
            speed_theory: rep.speeds.delta.value,
            speed_measured: None,
        });
    }
    let png = out.join("comparison.png");
    fig.save_png(&png)
        .map_err(|e| input(format!("drawing {}: {e}", png.display())))?;
    files.push(png);

    if let Some(pu) = &req.physical {
        let csv = out.join("theory_profile_physical.csv");
        let [x, p, v] = t.main.physical_columns(pu);
        write_table(
            write,
            &csv,
            &["x_minus_x0_um", "p_x_mN_per_m", "v_um_per_h"],
            &[&x, &p, &v],
        )?;
        files.push(csv);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bulk_json(extra: &str) -> String {
        format!(
            r#"{{"label": "eps2", "theory_input": {{"p_h": -2.0, "rho": 0.6, "kappa": 0.0034,
            "gamma": 22.36, "v0": 0.0, "k_a": 0.01{extra}}}}}"#
        )
    }

    #[test]
    fn bulk_numbers_parse_and_bad_entries_are_named() {
        let b = parse_bulk(&bulk_json(""), "b.json").unwrap();
        assert_eq!(b.label, "eps2");
        assert_eq!((b.input.p_h, b.input.k_a), (-2.0, 0.01));
        assert!(b.params.is_none());
        let e = parse_bulk(&bulk_json(r#", "rho_error": "x""#), "b.json").unwrap_err();
        assert_eq!(
            e.to_string(),
            "b.json: `theory_input.rho_error` = \"x\" is not a finite number"
        );
        let e = parse_bulk("{", "b.json").unwrap_err();
        assert!(
            e.to_string().starts_with("b.json is not valid JSON: "),
            "{e}"
        );
        let e = parse_bulk(r#"{"theory_input": {"p_h": 1.0}}"#, "b.json").unwrap_err();
        assert!(
            e.to_string().contains("b.json: missing `theory_input.rho`"),
            "{e}"
        );
    }

    #[test]
    fn an_analysis_directory_needs_its_phases_json() {
        let d = tempfile::tempdir().unwrap();
        let mut notes = Vec::new();
        let e = read_analysis(d.path(), 0.01, &mut notes).unwrap_err();
        assert!(e.to_string().contains("no readable phases.json"), "{e}");
        std::fs::write(d.path().join("phases.json"), "[]").unwrap();
        let e = read_analysis(d.path(), 0.01, &mut notes).unwrap_err();
        assert!(e.to_string().contains("is not a phases.json"), "{e}");
    }

    #[test]
    fn a_run_at_other_parameters_is_noted() {
        let d = tempfile::tempdir().unwrap();
        let analysis = d.path().join("analysis");
        std::fs::create_dir(&analysis).unwrap();
        let params = |g: f64| -> RunParams {
            serde_json::from_value(serde_json::json!({"g": g, "epsilon": 2.0})).unwrap()
        };
        let mut notes = Vec::new();
        // No summary.json: nothing to compare.
        check_run_matches(&analysis, Some(&params(16.4)), &mut notes);
        assert!(notes.is_empty());
        std::fs::write(
            d.path().join("summary.json"),
            r#"{"params_simulation_units": {"g": 20.0, "epsilon": 2.0}}"#,
        )
        .unwrap();
        check_run_matches(&analysis, Some(&params(20.0)), &mut notes);
        assert!(notes.is_empty(), "{notes:?}");
        check_run_matches(&analysis, Some(&params(16.4)), &mut notes);
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(notes[0].contains("g = 20 but the bulk numbers were measured at g = 16.4"));
    }
}
