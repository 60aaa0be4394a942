//! In-run measurement: an [`Observer`] that samples profiles every `measure.every` steps
//! inside the window and the time series every `measure.series_every` steps, and writes
//! `OUT/analysis/` when the run ends. It times itself, so the cost of measuring is known.

use crate::analysis::{Analyzer, Context};
use crate::error::{MeasureError, Result};
use crate::options::MeasureOptions;
use crate::options::StressAssignment;
use crate::sample::{Needs, Sample};
use colony_core::run::{Observer, Progress};
use colony_core::{Config, Simulation};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Name of the analysis directory inside a run directory.
pub const ANALYSIS_DIR: &str = "analysis";

pub struct MeasureObserver {
    analyzer: Option<Analyzer>,
    every: u64,
    series_every: u64,
    mode: Needs,
    spent: Duration,
    started: Instant,
    profile_samples: u64,
    series_samples: u64,
    /// The first error while measuring; measuring stops, the run goes on.
    failed: Option<MeasureError>,
    first_step: u64,
}

/// What a profile sample needs under these options.
pub fn profile_needs(o: &MeasureOptions) -> Needs {
    Needs {
        virial: true,
        pairs: o.stress_assignment == StressAssignment::Bond,
        noise: o.virial_noise,
    }
}

impl MeasureObserver {
    /// For a run from `start_step` to `total_steps` of `cfg` (its `[measure]` section, or
    /// the defaults). Checks the options and the window before the run starts.
    pub fn new(cfg: &Config, sim: &Simulation, start_step: u64, total_steps: u64) -> Result<Self> {
        let opts = MeasureOptions::from_config(cfg)?;
        let ctx = Context::new(sim.params().clone(), opts, &sim.state().sim_box)?;
        let o = ctx.opts.clone();
        let (t0, t1) = (ctx.time_of(start_step), ctx.time_of(total_steps));
        let tl = ctx.units.time_label.clone();
        let check = |name: &str, w: [f64; 2]| -> Result<()> {
            let tol = 0.5 * ctx.params.dt * ctx.units.time_scale;
            if w[1] > t1 + tol {
                return Err(MeasureError::Window(format!(
                    "measure.{name} = [{}, {}] ends after the run ({tl} = {t1:.4}): it is longer than the run",
                    w[0], w[1]
                )));
            }
            if w[0] < t0 - tol {
                return Err(MeasureError::Window(format!(
                    "measure.{name} = [{}, {}] starts before this run's first step ({tl} = {t0:.4})",
                    w[0], w[1]
                )));
            }
            Ok(())
        };
        let window = match o.window {
            Some(w) => {
                check("window", w)?;
                ctx.window_steps(w)
            }
            None => [start_step + (total_steps - start_step) / 2, total_steps],
        };
        let fit = match o.fit_window {
            Some(w) => {
                check("fit_window", w)?;
                ctx.window_steps(w)
            }
            None => window,
        };
        let every = o.every;
        let first = window[0].div_ceil(every) * every;
        let n_samples = if window[1] >= first {
            (window[1] - first) / every + 1
        } else {
            0
        };
        if !ctx.profiles.is_empty() && n_samples < 2 {
            return Err(MeasureError::TooFewSamples(format!(
                "the window {tl} = {:.4}..{:.4} holds {n_samples} profile sample(s) at measure.every = {every} steps; \
                 error bars need at least 2",
                ctx.time_of(window[0]),
                ctx.time_of(window[1])
            )));
        }
        let series_every = o.series_every();
        let mode = profile_needs(&o);
        let analyzer = Analyzer::new(ctx, window, fit, "in-run")?;
        Ok(MeasureObserver {
            analyzer: Some(analyzer),
            every,
            series_every,
            mode,
            spent: Duration::ZERO,
            started: Instant::now(),
            profile_samples: 0,
            series_samples: 0,
            failed: None,
            first_step: start_step,
        })
    }

    fn sample(&mut self, sim: &Simulation) -> Result<()> {
        let Some(an) = self.analyzer.as_mut() else {
            return Ok(());
        };
        let s = sim.state().step;
        if s.is_multiple_of(self.every) {
            if an.wants_profile(s) {
                an.add_profile_sample(&Sample::from_sim(sim, self.mode))?;
                self.profile_samples += 1;
            } else if s < an.window[0] && s + self.every >= an.window[0] {
                // The reference for the first window sample's divisions and apoptoses.
                an.add_profile_sample(&Sample::from_sim(sim, Needs::NONE))?;
            }
        }
        if s.is_multiple_of(self.series_every) {
            an.add_series_sample(&Sample::from_sim(sim, Needs::NONE));
            self.series_samples += 1;
        }
        Ok(())
    }

    /// Finishes after the run: samples the final state for the snapshot (and the time
    /// series), then writes `out/analysis/`. Returns the files written.
    pub fn finish(mut self, sim: &mut Simulation, out: &Path) -> Result<Vec<PathBuf>> {
        let wall = self.started.elapsed();
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        let Some(mut an) = self.analyzer.take() else {
            return Err(MeasureError::Input(
                "the measurement was already finished".into(),
            ));
        };
        if sim.state().step < an.window[1].max(an.fit_window[1]) {
            for m in an.stopped_at(sim.state().step, self.first_step) {
                log::warn!("{m}");
            }
        }
        if sim.state().cells.is_empty() {
            log::warn!("the tissue died out: no final snapshot");
        } else {
            sim.prepare()?;
            if an.last_series_step() != Some(sim.state().step) {
                an.add_series_sample(&Sample::from_sim(sim, Needs::NONE));
            }
            an.set_snapshot(Sample::from_sim(
                sim,
                Needs {
                    pairs: false,
                    ..self.mode
                },
            ));
        }
        let analysis = an.finish()?;
        let frac = self.spent.as_secs_f64() / wall.as_secs_f64().max(1e-9);
        let extra = serde_json::json!({
            "in_run": {
                "measure_seconds": self.spent.as_secs_f64(),
                "run_seconds": wall.as_secs_f64(),
                "cost_fraction": frac,
                "profile_samples": self.profile_samples,
                "series_samples": self.series_samples,
                "every": self.every,
                "series_every": self.series_every,
            }
        });
        log::info!(
            "in-run measurement took {:.2} s of {:.2} s ({:.1}%)",
            self.spent.as_secs_f64(),
            wall.as_secs_f64(),
            100.0 * frac
        );
        crate::output::write_analysis(&analysis, &out.join(ANALYSIS_DIR), extra)
    }

    /// Seconds spent measuring so far.
    pub fn spent(&self) -> f64 {
        self.spent.as_secs_f64()
    }
}

impl Observer for MeasureObserver {
    fn next_wanted(&self, step: u64) -> u64 {
        let next = |e: u64| (step / e.max(1) + 1) * e.max(1);
        next(self.every).min(next(self.series_every))
    }
    fn after_step(&mut self, sim: &Simulation) -> colony_core::Result<()> {
        let s = sim.state().step;
        if self.failed.is_some()
            || (!s.is_multiple_of(self.every) && !s.is_multiple_of(self.series_every))
        {
            return Ok(());
        }
        let t = Instant::now();
        if let Err(e) = self.sample(sim) {
            // A measurement problem must not end a long run: stop measuring, report at the end.
            log::error!("measurement stopped at step {s}: {e}");
            self.failed = Some(e);
        }
        self.spent += t.elapsed();
        Ok(())
    }
}

/// Forwards every hook to two observers (e.g. the progress display and the measurement).
pub struct FanOut<'a> {
    pub first: &'a mut dyn Observer,
    pub second: &'a mut dyn Observer,
}

impl Observer for FanOut<'_> {
    fn progress(&mut self, p: &Progress) {
        self.first.progress(p);
        self.second.progress(p);
    }
    fn after_step(&mut self, sim: &Simulation) -> colony_core::Result<()> {
        self.first.after_step(sim)?;
        self.second.after_step(sim)
    }
    fn wants_virial(&self, step: u64) -> bool {
        self.first.wants_virial(step) || self.second.wants_virial(step)
    }
    fn next_wanted(&self, step: u64) -> u64 {
        self.first
            .next_wanted(step)
            .min(self.second.next_wanted(step))
    }
}
