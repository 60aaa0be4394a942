//! A run with its outputs: `trajectory.gsd`, `timeseries.csv` and `summary.json` in one
//! directory. Schedules are keyed on integer steps; files are synced per frame/row and
//! the summary is replaced atomically, so nothing is ever left half-written.

use crate::config::Config;
use crate::error::{ColonyError, Result};
use crate::gsd_io::TrajectoryWriter;
use crate::observe;
use crate::simulation::Simulation;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const TRAJECTORY: &str = "trajectory.gsd";
pub const TIMESERIES: &str = "timeseries.csv";
pub const SUMMARY: &str = "summary.json";
pub const CONFIG: &str = "config.toml";
/// Physics changes allowed at restarts (`colony run --restart --allow-changes`): a list of
/// {field, old, new, step}, copied into the summary.
pub const CHANGES: &str = "config-changes.json";

/// Header of the time series (timeseries.csv), one row per [`timeseries_row`].
pub const TS_HEADER: &str = "step,t,t_ka,cells,particles,divisions,apoptoses,kBT,pressure,extent";

/// What a progress display needs.
#[derive(Clone, Debug)]
pub struct Progress {
    pub step: u64,
    pub start_step: u64,
    pub total_steps: u64,
    pub t_ka: f64,
    pub cells: usize,
    pub particle_steps_per_s: f64,
    pub eta_s: f64,
}

/// Hooks into a run: progress display and in-run measurements.
pub trait Observer {
    fn progress(&mut self, _p: &Progress) {}
    /// Called after every step (with a device backend, at least at the steps
    /// [`Observer::next_wanted`] names), with forces matching the state.
    fn after_step(&mut self, _sim: &Simulation) -> Result<()> {
        Ok(())
    }
    /// The first step after `step` at which [`Observer::after_step`] must see the state
    /// (a device backend runs to it without host copies). Every step by default.
    fn next_wanted(&self, step: u64) -> u64 {
        step + 1
    }
    /// Steps at which [`Observer::after_step`] needs the virial.
    fn wants_virial(&self, _step: u64) -> bool {
        false
    }
}

pub struct NoObserver;
impl Observer for NoObserver {}

#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub status: String,
    pub message: Option<String>,
    pub version: String,
    pub seed: u32,
    pub threads: usize,
    pub start_step: u64,
    pub final_step: u64,
    pub total_steps: u64,
    pub t_final: f64,
    pub t_ka_final: f64,
    pub cells: usize,
    pub particles: usize,
    pub divisions: u64,
    pub apoptoses: u64,
    pub wall_time_s: f64,
    pub particle_steps: f64,
    pub particle_steps_per_s: f64,
    pub neighbor_builds: u64,
    /// Seconds of this part's steps by phase (events, neighbour list, the full and the
    /// dissipative force pass, integration, other): where the wall time went.
    pub phase_seconds: crate::backend::Timers,
    pub last_frame_step: Option<u64>,
    /// The adapter of a device backend (name, driver, whether it is a CPU
    /// implementation); absent for CPU runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub device: Option<crate::backend::Device>,
    /// Physics changed at restarts: {field, old, new, step} (empty when none).
    pub config_changes: serde_json::Value,
    /// The config of the last part (earlier parts: `config_changes`).
    pub config: Config,
    pub params_simulation_units: crate::config::Params,
    pub units: serde_json::Value,
}

/// Writes `data` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, data: &[u8]) -> Result<()> {
    let tmp = path.with_extension("tmp");
    let res = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(data)?;
        f.sync_all()
    });
    if let Err(e) = res {
        // Leave neither a 0-byte temporary nor a half-written file behind (disk full).
        let _ = std::fs::remove_file(&tmp);
        return Err(ColonyError::io(path, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ColonyError::io(path, e)
    })
}

fn units_doc() -> serde_json::Value {
    serde_json::json!({
        "simulation": "σ = 1 (particle diameter), ε = 1 (reference adhesion), m = 1, τ = σ·sqrt(m/ε)",
        "reduced": "lengths in σ, time t·k_a, energies in ε; v* = v/(σ k_a), γ* = γ k_a σ²/ε, P* = P σ²/ε",
        "params_simulation_units": {
            "dt": "τ", "mass": "m", "kbt": "ε", "g": "ε/σ", "epsilon": "ε", "v0": "σ/τ",
            "k_a": "1/τ", "gamma_c": "m/τ", "gamma_t": "m/τ", "gamma_b": "m/τ",
            "r_pp": "σ", "sigma_bar": "σ", "r_c": "σ", "r_d": "σ", "d_r": "1/τ", "skin": "σ",
            "barostat.p0": "ε/σ²", "barostat.t_p": "τ"
        },
        "timeseries": {"t": "τ", "t_ka": "t·k_a", "kBT": "ε", "pressure": "ε/σ² (2D virial)", "extent": "σ"}
    })
}

/// Most steps a chunked backend runs between two looks at the state.
const CHUNK: u64 = 500;

/// The first multiple of `every` after `s`.
fn next_multiple(s: u64, every: u64) -> u64 {
    (s / every + 1) * every
}

/// Runs `sim` until `total_steps`, writing into `out`. With `resume`, appends to the
/// outputs already there (the state must come from their last frame).
///
/// ```
/// use colony_core::{Config, Simulation, run};
/// let cfg = Config::from_toml_str("[run]\nsteps = 200\n[output]\ntrajectory_every = 100\n").unwrap();
/// let mut sim = Simulation::from_config(&cfg).unwrap();
/// let dir = tempfile::tempdir().unwrap();
/// let s = run::run(&cfg, &mut sim, dir.path(), 200, false, 1, &mut run::NoObserver).unwrap();
/// assert_eq!((s.status.as_str(), s.final_step), ("completed", 200));
/// let last = colony_core::gsd_io::read_state(&dir.path().join(run::TRAJECTORY), -1).unwrap();
/// assert_eq!(last.step, 200);
/// // Going on with the same simulation appends; each summary times its own part.
/// let s2 = run::run(&cfg, &mut sim, dir.path(), 400, true, 1, &mut run::NoObserver).unwrap();
/// assert_eq!((s2.start_step, s2.final_step), (200, 400));
/// for s in [&s, &s2] {
///     let phases = s.phase_seconds.total();
///     assert!(phases > 0.0 && phases <= s.wall_time_s, "{phases} {}", s.wall_time_s);
/// }
/// ```
pub fn run(
    cfg: &Config,
    sim: &mut Simulation,
    out: &Path,
    total_steps: u64,
    resume: bool,
    threads: usize,
    obs: &mut dyn Observer,
) -> Result<RunSummary> {
    // One writer per run directory (re-entrant: the command line locked it already).
    let _lock = crate::lock::lock_dir(out)?;
    let cfg_text = cfg.to_toml_string();
    let traj_path = out.join(TRAJECTORY);
    let ts_path = out.join(TIMESERIES);
    let start_step = sim.state().step;
    let mut traj = if resume {
        // Record what runs now; a different earlier config is kept beside it.
        let cfg_path = out.join(CONFIG);
        let old = std::fs::read_to_string(&cfg_path).unwrap_or_default();
        if old != cfg_text {
            if !old.is_empty() {
                let keep = out.join(format!("config.until-step-{start_step}.toml"));
                std::fs::rename(&cfg_path, &keep).map_err(|e| ColonyError::io(&keep, e))?;
            }
            write_atomic(&cfg_path, cfg_text.as_bytes())?;
        }
        TrajectoryWriter::append(&traj_path)?
    } else {
        write_atomic(&out.join(CONFIG), cfg_text.as_bytes())?;
        TrajectoryWriter::create(&traj_path)?
    };
    let (mut ts, has_start_row) = open_timeseries(&ts_path, resume, start_step)?;
    let every_frame = cfg.output.trajectory_every;
    let every_ts = cfg.output.timeseries_every.max(1);
    let max_cells = cfg.run.max_cells as usize;
    let p = sim.params().clone();
    let mut last_frame = if resume { Some(start_step) } else { None };
    // The last frame written that passed the sanity check: after a blow-up the last
    // frame written may already be far from equilibrium.
    let mut last_good = if resume { Some(start_step) } else { None };
    let t_max = frame_temperature_bound(&p);
    let mut health = Health::default();
    // The summary's phase seconds are this call's, however often the simulation ran.
    sim.reset_timers();
    let t0 = Instant::now();
    let mut particle_steps = 0.0;
    let mut last_progress = Instant::now();
    let mut status = "completed".to_string();
    let mut message = None;

    sim.set_want_virial(true);
    sim.prepare()?;
    if !resume {
        traj.write(sim.state(), Some(&cfg_text))?;
        sim.invalidate_forces();
        sim.prepare()?;
        last_frame = Some(sim.state().step);
        if frame_is_sane(sim.state(), p.mass, t_max) {
            last_good = last_frame;
        }
        sim.refresh_virial();
        write_row(&mut ts, &ts_path, sim)?;
    } else if start_step == 0 && !has_start_row {
        // Killed between its first frame and its first row: the row of step 0 is
        // computed as the first run would have (the frame rebuilt, forces recomputed).
        sim.refresh_virial();
        write_row(&mut ts, &ts_path, sim)?;
    }
    let result: Result<()> = (|| {
        while sim.state().step < total_steps {
            let next = sim.state().step + 1;
            sim.set_want_virial(
                next.is_multiple_of(every_ts) || next == total_steps || obs.wants_virial(next),
            );
            let n_before = sim.state().particles.len();
            let s0 = sim.state().step;
            if sim.prefers_chunks() {
                // To the next step anything looks at: a row, a frame, an observer, the end
                // (at most CHUNK, so that max_cells and progress are checked).
                let mut to = (s0 + CHUNK).min(total_steps).min(obs.next_wanted(s0));
                to = to.min(next_multiple(s0, every_ts));
                if every_frame > 0 {
                    to = to.min(next_multiple(s0, every_frame));
                }
                let to = to.max(s0 + 1);
                sim.set_want_virial(
                    to.is_multiple_of(every_ts) || to == total_steps || obs.wants_virial(to),
                );
                sim.advance(to - s0)?;
            } else {
                sim.step()?;
            }
            particle_steps += n_before as f64 * (sim.state().step - s0) as f64;
            obs.after_step(sim)?;
            let s = sim.state().step;
            let last = s == total_steps;
            if s.is_multiple_of(every_ts) || last {
                write_row(&mut ts, &ts_path, sim)?;
                health.look(sim.state(), p.mass, t_max, last)?;
            }
            let extinct = sim.state().cells.is_empty();
            let too_many = sim.state().cells.len() > max_cells;
            if ((every_frame > 0 && s.is_multiple_of(every_frame)) || last || too_many) && !extinct
            {
                traj.write(sim.state(), None)?;
                // Rebuild and recompute now, exactly as a restart from this frame will.
                last_frame = Some(s);
                if frame_is_sane(sim.state(), p.mass, t_max) {
                    last_good = last_frame;
                }
                health.look(sim.state(), p.mass, t_max, last)?;
                sim.invalidate_forces();
                sim.prepare()?;
            }
            if extinct {
                status = "extinct".into();
                message = Some(format!("all cells died by step {s}"));
                break;
            }
            if too_many {
                status = "max_cells".into();
                message = Some(format!(
                    "stopped at step {s}: {} cells > run.max_cells = {max_cells}",
                    sim.state().cells.len()
                ));
                break;
            }
            if last_progress.elapsed().as_secs_f64() > 0.5 || last {
                last_progress = Instant::now();
                let el = t0.elapsed().as_secs_f64();
                let rate = particle_steps / el.max(1e-9);
                let left = (total_steps - s) as f64 * sim.state().particles.len() as f64;
                obs.progress(&Progress {
                    step: s,
                    start_step,
                    total_steps,
                    t_ka: s as f64 * p.dt * p.k_a,
                    cells: sim.state().cells.len(),
                    particle_steps_per_s: rate,
                    eta_s: left / rate.max(1e-9),
                });
            }
        }
        Ok(())
    })();
    if let Err(e) = &result {
        status = if matches!(e, ColonyError::BlowUp { .. }) {
            "blew_up"
        } else {
            "failed"
        }
        .into();
        message = Some(match (last_good, last_frame) {
            (Some(g), Some(f)) if g == f => format!(
                "{e}; the last good frame (step {g}: finite, k_BT within {t_max:.3}) is in {}",
                traj_path.display()
            ),
            (Some(g), Some(f)) => format!(
                "{e}; the last good frame (step {g}: finite, k_BT within {t_max:.3}) is in {}; later frames up to step {f} failed that check",
                traj_path.display()
            ),
            (None, Some(f)) => format!(
                "{e}; no frame in {} passed the check (finite, k_BT within {t_max:.3}); the last one written is step {f}",
                traj_path.display()
            ),
            _ => e.to_string(),
        });
    }
    let wall = t0.elapsed().as_secs_f64();
    let st = sim.state();
    let summary = RunSummary {
        status,
        message: message.clone(),
        version: crate::VERSION.to_string(),
        seed: p.seed,
        threads,
        start_step,
        final_step: st.step,
        total_steps,
        t_final: st.step as f64 * p.dt,
        t_ka_final: st.step as f64 * p.dt * p.k_a,
        cells: st.cells.len(),
        particles: st.particles.len(),
        divisions: st.n_divisions,
        apoptoses: st.n_apoptoses,
        wall_time_s: wall,
        particle_steps,
        particle_steps_per_s: particle_steps / wall.max(1e-9),
        neighbor_builds: sim.stats().neighbor_builds,
        phase_seconds: sim.stats().timers,
        last_frame_step: last_frame,
        device: sim.backend_device(),
        config_changes: std::fs::read(out.join(CHANGES))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or_else(|| serde_json::json!([])),
        config: cfg.clone(),
        params_simulation_units: p,
        units: units_doc(),
    };
    let json = serde_json::to_vec_pretty(&summary).unwrap_or_default();
    let written = write_atomic(&out.join(SUMMARY), &json);
    match (&result, written) {
        // The first failure is the one to report (a full disk fails the frame first).
        (Err(_), Err(w)) => log::warn!("{w}"),
        (Ok(()), Err(w)) => return Err(w),
        _ => {}
    }
    match result {
        Ok(()) => Ok(summary),
        Err(e) => Err(match e {
            // The message starts with this error's own text; keep it once.
            ColonyError::BlowUp { step, reason } => ColonyError::BlowUp {
                step,
                reason: message
                    .map(|m| m.replacen(&format!("simulation blew up at step {step}: "), "", 1))
                    .unwrap_or(reason),
            },
            other => other,
        }),
    }
}

/// Kinetic temperature above which a frame no longer counts as a good one.
fn frame_temperature_bound(p: &crate::config::Params) -> f64 {
    (100.0 * p.kbt)
        .max(10.0 * p.epsilon)
        .max(10.0 * p.v0 * p.v0 * p.mass)
}

/// Consecutive failed looks after which a run has blown up, and the fewest steps they span.
pub const UNHEALTHY_LOOKS: u32 = 5;
pub const UNHEALTHY_STEPS: u64 = 1000;
/// At the end of a run, this many failed looks in a row suffice.
pub const UNHEALTHY_LOOKS_AT_END: u32 = 3;

/// The run's own health check (finite positions, k_BT within [`frame_temperature_bound`])
/// at every time-series row and frame: a run that keeps failing it has blown up, even if
/// no step moved a particle by more than the skin.
#[derive(Default)]
struct Health {
    /// Failed looks in a row, the step of the first and the temperature of the last.
    failed: u32,
    since: u64,
    last_t: f64,
    /// The step of the last look (rows and frames can fall on one step: counted once).
    at: Option<u64>,
}

impl Health {
    fn look(&mut self, st: &crate::state::State, mass: f64, t_max: f64, end: bool) -> Result<()> {
        if self.at == Some(st.step) {
            return Ok(());
        }
        self.at = Some(st.step);
        if frame_is_sane(st, mass, t_max) {
            self.failed = 0;
            return Ok(());
        }
        if self.failed == 0 {
            self.since = st.step;
        }
        self.failed += 1;
        self.last_t = observe::kinetic_temperature(st, mass);
        let sustained = self.failed >= UNHEALTHY_LOOKS && st.step - self.since >= UNHEALTHY_STEPS;
        if sustained || (end && self.failed >= UNHEALTHY_LOOKS_AT_END) {
            return Err(ColonyError::BlowUp {
                step: st.step,
                reason: format!(
                    "the state has failed the run's health check (finite, k_BT within {t_max:.3}) at every look since step {} ({} looks; k_BT = {:.4e} now)",
                    self.since, self.failed, self.last_t
                ),
            });
        }
        Ok(())
    }
}

fn frame_is_sane(st: &crate::state::State, mass: f64, t_max: f64) -> bool {
    let t = observe::kinetic_temperature(st, mass);
    t.is_finite()
        && t <= t_max
        && st
            .particles
            .pos
            .iter()
            .all(|r| r[0].is_finite() && r[1].is_finite())
}

struct Ts {
    w: std::io::BufWriter<std::fs::File>,
}

/// Opens the time series for appending; on a resume, keeps the rows up to the restart step
/// and says whether the restart step's own row is among them.
fn open_timeseries(path: &Path, resume: bool, start_step: u64) -> Result<(Ts, bool)> {
    let mut kept = String::from(TS_HEADER);
    kept.push('\n');
    let mut has_start_row = false;
    if resume {
        // Keep rows up to the restart step; later rows belong to the part being redone.
        let old = std::fs::read_to_string(path).map_err(|e| ColonyError::io(path, e))?;
        for line in old.lines().skip(1) {
            let Some(step) = line.split(',').next().and_then(|s| s.parse::<u64>().ok()) else {
                continue;
            };
            if step <= start_step && line.split(',').count() == TS_HEADER.split(',').count() {
                kept.push_str(line);
                kept.push('\n');
                has_start_row |= step == start_step;
            }
        }
    }
    write_atomic(path, kept.as_bytes())?;
    let f = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| ColonyError::io(path, e))?;
    Ok((
        Ts {
            w: std::io::BufWriter::new(f),
        },
        has_start_row,
    ))
}

fn write_row(ts: &mut Ts, path: &PathBuf, sim: &Simulation) -> Result<()> {
    let line = timeseries_row(sim);
    ts.w.write_all(line.as_bytes())
        .and_then(|_| ts.w.flush())
        .map_err(|e| ColonyError::io(path, e))
}

/// One time-series row of the current state (columns [`TS_HEADER`], newline included);
/// the pressure is NaN unless the last step computed the virial.
pub fn timeseries_row(sim: &Simulation) -> String {
    let st = sim.state();
    let p = sim.params();
    let (extent, area) = observe::extent(st);
    let pressure = sim.virial().map(|v| v.pressure(area)).unwrap_or(f64::NAN);
    format!(
        "{},{},{},{},{},{},{},{},{},{}\n",
        st.step,
        st.step as f64 * p.dt,
        st.step as f64 * p.dt * p.k_a,
        st.cells.len(),
        st.particles.len(),
        st.n_divisions,
        st.n_apoptoses,
        observe::kinetic_temperature(st, p.mass),
        pressure,
        extent
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_atomic_write_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        // The target is a directory: the rename fails after the temporary was written.
        let target = dir.path().join("summary.json");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("x"), "x").unwrap();
        let e = write_atomic(&target, b"{}").unwrap_err();
        assert!(e.to_string().contains("summary.json"), "{e}");
        assert!(!dir.path().join("summary.tmp").exists());
        // And into a missing directory: the error names the file, nothing is created.
        let e = write_atomic(&dir.path().join("nope/summary.json"), b"{}").unwrap_err();
        assert!(e.to_string().contains("nope/summary.json"), "{e}");
    }

    #[test]
    fn frames_far_from_equilibrium_do_not_count_as_good() {
        let cfg = Config::default();
        let p = cfg.params().unwrap();
        let mut st = crate::init::initial_state(&cfg, &p).unwrap();
        let t_max = frame_temperature_bound(&p);
        assert!(frame_is_sane(&st, p.mass, t_max));
        // k_BT ≈ 2867 against 0.1, as after the blow-up in issue 15.
        st.particles.vel[0] = [75.0, 0.0];
        st.particles.vel[1] = [-75.0, 0.0];
        assert!(!frame_is_sane(&st, p.mass, t_max));
        st.particles.vel[0] = [0.0, 0.0];
        st.particles.vel[1] = [0.0, 0.0];
        st.particles.pos[0][0] = f64::NAN;
        assert!(!frame_is_sane(&st, p.mass, t_max));
    }
}
