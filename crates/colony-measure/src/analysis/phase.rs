//! The growth phase (MODEL.md section 8) of an analysis: decided at face value from the
//! fits and the bulk pressure, then marked uncertain when the run is too short.

use super::*;

fn est_json(e: &Option<Estimate>) -> serde_json::Value {
    serde_json::to_value(e).unwrap_or(serde_json::Value::Null)
}

/// The rule stated in phases.json next to the run length it was applied to.
pub const PHASE_RULE: &str = "a phase counts (uncertain: false) only when the run lasted at least \
min_phase_duration t·k_a and its fit window spans at least a quarter of that; extinction always counts, \
and so does growth (II, III) or scattering (IV) in a run stopped at run.max_cells whose fit window spans \
at least 0.25 t·k_a (it outgrew the size its config allows, which no finite colony of that config reaches)";

/// The growth phase (MODEL.md section 8) with the numbers it was decided from; marked
/// uncertain when the run is too short for it to count ([`PHASE_RULE`]).
pub fn classify(
    ctx: &Context,
    fits: &Fits,
    bulk: Option<&BulkPressure>,
    series: &[SeriesRow],
    fit_window: [u64; 2],
) -> Phase {
    let mut ph = classify_at_face_value(ctx, fits, bulk, series);
    let ka = ctx.params.dt * ctx.params.k_a;
    let run_ka = series.last().map_or(0.0, |r| r.step as f64 * ka);
    let last = series.last().map_or(0, |r| r.step);
    let fit_ka = (fit_window[1].min(last).saturating_sub(fit_window[0])) as f64 * ka;
    let min = ctx.opts.min_phase_duration;
    ph.numbers["run_duration_t_ka"] = serde_json::json!(run_ka);
    ph.numbers["fit_window_t_ka"] = serde_json::json!(fit_ka);
    ph.numbers["min_phase_duration_t_ka"] = serde_json::json!(min);
    ph.numbers["phase_rule"] = serde_json::json!(PHASE_RULE);
    let extinct = series.last().is_some_and(|r| r.cells == 0);
    let capped = ctx
        .opts
        .run_max_cells
        .zip(series.last())
        .is_some_and(|(m, r)| r.cells as u64 > m);
    ph.numbers["stopped_at_max_cells"] = serde_json::json!(capped);
    let outgrew = capped && fit_ka >= 0.25 && ph.phase.as_deref().is_some_and(|p| p != "I");
    let short = ka > 0.0 && (run_ka < min || fit_ka < 0.25 * min);
    if ph.phase.is_some() && short && !extinct && !outgrew {
        ph.uncertain = true;
        ph.reason.push_str(&format!(
            "; uncertain: the run lasted {run_ka:.2} t·k_a with a fit window of {fit_ka:.2}, \
             shorter than the {min} t·k_a (and a quarter of it) a phase needs to count"
        ));
    }
    ph
}

/// A decided phase: its number ("I" to "IV"), name and why.
fn decided(
    phase: &str,
    name: &str,
    reason: String,
    uncertain: bool,
    numbers: serde_json::Value,
) -> Phase {
    Phase {
        phase: Some(phase.into()),
        name: name.into(),
        reason,
        uncertain,
        numbers,
    }
}

fn classify_at_face_value(
    ctx: &Context,
    fits: &Fits,
    bulk: Option<&BulkPressure>,
    series: &[SeriesRow],
) -> Phase {
    let o = &ctx.opts;
    let mut numbers = serde_json::json!({
        "largest_cluster_fraction_mean": fits.largest_cluster_fraction_mean,
        "largest_cluster_fraction_min": fits.largest_cluster_fraction_min,
        "scattered_fraction_threshold": o.scattered_fraction,
        "growth_dN_dt": est_json(&fits.growth),
        "N_mean": fits.n_mean,
        "finite_growth_threshold": o.finite_growth,
        "alpha": est_json(&fits.alpha),
        "bulk_pressure": bulk,
        "fit_points": fits.points,
    });
    let undecided = |reason: String, numbers: serde_json::Value| Phase {
        phase: None,
        name: "undecided".into(),
        reason,
        uncertain: true,
        numbers,
    };
    if ctx.geometry == Geometry::Bulk {
        return undecided(
            "a periodic box has no free edge: phases apply to strips and colonies".into(),
            numbers,
        );
    }
    if series.last().is_some_and(|r| r.cells == 0) {
        return decided("I", "finite", "the colony died out".into(), false, numbers);
    }
    let (Some(fmean), Some(growth), Some(nmean)) = (
        fits.largest_cluster_fraction_mean,
        fits.growth.as_ref(),
        fits.n_mean,
    ) else {
        return undecided(
            format!(
                "the fit window holds {} time-series point(s): too few to fit N(t)",
                fits.points
            ),
            numbers,
        );
    };
    if fmean < o.scattered_fraction {
        let reason = format!(
            "the largest cluster holds on average {:.1}% of the cells, below {:.0}%",
            100.0 * fmean,
            100.0 * o.scattered_fraction
        );
        let uncertain = (fmean - o.scattered_fraction).abs() < 0.02;
        return decided("IV", "scattered", reason, uncertain, numbers);
    }
    let rel = growth.value / nmean;
    // `finite_growth` is per t·k_a; the fit's rate is per the output time unit (τ in
    // simulation units), so the threshold is converted before the two are compared.
    let k_a = ctx.params.k_a;
    let threshold = if k_a > 0.0 {
        o.finite_growth * k_a / ctx.units.time_scale
    } else {
        o.finite_growth
    };
    let tl = &ctx.units.time_label;
    numbers["relative_growth_rate"] = serde_json::json!(rel);
    numbers["relative_growth_threshold"] = serde_json::json!(threshold);
    let significant = growth.error.is_none_or(|e| growth.value > 3.0 * e);
    if rel < threshold || !significant {
        // The reason names the rule that decided: a rate above the threshold whose error
        // is too large is "not established", not "stopped".
        let reason = if rel < threshold {
            format!(
                "N stopped growing: dN/dt / N = {rel:.4} per {tl}, below the threshold {threshold:.4}{}",
                if significant {
                    ""
                } else {
                    ", and dN/dt is not 3 errors above zero"
                }
            )
        } else {
            format!(
                "growth is not established: dN/dt = {:.4} ± {:.4} cells per {tl} is not 3 errors above zero (dN/dt / N = {rel:.4} per {tl}, above the threshold {threshold:.4})",
                growth.value,
                growth.error.unwrap_or(0.0)
            )
        };
        let uncertain = growth
            .error
            .is_some_and(|e| (growth.value - threshold * nmean).abs() < 2.0 * e);
        return decided("I", "finite", reason, uncertain, numbers);
    }
    let Some(b) = bulk else {
        return undecided(
            "the colony grows, but no front or radial profile gives the bulk pressure to tell II from III".into(),
            numbers,
        );
    };
    let uncertain = b.value.abs() < 2.0 * b.error;
    let (ph, name) = if b.value < 0.0 {
        ("II", "growing under tension")
    } else {
        ("III", "growing under pressure")
    };
    let reason = format!(
        "N grows (dN/dt / N = {rel:.4} per {}) and the bulk pressure is {:.4} ± {:.4} {} ({}){}",
        ctx.units.time_label,
        b.value,
        b.error,
        ctx.units.stress_label,
        b.region,
        if uncertain {
            "; uncertain: the sign is within 2 errors of zero"
        } else {
            ""
        }
    );
    decided(ph, name, reason, uncertain, numbers)
}

#[cfg(test)]
mod phase_rule_tests {
    use super::*;

    /// The context of a strip analysed with `opts`.
    fn strip(opts: MeasureOptions) -> Context {
        let params = colony_core::Config::default().params().unwrap();
        Context::new(params, opts, &colony_core::geometry::SimBox::strip(15.0)).unwrap()
    }

    /// The phase of a strip growing by `growth` at N = 600 over `rows`, with a tensile
    /// bulk (II at face value).
    fn phase_of_growth(
        ctx: &Context,
        growth: Estimate,
        rows: &[SeriesRow],
        window: [u64; 2],
    ) -> Phase {
        let fits = Fits {
            growth: Some(growth),
            n_mean: Some(600.0),
            largest_cluster_fraction_mean: Some(1.0),
            largest_cluster_fraction_min: Some(1.0),
            points: 11,
            ..Default::default()
        };
        let bulk = BulkPressure {
            value: -1.0,
            error: 0.1,
            region: "test".into(),
        };
        classify(ctx, &fits, Some(&bulk), rows, window)
    }

    /// A strip growing from 300 cells at 1e5 steps per t·k_a, to `last_step`, ending
    /// with `end_cells`.
    fn phase_of(last_step: u64, end_cells: usize, max_cells: u64) -> Phase {
        let ctx = strip(MeasureOptions {
            run_max_cells: Some(max_cells),
            ..Default::default()
        });
        let rows: Vec<SeriesRow> = (0..=10)
            .map(|k| {
                let step = last_step * k / 10;
                SeriesRow {
                    step,
                    t: ctx.time_of(step),
                    cells: 300 + (end_cells - 300) * k as usize / 10,
                    boundary_cells: 30,
                    x0_left: None,
                    x0_right: None,
                    half_width: None,
                    r0: None,
                    com: [0.0; 2],
                    clusters: 1,
                    largest_cluster_fraction: 1.0,
                    divisions: 0,
                    apoptoses: 0,
                    boundary_cells_all: 30,
                    edge_roughness: None,
                    holes: None,
                    hole_area: None,
                    hole_cells: None,
                }
            })
            .collect();
        let growth = Estimate::new(500.0, Some(5.0));
        phase_of_growth(&ctx, growth, &rows, [last_step / 2, last_step])
    }

    /// The phase of a long strip with the given dN/dt ± error at N = 600, in `units`.
    fn phase_with_growth(v: f64, e: f64, units: crate::options::OutputUnits) -> Phase {
        let ctx = strip(MeasureOptions {
            units,
            ..Default::default()
        });
        phase_of_growth(&ctx, Estimate::new(v, Some(e)), &[], [250_000, 500_000])
    }

    #[test]
    fn the_finite_phase_says_which_rule_decided_in_the_output_units() {
        use crate::options::OutputUnits;
        // 1.0 per t·k_a, but its error is larger than a third of it: not established.
        let p = phase_with_growth(600.0, 300.0, OutputUnits::Reduced);
        assert_eq!(p.phase.as_deref(), Some("I"));
        assert!(!p.reason.contains("stopped growing"), "{}", p.reason);
        assert!(
            p.reason.starts_with("growth is not established: dN/dt = 600.0000 ± 300.0000 cells per t·k_a is not 3 errors above zero (dN/dt / N = 1.0000 per t·k_a, above the threshold 0.0200)"),
            "{}",
            p.reason
        );
        // Below the threshold of 0.02 per t·k_a.
        let p = phase_with_growth(6.0, 0.1, OutputUnits::Reduced);
        assert!(
            p.reason.starts_with(
                "N stopped growing: dN/dt / N = 0.0100 per t·k_a, below the threshold 0.0200"
            ),
            "{}",
            p.reason
        );
        // The same growth of 1 per t·k_a in simulation units is k_a = 0.01 per τ: growing,
        // as the threshold is 0.02·k_a per τ (compared raw, 0.01 < 0.02 would call it I).
        let p = phase_with_growth(6.0, 0.1, OutputUnits::Simulation);
        assert_eq!(p.phase.as_deref(), Some("II"), "{}", p.reason);
        assert_eq!(p.numbers["relative_growth_threshold"], 0.0002);
    }

    #[test]
    fn a_short_run_is_uncertain_unless_it_outgrew_max_cells() {
        // 1.6 t·k_a, fit window 0.8: short.
        let p = phase_of(160_000, 900, 1080);
        assert_eq!(p.phase.as_deref(), Some("II"));
        assert!(p.uncertain, "{}", p.reason);
        // The same run stopped past max_cells counts.
        let p = phase_of(160_000, 1081, 1080);
        assert!(!p.uncertain, "{}", p.reason);
        assert_eq!(p.numbers["stopped_at_max_cells"], true);
        // ... but not with a fit window under 0.25 t·k_a.
        let p = phase_of(40_000, 1081, 1080);
        assert!(p.uncertain, "{}", p.reason);
        // A long run counts without it.
        let p = phase_of(500_000, 900, 1080);
        assert!(!p.uncertain, "{}", p.reason);
    }
}
