//! The framework: a figure is groups of runs (each group one sweep directory, each run one
//! sweep point), an evaluation that turns the finished runs into plots, tables and claim
//! verdicts, and a record (`FIG/figure.json`) that the report is written from.
//!
//! ```text
//! OUT/paper.json              the scale of this directory (one scale per directory)
//! OUT/runs/KIND-HASH/         a `colony sweep` directory (points/NAME/run/ ...) per distinct
//!                             base config and analysis: figures that need the same run share it
//! OUT/FIG/*.png, *.csv        the figure's plots and tables
//! OUT/FIG/figure.json         claims with verdicts, runs with their cost, notes
//! ```
//!
//! A shared directory is planned with the points of every figure at its scale (re-planning
//! only ever adds points), but a figure runs only the points it needs.

use crate::data::Run;
use crate::error::{PaperError, Result};
use crate::verdict::{Target, Verdict, judge};
use colony_core::Preset;
use colony_stats::ValueAndError;
use colony_sweep::point::{self, PointState};
use colony_sweep::spec::{Axis, PointSpec, Spec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Seconds per figure: the test suite runs every figure's whole pipeline.
    Test,
    /// At most about 20 minutes per figure on 2 cores.
    Quick,
    /// The 2D colony figures (1ab, 1cd, 2a, 6) at the sizes the paper shows them: colonies
    /// grown to t·k_a = 25, Fig. 6 with G* = 24, bulk runs for λ and the late window.
    /// About 3 hours on 2 cores; the other figures have no paper scale.
    Paper,
    /// The paper's sizes and times, for a cluster.
    Full,
}

impl Scale {
    pub fn parse(s: &str) -> Option<Scale> {
        match s {
            "test" => Some(Scale::Test),
            "quick" => Some(Scale::Quick),
            "paper" => Some(Scale::Paper),
            "full" => Some(Scale::Full),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Scale::Test => "test",
            Scale::Quick => "quick",
            Scale::Paper => "paper",
            Scale::Full => "full",
        }
    }
    pub const ALL: [Scale; 4] = [Scale::Test, Scale::Quick, Scale::Paper, Scale::Full];
    /// The sizes of `Quick` for the figures that have no size of their own at `Paper`.
    pub fn or_quick(self) -> Scale {
        match self {
            Scale::Paper => Scale::Quick,
            s => s,
        }
    }
}

/// One run: a point name and the config keys it sets on the group's base.
#[derive(Clone, Debug)]
pub struct Pt {
    pub name: String,
    pub set: Vec<(String, toml::Value)>,
}

impl Pt {
    /// A point setting (G*, ε*, v0*).
    pub fn gev(name: impl Into<String>, g: f64, eps: f64, v0: f64) -> Pt {
        Pt {
            name: name.into(),
            set: vec![
                ("model.G".into(), toml::Value::Float(g)),
                ("model.epsilon".into(), toml::Value::Float(eps)),
                ("model.v0".into(), toml::Value::Float(v0)),
            ],
        }
    }
    pub fn get(&self, path: &str) -> Option<f64> {
        self.set
            .iter()
            .find(|(p, _)| p == path)
            .and_then(|(_, v)| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    }
}

/// A set of runs sharing a base config: one sweep directory.
#[derive(Clone, Debug)]
pub struct Group {
    pub name: String,
    /// The base config (TOML); points set keys on it.
    pub base: String,
    pub points: Vec<Pt>,
    /// `colony` subcommands run on each finished run (e.g. a bulk measurement).
    pub analysis: Vec<String>,
    /// Estimated particle-steps of one point (for `paper list`; measured ones go to the report).
    pub est_particle_steps: f64,
}

/// A figure of the paper.
pub struct Figure {
    pub id: &'static str,
    pub title: &'static str,
    /// What the paper shows, in one sentence.
    pub paper: &'static str,
    /// The claims it tests: (id, statement).
    pub claims: &'static [(&'static str, &'static str)],
    /// None: not yet implemented (listed honestly, never faked).
    pub groups: Option<fn(Scale) -> Vec<Group>>,
    pub evaluate: Option<fn(&mut Eval) -> Result<()>>,
    /// The model preset its runs use and why (`None`: the default preset, which every
    /// figure not calibrated on its own targets uses).
    pub preset: Option<(Preset, &'static str)>,
}

impl Figure {
    pub fn implemented(&self) -> bool {
        self.groups.is_some() && self.evaluate.is_some()
    }
    /// Whether the figure runs at `s` (every figure but the 2D colony ones lacks `Paper`).
    pub fn has_scale(&self, s: Scale) -> bool {
        s != Scale::Paper || crate::figs::PAPER_SCALE.contains(&self.id)
    }
    pub fn groups(&self, s: Scale) -> Vec<Group> {
        if !self.has_scale(s) {
            return Vec::new();
        }
        let mut gs = self.groups.map(|g| g(s)).unwrap_or_default();
        if let Some((p, _)) = self.preset {
            for g in &mut gs {
                g.base = with_preset(&g.base, p);
            }
        }
        gs
    }
    /// The preset's name and the reason, for notes and `paper list`.
    pub fn preset_note(&self) -> String {
        match self.preset {
            Some((p, why)) => format!("model preset {}: {why}", p.name()),
            None => format!(
                "model preset {} (the default: calibrated on the non-motile headline point)",
                Preset::default().name()
            ),
        }
    }
    /// (runs, particle-steps) estimated at a scale.
    pub fn cost(&self, s: Scale) -> (usize, f64) {
        self.groups(s).iter().fold((0, 0.0), |(n, ps), g| {
            (
                n + g.points.len(),
                ps + g.est_particle_steps * g.points.len() as f64,
            )
        })
    }
}

/// `base` (a run config) with `model.preset = p`: the keys it gives still override.
pub fn with_preset(base: &str, p: Preset) -> String {
    let line = format!("preset = \"{}\"\n", p.name());
    match base.find("[model]\n") {
        Some(i) => {
            let at = i + "[model]\n".len();
            format!("{}{line}{}", &base[..at], &base[at..])
        }
        None => format!("{base}\n[model]\n{line}"),
    }
}

/// Particle-steps per second of one core assumed by the estimates (the README's slow-day
/// bench figure on a shared 2-core VM).
pub const EST_RATE: f64 = 1.0e6;

/// One claim's outcome.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ClaimResult {
    pub id: String,
    pub claim: String,
    /// What was measured, in words with its unit.
    pub quantity: String,
    #[serde(flatten)]
    pub measured: ValueAndError,
    pub target: String,
    pub verdict: Verdict,
    pub reason: String,
}

/// One run's parameters and cost, for the report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    pub group: String,
    pub point: String,
    pub params: String,
    pub status: String,
    pub cells: Option<u64>,
    pub t_ka: Option<f64>,
    pub wall_s: f64,
    pub particle_steps: f64,
}

/// `FIG/figure.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FigureRecord {
    pub id: String,
    pub title: String,
    pub paper: String,
    pub scale: Scale,
    pub plots: Vec<String>,
    pub tables: Vec<String>,
    pub claims: Vec<ClaimResult>,
    pub runs: Vec<RunRecord>,
    pub notes: Vec<String>,
    /// The windows the growth fits used, per colony run (absent in older records).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fit_windows: Vec<crate::late::FitWindow>,
}

pub const FIGURE_JSON: &str = "figure.json";
pub const PAPER_JSON: &str = "paper.json";
pub const RUNS_DIR: &str = "runs";

/// What an evaluation works with and collects.
pub struct Eval {
    /// The figure's record as it is collected: plots, tables, claims, notes and fit
    /// windows (its runs are added when the evaluation is done).
    pub rec: FigureRecord,
    /// OUT/FIG: plots and tables go here.
    pub dir: PathBuf,
    /// OUT: the shared runs live in OUT/runs/.
    pub out: PathBuf,
    pub groups: Vec<Group>,
    claim_defs: &'static [(&'static str, &'static str)],
}

impl Eval {
    /// The finished run of a point.
    pub fn run(&self, group: &str, point: &str) -> Result<Run> {
        let dir = self
            .out
            .join(RUNS_DIR)
            .join(run_dir_name(self.group(group)?));
        let plan = colony_sweep::Plan::load(&dir)?;
        let i = plan.find(point)?;
        Run::load(point, &plan.point_dir(&dir, i).join(point::RUN_DIR))
    }

    pub fn group(&self, name: &str) -> Result<&Group> {
        self.groups
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| PaperError::fig(&self.rec.id, format!("no group `{name}`")))
    }

    /// A path in the figure directory for a file `name`, recorded as a plot.
    pub fn plot_path(&mut self, name: &str) -> PathBuf {
        self.rec.plots.push(name.to_string());
        self.dir.join(name)
    }

    /// Writes a CSV table into the figure directory.
    pub fn table(&mut self, name: &str, header: &str, rows: &[Vec<f64>]) -> Result<()> {
        let mut s = format!("{header}\n");
        for r in rows {
            let cells: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        let p = self.dir.join(name);
        std::fs::write(&p, s).map_err(|e| PaperError::io(&p, e))?;
        self.rec.tables.push(name.to_string());
        Ok(())
    }

    /// Judges claim `id` (declared by the figure) on a measured value.
    pub fn claim(
        &mut self,
        id: &str,
        quantity: impl Into<String>,
        value: Option<f64>,
        error: Option<f64>,
        target: Target,
    ) {
        let claim = self
            .claim_defs
            .iter()
            .find(|(c, _)| *c == id)
            .map(|(_, t)| t.to_string())
            .unwrap_or_else(|| id.to_string());
        let (verdict, reason) = judge(&target, value, error);
        self.rec.claims.push(ClaimResult {
            id: id.to_string(),
            claim,
            quantity: quantity.into(),
            measured: ValueAndError::new(value, error),
            target: target.describe(),
            verdict,
            reason,
        });
    }

    /// Judges claim `id` on a measured value ± error (`None`: not measured).
    pub fn claim_est(
        &mut self,
        id: &str,
        quantity: impl Into<String>,
        v: Option<crate::data::Est>,
        target: Target,
    ) {
        self.claim(id, quantity, v.map(|x| x.0), v.map(|x| x.1), target);
    }

    /// A note for the report; paths under OUT are written relative to it, so a committed
    /// report names no machine's directories.
    pub fn note(&mut self, s: impl Into<String>) {
        let s = relative_to(&self.out, &s.into());
        self.rec.notes.push(s);
    }
}

/// `s` with the paths under `out` written relative to it.
fn relative_to(out: &Path, s: &str) -> String {
    s.replace(&format!("{}/", out.display()), "")
}

fn sweep_spec(name: &str, g: &Group) -> Result<Spec> {
    let fig = name;
    let cfg = colony_core::Config::from_toml_str(&g.base)
        .map_err(|e| PaperError::fig(fig, format!("group {}: {e}", g.name)))?;
    let base: toml::Table = toml::from_str(&cfg.to_toml_string())
        .map_err(|e| PaperError::fig(fig, format!("group {}: {e}", g.name)))?;
    let mut axes: Vec<Axis> = Vec::new();
    for p in &g.points {
        for (path, _) in &p.set {
            if !axes.iter().any(|a| &a.path == path) {
                axes.push(Axis {
                    path: path.clone(),
                    label: path.rsplit('.').next().unwrap_or(path).to_string(),
                    values: Vec::new(),
                });
            }
        }
    }
    Ok(Spec {
        name: format!("paper-{fig}-{}", g.name),
        source: format!("colony paper {fig}"),
        text: format!(
            "# runs of group {} of figure {fig}; planned by `colony paper`\n",
            g.name
        ),
        base,
        axes,
        analysis: g.analysis.clone(),
        threads: 1,
        explicit: Some(
            g.points
                .iter()
                .map(|p| PointSpec {
                    name: p.name.clone(),
                    params: p.set.clone(),
                })
                .collect(),
        ),
    })
}

/// Records the scale of `out`, refusing a directory made at another scale.
pub fn claim_dir(out: &Path, scale: Scale) -> Result<()> {
    let f = out.join(PAPER_JSON);
    if f.exists() {
        let v = crate::data::read_json(&f)?;
        let have = v.get("scale").and_then(|s| s.as_str()).unwrap_or("?");
        if have != scale.name() {
            return Err(PaperError::dir(
                out,
                format!(
                    "holds figures at scale `{have}`, not `{}`: use another --out",
                    scale.name()
                ),
            ));
        }
        return Ok(());
    }
    std::fs::create_dir_all(out).map_err(|e| PaperError::io(out, e))?;
    let v = serde_json::json!({"format": "colony-paper/1", "scale": scale.name()});
    point::write_atomic(&f, v.to_string().as_bytes())?;
    Ok(())
}

/// The scale `out` was made at.
pub fn dir_scale(out: &Path) -> Result<Scale> {
    let v = crate::data::read_json(&out.join(PAPER_JSON))?;
    v.get("scale")
        .and_then(|s| s.as_str())
        .and_then(Scale::parse)
        .ok_or_else(|| PaperError::dir(out, "paper.json names no scale"))
}

/// FNV-1a: a hash that stays the same across Rust releases (directory names depend on it).
fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The shared sweep directory of a group: its geometry and a hash of its base and analyses.
pub fn run_dir_name(g: &Group) -> String {
    let kind = toml::from_str::<toml::Table>(&g.base)
        .ok()
        .and_then(|t| {
            t.get("geometry")
                .and_then(|x| x.get("kind"))
                .and_then(|k| k.as_str())
                .map(String::from)
        })
        .unwrap_or_else(|| "runs".into());
    format!(
        "{kind}-{:08x}",
        fnv(&format!("{}\n{}", g.base, g.analysis.join("\n"))) & 0xffff_ffff
    )
}

/// Every group of every implemented figure at `scale` with the same run directory as `g`,
/// merged: the union of their points (by name), in a stable order.
fn union_group(g: &Group, scale: Scale) -> Group {
    let key = run_dir_name(g);
    let mut u = g.clone();
    u.points.clear();
    for f in crate::figs::all().iter().filter(|f| f.implemented()) {
        for o in f.groups(scale) {
            if run_dir_name(&o) == key {
                for p in o.points {
                    if !u.points.iter().any(|q| q.name == p.name) {
                        u.points.push(p);
                    }
                }
            }
        }
    }
    for p in &g.points {
        if !u.points.iter().any(|q| q.name == p.name) {
            u.points.push(p.clone());
        }
    }
    u
}

/// Plans (or extends) the run directories of a figure's groups; returns them.
pub fn plan(fig: &Figure, scale: Scale, out: &Path) -> Result<Vec<PathBuf>> {
    if !fig.implemented() {
        return Err(PaperError::NotImplemented(fig.id.into()));
    }
    claim_dir(out, scale)?;
    let mut dirs: Vec<PathBuf> = Vec::new();
    for g in fig.groups(scale) {
        let name = run_dir_name(&g);
        let d = out.join(RUNS_DIR).join(&name);
        if dirs.contains(&d) {
            continue;
        }
        let mut u = union_group(&g, scale);
        // Points that a figure no longer asks for (its definition changed) stay planned
        // with their results; no figure needs them, so none runs them.
        if d.join(colony_sweep::plan::PLAN_FILE).exists() {
            for p in colony_sweep::Plan::load(&d)?.points {
                if !u.points.iter().any(|q| q.name == p.name) {
                    u.points.push(Pt {
                        name: p.name,
                        set: p.params.into_iter().map(|x| (x.path, x.value)).collect(),
                    });
                }
            }
        }
        let spec = sweep_spec(&name, &u)?;
        colony_sweep::plan(&spec, &d)?;
        dirs.push(d);
    }
    Ok(dirs)
}

/// A run a figure needs: its sweep directory, point index and a label.
#[derive(Clone, Debug, PartialEq)]
pub struct Needed {
    pub dir: PathBuf,
    pub index: usize,
    pub label: String,
    pub state: &'static str,
}

/// The runs of a figure that are not done (pending, interrupted, running or failed).
pub fn needed(fig: &Figure, scale: Scale, out: &Path) -> Result<Vec<Needed>> {
    let mut left = Vec::new();
    for g in fig.groups(scale) {
        let name = run_dir_name(&g);
        let d = out.join(RUNS_DIR).join(&name);
        let plan = colony_sweep::Plan::load(&d)?;
        for p in &g.points {
            let i = plan.find(&p.name)?;
            let st = point::state(&plan.point_dir(&d, i), &plan.analysis);
            let item = Needed {
                dir: d.clone(),
                index: i,
                label: format!("{}/{}", name, p.name),
                state: st.label(),
            };
            if !matches!(st, PointState::Done(_)) && !left.contains(&item) {
                left.push(item);
            }
        }
    }
    Ok(left)
}

/// Labels of the runs of a figure not done yet.
pub fn unfinished(fig: &Figure, scale: Scale, out: &Path) -> Result<Vec<String>> {
    Ok(needed(fig, scale, out)?
        .into_iter()
        .map(|n| format!("{} ({})", n.label, n.state))
        .collect())
}

/// Evaluates a figure whose runs are all done: plots, tables, claims, FIG/figure.json.
pub fn evaluate(fig: &Figure, scale: Scale, out: &Path) -> Result<FigureRecord> {
    let Some(ev) = fig.evaluate else {
        return Err(PaperError::NotImplemented(fig.id.into()));
    };
    let left = unfinished(fig, scale, out)?;
    if !left.is_empty() {
        return Err(PaperError::fig(
            fig.id,
            format!("{} run(s) not done: {}", left.len(), left.join(", ")),
        ));
    }
    let dir = out.join(fig.id);
    std::fs::create_dir_all(&dir).map_err(|e| PaperError::io(&dir, e))?;
    let mut e = Eval {
        rec: FigureRecord {
            id: fig.id.into(),
            title: fig.title.into(),
            paper: fig.paper.into(),
            scale,
            plots: Vec::new(),
            tables: Vec::new(),
            claims: Vec::new(),
            runs: Vec::new(),
            notes: Vec::new(),
            fit_windows: Vec::new(),
        },
        dir: dir.clone(),
        out: out.to_path_buf(),
        groups: fig.groups(scale),
        claim_defs: fig.claims,
    };
    e.note(fig.preset_note());
    // A figure whose runs lack something (a run stopped before its measurement window,
    // say) is still reported: the claims it did not reach are inconclusive, with the reason.
    if let Err(err) = ev(&mut e) {
        let why = relative_to(out, &err.to_string());
        e.note(format!("the evaluation stopped early: {why}"));
        for (id, text) in fig.claims {
            if !e.rec.claims.iter().any(|c| c.id == *id) {
                e.rec.claims.push(ClaimResult {
                    id: id.to_string(),
                    claim: text.to_string(),
                    quantity: "—".into(),
                    measured: ValueAndError::default(),
                    target: "—".into(),
                    verdict: Verdict::Inconclusive,
                    reason: format!("not evaluated: {why}"),
                });
            }
        }
    }
    let mut runs = Vec::new();
    for g in &e.groups {
        for p in &g.points {
            let r = e.run(&g.name, &p.name)?;
            let (wall_s, particle_steps) = r.cost();
            let params: Vec<String> = p
                .set
                .iter()
                .map(|(k, v)| format!("{}={v}", k.rsplit('.').next().unwrap_or(k)))
                .collect();
            runs.push(RunRecord {
                group: run_dir_name(g),
                point: p.name.clone(),
                params: params.join(" "),
                status: r
                    .summary
                    .get("status")
                    .and_then(|s| s.as_str())
                    .unwrap_or("?")
                    .to_string(),
                cells: r.summary.get("cells").and_then(|v| v.as_u64()),
                t_ka: r.num("t_ka_final"),
                wall_s,
                particle_steps,
            });
        }
    }
    let rec = FigureRecord { runs, ..e.rec };
    let json = serde_json::to_string_pretty(&rec).map_err(|e| PaperError::parse(&dir, e))?;
    point::write_atomic(&dir.join(FIGURE_JSON), json.as_bytes())?;
    Ok(rec)
}

/// (distinct runs, estimated particle-steps) of every implemented figure at `scale`, each
/// shared run counted once.
pub fn total_cost(scale: Scale) -> (usize, f64) {
    let mut seen = std::collections::HashSet::new();
    let mut ps = 0.0;
    for f in crate::figs::all()
        .iter()
        .filter(|f| f.implemented() && f.has_scale(scale))
    {
        for g in f.groups(scale) {
            for p in &g.points {
                if seen.insert((run_dir_name(&g), p.name.clone())) {
                    ps += g.est_particle_steps;
                }
            }
        }
    }
    (seen.len(), ps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_keeps_its_json_keys_and_reads_back() {
        let c = ClaimResult {
            id: "speed".into(),
            claim: "the front moves".into(),
            quantity: "speed [σ·k_a]".into(),
            measured: ValueAndError::new(Some(0.5), Some(0.125)),
            target: "> 0".into(),
            verdict: Verdict::Agrees,
            reason: "0.5 ± 0.125 > 0".into(),
        };
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(
            json,
            r#"{"id":"speed","claim":"the front moves","quantity":"speed [σ·k_a]","value":0.5,"error":0.125,"target":"> 0","verdict":"agrees","reason":"0.5 ± 0.125 > 0"}"#
        );
        let back: ClaimResult = serde_json::from_str(&json).unwrap();
        assert_eq!(back.measured, c.measured);
        let none: ClaimResult = serde_json::from_str(&json.replace("0.125", "null")).unwrap();
        assert_eq!(none.measured, ValueAndError::new(Some(0.5), None));
    }
}
