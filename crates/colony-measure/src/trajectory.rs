//! Analysis of a saved trajectory: every chosen frame is loaded exactly, its forces are
//! recomputed (they equal the run's: the noise is keyed by step), and it is fed to the
//! same [`Analyzer`] the in-run observer uses.

use crate::analysis::{Analysis, Analyzer, Context};
use crate::error::{MeasureError, Result};
use crate::observer::profile_needs;
use crate::options::MeasureOptions;
use crate::sample::{Needs, Sample};
use colony_core::gsd_io::Trajectory;
use colony_core::run::{CONFIG, TRAJECTORY};
use colony_core::{Config, Simulation};
use std::path::{Path, PathBuf};

/// Which frames to analyse and how.
#[derive(Clone, Debug, Default)]
pub struct TrajectoryRequest {
    /// First and last frame (negative counts from the end); default all.
    pub from: Option<i64>,
    pub to: Option<i64>,
    /// Use every n-th frame (1 = all).
    pub stride: usize,
    /// Options replacing the run's `[measure]` section.
    pub options: Option<MeasureOptions>,
    /// A config replacing the one stored with the run.
    pub config: Option<Config>,
}

/// Where a run's files are: (run directory, trajectory file).
pub fn locate(input: &Path) -> Result<(PathBuf, PathBuf)> {
    if input.is_dir() {
        let t = input.join(TRAJECTORY);
        if !t.exists() {
            return Err(MeasureError::Input(format!(
                "{} holds no {TRAJECTORY}: give a run directory or a GSD file",
                input.display()
            )));
        }
        Ok((input.to_path_buf(), t))
    } else if input.exists() {
        let dir = input
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Ok((dir.to_path_buf(), input.to_path_buf()))
    } else {
        Err(MeasureError::Input(format!(
            "{} does not exist",
            input.display()
        )))
    }
}

/// Where `colony analyze` writes by default inside a run directory: beside the
/// in-run `analysis/`, never over it (the two sample the run differently).
pub const FRAMES_ANALYSIS_DIR: &str = "analysis-frames";

/// The default output directory of an analysis of `input`.
pub fn default_out(input: &Path) -> Result<PathBuf> {
    Ok(locate(input)?.0.join(FRAMES_ANALYSIS_DIR))
}

/// Whether `dir` holds an in-run measurement (its phases.json has the in-run record).
pub fn holds_in_run_analysis(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(crate::output::PHASES)).is_ok_and(|t| t.contains("\"in_run\""))
}

fn frame_err(f: u64, e: colony_core::ColonyError) -> MeasureError {
    MeasureError::Input(format!("frame {f}: {e}"))
}

/// Analyses a run directory or GSD file.
pub fn analyze_trajectory(input: &Path, req: &TrajectoryRequest) -> Result<Analysis> {
    let (dir, path) = locate(input)?;
    let traj = Trajectory::open(&path)?;
    let n = traj.n_frames();
    if let Some(d) = traj.damage()
        && n > 0
    {
        log::warn!(
            "{} is damaged ({}): analysing its {n} complete frame(s), the last is frame {}",
            path.display(),
            d.reason,
            n - 1
        );
    }
    if n == 0 {
        return Err(MeasureError::Input(format!(
            "{} holds no complete frame (an empty or truncated trajectory)",
            path.display()
        )));
    }
    if !traj.is_colony() {
        return Err(MeasureError::Input(format!(
            "{} holds no colony state (log/particles/position_f64): a GSD file from another program (schema `{}`) can only start a run, through init.kind = \"frame\"",
            path.display(),
            traj.schema()
        )));
    }
    let cfg = match &req.config {
        Some(c) => c.clone(),
        None if dir.join(CONFIG).exists() => Config::from_file(&dir.join(CONFIG))?,
        None => match traj.config() {
            Some(t) => Config::from_toml_str(&t)?,
            None => {
                return Err(MeasureError::Input(format!(
                    "{} stores no config and {} has no {CONFIG}: put the run's config.toml beside it",
                    path.display(),
                    dir.display()
                )));
            }
        },
    };
    let params = cfg.params()?;
    let opts = match &req.options {
        Some(o) => o.clone(),
        None => MeasureOptions::from_config(&cfg)?,
    };
    let from = traj.index(req.from.unwrap_or(0))?;
    let to = traj.index(req.to.unwrap_or(-1))?;
    if to < from {
        return Err(MeasureError::Input(format!(
            "--from frame {from} comes after --to frame {to}"
        )));
    }
    let stride = req.stride.max(1);
    let frames: Vec<u64> = (from..=to).step_by(stride).collect();
    let steps: Vec<u64> = frames
        .iter()
        .map(|&f| traj.step(f).map_err(|e| frame_err(f, e)))
        .collect::<Result<_>>()?;
    if steps.windows(2).any(|w| w[1] <= w[0]) {
        return Err(MeasureError::Input(format!(
            "{}: frame steps do not increase (a restarted run appended to an older file?)",
            path.display()
        )));
    }
    let first = traj
        .read(frames[0] as i64)
        .map_err(|e| frame_err(frames[0], e))?;
    let ctx = Context::new(params.clone(), opts, &first.sim_box)?;
    let (s0, s1) = (steps[0], steps[steps.len() - 1]);
    let tl = ctx.units.time_label.clone();
    let check = |name: &str, w: [f64; 2]| -> Result<[u64; 2]> {
        let ws = ctx.window_steps(w);
        if ws[0] < s0 || ws[1] > s1 {
            return Err(MeasureError::Window(format!(
                "measure.{name} = [{}, {}] ({tl}) is not inside the analysed frames ({tl} = {:.4}..{:.4}, frames {from}..{to}): \
                 it is longer than the run or the frame range",
                w[0],
                w[1],
                ctx.time_of(s0),
                ctx.time_of(s1)
            )));
        }
        Ok(ws)
    };
    let window = match ctx.opts.window {
        Some(w) => check("window", w)?,
        None => [s0 + (s1 - s0) / 2, s1],
    };
    let fit = match ctx.opts.fit_window {
        Some(w) => check("fit_window", w)?,
        None => window,
    };
    let mode = profile_needs(&ctx.opts);
    let mut an = Analyzer::new(ctx, window, fit, format!("trajectory {}", path.display()))?;
    let last = frames.len() - 1;
    for (k, &f) in frames.iter().enumerate() {
        let state = traj.read(f as i64).map_err(|e| frame_err(f, e))?;
        let step = state.step;
        let needs_virial = an.wants_profile(step) || k == last;
        let sample = if needs_virial {
            let mut sim = Simulation::new(params.clone(), state).map_err(|e| frame_err(f, e))?;
            sim.prepare().map_err(|e| frame_err(f, e))?;
            Sample::from_sim(
                &sim,
                if an.wants_profile(step) {
                    mode
                } else {
                    Needs {
                        pairs: false,
                        ..mode
                    }
                },
            )
        } else {
            Sample::from_state(&state, None)
        };
        if an.wants_profile(step) {
            an.add_profile_sample(&sample)?;
        } else if k < last && an.in_window(steps[k + 1]) {
            let mut s = sample.clone();
            s.virial = None;
            an.add_profile_sample(&s)?;
        }
        an.add_series_sample(&sample);
        if k == last {
            let mut s = sample;
            s.pairs = None;
            an.set_snapshot(s);
        }
    }
    if an.series_len() == 0 {
        return Err(MeasureError::Input("no frame was analysed".into()));
    }
    an.finish()
}

/// Analyses and writes the results into `out` (default `DIR/analysis`).
pub fn analyze_and_write(
    input: &Path,
    req: &TrajectoryRequest,
    out: Option<&Path>,
) -> Result<(Analysis, Vec<PathBuf>)> {
    let a = analyze_trajectory(input, req)?;
    let out = match out {
        Some(o) => o.to_path_buf(),
        None => default_out(input)?,
    };
    let files = crate::output::write_analysis(&a, &out, serde_json::json!({}))?;
    Ok((a, files))
}
