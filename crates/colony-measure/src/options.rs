//! The `[measure]` section of a run configuration. Every field has a default; the values
//! actually used are written into `analysis/phases.json`.

use crate::error::{MeasureError, Result};
use colony_core::geometry::SimBox;
use serde::{Deserialize, Serialize};

/// Which profiles to accumulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum ProfileKind {
    /// Slabs along x in the lab frame (strip and bulk).
    Lab,
    /// Strip slabs folded onto the distance from the nearest front.
    Front,
    /// Annuli about the centre of mass (2D colony).
    Radial,
}

impl ProfileKind {
    pub fn name(self) -> &'static str {
        match self {
            ProfileKind::Lab => "lab",
            ProfileKind::Front => "front",
            ProfileKind::Radial => "radial",
        }
    }
}

/// The velocity the kinetic stress m(v − ū)⊗(v − ū) is taken relative to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum KineticReference {
    /// ū = mean velocity of the particle's bin in the bin's frame (MODEL.md: local mean).
    #[default]
    Bin,
    /// ū = mean velocity of all particles (what the engine's total virial uses).
    Global,
}

/// How the pair virial is attributed to bins.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StressAssignment {
    /// Each particle carries W_i = ½ Σ_j r_ij ⊗ F_ij into the bin it sits in (MODEL.md).
    #[default]
    Particle,
    /// Irving–Kirkwood: each pair's r_ij ⊗ F_ij is spread along the segment between the
    /// two particles, in proportion to the length in each bin. Same totals; local force
    /// balance holds to the bin scale, without the dipole layer the particle assignment
    /// leaves at a free surface.
    Bond,
}

/// Units of the written tables and plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum OutputUnits {
    /// Lengths σ, time t·k_a, velocities σ·k_a, rates k_a, stresses ε/σ².
    #[default]
    Reduced,
    /// Lengths σ, time τ, velocities σ/τ, rates 1/τ, stresses ε/σ².
    Simulation,
}

/// Geometry of a run, from its box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    Bulk,
    Strip,
    Colony,
}

impl Geometry {
    pub fn of(b: &SimBox) -> Result<Self> {
        match b.l {
            [Some(_), Some(_)] => Ok(Geometry::Bulk),
            [None, Some(_)] => Ok(Geometry::Strip),
            [None, None] => Ok(Geometry::Colony),
            [Some(_), None] => Err(MeasureError::Input(
                "a box periodic in x and open in y is not a geometry colony makes (strips are periodic in y)".into(),
            )),
        }
    }

    pub fn default_profiles(self) -> Vec<ProfileKind> {
        match self {
            Geometry::Bulk => vec![ProfileKind::Lab],
            Geometry::Strip => vec![ProfileKind::Lab, ProfileKind::Front],
            Geometry::Colony => vec![ProfileKind::Radial],
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MeasureOptions {
    /// Profiles to accumulate; default by geometry (strip: lab and front, colony: radial,
    /// bulk: lab).
    pub profiles: Option<Vec<ProfileKind>>,
    /// Bin width (slab thickness or annulus width) in σ.
    pub bin_width: f64,
    /// Steps between profile samples during a run.
    pub every: u64,
    /// Steps between time-series samples (fronts, N, N_b, clusters) during a run;
    /// default max(every, 1000).
    pub series_every: Option<u64>,
    /// Time window [start, end] in t·k_a over which profiles are averaged; default the
    /// second half of the run (or of the analysed frames).
    pub window: Option<[f64; 2]>,
    /// Window [start, end] in t·k_a for the speed and exponent fits; default `window`.
    pub fit_window: Option<[f64; 2]>,
    /// Number of blocks for the error bars (block averages).
    pub blocks: usize,
    /// Reference velocity of the kinetic stress.
    pub kinetic_reference: KineticReference,
    /// Attribution of the pair virial to bins: "particle" (MODEL.md) or "bond" (Irving–Kirkwood).
    pub stress_assignment: StressAssignment,
    /// Keep the pair random forces in the virial (MODEL.md). They average to zero but add
    /// most of the sample-to-sample noise; `false` drops them (same mean, smaller errors).
    pub virial_noise: bool,
    /// Boundary rule: the empty angular sector (degrees) that makes a particle a boundary one.
    pub boundary_angle: f64,
    /// Boundary rule: neighbours within this radius (σ) count.
    pub boundary_radius: f64,
    /// Cluster linking distance (σ).
    pub cluster_link: f64,
    /// Colony outer edge and holes: Delaunay triangles with every edge shorter than this
    /// (σ) are tissue; default `cluster_link`.
    pub edge_link: Option<f64>,
    /// Gaps inside the colony enclosing less than this area (σ², through the particle
    /// centres) are not holes; default `edge_link`², above the smallest gap a long link
    /// leaves (two triangles, ≈ link²/2) and a single missing particle (≈ 3 σ²).
    pub hole_min_area: Option<f64>,
    /// The colony is scattered when the largest cluster holds less than this fraction of cells.
    pub scattered_fraction: f64,
    /// Height (σ) of the rows of y over which the strip front is averaged.
    pub front_row: f64,
    /// The bulk, for the bulk pressure of the phase: bins at least this far (σ) from the
    /// front; default half the depth of the profile.
    pub bulk_depth: Option<f64>,
    /// Phase I (finite) when N grows more slowly than this fraction of N per unit t·k_a
    /// (or not significantly at all) over the fit window.
    pub finite_growth: f64,
    /// A phase counts (`uncertain: false`) only from a run at least this long, in t·k_a,
    /// whose fit window spans at least a quarter of it: a finite colony settles and the
    /// tension of a centre builds up over a few cell lifetimes 1/k_a.
    pub min_phase_duration: f64,
    /// `run.max_cells` of the measured run (from its config, not a `[measure]` key): a run
    /// stopped there has outgrown the size its config allows, and its phase counts if it
    /// grows (see `analysis::PHASE_RULE`).
    #[serde(skip_deserializing)]
    pub run_max_cells: Option<u64>,
    /// Radius (σ) of the disk the snapshot's local pressure is averaged over.
    pub snapshot_radius: f64,
    pub units: OutputUnits,
    /// Draw PNG plots.
    pub plots: bool,
}

impl Default for MeasureOptions {
    fn default() -> Self {
        MeasureOptions {
            profiles: None,
            bin_width: 1.0,
            every: 100,
            series_every: None,
            window: None,
            fit_window: None,
            blocks: 10,
            kinetic_reference: KineticReference::Bin,
            stress_assignment: StressAssignment::Particle,
            virial_noise: true,
            boundary_angle: 90.0,
            boundary_radius: 1.8,
            cluster_link: 1.8,
            edge_link: None,
            hole_min_area: None,
            scattered_fraction: 0.9,
            front_row: 1.0,
            bulk_depth: None,
            finite_growth: 0.02,
            min_phase_duration: 4.0,
            run_max_cells: None,
            snapshot_radius: 2.5,
            units: OutputUnits::Reduced,
            plots: true,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(MeasureError::option(
            field,
            format!("{v} must be a finite number > 0"),
        ))
    }
}

fn check_window(field: &str, w: Option<[f64; 2]>) -> Result<()> {
    if let Some([a, b]) = w
        && !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a)
    {
        return Err(MeasureError::option(
            field,
            format!("[{a}, {b}] must be [start, end] in t·k_a with 0 <= start < end"),
        ));
    }
    Ok(())
}

/// Widest profile bin accepted, in σ.
pub const MAX_BIN_WIDTH: f64 = 100.0;

impl MeasureOptions {
    /// Parses the `[measure]` table; unknown keys are errors naming the key.
    pub fn from_table(t: &toml::Table) -> Result<Self> {
        let o: MeasureOptions = t.clone().try_into().map_err(|e: toml::de::Error| {
            MeasureError::option("[measure]", e.message().to_string())
        })?;
        o.validate()?;
        Ok(o)
    }

    /// The options of a run config: its `[measure]` table, or the defaults.
    pub fn from_config(cfg: &colony_core::Config) -> Result<Self> {
        let mut o = match &cfg.measure {
            Some(t) => Self::from_table(t)?,
            None => Self::default(),
        };
        o.run_max_cells = Some(cfg.run.max_cells);
        Ok(o)
    }

    pub fn validate(&self) -> Result<()> {
        positive("bin_width", self.bin_width)?;
        if self.bin_width > MAX_BIN_WIDTH {
            return Err(MeasureError::option(
                "bin_width",
                format!(
                    "{} σ: 0 < bin_width <= {MAX_BIN_WIDTH} σ (a profile needs several bins across the tissue)",
                    self.bin_width
                ),
            ));
        }
        if self.every == 0 {
            return Err(MeasureError::option("every", "must be >= 1 step"));
        }
        if self.series_every == Some(0) {
            return Err(MeasureError::option("series_every", "must be >= 1 step"));
        }
        if self.blocks < 2 {
            return Err(MeasureError::option(
                "blocks",
                format!("{}: error bars need at least 2 blocks", self.blocks),
            ));
        }
        check_window("window", self.window)?;
        check_window("fit_window", self.fit_window)?;
        if !(self.boundary_angle > 0.0 && self.boundary_angle < 360.0) {
            return Err(MeasureError::option(
                "boundary_angle",
                format!("{} must lie in (0, 360) degrees", self.boundary_angle),
            ));
        }
        positive("boundary_radius", self.boundary_radius)?;
        positive("cluster_link", self.cluster_link)?;
        if let Some(l) = self.edge_link {
            positive("edge_link", l)?;
        }
        if let Some(a) = self.hole_min_area
            && !(a.is_finite() && a >= 0.0)
        {
            return Err(MeasureError::option(
                "hole_min_area",
                format!("{a} must be a finite area >= 0 (σ²)"),
            ));
        }
        positive("front_row", self.front_row)?;
        positive("snapshot_radius", self.snapshot_radius)?;
        if !(self.scattered_fraction > 0.0 && self.scattered_fraction <= 1.0) {
            return Err(MeasureError::option(
                "scattered_fraction",
                format!("{} must lie in (0, 1]", self.scattered_fraction),
            ));
        }
        if !(self.finite_growth.is_finite() && self.finite_growth >= 0.0) {
            return Err(MeasureError::option(
                "finite_growth",
                "must be a finite number >= 0",
            ));
        }
        if !(self.min_phase_duration.is_finite() && self.min_phase_duration >= 0.0) {
            return Err(MeasureError::option(
                "min_phase_duration",
                "must be a finite number >= 0 (t·k_a)",
            ));
        }
        if let Some(d) = self.bulk_depth {
            positive("bulk_depth", d)?;
        }
        if let Some(p) = &self.profiles {
            let mut s = p.clone();
            s.sort();
            s.dedup();
            if s.len() != p.len() {
                return Err(MeasureError::option("profiles", "lists a profile twice"));
            }
        }
        Ok(())
    }

    /// Link length of the colony's alpha shape (σ).
    pub fn edge_link(&self) -> f64 {
        self.edge_link.unwrap_or(self.cluster_link)
    }

    /// Smallest counted hole (σ²).
    pub fn hole_min_area(&self) -> f64 {
        self.hole_min_area.unwrap_or(self.edge_link().powi(2))
    }

    pub fn series_every(&self) -> u64 {
        self.series_every.unwrap_or(self.every.max(1000))
    }

    /// The profiles to accumulate for a geometry; an error when one does not apply.
    pub fn profiles_for(&self, g: Geometry) -> Result<Vec<ProfileKind>> {
        let p = self
            .profiles
            .clone()
            .unwrap_or_else(|| g.default_profiles());
        for k in &p {
            let ok = match k {
                ProfileKind::Lab => matches!(g, Geometry::Strip | Geometry::Bulk),
                ProfileKind::Front => g == Geometry::Strip,
                ProfileKind::Radial => g == Geometry::Colony,
            };
            if !ok {
                return Err(MeasureError::option(
                    "profiles",
                    format!(
                        "\"{}\" does not apply to a {g:?} run (strip: lab, front; colony: radial; bulk: lab)",
                        k.name()
                    ),
                ));
            }
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let t: toml::Table =
            toml::from_str("bin_width = 2.0\nprofiles = [\"front\"]\nwindow = [1.0, 2.0]").unwrap();
        let o = MeasureOptions::from_table(&t).unwrap();
        assert_eq!(o.bin_width, 2.0);
        assert_eq!(o.profiles, Some(vec![ProfileKind::Front]));
        let bad: toml::Table = toml::from_str("bin_wdth = 2.0").unwrap();
        let e = MeasureOptions::from_table(&bad).unwrap_err().to_string();
        assert!(e.contains("bin_wdth"), "{e}");
        let bad: toml::Table = toml::from_str("bin_width = -1.0").unwrap();
        assert!(MeasureOptions::from_table(&bad).is_err());
        let bad: toml::Table = toml::from_str("window = [2.0, 1.0]").unwrap();
        assert!(MeasureOptions::from_table(&bad).is_err());
        let o = MeasureOptions::default();
        assert!(o.profiles_for(Geometry::Colony).unwrap() == vec![ProfileKind::Radial]);
        let o = MeasureOptions {
            profiles: Some(vec![ProfileKind::Front]),
            ..Default::default()
        };
        assert!(o.profiles_for(Geometry::Colony).is_err());
    }
}
