//! Writing an analysis: one CSV per profile quantity (bin centre, value, error, samples),
//! the traction balance, the time series, `phases.json` with the scalar results and the
//! PNG plots. Files are written whole and renamed into place.

use crate::analysis::Analysis;
use crate::error::{MeasureError, Result};
use crate::options::ProfileKind;
use crate::profile::Row;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub const PHASES: &str = "phases.json";
pub const SERIES: &str = "series.csv";

fn write_file(path: &Path, data: &[u8]) -> Result<()> {
    colony_core::run::write_atomic(path, data).map_err(MeasureError::from)
}

/// Coordinate of a profile's bins: (CSV meaning, plot label).
pub fn coordinate(kind: ProfileKind) -> (&'static str, &'static str) {
    match kind {
        ProfileKind::Lab => ("x: slab centre in the lab frame [σ]", "x [σ]"),
        ProfileKind::Front => (
            "d: distance from the nearest front, positive inside [σ]",
            "x − x0 [σ]",
        ),
        ProfileKind::Radial => ("r: distance from the centre of mass [σ]", "r [σ]"),
    }
}

/// Meaning and unit of each profile quantity.
pub fn describe(q: &str, u: &crate::analysis::Units) -> (String, String) {
    let (what, unit) = match q {
        "rho" => ("cell density ρ", u.density_label.as_str()),
        "sigma_xx" => ("stress σ_xx", u.stress_label.as_str()),
        "sigma_yy" => ("stress σ_yy", u.stress_label.as_str()),
        "sigma_xy_out" => (
            "shear stress σ_xy in the outward frame",
            u.stress_label.as_str(),
        ),
        "sigma_rr" => ("radial stress σ_rr", u.stress_label.as_str()),
        "sigma_tt" => ("hoop stress σ_θθ", u.stress_label.as_str()),
        "sigma_rt" => ("shear stress σ_rθ", u.stress_label.as_str()),
        "P" => ("pressure P = −(σ_11 + σ_22)/2", u.stress_label.as_str()),
        "P_x" => ("normal pressure P_x = −σ_xx", u.stress_label.as_str()),
        "P_r" => ("radial pressure P_r = −σ_rr", u.stress_label.as_str()),
        "v_out" => ("outward velocity ⟨v·n⟩", u.v_label.as_str()),
        "v_r" => ("radial velocity ⟨v_r⟩", u.v_label.as_str()),
        "polarization" => ("polarization ⟨p·n⟩ (n outward)", "1"),
        "division_rate" => ("division rate per cell", u.rate_label.as_str()),
        "apoptosis_rate" => ("apoptosis rate per cell", u.rate_label.as_str()),
        "f_friction" => (
            "friction traction density −γ_b v·n (outward)",
            u.traction_label.as_str(),
        ),
        "f_motility" => (
            "motility traction density γ_b v0 p·n (outward)",
            u.traction_label.as_str(),
        ),
        _ => ("", ""),
    };
    (what.to_string(), unit.to_string())
}

fn rows_csv(rows: &[Row]) -> String {
    let mut s = String::from("bin_centre,value,error,samples\n");
    for r in rows {
        let _ = writeln!(s, "{},{},{},{}", r.centre, r.value, r.error, r.samples);
    }
    s
}

/// Writes everything into `dir`; `extra` is merged into `phases.json` (e.g. the in-run
/// cost). Returns the files written.
pub fn write_analysis(a: &Analysis, dir: &Path, extra: serde_json::Value) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| MeasureError::io(dir, e))?;
    let mut files = Vec::new();
    let mut profiles_doc = serde_json::Map::new();
    let mut warnings = a.warnings.clone();
    let u = &a.ctx.units;
    for (p, bal) in &a.profiles {
        let kind = p.kind.name();
        let mut qdoc = serde_json::Map::new();
        for (q, rows) in &p.quantities {
            let name = format!("{kind}_{q}.csv");
            let path = dir.join(&name);
            write_file(&path, rows_csv(rows).as_bytes())?;
            files.push(path);
            let (what, unit) = describe(q, u);
            qdoc.insert(
                name,
                serde_json::json!({"quantity": what, "unit": unit, "rows": rows.len()}),
            );
        }
        if let Some(b) = bal {
            let name = format!("{kind}_traction_balance.csv");
            let path = dir.join(&name);
            let parts: Vec<&str> = ["virial", "friction", "motility", "hoop", "sum", "deviation"]
                .into_iter()
                .filter(|k| b.parts.contains_key(*k))
                .collect();
            let mut s = String::from("bin_centre");
            for k in &parts {
                let _ = write!(s, ",{k},{k}_error");
            }
            s.push('\n');
            for v in &b.parts["virial"] {
                let row: Option<Vec<&Row>> = parts
                    .iter()
                    .map(|k| b.parts[*k].iter().find(|r| r.centre == v.centre))
                    .collect();
                // All parts come from the same blocks; a bin missing in one is left out.
                let Some(row) = row else { continue };
                let _ = write!(s, "{}", v.centre);
                for r in row {
                    let _ = write!(s, ",{},{}", r.value, r.error);
                }
                s.push('\n');
            }
            write_file(&path, s.as_bytes())?;
            files.push(path);
            qdoc.insert(
                name,
                serde_json::json!({
                    "quantity": "traction balance of the normal pressure: virial P_1 and −∫ of the outward traction \
                                 densities from the edge (friction, motility, and for the colony the hoop term (σ_rr − σ_θθ)/r); \
                                 sum = friction + motility (+ hoop); deviation = virial − sum",
                    "unit": u.stress_label,
                }),
            );
        }
        let (coord, _) = coordinate(p.kind);
        profiles_doc.insert(
            kind.to_string(),
            serde_json::json!({
                "bin_centre": coord,
                "bin_width": p.width,
                "samples": p.samples,
                "blocks": p.blocks,
                "edge_mean": p.edge_mean,
                "rows_left_out": p.rows_left_out,
                "files": qdoc,
            }),
        );
    }
    let series_path = dir.join(SERIES);
    write_file(&series_path, series_csv(a).as_bytes())?;
    files.push(series_path);
    if a.ctx.opts.plots {
        match crate::plots::draw_all(a, dir) {
            Ok((pngs, w)) => {
                files.extend(pngs);
                warnings.extend(w);
            }
            Err(e) => warnings.push(format!("plots: {e}")),
        }
    }
    let mut doc = phases_json(a, profiles_doc, &warnings);
    if let (Some(d), serde_json::Value::Object(x)) = (doc.as_object_mut(), extra) {
        d.extend(x);
    }
    let names: Vec<String> = files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .chain([PHASES.to_string()])
        .collect();
    doc["files"] = serde_json::json!(names);
    let path = dir.join(PHASES);
    let text = serde_json::to_vec_pretty(&doc)
        .map_err(|e| MeasureError::Input(format!("phases.json: {e}")))?;
    write_file(&path, &text)?;
    files.push(path);
    for w in &warnings {
        log::warn!("{w}");
    }
    Ok(files)
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| x.to_string())
}

fn series_csv(a: &Analysis) -> String {
    let mut s = String::from(
        "step,t,cells,boundary_cells,x0_left,x0_right,half_width,r0,com_x,com_y,clusters,largest_cluster_fraction,divisions,apoptoses,\
         boundary_cells_all,edge_roughness,holes,hole_area,hole_cells\n",
    );
    let count = |v: Option<usize>| v.map_or_else(String::new, |x| x.to_string());
    for r in &a.series {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.step,
            r.t,
            r.cells,
            r.boundary_cells,
            opt(r.x0_left),
            opt(r.x0_right),
            opt(r.half_width),
            opt(r.r0),
            r.com[0],
            r.com[1],
            r.clusters,
            r.largest_cluster_fraction,
            r.divisions,
            r.apoptoses,
            r.boundary_cells_all,
            opt(r.edge_roughness),
            count(r.holes),
            opt(r.hole_area),
            count(r.hole_cells)
        );
    }
    s
}

/// What the edge columns mean, with the options used.
fn edge_doc(a: &Analysis) -> serde_json::Value {
    let o = &a.ctx.opts;
    let colony = a.ctx.geometry == crate::options::Geometry::Colony;
    serde_json::json!({
        "boundary_cells": if colony {
            "cells with a particle on the outer contour of the largest cluster (alpha shape)"
        } else {
            "boundary cells by the angular-gap rule (periodic axis: no alpha shape)"
        },
        "boundary_cells_all": format!(
            "cells with a particle whose neighbours within {} σ leave a gap > {}°: outer edge and holes",
            o.boundary_radius, o.boundary_angle
        ),
        "edge_roughness": "rms of the outer-edge cells' distance from the largest cluster's centre of mass over its mean r0",
        "holes": "gaps of the alpha shape inside the outer contour enclosing at least hole_min_area; hole_area (σ²) their total, hole_cells the cells on their contours",
        "edge_link": o.edge_link(),
        "hole_min_area": o.hole_min_area(),
        "measured": colony,
    })
}

fn phases_json(
    a: &Analysis,
    profiles: serde_json::Map<String, serde_json::Value>,
    warnings: &[String],
) -> serde_json::Value {
    let c = &a.ctx;
    let u = &c.units;
    let last = a.series.last();
    let balance: serde_json::Map<String, serde_json::Value> = a
        .profiles
        .iter()
        .filter_map(|(p, b)| b.as_ref().map(|b| (p.kind.name().to_string(), b)))
        .map(|(k, b)| {
            (
                k,
                serde_json::json!({
                    "max_deviation": b.max_deviation,
                    "tension_T": b.tension.map(|(v, e)| serde_json::json!({"value": v, "error": e})),
                }),
            )
        })
        .collect();
    let tension = a
        .profiles
        .iter()
        .filter_map(|(p, b)| b.as_ref().and_then(|b| b.tension).map(|t| (p.kind, t)))
        .next()
        .map(|(k, (v, e))| {
            serde_json::json!({"value": v, "error": e, "unit": u.stress_label, "profile": k.name(),
                "meaning": "motility tension T = ∫ γ_b v0 ρ_p ⟨p·n⟩ from the edge in"})
        });
    serde_json::json!({
        "colony_measure_version": env!("CARGO_PKG_VERSION"),
        "source": a.source,
        "geometry": c.geometry,
        "units": u,
        "options": c.opts,
        "profiles_measured": c.profiles,
        "window": {
            "steps": a.window,
            "t": [c.time_of(a.window[0]), c.time_of(a.window[1])],
            "front_mean": a.front_mean(a.window),
        },
        "fit_window": {
            "steps": a.fit_window,
            "t": [c.time_of(a.fit_window[0]), c.time_of(a.fit_window[1])],
            "points": a.fits.points,
            "front_mean": a.front_mean(a.fit_window),
        },
        "final": last.map(|r| serde_json::json!({
            "step": r.step, "t": r.t, "cells": r.cells, "boundary_cells": r.boundary_cells,
            "x0_left": r.x0_left, "x0_right": r.x0_right, "r0": r.r0,
            "clusters": r.clusters, "largest_cluster_fraction": r.largest_cluster_fraction,
            "boundary_cells_all": r.boundary_cells_all, "edge_roughness": r.edge_roughness,
            "holes": r.holes, "hole_area": r.hole_area, "hole_cells": r.hole_cells,
        })),
        "edge": edge_doc(a),
        "speed": {
            "value": a.fits.speed,
            "left": a.fits.speed_left,
            "right": a.fits.speed_right,
            "unit": u.v_label,
            "meaning": match c.geometry {
                crate::options::Geometry::Strip => "d(half width)/dt of the strip; left and right: outward speed of each front",
                crate::options::Geometry::Colony => "dr0/dt, r0 = mean distance of the outer-edge cells from the largest cluster's centre of mass",
                crate::options::Geometry::Bulk => "no front in a periodic box",
            },
        },
        "retrograde": {
            "value": a.fits.retrograde,
            "unit": u.v_label,
            "meaning": "largest inward (retrograde) flow: −min of the outward velocity profile over well-filled bins; 0 when all flow is outward",
        },
        "alpha": {"value": a.fits.alpha, "meaning": "N ∝ t^α over the fit window"},
        "beta": {"value": a.fits.beta, "meaning": "N_b ∝ N^β over the fit window (colony: N_b = outer-edge cells)"},
        "beta_all": {"value": a.fits.beta_all, "meaning": "N_b,all ∝ N^β with the angular-gap count boundary_cells_all (outer edge and holes)"},
        "growth": {"value": a.fits.growth, "unit": format!("cells per {}", u.time_label)},
        "tension_T": tension,
        "traction_balance": balance,
        "bulk_pressure": a.bulk_pressure,
        "clusters": {
            "largest_fraction_mean": a.fits.largest_cluster_fraction_mean,
            "largest_fraction_min": a.fits.largest_cluster_fraction_min,
            "link": c.opts.cluster_link,
        },
        "phase": a.phase,
        "profiles": profiles,
        "warnings": warnings,
    })
}
