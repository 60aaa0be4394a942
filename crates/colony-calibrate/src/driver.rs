//! The calibration loop over sweep directories, one per target:
//!
//! ```text
//! DIR/spec.toml                the calibration spec as given
//! DIR/state.json               candidates (parameter points) and the stage reached
//! DIR/targets/NAME/            a `colony sweep` directory: one point per candidate and seed
//! DIR/calibration.json         the result: best parameters, uncertainties, every point
//! DIR/points.csv               one row per candidate: parameters, per-target value, error, z
//! DIR/plots/TARGET__PARAM.png  each target against each searched parameter
//! ```
//!
//! A spec with `[screen]` runs its Latin hypercube design instead (all of it in round 0)
//! and writes `screen.csv`, `screen-ranking.csv`, `screen.json` and `plots/screen-*.png`
//! (see [`crate::screen_report`]).
//!
//! Every stage is written before its runs start, and each run is a sweep point (run once,
//! resumable, local or SLURM), so an interrupted calibration continues where it stopped and
//! proposes the same points again.

use crate::error::{CalError, Result};
use crate::observe::{self, Measured};
use crate::search::{self, Candidate, Model, TargetResult};
use crate::spec::CalSpec;
use colony_sweep::local::{Event, LocalOptions, run_local};
use colony_sweep::plan;
use colony_sweep::point::{self, PointState};
use colony_sweep::slurm::{SlurmOptions, submit};
use colony_sweep::spec::{Axis, PointSpec, Spec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const STATE: &str = "state.json";
pub const SPEC_COPY: &str = "spec.toml";
pub const TARGETS_DIR: &str = "targets";
const FORMAT: &str = "colony-calibrate/1";

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    pub format: String,
    /// What the spec means (parameters, targets), to refuse another spec.
    pub fingerprint: String,
    pub candidates: Vec<Candidate>,
    /// Refinement rounds proposed so far.
    pub rounds: usize,
    /// Whether the replica stage is over.
    pub replicated: bool,
    /// Replica stages run (each adds seeds to the best point of its time).
    #[serde(default)]
    pub replica_stages: usize,
}

/// How to run the points.
#[derive(Clone, Debug)]
pub enum Runner {
    /// On this machine, `jobs` points at a time.
    Local { jobs: usize, exe: PathBuf },
    /// As SLURM job arrays; the call returns after submitting.
    Slurm(Box<SlurmOptions>),
}

/// What the library reports while it works (the command line prints it).
#[derive(Clone, Debug)]
pub enum Progress {
    Stage {
        round: usize,
        new_points: usize,
        what: String,
    },
    Point {
        target: String,
        event: String,
    },
}

/// How a call ended.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Every stage done; the result is written.
    Done(Box<crate::report::Report>),
    /// Points are still queued or running (SLURM, or another process): call again later.
    Waiting { pending: usize, note: String },
    /// A screening is done; its tables are written.
    Screened(Box<crate::screen_report::ScreenReport>),
}

fn fingerprint(spec: &CalSpec) -> String {
    let targets: Vec<serde_json::Value> = spec
        .targets
        .iter()
        .map(|t| {
            serde_json::json!({
                "name": t.name, "base": toml::to_string(&t.base).unwrap_or_default(),
                "observable": t.observable, "goal": t.goal, "weight": t.weight,
            })
        })
        .collect();
    // [refine] is left out: more rounds or replicas extend a calibration, they do not
    // change what its runs mean. [screen] is in only when present, so that calibrations
    // started before screening existed still resume.
    let mut fp = serde_json::json!({"params": spec.params, "targets": targets});
    if let Some(s) = &spec.screen {
        fp["screen"] = serde_json::json!(s);
    }
    fp.to_string()
}

impl State {
    fn load_or_new(spec: &CalSpec, out: &Path) -> Result<State> {
        let f = out.join(STATE);
        let fp = fingerprint(spec);
        if f.exists() {
            let text = std::fs::read_to_string(&f).map_err(|e| CalError::io(&f, e))?;
            let st: State = serde_json::from_str(&text)
                .map_err(|e| CalError::dir(out, format!("{STATE} is damaged: {e}")))?;
            plan::check_format(STATE, &st.format, FORMAT).map_err(|m| CalError::dir(out, m))?;
            if st.fingerprint != fp {
                return Err(CalError::dir(
                    out,
                    "was started from another spec (its searched parameters or targets differ); use a new --out",
                ));
            }
            return Ok(st);
        }
        // Hidden files (the command's directory lock) do not make a directory another's.
        if out.is_dir()
            && std::fs::read_dir(out)
                .map_err(|e| CalError::io(out, e))?
                .flatten()
                .any(|e| !e.file_name().to_string_lossy().starts_with('.'))
        {
            return Err(CalError::dir(
                out,
                format!(
                    "exists, is not empty and has no {STATE}: not a calibration directory; choose a new --out"
                ),
            ));
        }
        let design = match &spec.screen {
            Some(s) => crate::screen::design(&spec.params, s.points, s.seed),
            None => search::grid(&spec.params),
        };
        let candidates = design
            .into_iter()
            .enumerate()
            .map(|(id, u)| candidate(spec, id, 0, &u, 1))
            .collect();
        Ok(State {
            format: FORMAT.into(),
            fingerprint: fp,
            candidates,
            rounds: 0,
            replicated: false,
            replica_stages: 0,
        })
    }

    fn save(&self, out: &Path) -> Result<()> {
        crate::report::write_json(out, STATE, self)
    }
}

/// A candidate at unit coordinates `u`, its values tidied to 4 digits (and `u` to match).
fn candidate(spec: &CalSpec, id: usize, round: usize, u: &[f64], seeds: usize) -> Candidate {
    let values: Vec<f64> = spec
        .params
        .iter()
        .zip(u)
        .map(|(p, &x)| search::tidy(p.value(x)).clamp(p.min, p.max))
        .collect();
    let u = spec
        .params
        .iter()
        .zip(&values)
        .map(|(p, &v)| p.unit(v))
        .collect();
    Candidate {
        id,
        round,
        u,
        values,
        seeds,
    }
}

/// Targets whose runs are the same config share one sweep directory (named after the
/// first of them), so two observables of one run cost one run.
pub fn run_dir_name(spec: &CalSpec, ti: usize) -> String {
    let t = &spec.targets[ti];
    spec.targets
        .iter()
        .find(|o| o.base == t.base)
        .map(|o| o.name.clone())
        .unwrap_or_else(|| t.name.clone())
}

/// The sweep directories, each with the targets it serves.
fn groups(spec: &CalSpec) -> Vec<(String, Vec<usize>)> {
    let mut g: Vec<(String, Vec<usize>)> = Vec::new();
    for ti in 0..spec.targets.len() {
        let n = run_dir_name(spec, ti);
        match g.iter_mut().find(|x| x.0 == n) {
            Some(x) => x.1.push(ti),
            None => g.push((n, vec![ti])),
        }
    }
    g
}

fn point_name(c: &Candidate, seed: usize) -> String {
    format!("c{:03}-s{seed}", c.id)
}

fn base_seed(t: &crate::spec::Target) -> i64 {
    colony_sweep::spec::get_path(&t.base, "run.seed")
        .and_then(|v| v.as_integer())
        .unwrap_or(1)
}

/// Writes (extends) every target's sweep directory with every candidate and seed.
fn sync_plans(spec: &CalSpec, st: &State, out: &Path) -> Result<()> {
    for (gname, members) in groups(spec) {
        let t = &spec.targets[members[0]];
        let mut points = Vec::new();
        for c in &st.candidates {
            for s in 0..c.seeds {
                let mut params: Vec<(String, toml::Value)> = spec
                    .params
                    .iter()
                    .zip(&c.values)
                    .map(|(p, v)| (p.path.clone(), p.config_value(*v)))
                    .collect();
                params.push((
                    "run.seed".into(),
                    toml::Value::Integer(base_seed(t) + s as i64),
                ));
                points.push(PointSpec {
                    name: point_name(c, s),
                    params,
                });
            }
        }
        let mut axes: Vec<Axis> = spec
            .params
            .iter()
            .map(|p| Axis {
                path: p.path.clone(),
                label: p.path.rsplit('.').next().unwrap_or(&p.path).to_string(),
                values: Vec::new(),
            })
            .collect();
        axes.push(Axis {
            path: "run.seed".into(),
            label: "seed".into(),
            values: Vec::new(),
        });
        // A run with a [measure] table measures itself (every sample, not just the frames);
        // only runs without one need `colony analyze` for their observables.
        let needs_analysis = t.base.get("measure").is_none()
            && members.iter().any(|&i| {
                !matches!(
                    spec.targets[i].observable,
                    crate::spec::Observable::Diffusion
                )
            });
        let sweep = Spec {
            name: format!("{}-{gname}", spec.name),
            source: spec.source.clone(),
            text: format!(
                "# runs of target(s) {} of calibration spec {}; planned by `colony calibrate`\n",
                members
                    .iter()
                    .map(|&i| spec.targets[i].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                spec.source
            ),
            base: t.base.clone(),
            axes,
            analysis: if needs_analysis {
                vec!["analyze".into()]
            } else {
                Vec::new()
            },
            threads: spec.threads,
            explicit: Some(points),
        };
        plan(&sweep, &out.join(TARGETS_DIR).join(&gname)).map_err(|e| match e {
            colony_sweep::SweepError::Point { point, msg } => CalError::target(
                &t.name,
                format!("point {point}: {msg} (is the [search] range allowed for this parameter?)"),
            ),
            e => CalError::Sweep(e),
        })?;
    }
    Ok(())
}

/// Runs what is pending; returns how many points are still not finished.
fn run_pending(
    spec: &CalSpec,
    out: &Path,
    runner: &Runner,
    on: &mut dyn FnMut(Progress),
) -> Result<(usize, String)> {
    let mut pending = 0;
    let mut notes = Vec::new();
    for (gname, _) in groups(spec) {
        let dir = out.join(TARGETS_DIR).join(&gname);
        match runner {
            Runner::Local { jobs, exe } => {
                let opts = LocalOptions {
                    jobs: *jobs,
                    threads: None,
                    retry_failed: false,
                    exe: exe.clone(),
                };
                let name = gname.clone();
                let mut cb = |e: &Event| {
                    let msg = match e {
                        Event::Started { name, .. } => format!("{name} started"),
                        Event::Done {
                            name,
                            status,
                            seconds,
                            ..
                        } => format!("{name} {status} in {seconds:.0} s"),
                        Event::Failed { name, error, .. } => format!("{name} FAILED: {error}"),
                        Event::Busy { name, .. } => format!("{name} is run by another process"),
                    };
                    on(Progress::Point {
                        target: name.clone(),
                        event: msg,
                    });
                };
                let rep = run_local(&dir, &opts, &mut cb)?;
                pending += rep.busy;
            }
            Runner::Slurm(o) => {
                let rep = submit(&dir, o.as_ref())?;
                pending += rep.to_run + rep.running + rep.queued;
                for s in &rep.submissions {
                    notes.push(format!(
                        "runs {}: submitted {} point(s) as job {}",
                        gname,
                        s.points.len(),
                        s.job_id.as_deref().unwrap_or("(dry run)")
                    ));
                }
                notes.extend(rep.notes);
            }
        }
    }
    Ok((pending, notes.join("; ")))
}

/// Measures every candidate for every target from the finished points.
pub fn evaluate(spec: &CalSpec, st: &State, out: &Path) -> Result<Vec<Vec<TargetResult>>> {
    let mut per_target = Vec::new();
    for (ti, t) in spec.targets.iter().enumerate() {
        let dir = out.join(TARGETS_DIR).join(run_dir_name(spec, ti));
        let table = colony_sweep::collect(&dir)?;
        let plan = colony_sweep::Plan::load(&dir)?;
        // A search must not choose a best point without it; a screening reports such a
        // target as unmeasured (its missing count), beside the targets it could rank.
        if spec.screen.is_none() {
            check_column_exists(t, &table)?;
        }
        let mut by_cand = Vec::new();
        for c in &st.candidates {
            let mut runs: Vec<std::result::Result<Measured, String>> = Vec::new();
            for s in 0..c.seeds {
                let name = point_name(c, s);
                let Ok(idx) = plan.find(&name) else {
                    runs.push(Err(format!("{name}: not planned")));
                    continue;
                };
                let pd = plan.point_dir(&dir, idx);
                let row = (0..table.rows.len()).find(|&r| table.get(r, "name") == Some(&name));
                let m = match (point::state(&pd, &plan.analysis), row) {
                    (PointState::Done(_), Some(r)) => {
                        observe::measure(&t.observable, &table, r, &pd.join(point::RUN_DIR))
                    }
                    (PointState::Failed(f), _) => Err(format!("{name}: run failed: {}", f.error)),
                    _ => Err(format!("{name}: not finished")),
                };
                runs.push(m.map_err(|e| format!("{name}: {e}")));
            }
            by_cand.push(search::combine(t, &runs));
        }
        per_target.push(by_cand);
    }
    // Transpose to [candidate][target].
    Ok((0..st.candidates.len())
        .map(|c| per_target.iter().map(|t| t[c].clone()).collect())
        .collect())
}

/// A results column that no finished run has is a mistake of the spec, not a property of
/// the points: stop and name it, with the columns closest to it.
fn check_column_exists(t: &crate::spec::Target, table: &colony_sweep::Table) -> Result<()> {
    let crate::spec::Observable::Column { value, .. } = &t.observable else {
        return Ok(());
    };
    let done = table
        .column("state")
        .is_some_and(|c| table.rows.iter().any(|r| r[c] == "done"));
    if !done || table.column(value).is_some() {
        return Ok(());
    }
    let mut near: Vec<&String> = table.columns.iter().collect();
    near.sort_by_key(|c| strsim::levenshtein(c, value));
    let near: Vec<&str> = near.iter().take(3).map(|c| c.as_str()).collect();
    Err(CalError::target(
        &t.name,
        format!(
            "observable `{value}`: no finished run has this results column; the closest are {}",
            near.join(", ")
        ),
    ))
}

/// Index of the valid candidate with the least loss among those with the most seeds that
/// reach `replicas` (once any does), else among all valid ones; more seeds win among
/// equals. None when no candidate is valid.
pub fn best(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>]) -> Option<usize> {
    let loss = |i: usize| search::loss(&spec.targets, &res[i]);
    let valid: Vec<usize> = (0..st.candidates.len())
        .filter(|&i| loss(i).is_some())
        .collect();
    let full: Vec<usize> = valid
        .iter()
        .copied()
        .filter(|&i| st.candidates[i].seeds >= spec.refine.replicas)
        .collect();
    let pool = if full.is_empty() || spec.refine.replicas <= 1 {
        valid
    } else {
        full
    };
    pool.into_iter().min_by(|&a, &b| {
        loss(a)
            .unwrap_or(f64::INFINITY)
            .total_cmp(&loss(b).unwrap_or(f64::INFINITY))
            .then(st.candidates[b].seeds.cmp(&st.candidates[a].seeds))
    })
}

/// The error when no candidate could be measured for every target.
fn no_valid_point(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>], out: &Path) -> CalError {
    let first = st
        .candidates
        .iter()
        .zip(res)
        .find_map(|(c, r)| {
            search::invalid_reason(&spec.targets, r).map(|w| format!("c{:03}: {w}", c.id))
        })
        .unwrap_or_else(|| "no candidate".into());
    CalError::dir(
        out,
        format!(
            "none of the {} point(s) has a value for every target, so there is no best point; e.g. {first} (every point's reason is in {})",
            st.candidates.len(),
            out.join(crate::report::POINTS).display()
        ),
    )
}

/// Runs (or continues) the calibration of `spec` in `out`.
pub fn calibrate(
    spec: &CalSpec,
    out: &Path,
    runner: &Runner,
    on: &mut dyn FnMut(Progress),
) -> Result<Outcome> {
    if out.exists() && !out.is_dir() {
        return Err(CalError::dir(
            out,
            "is a file, not a directory: give --out a new directory (or the one this calibration started in)",
        ));
    }
    let mut st = State::load_or_new(spec, out)?;
    std::fs::create_dir_all(out).map_err(|e| CalError::io(out, e))?;
    point::write_atomic(&out.join(SPEC_COPY), spec.text.as_bytes())?;
    if st.rounds == 0 && !st.replicated {
        on(Progress::Stage {
            round: 0,
            new_points: st.candidates.len(),
            what: match &spec.screen {
                Some(s) => format!("screening, Latin hypercube with seed {}", s.seed),
                None => "grid".into(),
            },
        });
    }
    if spec.screen.is_some() {
        return screen(spec, &st, out, runner, on);
    }
    loop {
        if let Some(w) = run_stage(spec, &st, out, runner, on)? {
            return Ok(w);
        }
        let res = evaluate(spec, &st, out)?;
        let b = best_any(spec, &st, &res);
        if b.is_none() {
            crate::report::write_points(spec, &st, &res, out)?;
            return Err(no_valid_point(spec, &st, &res, out));
        }
        // A best point well inside every goal needs no more refinement, only replicas.
        let settled = b.is_some_and(|i| res[i].iter().all(|r| r.z.abs() <= 0.5));
        if st.rounds < spec.refine.rounds && !settled {
            let (model, centre, width) = model_about(spec, &st, &res, b);
            let gmax = spec.params.iter().map(|p| p.grid).max().unwrap_or(3).max(2);
            let min_dist = (0.25 / (gmax - 1) as f64).min(0.15 * width);
            let new = search::propose(
                &model,
                &spec.targets,
                &st.candidates,
                centre.as_deref(),
                width,
                spec.refine.points,
                min_dist,
            );
            st.rounds += 1;
            // A calibration extended by more rounds replicates its new best point too.
            st.replicated = false;
            let n0 = st.candidates.len();
            for u in new {
                let c = candidate(spec, st.candidates.len(), st.rounds, &u, 1);
                // Tidying can land on an evaluated point; it would add nothing.
                if st.candidates.iter().all(|x| x.values != c.values) {
                    st.candidates.push(c);
                }
            }
            on(Progress::Stage {
                round: st.rounds,
                new_points: st.candidates.len() - n0,
                what: "surrogate refinement".into(),
            });
            continue;
        }
        if !st.replicated {
            // Replicate the best point; if its mean over seeds falls behind a point with
            // fewer seeds, replicate that one too (at most three times).
            match b {
                Some(i)
                    if st.candidates[i].seeds < spec.refine.replicas && st.replica_stages < 3 =>
                {
                    let add = spec.refine.replicas - st.candidates[i].seeds;
                    st.candidates[i].seeds = spec.refine.replicas;
                    st.replica_stages += 1;
                    on(Progress::Stage {
                        round: st.rounds + st.replica_stages,
                        new_points: add,
                        what: format!("replicas of the best point c{:03}", st.candidates[i].id),
                    });
                }
                _ => st.replicated = true,
            }
            continue;
        }
        st.save(out)?;
        let (model, _, _) = model_about(spec, &st, &res, best(spec, &st, &res));
        let rep = crate::report::write(spec, &st, &res, &model, out)?;
        return Ok(Outcome::Done(Box::new(rep)));
    }
}

/// Saves the state, plans and runs the stage's points; `Waiting` while any is unfinished.
fn run_stage(
    spec: &CalSpec,
    st: &State,
    out: &Path,
    runner: &Runner,
    on: &mut dyn FnMut(Progress),
) -> Result<Option<Outcome>> {
    st.save(out)?;
    sync_plans(spec, st, out)?;
    let (pending, note) = run_pending(spec, out, runner, on)?;
    let unfinished = unfinished_points(spec, out)?;
    Ok((pending > 0 || unfinished > 0).then(|| Outcome::Waiting {
        pending: pending.max(unfinished),
        note,
    }))
}

/// A screening: the design (in state.json before anything runs), its runs, the tables.
fn screen(
    spec: &CalSpec,
    st: &State,
    out: &Path,
    runner: &Runner,
    on: &mut dyn FnMut(Progress),
) -> Result<Outcome> {
    if let Some(w) = run_stage(spec, st, out, runner, on)? {
        return Ok(w);
    }
    let res = evaluate(spec, st, out)?;
    let rep = crate::screen_report::write(spec, st, &res, out)?;
    Ok(Outcome::Screened(Box::new(rep)))
}

/// The surrogate in the trust region of the next round about candidate `centre`.
fn model_about(
    spec: &CalSpec,
    st: &State,
    res: &[Vec<TargetResult>],
    centre: Option<usize>,
) -> (Model, Option<Vec<f64>>, f64) {
    let c = centre.map(|i| st.candidates[i].u.clone());
    let width = search::trust_width(st.rounds + 1);
    let model = Model::fit(&spec.targets, &st.candidates, res, c.as_deref(), width);
    (model, c, width)
}

/// The valid candidate with the least loss regardless of seeds.
fn best_any(spec: &CalSpec, st: &State, res: &[Vec<TargetResult>]) -> Option<usize> {
    let loss = |i: usize| search::loss(&spec.targets, &res[i]);
    (0..st.candidates.len())
        .filter_map(|i| loss(i).map(|l| (i, l)))
        .min_by(|a, b| {
            a.1.total_cmp(&b.1)
                .then(st.candidates[b.0].seeds.cmp(&st.candidates[a.0].seeds))
        })
        .map(|x| x.0)
}

fn unfinished_points(spec: &CalSpec, out: &Path) -> Result<usize> {
    let mut n = 0;
    for (gname, _) in groups(spec) {
        let dir = out.join(TARGETS_DIR).join(&gname);
        let plan = colony_sweep::Plan::load(&dir)?;
        for p in &plan.points {
            match point::state(&plan.point_dir(&dir, p.index), &plan.analysis) {
                PointState::Done(_) | PointState::Failed(_) => {}
                _ => n += 1,
            }
        }
    }
    Ok(n)
}
