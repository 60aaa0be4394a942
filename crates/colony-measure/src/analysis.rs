//! The analyzer: takes samples (from a running simulation or from saved frames), keeps
//! the profile accumulators and the time series, and turns them into an [`Analysis`]:
//! profile tables with errors, traction balances, fronts and speeds, exponents, clusters
//! and the growth phase.

use crate::error::{MeasureError, Result};
use crate::options::{Geometry, MeasureOptions, OutputUnits, ProfileKind};
use crate::profile::{BinFrame, Consts, Events, Profile, ProfileAcc, Row};
use crate::sample::Sample;
use crate::shape::{self, Fronts};
use crate::stats::{self, Estimate};
use crate::traction::{self, Balance};
use colony_core::Params;
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// Conversion of simulation units to the output units.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    pub system: OutputUnits,
    /// t_out = (t in τ) · time_scale.
    pub time_scale: f64,
    pub time_label: String,
    pub v_scale: f64,
    pub v_label: String,
    pub rate_scale: f64,
    pub rate_label: String,
    pub length_label: String,
    pub stress_label: String,
    pub traction_label: String,
    pub density_label: String,
}

impl Units {
    pub fn new(system: OutputUnits, k_a: f64) -> Self {
        let reduced = system == OutputUnits::Reduced && k_a > 0.0;
        if reduced {
            Units {
                system,
                time_scale: k_a,
                time_label: "t·k_a".into(),
                v_scale: 1.0 / k_a,
                v_label: "σ·k_a".into(),
                rate_scale: 1.0 / k_a,
                rate_label: "k_a".into(),
                length_label: "σ".into(),
                stress_label: "ε/σ²".into(),
                traction_label: "ε/σ³".into(),
                density_label: "cells/σ²".into(),
            }
        } else {
            Units {
                system: OutputUnits::Simulation,
                time_scale: 1.0,
                time_label: "t [τ]".into(),
                v_scale: 1.0,
                v_label: "σ/τ".into(),
                rate_scale: 1.0,
                rate_label: "1/τ".into(),
                length_label: "σ".into(),
                stress_label: "ε/σ²".into(),
                traction_label: "ε/σ³".into(),
                density_label: "cells/σ²".into(),
            }
        }
    }
}

/// What an analysis is run on.
#[derive(Clone, Debug)]
pub struct Context {
    pub params: Params,
    pub opts: MeasureOptions,
    pub geometry: Geometry,
    pub profiles: Vec<ProfileKind>,
    /// Box of the run (periodic lengths).
    pub lx: Option<f64>,
    pub ly: Option<f64>,
    pub units: Units,
}

impl Context {
    pub fn new(
        params: Params,
        opts: MeasureOptions,
        sim_box: &colony_core::geometry::SimBox,
    ) -> Result<Self> {
        opts.validate()?;
        let geometry = Geometry::of(sim_box)?;
        let profiles = opts.profiles_for(geometry)?;
        let units = Units::new(opts.units, params.k_a);
        if opts.units == OutputUnits::Reduced && params.k_a <= 0.0 {
            log::warn!("k_a = 0: reduced time t·k_a is undefined, writing simulation units (τ)");
        }
        Ok(Context {
            params,
            opts,
            geometry,
            profiles,
            lx: sim_box.l[0],
            ly: sim_box.l[1],
            units,
        })
    }

    /// Steps per output time unit.
    pub fn steps_per_time(&self) -> f64 {
        1.0 / (self.params.dt * self.units.time_scale)
    }

    pub fn time_of(&self, step: u64) -> f64 {
        step as f64 * self.params.dt * self.units.time_scale
    }

    /// A window in output time units as an inclusive step range.
    pub fn window_steps(&self, w: [f64; 2]) -> [u64; 2] {
        let s = self.steps_per_time();
        [
            (w[0] * s).round().max(0.0) as u64,
            (w[1] * s).round().max(0.0) as u64,
        ]
    }
}

/// One row of the measured time series.
#[derive(Clone, Debug, Serialize)]
pub struct SeriesRow {
    pub step: u64,
    /// Time in output units.
    pub t: f64,
    pub cells: usize,
    /// Colony: cells on the outer edge (alpha shape, `edge`); strip and bulk: the
    /// angular-gap rule, as `boundary_cells_all`.
    pub boundary_cells: usize,
    pub x0_left: Option<f64>,
    pub x0_right: Option<f64>,
    pub half_width: Option<f64>,
    pub r0: Option<f64>,
    pub com: [f64; 2],
    pub clusters: usize,
    pub largest_cluster_fraction: f64,
    pub divisions: u64,
    pub apoptoses: u64,
    /// Boundary cells by the angular-gap rule: the outer edge and the rims of holes.
    pub boundary_cells_all: usize,
    /// Colony: relative rms deviation of the outer-edge cells' distances from r0.
    pub edge_roughness: Option<f64>,
    /// Colony: holes of at least `hole_min_area`, their total area (σ²) and the cells on
    /// their contours.
    pub holes: Option<usize>,
    pub hole_area: Option<f64>,
    pub hole_cells: Option<usize>,
}

/// Data of the last frame for the snapshot plots.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub step: u64,
    pub t: f64,
    pub pos: Vec<[f64; 2]>,
    /// Local pressure (disk average of the per-particle stress), averaged by particle over
    /// `averaged_over` samples of the window's last block where the particle was present.
    pub local_pressure: Vec<f64>,
    pub averaged_over: usize,
    /// p·outward per particle.
    pub polarization: Vec<f64>,
    /// Cell age per particle in output time units.
    pub age: Vec<f64>,
    pub boundary: Vec<bool>,
    /// Colony: outer edge and holes of the frame.
    pub edge: Option<crate::edge::ColonyEdge>,
}

struct PrevCells {
    step: u64,
    centre: HashMap<u64, [f64; 2]>,
}

pub struct Analyzer {
    pub ctx: Context,
    /// Inclusive step ranges.
    pub window: [u64; 2],
    pub fit_window: [u64; 2],
    accs: Vec<ProfileAcc>,
    prev: Option<PrevCells>,
    series: Vec<SeriesRow>,
    box_pressure: Vec<(u64, f64)>,
    last: Option<Sample>,
    /// Local pressure per particle id summed over the samples of the window's last block,
    /// so the snapshot shows a time average rather than one frame's thermal noise.
    snap_sum: HashMap<u64, (f64, u32)>,
    snap_samples: usize,
    pub source: String,
    /// Said in the analysis' warnings (e.g. a window shrunk to a run stopped early).
    notes: Vec<String>,
}

/// Everything an analysis produces.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub ctx: Context,
    pub source: String,
    pub window: [u64; 2],
    pub fit_window: [u64; 2],
    pub profiles: Vec<(Profile, Option<Balance>)>,
    pub bulk_pressure: Option<BulkPressure>,
    pub series: Vec<SeriesRow>,
    pub fits: Fits,
    pub phase: Phase,
    pub snapshot: Option<Snapshot>,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct BulkPressure {
    pub value: f64,
    pub error: f64,
    /// Where the bulk was taken (which profile and coordinate range, σ).
    pub region: String,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Fits {
    /// Expansion speed (output velocity units): d(half width)/dt (strip) or dr0/dt (colony).
    pub speed: Option<Estimate>,
    pub speed_left: Option<Estimate>,
    pub speed_right: Option<Estimate>,
    /// N ∝ t^α over the fit window (t from the start of the run).
    pub alpha: Option<Estimate>,
    /// N_b ∝ N^β over the fit window (colony: outer-edge cells).
    pub beta: Option<Estimate>,
    /// The same with the angular-gap count `boundary_cells_all` (holes included).
    pub beta_all: Option<Estimate>,
    /// dN/dt over the fit window (cells per output time unit).
    pub growth: Option<Estimate>,
    /// Largest retrograde (inward) flow: −min of the outward velocity over the bins of the
    /// front-folded (strip) or radial (colony) profile that were occupied in at least half
    /// of the samples of the best-filled bin; 0 when the flow is outward everywhere. Its
    /// error is that bin's block error; the note says where it was.
    pub retrograde: Option<Estimate>,
    pub n_mean: Option<f64>,
    pub largest_cluster_fraction_mean: Option<f64>,
    pub largest_cluster_fraction_min: Option<f64>,
    pub points: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct Phase {
    /// "I", "II", "III", "IV", or null when it cannot be decided.
    pub phase: Option<String>,
    pub name: String,
    pub reason: String,
    /// True when the deciding number is within two errors of its threshold.
    pub uncertain: bool,
    pub numbers: serde_json::Value,
}

impl Analyzer {
    /// `window`/`fit_window` in output time units (inclusive); `None` when no profile is wanted.
    pub fn new(
        ctx: Context,
        window: [u64; 2],
        fit_window: [u64; 2],
        source: impl Into<String>,
    ) -> Result<Self> {
        if window[1] <= window[0] {
            return Err(MeasureError::Window(format!(
                "the profile window spans steps {}..{}: it must hold more than one step",
                window[0], window[1]
            )));
        }
        let consts = Consts {
            mass: ctx.params.mass,
            gamma_b: ctx.params.gamma_b,
            f_mot: ctx.params.f_mot(),
        };
        let mut accs = Vec::new();
        for &k in &ctx.profiles {
            let (width, ly, wrap) = match (k, ctx.lx, ctx.ly) {
                (ProfileKind::Lab, Some(lx), Some(ly)) => {
                    // Whole bins tile a periodic box.
                    let n = (lx / ctx.opts.bin_width).round().max(1.0);
                    (lx / n, ly, Some(n as i64))
                }
                (ProfileKind::Lab | ProfileKind::Front, _, Some(ly)) => {
                    (ctx.opts.bin_width, ly, None)
                }
                _ => (ctx.opts.bin_width, 0.0, None),
            };
            accs.push(ProfileAcc::new(
                k,
                width,
                ly,
                ctx.opts.blocks,
                ctx.opts.kinetic_reference,
                ctx.opts.stress_assignment,
                wrap,
                consts,
            ));
        }
        Ok(Analyzer {
            ctx,
            window,
            fit_window,
            accs,
            prev: None,
            series: Vec::new(),
            box_pressure: Vec::new(),
            last: None,
            snap_sum: HashMap::new(),
            snap_samples: 0,
            source: source.into(),
            notes: Vec::new(),
        })
    }

    /// The run stopped at `step`, before the end of the windows (run.max_cells): the
    /// windows shrink to what ran, and profiles without two samples are left out, so the
    /// time series, fits and snapshot are kept. Returns what was said.
    pub fn stopped_at(&mut self, step: u64, first_step: u64) -> Vec<String> {
        let tl = self.ctx.units.time_label.clone();
        let t = |s: u64| self.ctx.time_of(s);
        let mut said = Vec::new();
        if self.window[1] > step {
            let w = self.window;
            self.window[1] = step.max(w[0]);
            said.push(format!(
                "the run stopped at {tl} = {:.4}, inside or before the profile window {tl} = {:.4}..{:.4}: the window shrinks to {:.4}..{:.4}",
                t(step),
                t(w[0]),
                t(w[1]),
                t(self.window[0]),
                t(self.window[1])
            ));
            let before = self.accs.len();
            self.accs.retain(|a| a.total_samples() >= 2.0);
            if self.accs.len() < before {
                said.push(format!(
                    "{} profile(s) left out: fewer than 2 samples before the run stopped",
                    before - self.accs.len()
                ));
            }
        }
        if self.fit_window[1] > step {
            let f0 = if self.fit_window[0] >= step {
                first_step
            } else {
                self.fit_window[0]
            };
            self.fit_window = [f0, step];
            said.push(format!(
                "the fit window shrinks to {tl} = {:.4}..{:.4}",
                t(f0),
                t(step)
            ));
        }
        self.notes.extend(said.iter().cloned());
        said
    }

    pub fn in_window(&self, step: u64) -> bool {
        step >= self.window[0] && step <= self.window[1]
    }

    fn block_of(&self, step: u64) -> usize {
        let span = (self.window[1] - self.window[0] + 1) as f64;
        let b =
            ((step - self.window[0]) as f64 * self.ctx.opts.blocks as f64 / span).floor() as usize;
        b.min(self.ctx.opts.blocks - 1)
    }

    /// Whether the analyzer wants a profile sample (with virial) at `step`.
    pub fn wants_profile(&self, step: u64) -> bool {
        !self.accs.is_empty() && self.in_window(step)
    }

    /// Adds a profile sample: accumulated when inside the window (it must then carry the
    /// virial); outside, only remembered as the reference for the next sample's events.
    pub fn add_profile_sample(&mut self, s: &Sample) -> Result<()> {
        if self.in_window(s.step) && !self.accs.is_empty() {
            if s.virial.is_none() {
                return Err(MeasureError::Input(format!(
                    "the sample at step {} needs its virial",
                    s.step
                )));
            }
            let block = self.block_of(s.step);
            let events = self
                .prev
                .as_ref()
                .and_then(|p| events_since(p, s, self.ctx.params.dt));
            let fronts = shape::strip_fronts(s, self.ctx.opts.front_row);
            let com = s.com();
            for acc in &mut self.accs {
                let (frame, edge) = match acc.kind {
                    ProfileKind::Lab => match self.ctx.lx {
                        Some(lx) => (
                            BinFrame::Lab {
                                centre: None,
                                origin: -0.5 * lx,
                            },
                            0.0,
                        ),
                        None => (
                            BinFrame::Lab {
                                centre: fronts.map(|f| f.centre()),
                                origin: 0.0,
                            },
                            0.0,
                        ),
                    },
                    ProfileKind::Front => {
                        let f = fronts.ok_or_else(|| {
                            MeasureError::Input("front profile without strip fronts".into())
                        })?;
                        (
                            BinFrame::Front {
                                left: f.left,
                                right: f.right,
                            },
                            f.half_width(),
                        )
                    }
                    ProfileKind::Radial => (BinFrame::Radial { com }, edge_radius(s, com)),
                };
                acc.add(block, s, &frame, events.as_ref(), edge)?;
            }
            if block == self.ctx.opts.blocks - 1
                && let Some(v) = s.virial.as_ref()
            {
                let lp = local_pressure(s, v, self.ctx.opts.snapshot_radius, self.ctx.params.mass);
                for (id, p) in s.particle_id.iter().zip(lp) {
                    let e = self.snap_sum.entry(*id).or_insert((0.0, 0));
                    e.0 += p;
                    e.1 += 1;
                }
                self.snap_samples += 1;
            }
            if let (Some(lx), Some(ly), Some(v)) = (self.ctx.lx, self.ctx.ly, s.virial.as_ref()) {
                self.box_pressure
                    .push((s.step, box_pressure(s, v, lx * ly, self.ctx.params.mass)));
            }
        }
        self.prev = Some(PrevCells {
            step: s.step,
            centre: s.cell_id.iter().copied().zip(s.cell_centres()).collect(),
        });
        Ok(())
    }

    /// Adds a time-series sample (fronts, N, N_b, r0, clusters).
    pub fn add_series_sample(&mut self, s: &Sample) {
        let o = &self.ctx.opts;
        let fronts: Option<Fronts> = if self.ctx.geometry == Geometry::Strip {
            shape::strip_fronts(s, o.front_row)
        } else {
            None
        };
        let all = shape::boundary_cells(s, o.boundary_radius, o.boundary_angle);
        let all = all.iter().filter(|&&b| b).count();
        let cl = shape::clusters(s, o.cluster_link);
        let edge = colony_edge(&self.ctx, s, &cl);
        let r0 = edge.as_ref().and_then(|e| e.r0);
        self.series.push(SeriesRow {
            step: s.step,
            t: self.ctx.time_of(s.step),
            cells: s.n_cells(),
            boundary_cells: edge.as_ref().map_or(all, |e| e.cells),
            x0_left: fronts.map(|f| f.left),
            x0_right: fronts.map(|f| f.right),
            half_width: fronts.map(|f| f.half_width()),
            r0,
            com: s.com(),
            clusters: cl.n_clusters,
            largest_cluster_fraction: cl.largest_fraction,
            divisions: s.n_divisions,
            apoptoses: s.n_apoptoses,
            boundary_cells_all: all,
            edge_roughness: edge.as_ref().and_then(|e| e.roughness),
            holes: edge.as_ref().map(|e| e.holes.len()),
            hole_area: edge.as_ref().map(|e| e.hole_area()),
            hole_cells: edge.as_ref().map(|e| e.hole_cells()),
        });
    }

    /// Keeps `s` (with virial) for the snapshot plots.
    pub fn set_snapshot(&mut self, s: Sample) {
        self.last = Some(s);
    }

    pub fn series_len(&self) -> usize {
        self.series.len()
    }

    pub fn last_series_step(&self) -> Option<u64> {
        self.series.last().map(|r| r.step)
    }

    pub fn finish(self) -> Result<Analysis> {
        let mut warnings = self.notes.clone();
        let mut profiles = Vec::new();
        for acc in &self.accs {
            let samples = acc.total_samples();
            if samples < 2.0 {
                return Err(MeasureError::TooFewSamples(format!(
                    "the {} profile got {} sample(s) in the window t = {:.4}..{:.4} ({}); error bars need at least 2: \
                     widen the window or sample more often (measure.every, or more trajectory frames)",
                    acc.kind.name(),
                    samples,
                    self.ctx.time_of(self.window[0]),
                    self.ctx.time_of(self.window[1]),
                    self.ctx.units.time_label
                )));
            }
            let mut p = acc.finish()?;
            let bal = traction::balance(acc, &p.bins)?;
            for (q, n) in &p.rows_left_out {
                warnings.push(format!(
                    "{} profile, {q}: {n} bin(s) left out (fewer than 2 blocks with a value)",
                    acc.kind.name()
                ));
            }
            scale_units(&mut p, &self.ctx.units);
            profiles.push((p, bal));
        }
        let bulk_pressure = self.bulk_pressure()?;
        let mut fits = self.fits();
        fits.retrograde = retrograde(&profiles);
        let phase = classify(
            &self.ctx,
            &fits,
            bulk_pressure.as_ref(),
            &self.series,
            self.fit_window,
        );
        let snapshot = self
            .last
            .as_ref()
            .map(|s| snapshot(&self.ctx, s, &self.snap_sum, self.snap_samples));
        Ok(Analysis {
            ctx: self.ctx.clone(),
            source: self.source.clone(),
            window: self.window,
            fit_window: self.fit_window,
            profiles,
            bulk_pressure,
            series: self.series,
            fits,
            phase,
            snapshot,
            warnings,
        })
    }

    /// Pressure in the interior: the whole box (bulk), the bins at least `bulk_depth`
    /// from the front (strip), or within `edge − bulk_depth` of the centre (colony).
    fn bulk_pressure(&self) -> Result<Option<BulkPressure>> {
        if self.ctx.geometry == Geometry::Bulk {
            let v: Vec<f64> = self.box_pressure.iter().map(|x| x.1).collect();
            if self.ctx.opts.blocks.min(v.len()) < 2 {
                return Ok(None);
            }
            let Some((m, e)) = colony_stats::block_error(&v, self.ctx.opts.blocks) else {
                return Ok(None);
            };
            return Ok(Some(BulkPressure {
                value: m,
                error: e.unwrap_or(0.0),
                region: "whole periodic box (total virial)".into(),
            }));
        }
        let acc = self
            .accs
            .iter()
            .find(|a| a.kind == ProfileKind::Front)
            .or_else(|| self.accs.iter().find(|a| a.kind == ProfileKind::Radial));
        let Some(acc) = acc else { return Ok(None) };
        let bins = acc.reported_bins()?;
        let total = acc.total_samples();
        let edge = acc.edge_sum / total;
        let depth = self.ctx.opts.bulk_depth;
        let (sel, region): (Vec<i64>, String) = match acc.kind {
            ProfileKind::Front => {
                let dmax = acc.depth_min;
                let d = depth.unwrap_or(0.5 * dmax);
                (
                    bins.iter()
                        .copied()
                        .filter(|&k| acc.centre(k) >= d)
                        .collect(),
                    format!(
                        "front profile, distance from the front >= {d:.2} σ (strip half width >= {dmax:.2} σ)"
                    ),
                )
            }
            _ => {
                let d = depth.unwrap_or(0.5 * edge);
                let rmax = edge - d;
                (
                    bins.iter()
                        .copied()
                        .filter(|&k| acc.centre(k) <= rmax)
                        .collect(),
                    format!("radial profile, r <= {rmax:.2} σ (mean edge radius {edge:.2} σ)"),
                )
            }
        };
        if sel.is_empty() {
            return Ok(None);
        }
        let pressure = |sums: &dyn Fn(i64) -> crate::profile::Sums, samples: f64| -> Option<f64> {
            if samples <= 0.0 {
                return None;
            }
            let (mut tr, mut area) = (0.0, 0.0);
            for &k in &sel {
                let s = sums(k);
                tr += s.w11 + s.k11 + s.w22 + s.k22;
                area += acc.area(k);
            }
            Some(0.5 * tr / (samples * area))
        };
        let tv = pressure(&|k| acc.window_sums(k), total);
        let blocks = (0..acc.n_blocks).map(|b| pressure(&|k| acc.block_sums(k, b), acc.samples[b]));
        Ok(
            crate::profile::block_estimate(tv, blocks).map(|(v, e, _)| BulkPressure {
                value: v,
                error: e,
                region,
            }),
        )
    }

    fn fits(&self) -> Fits {
        let fw = self.fit_window;
        let rows: Vec<&SeriesRow> = self
            .series
            .iter()
            .filter(|r| r.step >= fw[0] && r.step <= fw[1])
            .collect();
        let nb = self.ctx.opts.blocks;
        let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
        let n: Vec<f64> = rows.iter().map(|r| r.cells as f64).collect();
        let sel = |f: &dyn Fn(&SeriesRow) -> Option<f64>| -> (Vec<f64>, Vec<f64>) {
            rows.iter().filter_map(|r| f(r).map(|v| (r.t, v))).unzip()
        };
        let mut fits = Fits {
            points: rows.len(),
            ..Default::default()
        };
        match self.ctx.geometry {
            Geometry::Strip => {
                let (x, y) = sel(&|r| r.half_width);
                fits.speed = stats::slope_with_block_error(&x, &y, nb);
                let (x, y) = sel(&|r| r.x0_right);
                fits.speed_right = stats::slope_with_block_error(&x, &y, nb);
                let (x, y) = sel(&|r| r.x0_left.map(|v| -v));
                fits.speed_left = stats::slope_with_block_error(&x, &y, nb);
            }
            Geometry::Colony => {
                let (x, y) = sel(&|r| r.r0);
                fits.speed = stats::slope_with_block_error(&x, &y, nb);
            }
            Geometry::Bulk => {}
        }
        // Slopes of σ against output time are already in output velocity units.
        fits.alpha = stats::power_law_exponent(&t, &n, nb);
        let nbv: Vec<f64> = rows.iter().map(|r| r.boundary_cells as f64).collect();
        fits.beta = stats::power_law_exponent(&n, &nbv, nb);
        let nbv: Vec<f64> = rows.iter().map(|r| r.boundary_cells_all as f64).collect();
        fits.beta_all = stats::power_law_exponent(&n, &nbv, nb);
        fits.growth = stats::slope_with_block_error(&t, &n, nb);
        if !n.is_empty() {
            fits.n_mean = Some(n.iter().sum::<f64>() / n.len() as f64);
            let f: Vec<f64> = rows.iter().map(|r| r.largest_cluster_fraction).collect();
            fits.largest_cluster_fraction_mean = Some(f.iter().sum::<f64>() / f.len() as f64);
            fits.largest_cluster_fraction_min = f.iter().copied().reduce(f64::min);
        }
        fits
    }
}

/// See [`Fits::retrograde`].
fn retrograde(profiles: &[(Profile, Option<Balance>)]) -> Option<Estimate> {
    let (p, q) = profiles.iter().find_map(|(p, _)| match p.kind {
        ProfileKind::Front => Some((p, "v_out")),
        ProfileKind::Radial => Some((p, "v_r")),
        ProfileKind::Lab => None,
    })?;
    let rows = p.quantities.get(q)?;
    let full = rows.iter().map(|r| r.samples).max()?;
    let r = rows
        .iter()
        .filter(|r| 2 * r.samples >= full)
        .min_by(|a, b| a.value.total_cmp(&b.value))?;
    Some(
        Estimate::new((-r.value).max(0.0), Some(r.error))
            .counts(rows.len(), p.blocks)
            .note(format!(
                "{q} at bin centre {:.2} of the {} profile",
                r.centre,
                p.kind.name()
            )),
    )
}

/// The outer edge and holes of a colony's largest cluster; `None` for strips and bulk,
/// whose periodic axis the alpha shape does not follow (they keep the angular-gap rule).
fn colony_edge(ctx: &Context, s: &Sample, cl: &shape::Clusters) -> Option<crate::edge::ColonyEdge> {
    if ctx.geometry != Geometry::Colony {
        return None;
    }
    let o = &ctx.opts;
    crate::edge::colony_edge(s, cl, o.edge_link(), o.hole_min_area()).ok()
}

/// √2·R_g about `com`: the radius of the disk with the same radius of gyration.
fn edge_radius(s: &Sample, com: [f64; 2]) -> f64 {
    let n = s.pos.len().max(1) as f64;
    let rg2 = s
        .pos
        .iter()
        .map(|p| (p[0] - com[0]).powi(2) + (p[1] - com[1]).powi(2))
        .sum::<f64>()
        / n;
    (2.0 * rg2).sqrt()
}

/// Total virial pressure of a periodic box: (tr ΣW + tr ΣK)/(2A), kinetic part about the
/// mean velocity (as the engine's total virial).
pub fn box_pressure(s: &Sample, virial: &[[f64; 4]], area: f64, mass: f64) -> f64 {
    let vm = s.mean_velocity();
    let mut tr = 0.0;
    for (w, v) in virial.iter().zip(&s.vel) {
        let u = [v[0] - vm[0], v[1] - vm[1]];
        tr += w[0] + w[3] + mass * (u[0] * u[0] + u[1] * u[1]);
    }
    tr / (2.0 * area)
}

/// Divisions and apoptoses between `prev` and `s`: a cell born since `prev` marks one
/// division of its parent (one per distinct parent, so a daughter that divided again
/// counts too); a cell of `prev` that is gone and left no newborn child died.
fn events_since(prev: &PrevCells, s: &Sample, dt: f64) -> Option<Events> {
    if s.step <= prev.step {
        return None;
    }
    let bx = s.sim_box;
    let centres = s.cell_centres();
    let mut groups: HashMap<u64, ([f64; 2], [f64; 2], f64)> = HashMap::new();
    for (c, &p) in centres.iter().enumerate() {
        let id = s.cell_id[c];
        if prev.centre.contains_key(&id) || s.birth_step[c] < prev.step {
            continue;
        }
        let g = groups.entry(s.parent[c]).or_insert((p, [0.0, 0.0], 0.0));
        // Average about the first daughter by minimum image (strips are periodic in y).
        let d = bx.min_image([p[0] - g.0[0], p[1] - g.0[1]]);
        g.1[0] += d[0];
        g.1[1] += d[1];
        g.2 += 1.0;
    }
    let present: HashSet<u64> = s.cell_id.iter().copied().collect();
    let mut divisions: Vec<[f64; 2]> = groups
        .values()
        .map(|(r, d, n)| bx.wrap([r[0] + d[0] / n, r[1] + d[1] / n]))
        .collect();
    divisions.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut apoptoses: Vec<[f64; 2]> = prev
        .centre
        .iter()
        .filter(|(id, _)| !present.contains(id) && !groups.contains_key(id))
        .map(|(_, p)| *p)
        .collect();
    apoptoses.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    Some(Events {
        dt: (s.step - prev.step) as f64 * dt,
        divisions,
        apoptoses,
    })
}

fn scale_units(p: &mut Profile, u: &Units) {
    for (name, rows) in p.quantities.iter_mut() {
        let f = match name.as_str() {
            "v_out" | "v_r" => u.v_scale,
            "division_rate" | "apoptosis_rate" => u.rate_scale,
            _ => 1.0,
        };
        if f != 1.0 {
            for r in rows.iter_mut() {
                r.value *= f;
                r.error *= f;
            }
        }
    }
}

/// The outward direction at a position: radial from the centre of mass (colony), away
/// from the strip centre (strip), +x (bulk).
pub fn outward(geometry: Geometry, p: [f64; 2], com: [f64; 2], centre: f64) -> [f64; 2] {
    match geometry {
        Geometry::Colony => {
            let d = [p[0] - com[0], p[1] - com[1]];
            let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if r > 1e-12 {
                [d[0] / r, d[1] / r]
            } else {
                [1.0, 0.0]
            }
        }
        Geometry::Strip => [if p[0] >= centre { 1.0 } else { -1.0 }, 0.0],
        Geometry::Bulk => [1.0, 0.0],
    }
}

/// Per-particle local pressure: −½ tr of the stress of the disk of radius R about each
/// particle, kinetic part about the disk's mean velocity.
pub fn local_pressure(s: &Sample, virial: &[[f64; 4]], radius: f64, mass: f64) -> Vec<f64> {
    use rayon::prelude::*;
    let grid = crate::grid::Grid::new(&s.pos, s.sim_box, radius);
    let area = std::f64::consts::PI * radius * radius;
    (0..s.pos.len())
        .into_par_iter()
        .map(|i| {
            let mut idx = vec![i];
            grid.for_neighbors(i, |j, _| idx.push(j));
            let n = idx.len() as f64;
            let (mut tw, mut su, mut suu) = (0.0, [0.0; 2], 0.0);
            for &j in &idx {
                let w = virial[j];
                let v = s.vel[j];
                tw += w[0] + w[3];
                su[0] += v[0];
                su[1] += v[1];
                suu += v[0] * v[0] + v[1] * v[1];
            }
            let tk = mass * (suu - (su[0] * su[0] + su[1] * su[1]) / n);
            (tw + tk) / (2.0 * area)
        })
        .collect()
}

fn snapshot(
    ctx: &Context,
    s: &Sample,
    sums: &HashMap<u64, (f64, u32)>,
    samples: usize,
) -> Snapshot {
    let o = &ctx.opts;
    let com = s.com();
    let centre = shape::strip_fronts(s, o.front_row).map_or(0.0, |f| f.centre());
    let now = match &s.virial {
        Some(v) => local_pressure(s, v, o.snapshot_radius, ctx.params.mass),
        None => vec![0.0; s.n_particles()],
    };
    // Time average by particle where the window's last block saw it; else this frame.
    let local: Vec<f64> = s
        .particle_id
        .iter()
        .zip(&now)
        .map(|(id, p)| match sums.get(id) {
            Some(&(sum, n)) if n > 0 => sum / n as f64,
            _ => *p,
        })
        .collect();
    let bc = shape::boundary_particles(s, o.boundary_radius, o.boundary_angle);
    let mut pol = Vec::with_capacity(s.n_particles());
    let mut age = Vec::with_capacity(s.n_particles());
    for i in 0..s.n_particles() {
        let c = s.cell_of[i] as usize;
        let th = s.theta[c];
        let e = outward(ctx.geometry, s.pos[i], com, centre);
        pol.push(th.cos() * e[0] + th.sin() * e[1]);
        age.push(ctx.time_of(s.step.saturating_sub(s.birth_step[c])));
    }
    Snapshot {
        step: s.step,
        t: ctx.time_of(s.step),
        pos: s.pos.clone(),
        local_pressure: local,
        averaged_over: samples.max(1),
        polarization: pol,
        age,
        boundary: bc,
        edge: colony_edge(ctx, s, &shape::clusters(s, o.cluster_link)),
    }
}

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
        return Phase {
            phase: Some("I".into()),
            name: "finite".into(),
            reason: "the colony died out".into(),
            uncertain: false,
            numbers,
        };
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
        return Phase {
            phase: Some("IV".into()),
            name: "scattered".into(),
            reason: format!(
                "the largest cluster holds on average {:.1}% of the cells, below {:.0}%",
                100.0 * fmean,
                100.0 * o.scattered_fraction
            ),
            uncertain: (fmean - o.scattered_fraction).abs() < 0.02,
            numbers,
        };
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
        return Phase {
            phase: Some("I".into()),
            name: "finite".into(),
            reason,
            uncertain: growth
                .error
                .is_some_and(|e| (growth.value - threshold * nmean).abs() < 2.0 * e),
            numbers,
        };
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
    Phase {
        phase: Some(ph.into()),
        name: name.into(),
        reason: format!(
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
        ),
        uncertain,
        numbers,
    }
}

/// Front positions averaged over the time-series rows of a window: the geometry the
/// window's profiles and speed belong to (the final frame can be far from it).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrontMean {
    pub half_width: Option<f64>,
    pub x0_left: Option<f64>,
    pub x0_right: Option<f64>,
    pub r0: Option<f64>,
    /// Rows averaged.
    pub rows: usize,
}

impl Analysis {
    /// [`FrontMean`] over the rows with step in `w` (inclusive).
    pub fn front_mean(&self, w: [u64; 2]) -> FrontMean {
        let rows: Vec<&SeriesRow> = self
            .series
            .iter()
            .filter(|r| r.step >= w[0] && r.step <= w[1])
            .collect();
        let mean = |f: &dyn Fn(&SeriesRow) -> Option<f64>| {
            let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        FrontMean {
            half_width: mean(&|r| r.half_width),
            x0_left: mean(&|r| r.x0_left),
            x0_right: mean(&|r| r.x0_right),
            r0: mean(&|r| r.r0),
            rows: rows.len(),
        }
    }

    pub fn profile(&self, kind: ProfileKind) -> Option<&(Profile, Option<Balance>)> {
        self.profiles.iter().find(|(p, _)| p.kind == kind)
    }

    /// Rows of a quantity of a profile.
    pub fn rows(&self, kind: ProfileKind, q: &str) -> Option<&Vec<Row>> {
        self.profile(kind).and_then(|(p, _)| p.quantities.get(q))
    }
}

#[cfg(test)]
mod phase_rule_tests {
    use super::*;

    /// A strip growing from 300 cells at 1e5 steps per t·k_a, to `last_step`, ending
    /// with `end_cells`; a tensile bulk (II at face value).
    fn phase_of(last_step: u64, end_cells: usize, max_cells: u64) -> Phase {
        let opts = MeasureOptions {
            run_max_cells: Some(max_cells),
            ..Default::default()
        };
        let params = colony_core::Config::default().params().unwrap();
        let ctx = Context::new(params, opts, &colony_core::geometry::SimBox::strip(15.0)).unwrap();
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
        let est = |v: f64| Estimate::new(v, Some(0.01 * v));
        let fits = Fits {
            growth: Some(est(500.0)),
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
        classify(&ctx, &fits, Some(&bulk), &rows, [last_step / 2, last_step])
    }

    /// The phase of a long strip with the given dN/dt ± error at N = 600, in `units`.
    fn phase_with_growth(v: f64, e: f64, units: crate::options::OutputUnits) -> Phase {
        let opts = MeasureOptions {
            units,
            ..Default::default()
        };
        let params = colony_core::Config::default().params().unwrap();
        let ctx = Context::new(params, opts, &colony_core::geometry::SimBox::strip(15.0)).unwrap();
        let fits = Fits {
            growth: Some(Estimate::new(v, Some(e))),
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
        classify(&ctx, &fits, Some(&bulk), &[], [250_000, 500_000])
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

#[cfg(test)]
mod edge_series_tests {
    use super::*;
    use colony_core::geometry::SimBox;
    use colony_core::state::{NO_PARENT, NewCell};

    /// The series row of a square lattice of 12 × 12 sites (spacing 1.05, cells along x)
    /// with the 4 × 4 sites 4..8 in x and y left out, in `bx`.
    fn row_in(bx: SimBox) -> SeriesRow {
        let mut st = colony_core::State::new(bx);
        let a = 1.05;
        for j in 0..12 {
            for i in (0..12).step_by(2) {
                if (4..8).contains(&i) && (4..8).contains(&j) {
                    continue;
                }
                let (x, y) = (i as f64 * a - 6.0, j as f64 * a - 6.0);
                st.add_cell(NewCell {
                    pos_a: bx.wrap([x, y]),
                    pos_b: bx.wrap([x + a, y]),
                    vel_a: [0.0; 2],
                    vel_b: [0.0; 2],
                    theta: 0.0,
                    parent: NO_PARENT,
                    generation: 0,
                })
                .unwrap();
            }
        }
        let params = colony_core::Config::default().params().unwrap();
        let ctx = Context::new(params, MeasureOptions::default(), &bx).unwrap();
        let mut an = Analyzer::new(ctx, [0, 10], [0, 10], "test").unwrap();
        an.add_series_sample(&Sample::from_state(&st, None));
        an.series.pop().unwrap()
    }

    #[test]
    fn a_colony_counts_its_outer_edge_and_its_hole_apart() {
        let r = row_in(SimBox::open());
        // The rim: rows 0 and 11 (6 cells each), and the end cells of rows 1..10.
        assert_eq!(r.boundary_cells, 2 * 6 + 2 * 10);
        // The hole's contour runs through sites 3 and 8, cutting the corners along the
        // diagonals (1.48σ, tissue): a square of side 5a less 4 half cells, 12 cells.
        assert_eq!((r.holes, r.hole_cells), (Some(1), Some(12)));
        let area = r.hole_area.unwrap();
        assert!(
            (area - 23.0 * 1.05f64.powi(2)).abs() < 1e-9,
            "hole area {area}"
        );
        // The angular-gap rule sees both rims: the same cells.
        assert_eq!(r.boundary_cells_all, 32 + 12);
        assert!(r.r0.is_some() && r.edge_roughness.is_some());
    }

    #[test]
    fn a_strip_keeps_the_angular_gap_count() {
        let r = row_in(SimBox::strip(30.0));
        assert_eq!(r.boundary_cells, r.boundary_cells_all);
        assert_eq!((r.holes, r.hole_area, r.hole_cells), (None, None, None));
        assert_eq!((r.r0, r.edge_roughness), (None, None));
    }
}
