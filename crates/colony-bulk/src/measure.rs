//! The measurement of MODEL.md §9 for one or several parameter points:
//!
//! 1. fixed area: a filled periodic box relaxes until division balances apoptosis; the
//!    end of the relaxation is found by MSER on the block means of N and P; after it, the
//!    block-averaged virial pressure is P_H and the density ρ_H;
//! 2. growth: barostat runs at imposed pressures around P_H start from the relaxed state,
//!    relax again and count divisions and apoptoses: k(P) per run;
//! 3. fit: k = κ(P_H − P) by weighted least squares in the measured pressures; the zero
//!    crossing is the second P_H; λ = (ρκγ_b)^(−1/2) and the scales the theory uses.

use crate::error::{BulkError, Result};
use crate::options::{BulkOptions, Estimator, PointSpec, fixed_area_config, min_box_length};
use crate::runner::{Block, Cost, EarlyStop, ProgressFn, Runner};
use crate::stats::{self, BlockMean, LineFit};
use colony_core::config::BarostatConfig;
use colony_core::{Config, Params, Simulation, State, init};
use serde::Serialize;

/// A number with its standard error and unit (the shared [`colony_stats::Estimate`]).
/// `error` is `None` only where no error can be estimated (too few blocks); values are
/// always finite.
pub use colony_stats::Estimate as Quantity;

fn from_mean(b: &BlockMean, unit: &str) -> Option<Quantity> {
    b.mean
        .is_finite()
        .then(|| Quantity::with_unit(b.mean, b.error, unit))
}

pub const U_P: &str = "ε/σ² (2D stress)";
pub const U_RHO: &str = "cells/σ²";
pub const U_RATE: &str = "1/τ";
pub const U_KAPPA: &str = "σ²/(ε·τ)";
pub const U_LEN: &str = "σ";
pub const U_V: &str = "σ/τ";
pub const U_GAMMA: &str = "ε·τ/σ² (= m/τ)";

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    Ok,
    /// Stopped before its planned length (e.g. grew past max_growth); what it measured is used.
    StoppedEarly,
    /// Failed; its partial numbers are reported but not used.
    Failed,
    /// Not run because an earlier stage failed.
    Skipped,
}

/// Drift of N over the averaging window, in cells per 1/k_a, with its naive error.
#[derive(Clone, Debug, Serialize)]
pub struct Drift {
    pub cells_per_t_ka: f64,
    pub error: f64,
    pub relative_over_window: f64,
}

/// The averaging window of a run: [start, end] in t·k_a from the run's start and the
/// blocks in it (written as the run's `window_t_ka` and `window_blocks`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Window {
    #[serde(rename = "window_t_ka")]
    pub t_ka: [f64; 2],
    #[serde(rename = "window_blocks")]
    pub blocks: usize,
}

impl Window {
    /// The window of the blocks `w` that follow the first `skipped` blocks of `block`
    /// t·k_a each.
    fn after(skipped: usize, block: f64, w: &[Block]) -> Self {
        let start = skipped as f64 * block;
        Window {
            t_ka: [start, w.last().map_or(start, |b| b.t_ka)],
            blocks: w.len(),
        }
    }
}

/// Stage 1: the fixed-area run.
#[derive(Clone, Debug, Serialize)]
pub struct Homeostatic {
    pub status: RunStatus,
    pub message: Option<String>,
    pub relaxed: bool,
    /// Start of the averaging window found by MSER (t·k_a from the start).
    pub relaxed_at_t_ka: Option<f64>,
    #[serde(flatten)]
    pub window: Window,
    pub p_h: Option<Quantity>,
    pub rho_h: Option<Quantity>,
    pub cells: Option<Quantity>,
    pub area: f64,
    /// (D − A)/∫N dt over the window: zero within error in a steady state.
    pub k_net: Option<Quantity>,
    pub drift: Option<Drift>,
    pub error_blocks_pressure: usize,
    pub cost: Cost,
    #[serde(skip)]
    pub blocks: Vec<Block>,
}

/// Stage 2: one barostat run.
#[derive(Clone, Debug, Serialize)]
pub struct GrowthRun {
    pub index: usize,
    /// Imposed pressure P0 (ε/σ²).
    pub p0: f64,
    /// P0 − P_H(fixed area) when the run was placed by an offset.
    pub offset: Option<f64>,
    pub seed: u32,
    pub status: RunStatus,
    pub message: Option<String>,
    pub used_in_fit: bool,
    #[serde(flatten)]
    pub window: Window,
    /// Measured mean virial pressure ⟨P⟩ (what the fit uses).
    pub pressure: Option<Quantity>,
    /// Expected ⟨P⟩ − P0 of the Berendsen barostat: c·Var(P)/2 with c = β_TΔt/t_P and
    /// Var(P) of the single-step virial (from the discrete scaling), plus k·t_P/β_T (a
    /// growing box needs P0 − P < 0 on average).
    pub barostat_offset_expected: Option<f64>,
    pub density: Option<Quantity>,
    /// k by the chosen estimator (what the fit uses).
    pub k: Option<Quantity>,
    pub k_counted: Option<Quantity>,
    pub k_divisions: Option<Quantity>,
    pub divisions: u64,
    pub apoptoses: u64,
    /// ∫N dt over the window (cells·τ).
    pub cell_time: f64,
    pub cells_start: usize,
    pub cells_end: usize,
    pub area_start: f64,
    pub area_end: f64,
    pub cost: Cost,
    #[serde(skip)]
    pub blocks: Vec<Block>,
}

/// Stage 3: the linear fit k = κ(P_H − P).
#[derive(Clone, Debug, Serialize)]
pub struct GrowthFit {
    pub kappa: Quantity,
    pub kappa_reduced: Quantity,
    /// Zero crossing of the fit: the second estimate of P_H.
    pub p_h: Quantity,
    pub points: usize,
    pub chi2: f64,
    pub dof: usize,
    /// The covariance was scaled by χ²/dof > 1.
    pub errors_scaled_by_chi2: bool,
    /// Fitted k at the fixed-area P_H, with the P_H error propagated: zero within error
    /// when the two estimates agree.
    pub k_at_p_h: Option<Quantity>,
    /// The raw line k = a + b·(P − x_ref).
    pub line: LineFit,
}

/// Derived numbers for the continuum theory (simulation units, reduced in `_reduced`).
#[derive(Clone, Debug, Serialize)]
pub struct Derived {
    /// Screening length λ = (ρκγ_b)^(−1/2).
    pub lambda: Quantity,
    /// Speed scale s = sqrt(κ/(4ργ_b)), so the bulk part of the front speed is P_H·s.
    pub speed_scale: Quantity,
    pub speed_scale_reduced: Quantity,
    /// P_H·s: front speed of a large strip without surface growth.
    pub bulk_front_speed: Quantity,
    pub bulk_front_speed_reduced: Quantity,
    /// Friction coefficient per area 2ρ_Hγ_b (two particles per cell).
    pub friction_density: Quantity,
    /// γ_b (simulation) and γ_b* = γ_b·k_a.
    pub gamma: Quantity,
    pub gamma_reduced: Quantity,
    /// P_H(fixed area) − P_H(zero crossing) and how many combined errors that is.
    pub p_h_difference: Quantity,
    pub p_h_difference_sigmas: Option<f64>,
    pub note: &'static str,
}

/// The numbers `colony theory` reads (simulation units): the theory's own input type,
/// so bulk.json is written by the type that reads it.
pub use colony_theory::TheoryInput;

#[derive(Clone, Debug, Serialize)]
pub struct PointResult {
    pub label: String,
    pub spec: PointSpec,
    /// "ok": all numbers measured; "partial": some missing (see `problems`); "failed":
    /// not even P_H.
    pub status: String,
    pub problems: Vec<String>,
    pub warnings: Vec<String>,
    pub seed: u32,
    pub config: Config,
    pub params_simulation_units: Option<Params>,
    pub homeostatic: Homeostatic,
    pub growth: Vec<GrowthRun>,
    pub fit: Option<GrowthFit>,
    pub derived: Option<Derived>,
    pub theory_input: Option<TheoryInput>,
    pub cost: Cost,
}

/// Seed of growth run `i`: distinct from the fixed-area run and from each other, so the
/// runs' errors are independent.
pub fn growth_seed(seed: u32, i: usize) -> u32 {
    seed.wrapping_add(0x9E37_79B9u32.wrapping_mul(i as u32 + 1))
}

fn blocks_needed(t: f64, block: f64) -> usize {
    (t / block - 1e-9).ceil().max(0.0) as usize
}

/// State and parameters after the fixed-area run, the start of every growth run.
pub struct Relaxed {
    pub state: State,
    pub params: Params,
    /// What ran it (`run.backend`); the growth runs use the same.
    pub backend: colony_core::config::BackendKind,
}

fn empty_homeostatic(status: RunStatus, message: String) -> Homeostatic {
    Homeostatic {
        status,
        message: Some(message),
        relaxed: false,
        relaxed_at_t_ka: None,
        window: Window::default(),
        p_h: None,
        rho_h: None,
        cells: None,
        area: 0.0,
        k_net: None,
        drift: None,
        error_blocks_pressure: 0,
        cost: Cost::default(),
        blocks: Vec::new(),
    }
}

/// Stage 1 for one point; never loses what it measured: on failure the result carries
/// the partial averages and the message.
pub fn homeostatic(
    cfg: &Config,
    o: &BulkOptions,
    name: &str,
    progress: ProgressFn,
) -> (Homeostatic, Option<Relaxed>) {
    match homeostatic_inner(cfg, o, name, progress) {
        Ok(r) => r,
        Err(e) => (empty_homeostatic(RunStatus::Failed, e.to_string()), None),
    }
}

fn homeostatic_inner(
    cfg: &Config,
    o: &BulkOptions,
    name: &str,
    progress: ProgressFn,
) -> Result<(Homeostatic, Option<Relaxed>)> {
    o.validate(cfg)?;
    let c = fixed_area_config(cfg, o);
    let p = c.params()?;
    let st = init::initial_state(&c, &p)?;
    let sim = Simulation::with_kind(p.clone(), st, cfg.run.backend)?;
    let mut r = Runner::new(
        sim,
        format!("fixed-area run of {name}"),
        o,
        o.block_steps(&c),
        min_box_length(&c),
        progress,
    );
    let nb_meas = blocks_needed(o.measure, o.block);
    let nb_relax_min = blocks_needed(o.relax_min, o.block);
    let nb_max = blocks_needed(o.relax_max + o.measure, o.block);
    // Re-test for relaxation every quarter of a measuring window.
    let chunk = (nb_meas / 4).max(5);
    let mut failure = None;
    let mut relaxed_at = None;
    loop {
        let n = r.blocks.len();
        let target = if n == 0 {
            nb_relax_min + nb_meas
        } else {
            n + chunk
        }
        .min(nb_max);
        if let Err(e) = r.run_blocks(target - n) {
            failure = Some(e);
            break;
        }
        let n = r.blocks.len();
        let d_lim = n - nb_meas.min(n);
        let cells: Vec<f64> = r.blocks.iter().map(|b| b.cells_mean).collect();
        let pres: Vec<f64> = r.blocks.iter().map(|b| b.pressure).collect();
        let tn = stats::mser(&cells, d_lim);
        let tp = stats::mser(&pres, d_lim);
        if !tn.at_limit && !tp.at_limit {
            relaxed_at = Some(tn.d.max(tp.d).max(nb_relax_min).min(d_lim));
            break;
        }
        if n >= nb_max {
            failure = Some(BulkError::TooShort {
                t_ka: r.t_ka(),
                relax_max: o.relax_max,
            });
            break;
        }
    }
    let n = r.blocks.len();
    // Partial results after a failure: the last measuring window (or what there is).
    let d = relaxed_at.unwrap_or(n.saturating_sub(nb_meas));
    let w = &r.blocks[d.min(n)..];
    let area = c.geometry.lx * c.geometry.ly;
    let mut h = empty_homeostatic(
        if failure.is_some() {
            RunStatus::Failed
        } else {
            RunStatus::Ok
        },
        String::new(),
    );
    h.message = failure.as_ref().map(|e| e.to_string());
    h.relaxed = relaxed_at.is_some();
    h.relaxed_at_t_ka = relaxed_at.map(|d| d as f64 * o.block);
    h.window = Window::after(d, o.block, w);
    h.area = area;
    if !w.is_empty() {
        let pres: Vec<f64> = w.iter().map(|b| b.pressure).collect();
        let bp = stats::block_mean(&pres);
        h.error_blocks_pressure = bp.blocks;
        h.p_h = from_mean(&bp, U_P);
        let rho: Vec<f64> = w.iter().map(|b| b.cells_mean / area).collect();
        h.rho_h = from_mean(&stats::block_mean(&rho), U_RHO);
        let cells: Vec<f64> = w.iter().map(|b| b.cells_mean).collect();
        h.cells = from_mean(&stats::block_mean(&cells), "cells");
        let net: Vec<f64> = w
            .iter()
            .map(|b| b.divisions as f64 - b.apoptoses as f64)
            .collect();
        let ct: Vec<f64> = w.iter().map(|b| b.cell_time).collect();
        h.k_net = from_mean(&stats::ratio_mean(&net, &ct), U_RATE);
        let t: Vec<f64> = w.iter().map(|b| b.t_ka).collect();
        // Slope with its residual error; needs a degree of freedom.
        h.drift = colony_stats::ols(&t, &cells)
            .filter(|f| f.dof > 0)
            .map(|f| Drift {
                cells_per_t_ka: f.b,
                error: f.var_b.sqrt(),
                relative_over_window: f.b * (h.window.t_ka[1] - h.window.t_ka[0])
                    / h.cells.as_ref().map_or(f64::NAN, |q| q.value),
            });
    }
    h.cost = r.cost;
    h.blocks = r.blocks.clone();
    let relaxed = (failure.is_none()).then(|| Relaxed {
        state: r.sim.state().clone(),
        params: p,
        backend: cfg.run.backend,
    });
    Ok((h, relaxed))
}

/// Where a barostat run sits among the runs of a point.
#[derive(Clone, Copy, Debug)]
pub struct GrowthSpec {
    pub index: usize,
    /// Imposed pressure P0.
    pub p0: f64,
    /// P0 − P_H when placed by an offset.
    pub offset: Option<f64>,
    /// Smallest box length the cutoff allows.
    pub l_min: f64,
}

/// Stage 2: one barostat run at P0 from the relaxed state.
pub fn growth_run(
    start: &Relaxed,
    o: &BulkOptions,
    spec: GrowthSpec,
    name: &str,
    progress: ProgressFn,
) -> GrowthRun {
    let GrowthSpec {
        index,
        p0,
        offset,
        l_min,
    } = spec;
    let mut params = start.params.clone();
    params.barostat = Some(BarostatConfig {
        p0,
        beta_t: o.beta_t,
        t_p: o.t_p,
    });
    params.seed = growth_seed(start.params.seed, index);
    let st = &start.state;
    let area_start = st.sim_box.area().unwrap_or(f64::NAN);
    let mut g = GrowthRun {
        index,
        p0,
        offset,
        seed: params.seed,
        status: RunStatus::Ok,
        message: None,
        used_in_fit: false,
        window: Window::default(),
        pressure: None,
        barostat_offset_expected: None,
        density: None,
        k: None,
        k_counted: None,
        k_divisions: None,
        divisions: 0,
        apoptoses: 0,
        cell_time: 0.0,
        cells_start: st.cells.len(),
        cells_end: st.cells.len(),
        area_start,
        area_end: area_start,
        cost: Cost::default(),
        blocks: Vec::new(),
    };
    let (k_a, dt) = (params.k_a, params.dt);
    let block_steps = BulkOptions::steps_for(k_a, dt, o.block);
    // prepare() builds the neighbour list before the first step: the engine patches the
    // list for the pending events of a state that did not start at step 0.
    let sim = match Simulation::with_kind(params, st.clone(), start.backend)
        .and_then(|mut s| s.prepare().map(|_| s))
    {
        Ok(s) => s,
        Err(e) => {
            g.status = RunStatus::Failed;
            g.message = Some(e.to_string());
            return g;
        }
    };
    let mut r = Runner::new(
        sim,
        format!("barostat run at P0 = {p0:.4} of {name}"),
        o,
        block_steps,
        l_min,
        progress,
    );
    let nb_relax = blocks_needed(o.baro_relax, o.block);
    let nb_meas = blocks_needed(o.baro_measure, o.block);
    let outcome = r.run_blocks(nb_relax + nb_meas);
    let w: Vec<Block> = r.blocks.iter().skip(nb_relax).copied().collect();
    match outcome {
        Ok(None) => {}
        Ok(Some(EarlyStop::Grew { cells, limit })) => {
            g.status = RunStatus::StoppedEarly;
            g.message = Some(format!(
                "stopped at t·k_a = {:.3}: {cells} cells > max_growth × start = {limit}; counted over the shorter window",
                r.t_ka()
            ));
        }
        Ok(Some(EarlyStop::Shrank { l, l_min })) => {
            g.status = RunStatus::StoppedEarly;
            g.message = Some(format!(
                "stopped at t·k_a = {:.3}: the shrinking tissue brought the box to L = {l:.3}σ, the \
                 smallest the cutoff allows (3·(R_PP + skin) = {l_min:.3}σ); counted over the shorter \
                 window (a larger bulk.box or smaller offsets measure longer)",
                r.t_ka()
            ));
        }
        Err(e) => {
            g.status = RunStatus::Failed;
            g.message = Some(e.to_string());
        }
    }
    if w.len() < stats::MIN_BLOCKS && g.status != RunStatus::Failed {
        g.status = RunStatus::Failed;
        g.message = Some(format!(
            "{}; only {} counting blocks after the {} t·k_a relaxation (need {})",
            g.message.take().unwrap_or_default(),
            w.len(),
            o.baro_relax,
            stats::MIN_BLOCKS
        ));
    }
    g.window = Window::after(nb_relax, o.block, &w);
    g.cells_end = r.sim.state().cells.len();
    g.area_end = r.sim.state().sim_box.area().unwrap_or(f64::NAN);
    if w.len() >= 2 {
        let pres: Vec<f64> = w.iter().map(|b| b.pressure).collect();
        g.pressure = from_mean(&stats::block_mean(&pres), U_P);
        let rho: Vec<f64> = w.iter().map(|b| b.density()).collect();
        g.density = from_mean(&stats::block_mean(&rho), U_RHO);
        let ct: Vec<f64> = w.iter().map(|b| b.cell_time).collect();
        let net: Vec<f64> = w
            .iter()
            .map(|b| b.divisions as f64 - b.apoptoses as f64)
            .collect();
        let div: Vec<f64> = w.iter().map(|b| b.divisions as f64).collect();
        g.k_counted = from_mean(&stats::ratio_mean(&net, &ct), U_RATE);
        // Exact expected apoptosis rate per cell of the per-step Bernoulli draw.
        let ka_step = -(-k_a * dt).exp_m1() / dt;
        let kd = stats::ratio_mean(&div, &ct);
        g.k_divisions = from_mean(
            &BlockMean {
                mean: kd.mean - ka_step,
                ..kd
            },
            U_RATE,
        );
        g.k = match o.estimator {
            Estimator::Divisions => g.k_divisions.clone(),
            Estimator::Counted => g.k_counted.clone(),
        };
        let c = o.beta_t * dt / o.t_p;
        let var = w.iter().map(|b| b.pressure_var).sum::<f64>() / w.len() as f64;
        let k = g.k.as_ref().map_or(0.0, |k| k.value);
        g.barostat_offset_expected = Some(0.5 * c * var + k * o.t_p / o.beta_t);
        g.divisions = w.iter().map(|b| b.divisions).sum();
        g.apoptoses = w.iter().map(|b| b.apoptoses).sum();
        g.cell_time = ct.iter().sum();
    }
    g.used_in_fit = g.status != RunStatus::Failed
        && g.k
            .as_ref()
            .is_some_and(|k| k.error.is_some_and(|e| e > 0.0))
        && g.pressure.is_some();
    g.cost = r.cost;
    g.blocks = r.blocks.clone();
    g
}

/// Stage 3: fit, derived numbers, and the list of what is missing.
pub fn assemble(
    label: String,
    spec: PointSpec,
    cfg: &Config,
    o: &BulkOptions,
    h: Homeostatic,
    growth: Vec<GrowthRun>,
    planned_growth: usize,
) -> PointResult {
    let mut problems = Vec::new();
    let mut warnings = Vec::new();
    let params = fixed_area_config(cfg, o).params().ok();
    if let Some(m) = &h.message {
        problems.push(format!("fixed-area run: {m}"));
    }
    if let Some(d) = &h.drift
        && d.error > 0.0
        && (d.cells_per_t_ka / d.error).abs() > 3.0
        && d.relative_over_window.abs() > 0.02
    {
        warnings.push(format!(
            "fixed-area window: N drifts by {:+.1} % over the window ({:.1} ± {:.1} cells per 1/k_a); P_H may not be converged",
            100.0 * d.relative_over_window,
            d.cells_per_t_ka,
            d.error
        ));
    }
    if h.status == RunStatus::Ok && growth.len() < planned_growth {
        problems.push(format!(
            "{} of {planned_growth} growth runs were not run",
            planned_growth - growth.len()
        ));
    }
    if h.status != RunStatus::Ok && planned_growth > 0 {
        problems.push("growth runs skipped: they start from the relaxed fixed-area state".into());
    }
    for g in &growth {
        if let (RunStatus::Failed, Some(m)) = (g.status, &g.message) {
            problems.push(format!("growth run {} (P0 = {:.4}): {m}", g.index, g.p0));
        }
        if let (RunStatus::StoppedEarly, Some(m)) = (g.status, &g.message) {
            warnings.push(format!("growth run {} (P0 = {:.4}): {m}", g.index, g.p0));
        }
    }
    let k_a = cfg.model.k_a;
    let used: Vec<&GrowthRun> = growth.iter().filter(|g| g.used_in_fit).collect();
    let fit = if o.p_h_only {
        warnings
            .push("p_h_only: no barostat runs, so κ, the second P_H and λ are not measured".into());
        None
    } else {
        fit_growth(&used, k_a, h.p_h.as_ref())
            .map_err(|e| problems.push(e.to_string()))
            .ok()
    };
    if let Some(f) = &fit {
        for g in &used {
            if let Some(k) = &g.k
                && k.value.abs() > 0.8 * k_a
            {
                warnings.push(format!(
                    "growth run {}: |k| = {:.2} k_a is far from homeostasis; the response may be nonlinear (use smaller offsets)",
                    g.index,
                    k.value.abs() / k_a
                ));
            }
        }
        if f.kappa.value <= 0.0 {
            problems.push(format!(
                "κ = {:.4} ± {:.4} ≤ 0: the growth rate does not fall with pressure over these imposed pressures; no screening length",
                f.kappa.value,
                f.kappa.err()
            ));
        } else if f.kappa.value < 2.0 * f.kappa.err() {
            problems.push(format!(
                "κ = {:.4} ± {:.4} is not resolved (< 2σ): widen bulk.offsets or lengthen bulk.baro_measure",
                f.kappa.value,
                f.kappa.err()
            ));
        }
    }
    let gamma = params.as_ref().map_or(f64::NAN, |p| p.gamma_b);
    let derived = match (&h.p_h, &h.rho_h, &fit) {
        (Some(ph), Some(rho), Some(f)) if f.kappa.value > 0.0 && gamma > 0.0 => {
            Some(derive(ph, rho, f, gamma, k_a))
        }
        _ => None,
    };
    if gamma <= 0.0 {
        problems.push("γ_b = 0: no substrate friction, λ = (ρκγ_b)^(−1/2) is infinite".into());
    }
    if let Some(d) = &derived
        && let Some(s) = d.p_h_difference_sigmas
        && s > 3.0
    {
        warnings.push(format!(
            "the two P_H estimates differ by {s:.1} combined errors (fixed area vs zero crossing of k(P))"
        ));
    }
    let theory_input = match (&h.p_h, &h.rho_h, &fit, &derived) {
        (Some(ph), Some(rho), Some(f), Some(_)) => Some(TheoryInput {
            p_h: ph.value,
            p_h_error: ph.error,
            rho: rho.value,
            rho_error: rho.error,
            kappa: f.kappa.value,
            kappa_error: f.kappa.error,
            gamma,
            v0: params.as_ref().map_or(0.0, |p| p.v0),
            k_a,
            units: "simulation (σ = ε = m = 1, time τ)".into(),
        }),
        _ => None,
    };
    let status = if h.p_h.is_none() {
        "failed"
    } else if problems.is_empty() {
        "ok"
    } else {
        "partial"
    };
    let mut cost = h.cost;
    for g in &growth {
        cost.add(&g.cost);
    }
    PointResult {
        label,
        spec,
        status: status.to_string(),
        problems,
        warnings,
        seed: cfg.run.seed,
        // The configuration the fixed-area run used (bulk box and fill), not the file's.
        config: fixed_area_config(cfg, o),
        params_simulation_units: params,
        homeostatic: h,
        growth,
        fit,
        derived,
        theory_input,
        cost,
    }
}

fn fit_growth(used: &[&GrowthRun], k_a: f64, p_h: Option<&Quantity>) -> Result<GrowthFit> {
    let mut pts: Vec<(f64, f64, f64, f64)> = used
        .iter()
        .filter_map(|g| {
            let (p, k) = (g.pressure.as_ref()?, g.k.as_ref()?);
            Some((p.value, p.error.unwrap_or(0.0), k.value, k.error?))
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    if pts.len() < 2 {
        return Err(BulkError::Fit(format!(
            "{} usable growth run(s), need at least 2",
            pts.len()
        )));
    }
    let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let sx: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let y: Vec<f64> = pts.iter().map(|p| p.2).collect();
    let sy: Vec<f64> = pts.iter().map(|p| p.3).collect();
    let line = stats::line_fit(&x, &y, &sx, &sy).ok_or_else(|| {
        BulkError::Fit("the measured pressures of the growth runs do not differ".into())
    })?;
    let kappa = Quantity::with_unit(-line.b, Some(line.var_b.sqrt()), U_KAPPA);
    let (z, ze) = line.zero_crossing().ok_or_else(|| {
        BulkError::Fit("the fitted slope is zero: k does not depend on P here".into())
    })?;
    let k_at_p_h = p_h.map(|ph| {
        let (k, e) = line.value_at(ph.value);
        let var = e * e + line.b * line.b * ph.err_or_zero().powi(2);
        Quantity::with_unit(k, Some(var.sqrt()), U_RATE)
    });
    Ok(GrowthFit {
        kappa_reduced: kappa.scaled(1.0 / k_a, "κ* = κ·ε/(σ²·k_a)"),
        kappa,
        p_h: Quantity::with_unit(z, Some(ze), U_P),
        points: pts.len(),
        chi2: line.chi2,
        dof: line.dof,
        errors_scaled_by_chi2: line.scaled,
        k_at_p_h,
        line,
    })
}

fn derive(ph: &Quantity, rho: &Quantity, f: &GrowthFit, gamma: f64, k_a: f64) -> Derived {
    let (r, kp) = (rho.value, f.kappa.value);
    let rel = |q: &Quantity| q.error.map(|e| e / q.value.abs());
    // λ and s go as (ρκ)^(∓1/2): half the quadrature sum of the relative errors.
    let rel_rk = match (rel(rho), rel(&f.kappa)) {
        (Some(a), Some(b)) => Some(0.5 * (a * a + b * b).sqrt()),
        _ => None,
    };
    let lambda = (r * kp * gamma).sqrt().recip();
    let s = (kp / (4.0 * r * gamma)).sqrt();
    let speed_scale = Quantity::with_unit(s, rel_rk.map(|e| e * s), U_V);
    let v = ph.value * s;
    let v_err = match (ph.error, rel_rk) {
        (Some(pe), Some(re)) => Some(((pe * s).powi(2) + (v * re).powi(2)).sqrt()),
        _ => None,
    };
    let bulk_front_speed = Quantity::with_unit(v, v_err, U_V);
    let diff = ph.value - f.p_h.value;
    let diff_err = match (ph.error, f.p_h.error) {
        (Some(a), Some(b)) => Some((a * a + b * b).sqrt()),
        _ => None,
    };
    Derived {
        lambda: Quantity::with_unit(lambda, rel_rk.map(|e| e * lambda), U_LEN),
        speed_scale_reduced: speed_scale.scaled(1.0 / k_a, "σ·k_a"),
        speed_scale,
        bulk_front_speed_reduced: bulk_front_speed.scaled(1.0 / k_a, "σ·k_a"),
        bulk_front_speed,
        friction_density: Quantity::with_unit(
            2.0 * r * gamma,
            rho.error.map(|e| 2.0 * e * gamma),
            "ε·τ/σ⁴",
        ),
        gamma: Quantity::with_unit(gamma, Some(0.0), U_GAMMA),
        gamma_reduced: Quantity::with_unit(gamma * k_a, Some(0.0), "γ* = γ·k_a·σ²/ε"),
        p_h_difference: Quantity::with_unit(diff, diff_err, U_P),
        p_h_difference_sigmas: diff_err.filter(|e| *e > 0.0).map(|e| diff.abs() / e),
        note: "λ uses ρ_H of the fixed-area run; κ is fitted in the measured \
                               (not imposed) pressures of the barostat runs",
    }
}

/// Runs `f` on every item with at most `threads` threads in all: items run side by side
/// (one per slot), each inside its own rayon pool of threads/slots threads, so one run's
/// internal parallelism never waits on another run. Results keep the input order.
pub fn run_tasks<T: Send, R: Send>(
    items: Vec<T>,
    threads: usize,
    f: impl Fn(T) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = items.len();
    let slots = threads.max(1).min(n.max(1));
    let per = (threads.max(1) / slots).max(1);
    let items: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let out: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..slots {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(per)
                    .build()
                    .ok();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= n {
                        break;
                    }
                    let Some(item) = items[i].lock().ok().and_then(|mut g| g.take()) else {
                        continue;
                    };
                    let r = match &pool {
                        Some(p) => p.install(|| f(item)),
                        None => f(item),
                    };
                    if let Ok(mut g) = out[i].lock() {
                        *g = Some(r);
                    }
                }
            });
        }
    });
    out.into_iter()
        .map(|m| {
            m.into_inner()
                .ok()
                .flatten()
                .expect("every task ran exactly once")
        })
        .collect()
}

/// Measures every point: all fixed-area runs side by side, then all growth runs.
pub fn measure_points(
    base: &Config,
    specs: &[PointSpec],
    o: &BulkOptions,
    threads: usize,
    progress: ProgressFn,
) -> Vec<PointResult> {
    let cfgs: Vec<(String, Config)> = specs
        .iter()
        .map(|s| (s.label(base), s.apply(base)))
        .collect();
    let stage1 = run_tasks(cfgs.iter().collect(), threads, |(label, cfg)| {
        homeostatic(cfg, o, label, progress)
    });
    let mut tasks = Vec::new();
    let mut planned = Vec::new();
    for (i, (h, relaxed)) in stage1.iter().enumerate() {
        let list = o.growth_pressures(h.p_h.as_ref().map(|q| q.value));
        planned.push(list.len());
        if let Some(rel) = relaxed {
            for (j, (p0, off)) in list.into_iter().enumerate() {
                tasks.push((i, j, rel, p0, off));
            }
        }
    }
    let stage2 = run_tasks(tasks, threads, |(i, j, rel, p0, off)| {
        let spec = GrowthSpec {
            index: j,
            p0,
            offset: off,
            l_min: min_box_length(&cfgs[i].1),
        };
        (i, growth_run(rel, o, spec, &cfgs[i].0, progress))
    });
    let mut per_point: Vec<Vec<GrowthRun>> = specs.iter().map(|_| Vec::new()).collect();
    for (i, g) in stage2 {
        per_point[i].push(g);
    }
    stage1
        .into_iter()
        .zip(per_point)
        .zip(cfgs)
        .zip(specs)
        .zip(planned)
        .map(|((((h, g), (label, cfg)), spec), planned)| {
            assemble(label, spec.clone(), &cfg, o, h.0, g, planned)
        })
        .collect()
}

impl BulkOptions {
    pub fn steps_for(k_a: f64, dt: f64, t_ka: f64) -> u64 {
        ((t_ka / (k_a * dt)).round() as u64).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_is_written_as_the_runs_own_keys() {
        let mut h = empty_homeostatic(RunStatus::Ok, "m".into());
        h.relaxed_at_t_ka = Some(1.5);
        h.window = Window {
            t_ka: [1.5, 4.0],
            blocks: 5,
        };
        let json = serde_json::to_string(&h).unwrap();
        assert!(
            json.starts_with(
                r#"{"status":"ok","message":"m","relaxed":false,"relaxed_at_t_ka":1.5,"window_t_ka":[1.5,4.0],"window_blocks":5,"p_h":null,"#
            ),
            "{json}"
        );
    }
}
