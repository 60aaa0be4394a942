//! Fig. 4: motile strips: polarization, pressure against the motile theory, traction
//! balance, and the tension T against v0 and G.

use super::fig5::{fig5_bulk_v0, fig5_v0};
use super::pipeline::*;
use super::*;
use crate::data::Run;
use crate::error::{PaperError, Result};
use crate::figure::{Eval, Group, Scale};
use crate::fit;
use crate::verdict::Target;
use colony_plot::{LinePlot, LineStyle, Series, palette};

/// v0* of the T(v0) sweep (Fig. 5a's, so the runs are shared) and G* of the T(G) sweep.
fn fig4_g(s: Scale) -> Vec<f64> {
    match s {
        Scale::Test => vec![8.6, 11.4, 14.2],
        Scale::Quick | Scale::Paper => vec![8.6, 11.4, 14.2, 17.0],
        Scale::Full => vec![8.6, 10.0, 11.4, 12.8, 14.2, 15.6, 17.0],
    }
}

/// The v0* at which T(G) is taken: one of Fig. 5a's values at every scale.
fn fig4_v0_for_g(_: Scale) -> f64 {
    60.0
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    let mut p = along_v0(11.4, 1.0, &fig5_v0(s));
    let other_g: Vec<f64> = fig4_g(s).into_iter().filter(|&g| !is(g, 11.4)).collect();
    p.extend(along_g(&other_g, 1.0, fig4_v0_for_g(s)));
    // The motile theory of Fig. 4b needs the bulk numbers: Fig. 5b's bulk runs (shared).
    strips_and_bulk(s, p, along_v0(11.4, 1.0, &fig5_bulk_v0(s)), false)
}

/// The motile-front theory (MODEL.md's motile strip) of one strip from its bulk run: F and
/// λm fitted to the measured polarization, Δk·Δx from the measured speed, P_x over the
/// distance d from the front. Returns (d, P_x, note).
fn motile_theory(strip: &Run, bulk: &Run, win0: f64) -> Result<(Vec<f64>, Vec<f64>, String)> {
    use colony_theory::predict::Profile;
    use colony_theory::{Geometry, MeasuredRun, MeasuredX0, TheoryRequest, predict};
    let bf: colony_theory::BulkFile = serde_json::from_value(bulk.bulk()?)
        .map_err(|e| PaperError::dir(&bulk.dir, format!("bulk.json: {e}")))?;
    let input = bf
        .theory_input()
        .map_err(|e| PaperError::dir(&bulk.dir, e))?;
    let k_a = input.k_a;
    // Strip profiles are over the distance d from the front (positive inside): u = −d.
    let front = |file: &str| -> Result<Profile> {
        let rows = strip.profile(file)?;
        let mut p = Profile::default();
        for r in rows.iter().rev() {
            p.u.push(-r[0]);
            p.value.push(r[1]);
            p.error.push(r[2]);
        }
        Ok(p)
    };
    let speed = strip
        .estimate(&["speed", "value"])?
        .map(|(v, e)| (v * k_a, e * k_a));
    let x0 = mean_half_width(strip, win0)?;
    let mut req = TheoryRequest::new(input, strip.name.clone());
    req.measured = Some(MeasuredRun {
        geometry: Geometry::Strip,
        speed,
        x0: x0.map(|value| MeasuredX0 {
            value,
            how: "mean half width after the start-up transient".into(),
        }),
        p_x: Some(front("front_P_x.csv")?),
        v: None,
        polarization: Some(front("front_polarization.csv")?),
    });
    let rep = predict(&req)?;
    let m = rep.motility.as_ref().ok_or_else(|| {
        PaperError::dir(
            &strip.dir,
            format!(
                "the polarization fit gave no motility: {}",
                rep.notes.join("; ")
            ),
        )
    })?;
    let t = &rep.tables.main;
    // Increasing d (the table runs from inside out to the front).
    let mut rows: Vec<(f64, f64)> = t
        .x_minus_x0
        .iter()
        .zip(&t.p_x)
        .map(|(u, p)| (-u, *p))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (d, px): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
    let note = format!(
        "F = {:.3} ± {:.3} ε/σ³, λm = {:.2} ± {:.2} σ, T = {:.3} ± {:.3} ε/σ² (polarization fit χ²/dof {:.2})",
        m.f.value,
        m.f.error.unwrap_or(f64::NAN),
        m.lambda_m.value,
        m.lambda_m.error.unwrap_or(f64::NAN),
        m.t.value,
        m.t.error.unwrap_or(f64::NAN),
        m.chi2_reduced
    );
    Ok((d, px, note))
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let points = e.group("strips")?.points.clone();
    let vfix = fig4_v0_for_g(e.rec.scale);
    let mut pol = LinePlot::new("Fig. 4a: polarization ⟨p·n⟩ against the distance from the front")
        .x_label("distance from the front, positive inside [σ]")
        .y_label("polarization ⟨p·n⟩");
    let mut pres = LinePlot::new(
        "Fig. 4b: pressure P_x of motile strips (solid) and the motile theory (dashed)",
    )
    .x_label("distance from the front, positive inside [σ]")
    .y_label("P_x [ε/σ²]")
    .hline(0.0, None);
    let win0 = strip_size(e.rec.scale).win0;
    let bulk_names: Vec<String> = e
        .group("bulk")?
        .points
        .iter()
        .map(|p| p.name.clone())
        .collect();
    let mut chi = (0.0, 0usize);
    // T against v0* at G* = 11.4 and against G* at v0* = vfix.
    let (mut tv, mut tg) = (Xye::default(), Xye::default());
    let mut k = 0;
    for p in &points {
        let run = e.run("strips", &p.name)?;
        let t = run.estimate(&["tension_T"])?;
        if is(gp(p), 11.4) {
            if let Some(t) = t {
                tv.push(vp(p), t);
            }
            if vp(p) > 0.0 {
                let c = palette(k);
                let label = format!("v0* = {}", vp(p));
                let pz = Xye::of(&run.profile("front_polarization.csv")?);
                pol = pol.series(pz.band(label.clone()).color(c));
                let px_m = Xye::of(&run.profile("front_P_x.csv")?);
                let depth = px_m.x.iter().copied().fold(0.0, f64::max);
                pres = pres.series(px_m.band(label).color(c));
                if bulk_names.contains(&p.name) {
                    match motile_theory(&run, &e.run("bulk", &p.name)?, win0) {
                        Ok((d, px, note)) => {
                            // χ² per bin of the measured P_x about the theory (linear
                            // interpolation on its fine grid).
                            let Xye { x, y, err } = &px_m;
                            for ((xi, yi), ei) in x.iter().zip(y).zip(err) {
                                if let (true, Some(t)) = (*ei > 0.0, interp(&d, &px, *xi)) {
                                    chi.0 += ((yi - t) / ei).powi(2);
                                    chi.1 += 1;
                                }
                            }
                            // The theory only over the measured depth.
                            let (d, px): (Vec<f64>, Vec<f64>) =
                                d.into_iter().zip(px).filter(|(d, _)| *d <= depth).unzip();
                            pres = pres
                                .series(Series::new("", d, px).style(LineStyle::Dashed).color(c));
                            e.note(format!(
                                "Fig. 4b, v0* = {}: motile theory with {note}",
                                vp(p)
                            ));
                        }
                        Err(err) => {
                            e.note(format!("Fig. 4b, v0* = {}: no motile theory: {err}", vp(p)))
                        }
                    }
                }
                k += 1;
            }
        }
        if is(vp(p), vfix)
            && let Some(t) = t
        {
            tg.push(gp(p), t);
        }
    }
    if k > 0 {
        pol.save_png(e.plot_path("fig4a_polarization.png"))?;
        pres.save_png(e.plot_path("fig4b_pressure.png"))?;
    }
    let mean = (chi.1 > 0).then(|| chi.0 / chi.1 as f64);
    claim_chi2(
        e,
        "motile_theory_profile",
        "χ² per bin of measured P_x about the motile theory (G* = 11.4, motile points with bulk runs)",
        mean,
        chi.1,
    );
    // Friction and motility parts of the traction balance at the largest v0 whose strip
    // measured one (a scattering strip stopped at max_cells before its window has none).
    let balance = points
        .iter()
        .rev()
        .filter(|p| is(gp(p), 11.4))
        .find_map(|p| {
            let r = e.run("strips", &p.name).ok()?;
            let t = crate::data::Table::read(
                &r.dir.join("analysis").join("front_traction_balance.csv"),
            )
            .ok()?;
            t.col("virial")?
                .iter()
                .any(|x| x.is_finite())
                .then_some((vp(p), t))
        });
    if let Some((v0, tb)) = balance
        && let (Some(x), Some(vir), Some(fr), Some(mo)) = (
            tb.col("bin_centre"),
            tb.col("virial"),
            tb.col("friction"),
            tb.col("motility"),
        )
    {
        LinePlot::new(format!(
            "Fig. 4c: traction balance at G* = 11.4, v0* = {v0}: friction and motility parts"
        ))
        .x_label("distance from the front, positive inside [σ]")
        .y_label("[ε/σ²]")
        .series(Series::new("virial P_x", x.clone(), vir))
        .series(Series::new("friction part", x.clone(), fr).style(LineStyle::Dashed))
        .series(Series::new("motility part", x, mo).style(LineStyle::Dotted))
        .hline(0.0, None)
        .save_png(e.plot_path("fig4c_traction.png"))?;
    }
    let pos: Vec<(f64, f64)> =
        tv.x.iter()
            .zip(&tv.y)
            .filter(|(a, b)| **a > 0.0 && **b > 0.0)
            .map(|(a, b)| (*a, *b))
            .collect();
    let (px, py): (Vec<f64>, Vec<f64>) = pos.into_iter().unzip();
    let pl = if px.len() >= 3 {
        fit::power_law(&px, &py)
    } else {
        None
    };
    e.claim_est(
        "T_quadratic_v0",
        "exponent of T ∝ v0^p at G* = 11.4 (ε* = 1)",
        pl,
        Target::equals(2.0, 0.2, 0.4),
    );
    let mut rows: Vec<Vec<f64>> = tv
        .rows()
        .into_iter()
        .map(|r| [vec![11.4], r].concat())
        .collect();
    rows.extend(tg.rows().into_iter().map(|r| vec![r[0], vfix, r[1], r[2]]));
    let fv = Fitted::new(e, None, "strips", tv, 2, "quadratic fit");
    sweep_plot(
        "Fig. 4d: motility tension T against v0* (G* = 11.4, ε* = 1)",
        "v0*",
        "T [ε/σ²]",
        &[fv],
    )
    .save_png(e.plot_path("fig4d_T_v0.png"))?;
    let what = format!("T against G* at v0* = {vfix}");
    let fg = Fitted::new(
        e,
        Some(("T_linear_G", &what)),
        "strips",
        tg,
        1,
        "linear fit",
    );
    sweep_plot(
        &format!("Fig. 4e: motility tension T against G* (v0* = {vfix}, ε* = 1)"),
        "G*",
        "T [ε/σ²]",
        &[fg],
    )
    .save_png(e.plot_path("fig4e_T_G.png"))?;
    e.table("fig4_tension.csv", "G,v0,T,T_err", &rows)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &std::path::Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    /// Fig. 4b's motile theory from a strip's files and a bulk.json: the polarization's
    /// decay length is fitted back, and P_x comes out over increasing depth.
    #[test]
    fn the_motile_theory_reads_a_strip_and_its_bulk_numbers() {
        let t = tempfile::tempdir().unwrap();
        let (sd, bd) = (t.path().join("strip"), t.path().join("bulk"));
        write(&sd.join("summary.json"), "{}");
        write(&bd.join("summary.json"), "{}");
        write(
            &bd.join("bulk").join("bulk.json"),
            r#"{"theory_input": {"p_h": -1.0, "p_h_error": 0.05, "rho": 0.6, "rho_error": 0.003,
                "kappa": 0.0034, "kappa_error": 0.0004, "gamma": 22.36, "k_a": 0.01, "v0": 0.6}}"#,
        );
        let a = sd.join("analysis");
        let (mut pol, mut px) = (
            String::from("bin_centre,value,error\n"),
            String::from("bin_centre,value,error\n"),
        );
        for i in 0..40 {
            let d = 0.5 + i as f64;
            pol.push_str(&format!("{d},{},0.01\n", 0.4 * (-d / 5.0).exp()));
            px.push_str(&format!("{d},{},0.1\n", (-d / 4.7).exp() - 1.0));
        }
        write(&a.join("front_polarization.csv"), &pol);
        write(&a.join("front_P_x.csv"), &px);
        write(
            &a.join("phases.json"),
            r#"{"speed": {"value": {"value": 5.0, "error": 0.3}}}"#,
        );
        write(
            &a.join("series.csv"),
            "t,half_width\n0.5,30\n1.5,40\n2.5,50\n",
        );
        let (strip, bulk) = (Run::load("s", &sd).unwrap(), Run::load("b", &bd).unwrap());
        let (d, p, note) = motile_theory(&strip, &bulk, 1.0).unwrap();
        assert!(d.windows(2).all(|w| w[0] <= w[1]), "depth increasing");
        assert!(p.iter().all(|x| x.is_finite()) && p.len() > 10);
        // λm fitted back from the exp(−d/5) polarization.
        let lm: f64 = note
            .split("λm = ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap();
        assert!((lm - 5.0).abs() < 0.2, "{note}");
        // At the front P_x = 0, deep inside it tends to P_H (plus the motility tension).
        let front = interp(&d, &p, 0.0).unwrap();
        assert!(front.abs() < 1e-6, "{front}");
    }
}
