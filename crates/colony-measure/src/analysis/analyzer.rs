//! The analyzer's methods: samples in, [`Analysis`] out.

use super::frame::{colony_edge, edge_radius, events_since, snapshot};
use super::*;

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

#[cfg(test)]
mod edge_series_tests {
    use super::*;
    use colony_core::geometry::SimBox;
    use colony_core::state::NewCell;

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
                st.add_cell(NewCell::at_rest(bx.wrap([x, y]), bx.wrap([x + a, y])))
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
