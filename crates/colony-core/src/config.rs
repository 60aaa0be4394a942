//! Run configuration (TOML). Every field has a default (MODEL.md section 11) and is
//! validated into [`Params`] in simulation units before a run starts.

use crate::error::{ColonyError, Result};
use crate::geometry::SimBox;
use rules::{Model, Names, check, check_barostat, check_periodic};
use serde::{Deserialize, Serialize};

mod rules;

#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    #[serde(default)]
    pub run: RunConfig,
    #[serde(default)]
    pub model: ModelConfig,
    #[serde(default)]
    pub geometry: GeometryConfig,
    #[serde(default)]
    pub init: InitConfig,
    #[serde(default)]
    pub output: OutputConfig,
    #[serde(default)]
    pub barostat: Option<BarostatConfig>,
    /// Measurement options, interpreted by `colony-measure`; kept opaque here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measure: Option<toml::Table>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Number of steps; exclusive with `duration`.
    pub steps: Option<u64>,
    /// Run length in t·k_a; exclusive with `steps`.
    pub duration: Option<f64>,
    /// Time step Δt in τ.
    pub dt: f64,
    pub seed: u32,
    /// Neighbour-list skin in σ.
    pub skin: f64,
    /// Stop when the number of cells exceeds this (keeps open colonies bounded).
    pub max_cells: u64,
    /// What runs the steps: "cpu" (f64, every core) or "gpu" (f32 on a Vulkan device,
    /// when the build has it).
    pub backend: BackendKind,
}

/// The engine that steps a simulation (`run.backend`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    #[default]
    Cpu,
    Gpu,
}

impl BackendKind {
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Cpu => "cpu",
            BackendKind::Gpu => "gpu",
        }
    }
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            steps: None,
            duration: None,
            dt: 1e-3,
            seed: 1,
            skin: 0.3,
            max_cells: 2_000_000,
            backend: BackendKind::Cpu,
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// G, ε, v0, γ's and D_R given in simulation units (σ = ε = m = 1).
    Simulation,
    /// G* = Gσ/ε, v0* = v0/(σ k_a), γ* = γ k_a σ²/ε, D_R* = D_R/k_a.
    #[default]
    Reduced,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum PolarityRule {
    /// Both daughters inherit θ of the mother (the paper's default).
    #[default]
    Inherit,
    /// Both daughters draw a fresh uniform θ.
    Redraw,
}

/// How the motility force F^M = γ_b·v0 of a cell is applied (the paper's text reads "each
/// particle is subject to" F^M; the other reading is kept as a switch for calibration).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum MotilityForce {
    /// F^M on each particle: 2F^M on the cell (the paper's text).
    #[default]
    Particle,
    /// F^M on the cell, F^M/2 on each of its particles.
    Cell,
}

/// A named set of model defaults. Keys a config gives override it; the ones it leaves out
/// come from it, so that runs made with an older version's defaults can be repeated.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
pub enum Preset {
    /// The first release's defaults (γ_b* = 0.01, ...): the paper's ε* = 2, G* = 16.4 point
    /// is finite (phase I) with them.
    #[serde(rename = "v0.1")]
    V0_1,
    /// Calibrated defaults (see the model document, "Calibration").
    #[default]
    #[serde(rename = "v0.2")]
    V0_2,
    /// Calibrated on the non-motile headline point (phase II) and the Fig. 1c colony
    /// staying cohesive (T1 + T3): a lower friction and a shorter ELJ tail.
    #[serde(rename = "v0.3")]
    V0_3,
    /// Calibrated on the Fig. 1e strip's expansion speed alone (T2): a far lower friction.
    #[serde(rename = "fig1e")]
    Fig1e,
}

impl Preset {
    pub const ALL: [Preset; 4] = [Preset::V0_1, Preset::V0_2, Preset::V0_3, Preset::Fig1e];
    pub fn name(self) -> &'static str {
        match self {
            Preset::V0_1 => "v0.1",
            Preset::V0_2 => "v0.2",
            Preset::V0_3 => "v0.3",
            Preset::Fig1e => "fig1e",
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    /// The set of defaults for the keys not given.
    pub preset: Preset,
    /// Units of G, epsilon, v0, gamma_*, D_R below.
    pub units: Units,
    /// Growth force G.
    #[serde(rename = "G")]
    pub g: f64,
    /// ELJ depth ε.
    pub epsilon: f64,
    /// Motility speed v0.
    pub v0: f64,
    /// Apoptosis rate k_a in 1/τ (always simulation units: it defines the reduced time).
    pub k_a: f64,
    #[serde(rename = "kBT")]
    pub kbt: f64,
    pub gamma_c: f64,
    pub gamma_t: f64,
    pub gamma_b: f64,
    pub mass: f64,
    /// ELJ and DPD cutoff R_PP in σ.
    #[serde(rename = "R_PP")]
    pub r_pp: f64,
    pub sigma_bar: f64,
    /// Division distance r_c in σ; must lie on the ELJ plateau.
    pub r_c: f64,
    /// Daughter offset r_d in σ.
    pub r_d: f64,
    /// ELJ cutoff in σ; default R_PP (one cutoff for ELJ and DPD, as the paper writes).
    #[serde(rename = "R_ELJ")]
    pub r_elj: Option<f64>,
    /// Rotational diffusion D_R; default 3 k_BT/(γ_b σ²).
    #[serde(rename = "D_R")]
    pub d_r: Option<f64>,
    /// Whether F^M acts on each particle or is shared by the cell's two.
    pub motility_force: MotilityForce,
    pub polarity: PolarityRule,
    pub growth: bool,
    pub division: bool,
    pub apoptosis: bool,
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig::preset(Preset::default())
    }
}

impl ModelConfig {
    /// Every default of a preset.
    pub fn preset(p: Preset) -> Self {
        let v01 = ModelConfig::v0_1();
        match p {
            Preset::V0_1 => v01,
            // Calibrated so that the paper's ε* = 2, G* = 16.4 point is phase II (a 40σ
            // strip expands under tension; see the model document, "Calibration").
            Preset::V0_2 => ModelConfig {
                preset: Preset::V0_2,
                gamma_b: 0.2236,
                ..v01
            },
            // The joint calibration of T1 + T3 (model document, section 12): the ELJ tail
            // cut at 2.3σ raises P_H enough for phase II at a friction low enough that
            // the Fig. 1c motility does not tear the colony.
            Preset::V0_3 => ModelConfig {
                preset: Preset::V0_3,
                gamma_b: 0.06,
                r_elj: Some(2.3),
                ..v01
            },
            // T2 alone: the Fig. 1e strip expands at 0.6 σ·k_a near this friction.
            Preset::Fig1e => ModelConfig {
                preset: Preset::Fig1e,
                gamma_b: 0.0082,
                ..v01
            },
        }
    }

    fn v0_1() -> Self {
        ModelConfig {
            preset: Preset::V0_1,
            units: Units::Reduced,
            g: 16.4,
            epsilon: 2.0,
            v0: 0.0,
            k_a: 0.01,
            kbt: 0.1,
            gamma_c: 1.0,
            gamma_t: 0.5,
            gamma_b: 0.01,
            mass: 1.0,
            r_pp: 2.8,
            sigma_bar: 0.3,
            r_c: 1.27,
            r_d: 1e-5,
            r_elj: None,
            d_r: None,
            motility_force: MotilityForce::Particle,
            polarity: PolarityRule::Inherit,
            growth: true,
            division: true,
            apoptosis: true,
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum GeometryKind {
    /// Periodic in x and y.
    Bulk,
    /// Periodic in y, open in x.
    Strip,
    /// Open in x and y.
    #[default]
    Colony,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct GeometryConfig {
    pub kind: GeometryKind,
    /// Box length in x (bulk only).
    #[serde(rename = "Lx")]
    pub lx: f64,
    /// Box length in y (bulk and strip).
    #[serde(rename = "Ly")]
    pub ly: f64,
}

impl GeometryConfig {
    /// The simulation box of this geometry.
    pub fn sim_box(&self) -> SimBox {
        match self.kind {
            GeometryKind::Bulk => SimBox::bulk(self.lx, self.ly),
            GeometryKind::Strip => SimBox::strip(self.ly),
            GeometryKind::Colony => SimBox::open(),
        }
    }
}

impl Default for GeometryConfig {
    fn default() -> Self {
        GeometryConfig {
            kind: GeometryKind::Colony,
            lx: 30.0,
            ly: 15.0,
        }
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum InitKind {
    /// One cell at the origin.
    #[default]
    Single,
    /// A disk of cells of `radius` about the origin.
    Disk,
    /// A band of cells of `width` around x = 0 spanning y (strip).
    Band,
    /// The whole periodic box filled at `density` (bulk).
    Fill,
    /// A frame of an earlier trajectory (`file`, `frame`).
    Frame,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct InitConfig {
    pub kind: InitKind,
    /// Disk radius in σ.
    pub radius: f64,
    /// Band width in σ.
    pub width: f64,
    /// Cell density in cells/σ² for disk, band and fill.
    pub density: f64,
    /// Random displacement of lattice sites, in σ.
    pub jitter: f64,
    pub file: Option<String>,
    /// Frame index; negative counts from the end.
    pub frame: i64,
    /// init.kind = "frame": take the frame's box lengths along the periodic axes instead
    /// of refusing a frame whose box differs from geometry.Lx / Ly.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub keep_frame_box: bool,
}

impl Default for InitConfig {
    fn default() -> Self {
        InitConfig {
            kind: InitKind::Single,
            radius: 5.0,
            width: 6.0,
            density: 0.5,
            jitter: 0.05,
            file: None,
            frame: -1,
            keep_frame_box: false,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Steps between trajectory frames (0: first and last only).
    pub trajectory_every: u64,
    /// Steps between timeseries rows.
    pub timeseries_every: u64,
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            trajectory_every: 10_000,
            timeseries_every: 1_000,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarostatConfig {
    /// Imposed pressure P0 (simulation units of 2D stress, ε/σ², equal to reduced).
    #[serde(rename = "P0")]
    pub p0: f64,
    #[serde(default = "one")]
    pub beta_t: f64,
    #[serde(default = "one")]
    pub t_p: f64,
}

fn one() -> f64 {
    1.0
}

/// Run length when neither run.steps nor run.duration is given, in t·k_a (the
/// built-in default run, `colony run` without a config, uses the same).
pub const DEFAULT_DURATION: f64 = 6.0;

/// Longest run accepted, in steps: far beyond any feasible run, so larger values are typos.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

/// Validated parameters in simulation units; names follow MODEL.md.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Params {
    pub dt: f64,
    pub mass: f64,
    pub kbt: f64,
    pub g: f64,
    pub epsilon: f64,
    pub v0: f64,
    pub k_a: f64,
    pub gamma_c: f64,
    pub gamma_t: f64,
    pub gamma_b: f64,
    pub r_pp: f64,
    /// ELJ cutoff (≤ R_PP).
    pub r_elj: f64,
    pub sigma_bar: f64,
    pub r_c: f64,
    pub r_d: f64,
    pub d_r: f64,
    pub motility_force: MotilityForce,
    pub polarity: PolarityRule,
    pub growth: bool,
    pub division: bool,
    pub apoptosis: bool,
    pub skin: f64,
    pub seed: u32,
    pub barostat: Option<BarostatConfig>,
}

/// A TOML error as one line naming the line and the problem (toml's own text puts the
/// problem several lines below "TOML parse error at ...").
fn one_line(src: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(sp) => {
            let b = src.as_bytes();
            let line = b[..sp.start.min(b.len())]
                .iter()
                .filter(|&&c| c == b'\n')
                .count()
                + 1;
            let text = src.lines().nth(line - 1).unwrap_or("").trim();
            format!("line {line} (`{text}`): {msg}")
        }
        None => msg,
    }
}

impl Config {
    /// Parses TOML; unknown keys and wrong types are errors naming the key. Model keys that
    /// are not given take the values of `model.preset`.
    ///
    /// ```
    /// use colony_core::Config;
    /// let c = Config::from_toml_str("[model]\nG = 12.0\n").unwrap();
    /// assert_eq!(c.model.g, 12.0);
    /// let e = Config::from_toml_str("[model]\nGG = 1\n").unwrap_err().to_string();
    /// assert!(e.contains("GG"), "{e}");
    /// ```
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let cfg: Config = toml::from_str(s).map_err(|e| ColonyError::Config(one_line(s, &e)))?;
        if cfg.model.preset == Preset::default() {
            return Ok(cfg);
        }
        // Another preset: its defaults under the keys the file gives.
        let table: toml::Table =
            toml::from_str(s).map_err(|e| ColonyError::Config(one_line(s, &e)))?;
        let mut model: toml::Table = toml::Table::try_from(ModelConfig::preset(cfg.model.preset))
            .map_err(|e| ColonyError::Config(e.to_string()))?;
        if let Some(toml::Value::Table(given)) = table.get("model") {
            for (k, v) in given {
                model.insert(k.clone(), v.clone());
            }
        }
        let model: ModelConfig = toml::Value::Table(model)
            .try_into()
            .map_err(|e: toml::de::Error| ColonyError::Config(format!("[model]: {e}")))?;
        Ok(Config { model, ..cfg })
    }

    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let s = std::fs::read_to_string(path).map_err(|e| ColonyError::io(path, e))?;
        // Through from_toml_str: a file's model.preset must take effect as a string's does.
        Self::from_toml_str(&s).map_err(|e| match e {
            ColonyError::Config(m) => ColonyError::Config(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Total number of steps of the run.
    pub fn total_steps(&self) -> Result<u64> {
        let r = &self.run;
        match (r.steps, r.duration) {
            (Some(_), Some(_)) => Err(ColonyError::Config(
                "give either run.steps or run.duration (t·k_a), not both".into(),
            )),
            (Some(n), None) => {
                if n == 0 || n > MAX_STEPS {
                    return Err(ColonyError::range(
                        "run.steps",
                        n,
                        format!("1 <= steps <= {MAX_STEPS:e} (a run of at least one step)"),
                    ));
                }
                Ok(n)
            }
            (None, d) => {
                let d = d.unwrap_or(DEFAULT_DURATION);
                check("run.duration", d, d > 0.0, "a duration in t·k_a > 0")?;
                let n = (d / (self.model.k_a * r.dt)).round();
                if !(n >= 1.0 && n <= MAX_STEPS as f64) {
                    return Err(ColonyError::range(
                        "run.duration",
                        d,
                        format!(
                            "a duration of 1 to {MAX_STEPS:e} steps of Δt = {} at k_a = {} (here {n:e} steps)",
                            r.dt, self.model.k_a
                        ),
                    ));
                }
                Ok(n as u64)
            }
        }
    }

    /// Checks the box of a state taken from a frame (a restart) against this config's
    /// geometry: the same periodic axes, and the same periodic lengths unless a barostat
    /// changes them or `init.kind = "frame"` keeps the frame's box.
    pub fn check_state_box(&self, st: &crate::State) -> Result<()> {
        let want = self.geometry.sim_box();
        let periodic = |b: &SimBox| [b.l[0].is_some(), b.l[1].is_some()];
        if periodic(&want) != periodic(&st.sim_box) {
            let kind = match periodic(&st.sim_box) {
                [true, true] => "bulk",
                [false, true] => "strip",
                [false, false] => "colony",
                [true, false] => "periodic in x only",
            };
            return Err(ColonyError::Config(format!(
                "geometry.kind = \"{}\" but the frame's box is {kind} ({:?})",
                match self.geometry.kind {
                    GeometryKind::Bulk => "bulk",
                    GeometryKind::Strip => "strip",
                    GeometryKind::Colony => "colony",
                },
                st.sim_box.l
            )));
        }
        if self.barostat.is_some() || self.init.kind == InitKind::Frame {
            return Ok(());
        }
        for (k, name) in ["geometry.Lx", "geometry.Ly"].iter().enumerate() {
            if let (Some(a), Some(b)) = (want.l[k], st.sim_box.l[k])
                && (a - b).abs() > 1e-9 * a.abs().max(1.0)
            {
                return Err(ColonyError::range(
                    name,
                    a,
                    format!("the frame's box length {b} (set {name} = {b}, or add a [barostat])"),
                ));
            }
        }
        Ok(())
    }

    /// Converts to simulation units and checks every range.
    ///
    /// ```
    /// // Reduced units (the default): γ* = γ k_a σ²/ε, so γ = γ*/k_a.
    /// let c = colony_core::Config::from_toml_str("[model]\ngamma_b = 0.5\nk_a = 0.01\n").unwrap();
    /// assert!((c.params().unwrap().gamma_b - 50.0).abs() < 1e-12);
    /// let bad = colony_core::Config::from_toml_str("[run]\ndt = -1.0\n").unwrap();
    /// assert!(bad.params().unwrap_err().to_string().contains("run.dt"));
    /// ```
    pub fn params(&self) -> Result<Params> {
        let m = &self.model;
        let r = &self.run;
        let r_elj = m.r_elj.unwrap_or(m.r_pp);
        Model {
            dt: r.dt,
            k_a: m.k_a,
            mass: m.mass,
            kbt: m.kbt,
            epsilon: m.epsilon,
            g: m.g,
            v0: m.v0,
            gamma_c: m.gamma_c,
            gamma_t: m.gamma_t,
            gamma_b: m.gamma_b,
            sigma_bar: m.sigma_bar,
            r_pp: m.r_pp,
            r_elj,
            r_c: m.r_c,
            division: m.division,
            r_d: m.r_d,
            skin: r.skin,
            d_r: m.d_r,
        }
        .check(Names::Config)?;
        // Reduced units: velocities in σ k_a, frictions in ε/(k_a σ²), rates in k_a.
        let (vs, gs, ds) = match m.units {
            Units::Simulation => (1.0, 1.0, 1.0),
            Units::Reduced => (m.k_a, 1.0 / m.k_a.max(f64::MIN_POSITIVE), m.k_a),
        };
        if m.units == Units::Reduced && m.k_a <= 0.0 {
            return Err(ColonyError::range(
                "model.k_a",
                m.k_a,
                "k_a > 0 when model.units = \"reduced\" (k_a sets the reduced time unit)",
            ));
        }
        let gamma_b = m.gamma_b * gs;
        let d_r = match m.d_r {
            Some(d) => d * ds,
            None if gamma_b > 0.0 => 3.0 * m.kbt / gamma_b,
            None => 0.0,
        };
        // Without motility the polarity is never used nor diffused (every cell keeps its
        // θ), so the record says D_R = 0 rather than a rate that does not act.
        let d_r = if m.v0 == 0.0 { 0.0 } else { d_r };
        let p = Params {
            dt: r.dt,
            mass: m.mass,
            kbt: m.kbt,
            g: m.g,
            epsilon: m.epsilon,
            v0: m.v0 * vs,
            k_a: m.k_a,
            gamma_c: m.gamma_c * gs,
            gamma_t: m.gamma_t * gs,
            gamma_b,
            r_pp: m.r_pp,
            r_elj,
            sigma_bar: m.sigma_bar,
            r_c: m.r_c,
            r_d: m.r_d,
            d_r,
            motility_force: m.motility_force,
            polarity: m.polarity,
            growth: m.growth,
            division: m.division,
            apoptosis: m.apoptosis,
            skin: r.skin,
            seed: r.seed,
            barostat: self.barostat.clone(),
        };
        p.check_time_step()?;
        if let Some(b) = &p.barostat {
            check_barostat(b)?;
            if self.geometry.kind != GeometryKind::Bulk {
                return Err(ColonyError::Config(
                    "[barostat] needs geometry.kind = \"bulk\"".into(),
                ));
            }
        }
        let g = &self.geometry;
        let periodic = |field, l| check_periodic(field, l, m.r_pp, r.skin);
        match g.kind {
            GeometryKind::Bulk => {
                periodic("geometry.Lx", g.lx)?;
                periodic("geometry.Ly", g.ly)?;
            }
            GeometryKind::Strip => periodic("geometry.Ly", g.ly)?,
            GeometryKind::Colony => {}
        }
        let i = &self.init;
        check(
            "init.density",
            i.density,
            i.density > 0.0 && i.density <= 1.2,
            "0 < density <= 1.2 cells/σ²",
        )?;
        check(
            "init.jitter",
            i.jitter,
            (0.0..0.3).contains(&i.jitter),
            "0 <= jitter < 0.3 σ",
        )?;
        match (i.kind, g.kind) {
            (InitKind::Fill, GeometryKind::Colony | GeometryKind::Strip) => {
                return Err(ColonyError::Config(
                    "init.kind = \"fill\" fills a periodic box: needs geometry.kind = \"bulk\""
                        .into(),
                ));
            }
            (InitKind::Band, GeometryKind::Colony) => {
                return Err(ColonyError::Config(
                    "init.kind = \"band\" spans the periodic y axis: needs geometry.kind = \"strip\" or \"bulk\"".into(),
                ));
            }
            (InitKind::Frame, _) if i.file.is_none() => {
                return Err(ColonyError::Config(
                    "init.kind = \"frame\" needs init.file (a GSD trajectory)".into(),
                ));
            }
            (InitKind::Disk, _) => check("init.radius", i.radius, i.radius > 0.0, "radius > 0")?,
            (InitKind::Band, _) => check("init.width", i.width, i.width > 0.0, "width > 0")?,
            _ => {}
        }
        if self.output.timeseries_every == 0 {
            return Err(ColonyError::range(
                "output.timeseries_every",
                0,
                "timeseries_every >= 1 (steps between timeseries rows)",
            ));
        }
        self.total_steps()?;
        Ok(p)
    }
}

impl Params {
    /// Motility force on each particle: γ_b·v0, or half of it when the cell shares it.
    pub fn f_mot(&self) -> f64 {
        match self.motility_force {
            MotilityForce::Particle => self.gamma_b * self.v0,
            MotilityForce::Cell => 0.5 * self.gamma_b * self.v0,
        }
    }
}
