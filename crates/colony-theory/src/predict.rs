//! The `colony theory` computation as a function of typed inputs: model choice (delta
//! strip, piecewise growth layer, motile front, 2D disk), Δk·Δx from a measured speed,
//! the motility fit, the phase, and error propagation from P_H, ρ, κ.
//!
//! Everything is computed in simulation units (those of the bulk numbers); the report
//! gives velocities in reduced units σ·k_a (and on request in physical units), like the
//! paper. Its serialization is the `theory.json` document.

use colony_stats::Estimate;
use serde::Serialize;

use crate::error::{Result, TheoryError};
use crate::input::TheoryInput;
use crate::{
    BulkParams, DEFAULT_DX, DeltaStrip, FrontProfile, Motility, Phase, PhaseDecision,
    PhysicalUnits, PiecewiseStrip, ProfileTable, RadialColony, StripFront,
    critical_pressure_piecewise, dk_dx_from_speed, dk_dx_from_speed_finite,
    dk_dx_from_speed_motile, dk_from_speed_piecewise, fit_polarization_profile, front_grid,
    profile_table, steady_size,
};

/// Geometry of the measured run the prediction is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    Strip,
    Colony,
}

/// A measured profile in the front frame (u = x − x0 ≤ 0 inside, increasing), simulation
/// units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    pub u: Vec<f64>,
    pub value: Vec<f64>,
    pub error: Vec<f64>,
}

impl Profile {
    /// How far into the colony the profile reaches (≥ 0).
    pub fn extent(&self) -> f64 {
        -self.u.iter().copied().fold(0.0, f64::min)
    }
}

/// The strip half-width (or colony radius) of a run, and how it was obtained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasuredX0 {
    pub value: f64,
    pub how: String,
}

/// What a run's analysis provides, in simulation units.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredRun {
    pub geometry: Geometry,
    /// Expansion speed (σ/τ) and its error.
    pub speed: Option<(f64, f64)>,
    pub x0: Option<MeasuredX0>,
    /// Normal (strip) or radial (colony) pressure.
    pub p_x: Option<Profile>,
    /// Outward velocity, σ/τ.
    pub v: Option<Profile>,
    pub polarization: Option<Profile>,
}

/// Inputs of [`predict`]. Lengths in σ, velocities in σ/τ (simulation units).
#[derive(Clone, Debug)]
pub struct TheoryRequest {
    pub bulk: TheoryInput,
    /// Name of the bulk point in titles.
    pub label: String,
    pub measured: Option<MeasuredRun>,
    /// Expansion speed and error; overrides the measured one.
    pub speed: Option<(f64, f64)>,
    /// Growth-layer width Δx.
    pub dx: f64,
    /// Surface growth Δk·Δx, instead of inferring it from a speed.
    pub dk_dx: Option<f64>,
    /// Half-width / radius; overrides the measured one.
    pub x0: Option<f64>,
    /// Depth of the predicted profiles; default the measured extent, else 6λ.
    pub depth: Option<f64>,
    /// Points of the predicted profiles.
    pub points: usize,
    pub physical: Option<PhysicalUnits>,
    /// Notes from reading the inputs, put first in the report's notes.
    pub notes: Vec<String>,
}

impl TheoryRequest {
    /// A request with the defaults (Δx = 0.7σ, 401 points) and nothing measured.
    pub fn new(bulk: TheoryInput, label: impl Into<String>) -> Self {
        TheoryRequest {
            bulk,
            label: label.into(),
            measured: None,
            speed: None,
            dx: DEFAULT_DX,
            dk_dx: None,
            x0: None,
            depth: None,
            points: 401,
            physical: None,
            notes: Vec::new(),
        }
    }
}

/// A number with its unit, an error where one is known (no key otherwise), and a note
/// on what it is or where it came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Noted {
    pub value: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<f64>,
    pub unit: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meaning: Option<String>,
}

impl Noted {
    fn plain(value: f64, unit: &str) -> Self {
        Noted {
            value,
            error: None,
            unit: unit.to_string(),
            source: None,
            meaning: None,
        }
    }

    /// The error, 0 when none is known.
    pub fn err_or_zero(&self) -> f64 {
        self.error.map_or(0.0, f64::abs)
    }
}

fn noted(value: f64, error: Option<f64>, unit: &str, meaning: impl Into<String>) -> Noted {
    Noted {
        error,
        meaning: Some(meaning.into()),
        ..Noted::plain(value, unit)
    }
}

fn q(v: f64, e: f64, unit: &str) -> Estimate {
    Estimate::with_unit(v, Some(e), unit)
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BulkDoc {
    pub p_h: Estimate,
    pub rho: Estimate,
    pub kappa: Estimate,
    pub kappa_reduced: Estimate,
    pub gamma: Estimate,
    pub v0: f64,
    pub k_a: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct X0Doc {
    pub value: f64,
    pub unit: &'static str,
    /// "--x0" (given) or "analysis".
    pub from: &'static str,
    pub how: String,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotilityDoc {
    #[serde(rename = "F")]
    pub f: Estimate,
    pub lambda_m: Estimate,
    #[serde(rename = "T")]
    pub t: Estimate,
    pub points: usize,
    pub chi2_reduced: f64,
    pub from: &'static str,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SteadySize {
    pub value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unit: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meaning: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhaseDoc {
    pub phase: String,
    pub name: &'static str,
    pub p_h: f64,
    pub p_h_critical: f64,
    pub p_h_critical_piecewise: f64,
    /// σ·k_a.
    pub large_colony_front_speed: f64,
    pub steady_size: SteadySize,
    pub reason: &'static str,
}

/// Expansion speeds side by side, σ·k_a.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Speeds {
    pub measured: Option<Estimate>,
    pub bulk_part: Noted,
    pub delta: Noted,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub piecewise: Option<Noted>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radial: Option<Noted>,
}

/// The predicted profiles, velocities in σ·k_a (for CSV files and plots).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tables {
    pub delta: ProfileTable,
    pub piecewise: Option<ProfileTable>,
    /// The 2D disk: r, isotropic pressure, hoop stress, and its front table.
    pub radial: Option<RadialTables>,
    /// The model the comparison shows: radial, piecewise, or delta/motile.
    pub main: ProfileTable,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct RadialTables {
    pub r: Vec<f64>,
    pub p: Vec<f64>,
    pub sigma_tt: Vec<f64>,
    pub front: ProfileTable,
}

/// Physical-unit versions of the headline numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicalDoc {
    pub scales: PhysicalScales,
    pub p_h: Estimate,
    pub p_h_critical: Noted,
    pub rho: Estimate,
    pub kappa: Estimate,
    pub gamma: Noted,
    pub lambda: Noted,
    pub speed_scale: Noted,
    pub dk_dx: Noted,
    pub dk: Noted,
    /// Motility speed v0 of a free cell.
    pub v0: Noted,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motility_tension: Option<Estimate>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motility_lambda_m: Option<Estimate>,
    pub speed_theory: Noted,
    pub speed_measured: Option<Estimate>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p_h_3d: Option<Noted>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicalScales {
    pub sigma_m: f64,
    pub inv_ka_s: f64,
    pub epsilon_j: f64,
    pub height_m: Option<f64>,
}

/// The result of [`predict`]; its serialization is the theory JSON (without the file
/// names, which the caller adds).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TheoryReport {
    pub label: String,
    pub geometry: Geometry,
    pub units: &'static str,
    pub bulk: BulkDoc,
    pub lambda: Estimate,
    pub speed_scale: Estimate,
    pub dk_dx: Noted,
    pub dx: Noted,
    pub dk: Noted,
    pub dk_piecewise: Option<Noted>,
    pub x0: Option<X0Doc>,
    pub motility: Option<MotilityDoc>,
    pub phase: PhaseDoc,
    pub speeds: Speeds,
    pub notes: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub physical: Option<PhysicalDoc>,
    /// Which model the main table and `speed_theory` are: radial, piecewise, motile, delta.
    #[serde(skip)]
    pub main_model: &'static str,
    /// Predicted speed of the main model, σ·k_a.
    #[serde(skip)]
    pub speed_theory: f64,
    #[serde(skip)]
    pub tables: Tables,
}

fn input(what: impl Into<String>) -> TheoryError {
    TheoryError::Input(what.into())
}

fn finite(name: &str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(input(format!(
            "{name} came out as {x}: the inputs are outside the theory's range"
        )))
    }
}

/// The bulk numbers with their errors.
struct Bulk<'a>(&'a TheoryInput);

impl Bulk<'_> {
    fn params(&self) -> Result<BulkParams> {
        let b = self.0;
        BulkParams::new(b.p_h, b.rho, b.kappa, b.gamma)
    }
    /// The same with one input moved by δ (for error propagation).
    fn shifted(&self, which: usize, d: f64) -> Result<BulkParams> {
        let b = self.0;
        let (mut p, mut r, mut k) = (b.p_h, b.rho, b.kappa);
        match which {
            0 => p += d,
            1 => r += d,
            _ => k += d,
        }
        BulkParams::new(p, r, k, b.gamma)
    }
    fn errors(&self) -> [f64; 3] {
        let b = self.0;
        [b.p_h_error, b.rho_error, b.kappa_error]
            .map(|e| e.filter(|e| e.is_finite()).map_or(0.0, f64::abs))
    }

    /// f at the central inputs and its error from one-σ shifts of P_H, ρ, κ (and an extra
    /// input with its own error), added in quadrature.
    fn propagate(
        &self,
        extra: (f64, f64),
        f: &dyn Fn(&BulkParams, f64) -> Result<f64>,
    ) -> Result<(f64, f64)> {
        let bp = self.params()?;
        let v = f(&bp, extra.0)?;
        let central = [self.0.p_h, self.0.rho, self.0.kappa];
        let mut var = 0.0;
        for (i, e) in self.errors().into_iter().enumerate() {
            if e > 0.0 {
                // A shift that leaves the domain (ρ or κ ≤ 0) falls back to a smaller one.
                let h = if i == 0 {
                    e
                } else {
                    e.min(0.5 * central[i].abs())
                };
                if let Ok(p) = self.shifted(i, h) {
                    var += (f(&p, extra.0)? - v).powi(2) * (e / h).powi(2);
                }
            }
        }
        if extra.1 > 0.0 {
            var += (f(&bp, extra.0 + extra.1)? - v).powi(2);
        }
        Ok((v, var.sqrt()))
    }
}

/// Error of f(P_H, ρ, κ) propagated from the bulk errors by one-σ shifts (see
/// [`predict`]); exposed for tests and other callers.
pub fn propagate_bulk_error(
    bulk: &TheoryInput,
    f: &dyn Fn(&BulkParams) -> Result<f64>,
) -> Result<(f64, f64)> {
    Bulk(bulk).propagate((0.0, 0.0), &|p, _| f(p))
}

/// Continuum-theory predictions for `r`.
pub fn predict(r: &TheoryRequest) -> Result<TheoryReport> {
    let b = &r.bulk;
    let bulk = Bulk(b);
    let bp = bulk.params()?;
    if !(b.k_a.is_finite() && b.k_a > 0.0) {
        return Err(input(format!(
            "k_a = {} must be > 0 (it sets the reduced time unit)",
            b.k_a
        )));
    }
    if !(b.v0.is_finite() && b.v0 >= 0.0) {
        return Err(input(format!("v0 = {} must be finite and >= 0", b.v0)));
    }
    if !(r.dx.is_finite() && r.dx > 0.0) {
        return Err(input(format!(
            "--dx = {}: the growth-layer width must be > 0 (σ)",
            r.dx
        )));
    }
    if r.points < 2 {
        return Err(input(format!("--points = {}: need at least 2", r.points)));
    }
    let ka = b.k_a;
    let red_v = |v: f64| v / ka;
    let mut notes = r.notes.clone();
    let measured = r.measured.as_ref();
    let radial = measured.is_some_and(|m| m.geometry == Geometry::Colony);
    let speed = r.speed.or(measured.and_then(|m| m.speed));
    let (x0, x0_doc) = match (r.x0, measured.and_then(|m| m.x0.as_ref())) {
        (Some(x), _) => (
            Some(x),
            Some(X0Doc {
                value: x,
                unit: "σ",
                from: "--x0",
                how: "given".into(),
            }),
        ),
        (None, Some(m)) => (
            Some(m.value),
            Some(X0Doc {
                value: m.value,
                unit: "σ",
                from: "analysis",
                how: m.how.clone(),
            }),
        ),
        (None, None) => (None, None),
    };
    if let Some(x) = x0
        && !(x.is_finite() && x > 0.0)
    {
        return Err(input(format!(
            "the half-width / radius x0 = {x} must be > 0 (σ)"
        )));
    }
    let lambda = bp.lambda();
    let s = bp.speed_scale();

    // Motility from the measured polarization profile.
    let mut motility: Option<Motility> = None;
    let mut motility_doc = None;
    if b.v0 > 0.0 {
        match measured.and_then(|m| m.polarization.as_ref()) {
            Some(pol) => {
                let depth = pol.extent().max(1.0);
                let err = (pol.error.iter().all(|e| *e > 0.0)).then_some(pol.error.as_slice());
                match fit_polarization_profile(&bp, b.v0, &pol.u, &pol.value, err, depth) {
                    Ok(f) => {
                        motility = Some(f.motility()?);
                        motility_doc = Some(MotilityDoc {
                            f: q(f.f, f.f_err, "ε/σ³"),
                            lambda_m: q(f.lambda_m, f.lambda_m_err, "σ"),
                            t: q(f.tension, f.tension_err, "ε/σ²"),
                            points: f.n_used,
                            chi2_reduced: f.chi2_reduced,
                            from: "exponential fit F·e^{(x−x0)/λm} to 2ργv0⟨p·outward⟩ of the measured polarization",
                        });
                    }
                    Err(e) => notes.push(format!(
                        "motile (v0 = {}) but the polarization fit failed ({e}); predicting without motility",
                        b.v0
                    )),
                }
            }
            None => notes.push(format!(
                "motile (v0 = {}) but no measured polarization profile: predicting without the motility tension",
                b.v0
            )),
        }
    }

    // Surface growth Δk·Δx: given, or inverted from the measured speed, or none.
    let dk_dx_of = |p: &BulkParams, v: f64| -> Result<f64> {
        Ok(if radial {
            let rad = x0.unwrap_or(50.0 * p.lambda()).min(500.0 * p.lambda());
            v - RadialColony::new(*p, 0.0, rad, motility)?
                .solve(2)?
                .edge_velocity
        } else if let Some(m) = &motility {
            dk_dx_from_speed_motile(p, m, v)?
        } else if let Some(x) = x0 {
            dk_dx_from_speed_finite(p, x, v)?
        } else {
            dk_dx_from_speed(p, v)?
        })
    };
    let (dk_dx, dk_dx_err, dk_dx_source) = match (r.dk_dx, speed) {
        (Some(d), _) => (d, 0.0, "given (--dk-dx)"),
        (None, Some(v)) => {
            let (d, e) = bulk.propagate(v, &dk_dx_of)?;
            (d, e, "from the measured expansion speed")
        }
        (None, None) => {
            notes.push(
                "no measured speed and no --dk-dx: predictions without surface growth (Δk·Δx = 0)"
                    .into(),
            );
            (0.0, 0.0, "none (0)")
        }
    };
    finite("Δk·Δx", dk_dx)?;
    let dk = dk_dx / r.dx;
    // Δk of the piecewise layer that reproduces the measured speed.
    let dk_piecewise = match speed {
        Some((v, e)) if !radial && motility.is_none() => {
            Some(bulk.propagate((v, e), &|p, v| dk_from_speed_piecewise(p, r.dx, x0, v))?)
        }
        _ => None,
    };

    // Models. The default depth is what was measured (the curves end where the data do),
    // else 6λ; never deeper than the half-width.
    let measured_extent = measured
        .and_then(|m| m.p_x.as_ref())
        .map(Profile::extent)
        .filter(|d| *d > 0.0);
    let depth = r
        .depth
        .unwrap_or_else(|| measured_extent.unwrap_or(6.0 * lambda))
        .min(x0.unwrap_or(f64::INFINITY));
    if !(depth.is_finite() && depth > 0.0) {
        return Err(input(format!("--depth = {depth}: must be > 0 (σ)")));
    }
    let grid = front_grid(depth, r.points)?;
    let x0_large = x0.unwrap_or((30.0 * lambda).max(2.0 * depth));
    let delta: Box<dyn FrontProfile> = match (&motility, x0) {
        (Some(m), _) => Box::new(StripFront::motile(bp, dk_dx, *m)?),
        (None, Some(x)) => Box::new(DeltaStrip::new(bp, dk_dx, x)?),
        (None, None) => Box::new(StripFront::non_motile(bp, dk_dx)?),
    };
    let delta_table = profile_table(delta.as_ref(), &grid)?;
    let dk_pw = dk_piecewise.map_or(dk, |d| d.0);
    let piecewise = if motility.is_some() {
        None
    } else if r.dx >= x0_large {
        notes.push(format!(
            "piecewise form skipped: the growth layer Δx = {}σ is not thinner than the half-width x0 = {x0_large}σ",
            r.dx
        ));
        None
    } else {
        Some(PiecewiseStrip::new(bp, dk_pw, r.dx, x0_large)?)
    };
    let piecewise_table = match &piecewise {
        Some(p) => Some(profile_table(p, &grid)?),
        None => None,
    };
    let radial_sol = if radial {
        let rad = x0.ok_or_else(|| input("a colony comparison needs its radius (--x0)"))?;
        Some(RadialColony::new(bp, dk_dx, rad, motility)?.solve(r.points)?)
    } else {
        None
    };

    // Phase and critical pressure (large colony).
    let front = match &motility {
        Some(m) => StripFront::motile(bp, dk_dx, *m)?,
        None => StripFront::non_motile(bp, dk_dx)?,
    };
    let decision: PhaseDecision = front.classify();
    let steady = match steady_size(&bp, dk_dx) {
        Ok(w) => SteadySize {
            value: Some(w),
            unit: Some("σ"),
            meaning: Some("steady full width 2λ·atanh(P_H^C/P_H)"),
            reason: None,
        },
        Err(e) => SteadySize {
            value: None,
            unit: None,
            meaning: None,
            reason: Some(e.to_string()),
        },
    };
    let phase_name = match decision.phase {
        Phase::I => "I: finite size",
        Phase::II => "II: grows without bound under tension",
        Phase::III => "III: grows without bound under pressure",
    };
    // Speeds side by side (σ/τ); errors from P_H, ρ, κ.
    let bulk_part = bulk.propagate((0.0, 0.0), &|p, _| {
        Ok(p.p_h() * p.speed_scale()
            + motility.map_or(0.0, |m| m.effective_tension(p.lambda()) * p.speed_scale()))
    })?;
    let v_delta = delta.front_speed();
    let v_pw = piecewise.as_ref().map(PiecewiseStrip::front_speed);
    let v_radial = radial_sol.as_ref().map(|s| s.front_speed);
    let v_theory = v_radial.or(v_pw).unwrap_or(v_delta);
    for (n, v) in [("delta speed", v_delta), ("theory speed", v_theory)] {
        finite(n, v)?;
    }

    let reduce = |t: &ProfileTable| ProfileTable {
        x_minus_x0: t.x_minus_x0.clone(),
        p_x: t.p_x.clone(),
        v: t.v.iter().map(|v| red_v(*v)).collect(),
    };
    let tables = {
        let delta = reduce(&delta_table);
        let piecewise = piecewise_table.as_ref().map(reduce);
        let radial = radial_sol.as_ref().map(|s| RadialTables {
            r: s.r.clone(),
            p: s.p.clone(),
            sigma_tt: s.sigma_tt.clone(),
            front: reduce(&s.front_table()),
        });
        let main = match (&radial, &piecewise) {
            (Some(r), _) => r.front.clone(),
            (None, Some(p)) => p.clone(),
            (None, None) => delta.clone(),
        };
        Tables {
            delta,
            piecewise,
            radial,
            main,
        }
    };
    let not_finite = [&tables.delta]
        .into_iter()
        .chain(tables.piecewise.as_ref())
        .flat_map(|t| t.p_x.iter().chain(&t.v))
        .any(|x| !x.is_finite());
    if not_finite {
        return Err(input(
            "a predicted profile is not finite: the bulk numbers are outside the theory's range",
        ));
    }
    let main_model = if radial {
        "radial"
    } else if tables.piecewise.is_some() {
        "piecewise"
    } else if motility.is_some() {
        "motile"
    } else {
        "delta"
    };

    let e = bulk.errors();
    let lambda_err = bulk.propagate((0.0, 0.0), &|p, _| Ok(p.lambda()))?.1;
    let s_err = bulk.propagate((0.0, 0.0), &|p, _| Ok(p.speed_scale()))?.1;
    let speeds = Speeds {
        measured: speed.map(|(v, e)| q(red_v(v), red_v(e), "σ·k_a")),
        bulk_part: noted(
            red_v(bulk_part.0),
            Some(red_v(bulk_part.1)),
            "σ·k_a",
            "(P_H + T/(1 + λm/λ))·sqrt(κ/(4ργ)): expansion without surface growth",
        ),
        delta: noted(
            red_v(v_delta),
            None,
            "σ·k_a",
            "v(x0) + Δk·Δx with the delta surface growth (equals the measured speed when Δk·Δx was inferred from it)",
        ),
        piecewise: v_pw.map(|v| {
            noted(
                red_v(v),
                None,
                "σ·k_a",
                format!("growth layer of width Δx = {}σ with Δk = {}/τ", r.dx, dk_pw),
            )
        }),
        radial: v_radial.map(|v| {
            noted(
                red_v(v),
                None,
                "σ·k_a",
                "2D disk of the measured radius, dr0/dt",
            )
        }),
    };
    let p_h_c_pw = critical_pressure_piecewise(&bp, dk, r.dx);
    let physical = match &r.physical {
        Some(pu) => Some(physical(
            pu,
            b,
            lambda,
            s,
            dk_dx,
            dk,
            speed,
            v_theory,
            &decision,
            motility_doc.as_ref(),
        )?),
        None => None,
    };
    Ok(TheoryReport {
        label: r.label.clone(),
        geometry: if radial {
            Geometry::Colony
        } else {
            Geometry::Strip
        },
        units: "simulation units (σ = ε = m = 1, τ) unless marked; reduced: velocities σ·k_a, rates k_a, κ* = κ/k_a",
        bulk: BulkDoc {
            p_h: q(b.p_h, e[0], "ε/σ²"),
            rho: q(b.rho, e[1], "cells/σ²"),
            kappa: q(b.kappa, e[2], "σ²/(ε·τ)"),
            kappa_reduced: q(b.kappa / ka, e[2] / ka, "κ*"),
            gamma: q(b.gamma, 0.0, "ε·τ/σ²"),
            v0: b.v0,
            k_a: ka,
        },
        lambda: q(lambda, lambda_err, "σ"),
        speed_scale: q(red_v(s), red_v(s_err), "σ·k_a per ε/σ²"),
        dk_dx: Noted {
            error: Some(red_v(dk_dx_err)),
            source: Some(dk_dx_source.into()),
            ..Noted::plain(red_v(dk_dx), "σ·k_a")
        },
        dx: Noted::plain(r.dx, "σ"),
        dk: noted(
            dk / ka,
            Some(dk_dx_err / r.dx / ka),
            "k_a",
            "Δk = Δk·Δx / Δx",
        ),
        dk_piecewise: dk_piecewise.map(|(v, e)| {
            noted(
                v / ka,
                Some(e / ka),
                "k_a",
                "Δk of a growth layer of width Δx that gives the measured speed (piecewise form)",
            )
        }),
        x0: x0_doc,
        motility: motility_doc,
        phase: PhaseDoc {
            phase: format!("{:?}", decision.phase),
            name: phase_name,
            p_h: decision.p_h,
            p_h_critical: decision.p_h_c,
            p_h_critical_piecewise: p_h_c_pw,
            large_colony_front_speed: red_v(decision.front_speed),
            steady_size: steady,
            reason: "I if P_H ≤ P_H^C = −Δk·Δx·sqrt(4ργ/κ) − T/(1 + λm/λ), else III if P_H > 0, else II",
        },
        speeds,
        notes,
        physical,
        main_model,
        speed_theory: red_v(v_theory),
        tables,
    })
}

#[allow(clippy::too_many_arguments)]
fn physical(
    pu: &PhysicalUnits,
    b: &TheoryInput,
    lambda: f64,
    s: f64,
    dk_dx: f64,
    dk: f64,
    speed: Option<(f64, f64)>,
    v_theory: f64,
    d: &PhaseDecision,
    motility: Option<&MotilityDoc>,
) -> Result<PhysicalDoc> {
    let ka = b.k_a;
    let stress = |p: f64| pu.stress_2d_n_per_m(p) * 1e3;
    let um_h = |v: f64| pu.velocity_um_per_h(v / ka);
    let err = |e: Option<f64>| e.map_or(0.0, f64::abs);
    let one = Noted::plain;
    Ok(PhysicalDoc {
        scales: PhysicalScales {
            sigma_m: pu.sigma_m(),
            inv_ka_s: pu.inv_ka_s(),
            epsilon_j: pu.epsilon_j(),
            height_m: pu.height_m(),
        },
        p_h: q(stress(b.p_h), stress(err(b.p_h_error)), "mN/m"),
        p_h_critical: one(stress(d.p_h_c), "mN/m"),
        rho: q(
            pu.density_per_m2(b.rho) * 1e-6,
            pu.density_per_m2(err(b.rho_error)) * 1e-6,
            "cells/mm²",
        ),
        kappa: q(
            pu.kappa_m_per_n_s(b.kappa / ka),
            pu.kappa_m_per_n_s(err(b.kappa_error) / ka),
            "m/(N·s)",
        ),
        gamma: one(pu.friction_n_s_per_m(b.gamma * ka), "N·s/m"),
        lambda: one(pu.length_m(lambda) * 1e6, "µm"),
        speed_scale: one(um_h(s) / stress(1.0), "µm/h per mN/m"),
        dk_dx: one(um_h(dk_dx), "µm/h"),
        dk: one(dk / ka / pu.time_h(1.0), "1/h"),
        v0: one(um_h(b.v0), "µm/h"),
        motility_tension: motility.map(|m| q(stress(m.t.value), stress(m.t.err_or_zero()), "mN/m")),
        motility_lambda_m: motility.map(|m| {
            q(
                pu.length_m(m.lambda_m.value) * 1e6,
                pu.length_m(m.lambda_m.err_or_zero()) * 1e6,
                "µm",
            )
        }),
        speed_theory: one(um_h(v_theory), "µm/h"),
        speed_measured: speed.map(|(v, e)| q(um_h(v), um_h(e), "µm/h")),
        p_h_3d: match pu.height_m() {
            Some(_) => Some(one(pu.stress_3d_pa(b.p_h)?, "Pa")),
            None => None,
        },
    })
}
