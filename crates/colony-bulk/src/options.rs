//! Options of a bulk measurement (`[bulk]` table of the run configuration) and the
//! parameter points a command measures.
//!
//! Run lengths are in reduced time t·k_a: the tissue relaxes by turnover, so 1/k_a is
//! the natural clock whatever k_a is in simulation units.

use crate::error::{BulkError, Result};
use colony_core::Config;
use colony_core::config::{GeometryKind, InitKind};
use serde::{Deserialize, Serialize};

/// How the net growth rate k of a barostat run is estimated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// k = D/∫N dt − k_a′ with k_a′ = (1 − e^{−k_a Δt})/Δt the exact expected apoptosis rate
    /// per cell: unbiased like `counted` but without the Poisson noise of the apoptosis
    /// count (whose expectation is known), so about half the variance.
    #[default]
    Divisions,
    /// k = (D − A)/∫N dt, the spec's definition read literally.
    Counted,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BulkOptions {
    /// Periodic box [Lx, Ly] in σ at the start of every run.
    #[serde(rename = "box")]
    pub box_size: [f64; 2],
    /// Initial fill density in cells/σ². Below ρ_H the tissue grows quickly into
    /// homeostasis; far above it must shrink by apoptosis alone, at rate k_a.
    pub init_density: f64,
    /// Block length in t·k_a: the unit of the time series, of MSER and of the error blocks.
    pub block: f64,
    /// Steps between virial samples in the fixed-area run (the barostat needs one every step).
    pub sample_every: u64,
    /// Least relaxation before averaging in the fixed-area run (t·k_a).
    pub relax_min: f64,
    /// Longest the fixed-area run may take to relax before it is reported as too short (t·k_a).
    pub relax_max: f64,
    /// Averaging window after relaxation in the fixed-area run (t·k_a).
    pub measure: f64,
    /// Imposed pressures of the growth runs as offsets from the measured P_H (ε/σ²).
    /// Lopsided by default: under extra tension the tissue grows (costly) and may tear
    /// (at ε* = 2, G* = 16.4, P_H ≈ −2.5, it tears at P ≈ −3.3), under compression it
    /// only shrinks.
    pub offsets: Vec<f64>,
    /// Imposed pressures as absolute values (ε/σ²); replaces `offsets` when given.
    pub pressures: Option<Vec<f64>>,
    /// Only the fixed-area run (P_H, ρ_H): no barostat runs, so no κ or λ. For cheap
    /// scans such as P_H(v0).
    pub p_h_only: bool,
    /// Relaxation of each barostat run before counting (t·k_a).
    pub baro_relax: f64,
    /// Counting window of each barostat run (t·k_a).
    pub baro_measure: f64,
    /// Berendsen coupling β_T and time t_P (τ): μ = [1 − β_T(Δt/t_P)(P0 − P)]^(1/2).
    /// The time-mean pressure sits above P0 by c·Var(P)/2 (c = β_TΔt/t_P, Var(P) of the
    /// single-step virial, large from the pair noise), since the geometric mean of μ² must
    /// be 1, and by k·t_P/β_T in a growing box. Harmless: k is fitted against the measured
    /// ⟨P⟩. t_P must stay well below baro_relax/k_a, or the counting starts before the box
    /// has followed the imposed pressure (MODEL.md's default t_P = 1τ).
    pub beta_t: f64,
    pub t_p: f64,
    pub estimator: Estimator,
    /// A run with fewer cells has died out.
    pub min_cells: usize,
    /// A growing barostat run stops (keeping what it measured) once N exceeds this
    /// multiple of its starting cell number, to bound the cost.
    pub max_growth: f64,
    /// Side (σ) of the grid squares that the void detector checks for emptiness.
    pub void_cell: f64,
    /// The tissue has torn when more than this fraction of grid squares is empty.
    pub void_fraction: f64,
    /// ... or when its density falls below this fraction of the starting density.
    pub collapse: f64,
}

impl Default for BulkOptions {
    fn default() -> Self {
        BulkOptions {
            box_size: [20.0, 20.0],
            init_density: 0.45,
            block: 0.02,
            sample_every: 5,
            relax_min: 0.2,
            relax_max: 3.0,
            measure: 2.0,
            offsets: vec![-0.5, 0.0, 0.5, 1.0, 1.5],
            pressures: None,
            p_h_only: false,
            baro_relax: 0.3,
            baro_measure: 1.5,
            beta_t: 1.0,
            t_p: 1.0,
            estimator: Estimator::Divisions,
            min_cells: 20,
            max_growth: 4.0,
            void_cell: 2.0,
            void_fraction: 0.1,
            collapse: 0.5,
        }
    }
}

/// Smallest periodic length the engine's cell list accepts.
pub fn min_box_length(cfg: &Config) -> f64 {
    3.0 * (cfg.model.r_pp + cfg.run.skin)
}

impl BulkOptions {
    /// Checks every option against the model it will run with.
    pub fn validate(&self, cfg: &Config) -> Result<()> {
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(BulkError::option(field, v, "must be finite and > 0"))
            }
        };
        let l_min = min_box_length(cfg);
        for (k, l) in self.box_size.iter().enumerate() {
            if !(l.is_finite() && *l >= l_min) {
                return Err(BulkError::BoxTooSmall {
                    which: format!("bulk.box[{k}]"),
                    l: *l,
                    l_min,
                    hint: " (at ρ ≈ 0.6 a 20×20σ box holds ≈ 240 cells; larger boxes give smaller errors)"
                        .into(),
                });
            }
        }
        pos("bulk.init_density", self.init_density)?;
        if self.init_density > 1.2 {
            return Err(BulkError::option(
                "bulk.init_density",
                self.init_density,
                "<= 1.2 cells/σ²",
            ));
        }
        pos("bulk.block", self.block)?;
        pos("bulk.measure", self.measure)?;
        pos("bulk.relax_max", self.relax_max)?;
        pos("bulk.baro_measure", self.baro_measure)?;
        pos("bulk.beta_t", self.beta_t)?;
        pos("bulk.t_p", self.t_p)?;
        pos("bulk.void_cell", self.void_cell)?;
        pos("bulk.max_growth", self.max_growth)?;
        for (f, v) in [
            ("bulk.relax_min", self.relax_min),
            ("bulk.baro_relax", self.baro_relax),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(BulkError::option(f, v, "must be finite and >= 0"));
            }
        }
        if self.relax_min > self.relax_max {
            return Err(BulkError::option(
                "bulk.relax_min",
                self.relax_min,
                format!("<= relax_max = {}", self.relax_max),
            ));
        }
        for (f, v) in [
            ("bulk.void_fraction", self.void_fraction),
            ("bulk.collapse", self.collapse),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return Err(BulkError::option(f, v, "a fraction in (0, 1)"));
            }
        }
        if self.sample_every == 0 {
            return Err(BulkError::option("bulk.sample_every", 0, ">= 1 step"));
        }
        let steps = self.block_steps(cfg);
        if steps < self.sample_every {
            return Err(BulkError::option(
                "bulk.block",
                self.block,
                format!(
                    "a block of {steps} steps must hold a virial sample (sample_every = {})",
                    self.sample_every
                ),
            ));
        }
        let need = crate::stats::MIN_BLOCKS as f64 * self.block;
        for (f, v) in [
            ("bulk.measure", self.measure),
            ("bulk.baro_measure", self.baro_measure),
        ] {
            if v < need {
                return Err(BulkError::option(
                    f,
                    v,
                    format!(
                        "at least {} blocks of {} t·k_a = {need} t·k_a, for an error estimate",
                        crate::stats::MIN_BLOCKS,
                        self.block
                    ),
                ));
            }
        }
        self.validate_pressures()?;
        let m = &cfg.model;
        if m.k_a.is_nan() || m.k_a <= 0.0 || !m.apoptosis || !m.division || !m.growth {
            return Err(BulkError::option(
                "model",
                format!(
                    "k_a = {}, apoptosis = {}, division = {}, growth = {}",
                    m.k_a, m.apoptosis, m.division, m.growth
                ),
                "a homeostatic state needs turnover: k_a > 0 with growth, division and apoptosis on",
            ));
        }
        Ok(())
    }

    fn validate_pressures(&self) -> Result<()> {
        if self.p_h_only {
            return Ok(());
        }
        let list = self.pressures.as_ref().unwrap_or(&self.offsets);
        let field = if self.pressures.is_some() {
            "bulk.pressures"
        } else {
            "bulk.offsets"
        };
        if let Some(v) = list.iter().find(|v| !v.is_finite()) {
            return Err(BulkError::option(field, v, "finite pressures (ε/σ²)"));
        }
        let mut distinct = list.clone();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        if distinct.len() < 2 {
            return Err(BulkError::option(
                field,
                format!("{list:?}"),
                "at least two distinct imposed pressures, to fit κ",
            ));
        }
        Ok(())
    }

    /// Imposed pressures of the growth runs: (P0, offset) given the measured P_H.
    pub fn growth_pressures(&self, p_h: Option<f64>) -> Vec<(f64, Option<f64>)> {
        if self.p_h_only {
            return Vec::new();
        }
        match (&self.pressures, p_h) {
            (Some(ps), _) => ps.iter().map(|&p| (p, None)).collect(),
            (None, Some(ph)) => self.offsets.iter().map(|&d| (ph + d, Some(d))).collect(),
            (None, None) => Vec::new(),
        }
    }

    /// Steps in `t_ka` units of reduced time.
    pub fn steps(cfg: &Config, t_ka: f64) -> u64 {
        (t_ka / (cfg.model.k_a * cfg.run.dt)).round().max(0.0) as u64
    }

    pub fn block_steps(&self, cfg: &Config) -> u64 {
        Self::steps(cfg, self.block).max(1)
    }
}

/// A configuration file for `colony bulk`: the engine's run configuration plus an
/// optional `[bulk]` table. Only `[model]` and `run.dt`, `run.seed`, `run.skin` shape the
/// measurement; geometry, init, run length, output and barostat are set by it.
#[derive(Clone, Debug)]
pub struct BulkInput {
    pub config: Config,
    pub options: BulkOptions,
    /// Sections of the file that the measurement overrides (reported, not an error).
    pub overridden: Vec<String>,
}

impl BulkInput {
    pub fn from_toml_str(s: &str) -> Result<Self> {
        let mut table: toml::Table =
            toml::from_str(s).map_err(|e| colony_core::ColonyError::Config(e.to_string()))?;
        let options = match table.remove("bulk") {
            Some(v) => v
                .try_into::<BulkOptions>()
                .map_err(|e| BulkError::option("bulk", "(table)", e.to_string()))?,
            None => BulkOptions::default(),
        };
        let overridden = ["geometry", "init", "barostat", "output"]
            .into_iter()
            .filter(|k| table.contains_key(*k))
            .map(String::from)
            .collect();
        let rest =
            toml::to_string(&table).map_err(|e| colony_core::ColonyError::Config(e.to_string()))?;
        let config = Config::from_toml_str(&rest)?;
        Ok(BulkInput {
            config,
            options,
            overridden,
        })
    }

    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let s = std::fs::read_to_string(path).map_err(|e| BulkError::io(path, e))?;
        Self::from_toml_str(&s).map_err(|e| match e {
            BulkError::Core(colony_core::ColonyError::Config(m)) => BulkError::Core(
                colony_core::ColonyError::Config(format!("{}: {m}", path.display())),
            ),
            other => other,
        })
    }
}

/// One parameter point: values that replace the file's `[model]` entries, in the file's
/// `model.units` (reduced by default).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PointSpec {
    #[serde(rename = "G", skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v0: Option<f64>,
}

impl PointSpec {
    /// Short name for directories and tables, e.g. `G16.4_eps2_v00`.
    pub fn label(&self, base: &Config) -> String {
        let m = &base.model;
        let f = |x: f64| {
            let s = format!("{x}");
            s.replace('-', "m")
        };
        format!(
            "G{}_eps{}_v0{}",
            f(self.g.unwrap_or(m.g)),
            f(self.epsilon.unwrap_or(m.epsilon)),
            f(self.v0.unwrap_or(m.v0))
        )
    }

    pub fn apply(&self, base: &Config) -> Config {
        let mut c = base.clone();
        if let Some(g) = self.g {
            c.model.g = g;
        }
        if let Some(e) = self.epsilon {
            c.model.epsilon = e;
        }
        if let Some(v) = self.v0 {
            c.model.v0 = v;
        }
        c
    }

    /// The grid of all combinations of the given lists (an empty list keeps the file's value).
    pub fn grid(g: &[f64], epsilon: &[f64], v0: &[f64]) -> Vec<PointSpec> {
        let opt = |v: &[f64]| -> Vec<Option<f64>> {
            if v.is_empty() {
                vec![None]
            } else {
                v.iter().copied().map(Some).collect()
            }
        };
        let mut out = Vec::new();
        for e in opt(epsilon) {
            for g in opt(g) {
                for v in opt(v0) {
                    out.push(PointSpec {
                        g,
                        epsilon: e,
                        v0: v,
                    });
                }
            }
        }
        out
    }
}

/// The configuration of a run of a point: periodic box, fill, no barostat.
pub fn fixed_area_config(cfg: &Config, o: &BulkOptions) -> Config {
    let mut c = cfg.clone();
    c.geometry.kind = GeometryKind::Bulk;
    c.geometry.lx = o.box_size[0];
    c.geometry.ly = o.box_size[1];
    c.init.kind = InitKind::Fill;
    c.init.density = o.init_density;
    c.init.file = None;
    c.barostat = None;
    c.run.steps = None;
    c.run.duration = None;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bulk_table_is_split_off_and_checked() {
        let s = "[model]\nG = 12.0\n[bulk]\nbox = [15.0, 15.0]\noffsets = [-1.0, 1.0]\n[geometry]\nkind = \"strip\"\n";
        let b = BulkInput::from_toml_str(s).unwrap();
        assert_eq!(b.options.box_size, [15.0, 15.0]);
        assert_eq!(b.config.model.g, 12.0);
        assert_eq!(b.overridden, vec!["geometry".to_string()]);
        let bad = BulkInput::from_toml_str("[bulk]\nboxx = 3\n").unwrap_err();
        assert!(bad.to_string().contains("boxx"), "{bad}");
        let mut o = b.options.clone();
        o.box_size = [8.0, 20.0];
        let e = o.validate(&b.config).unwrap_err().to_string();
        assert!(
            e.contains("too small for the cutoff") && e.contains("bulk.box[0]"),
            "{e}"
        );
        o.box_size = [20.0, 20.0];
        o.offsets = vec![0.5, 0.5];
        assert!(
            o.validate(&b.config)
                .unwrap_err()
                .to_string()
                .contains("two distinct")
        );
    }

    #[test]
    fn grid_and_labels() {
        let base = Config::default();
        let g = PointSpec::grid(&[10.0, 12.0], &[1.0, 2.0], &[]);
        assert_eq!(g.len(), 4);
        assert_eq!(g[0].label(&base), "G10_eps1_v00");
        assert_eq!(g[3].apply(&base).model.epsilon, 2.0);
    }
}
