//! A run's analysis (what `colony analyze` writes: phases.json and the front_* or radial_*
//! profile CSVs) as the theory reads it: the expansion speed in simulation units, which
//! half-width x0 goes with it, and the measured profiles folded into the front frame.
//!
//! No file I/O: the caller reads the files and passes their contents; `source` is the
//! name of the file in messages (e.g. its path).

use colony_stats::Estimate;
use serde::Deserialize;

use crate::error::{Result, TheoryError};
use crate::predict::{Geometry, MeasuredRun, MeasuredX0, Profile};

/// The parts of phases.json the theory reads (other keys are ignored).
#[derive(Clone, Debug, Default, Deserialize)]
pub struct PhasesFile {
    geometry: Option<String>,
    #[serde(default)]
    units: PhasesUnits,
    #[serde(default)]
    speed: PhasesSpeed,
    #[serde(rename = "final")]
    last: Option<FrontPositions>,
    window: Option<Window>,
    fit_window: Option<Window>,
    #[serde(default)]
    profiles: PhasesProfiles,
}

#[derive(Clone, Debug, Default, Deserialize)]
struct PhasesUnits {
    system: Option<String>,
    v_scale: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
struct PhasesSpeed {
    value: Option<Estimate>,
}

/// Front positions: of the final frame, or averaged over a window.
#[derive(Clone, Debug, Default, Deserialize)]
struct FrontPositions {
    x0_left: Option<f64>,
    x0_right: Option<f64>,
    half_width: Option<f64>,
    r0: Option<f64>,
    rows: Option<usize>,
}

impl FrontPositions {
    fn x0(&self, radial: bool) -> Option<f64> {
        if radial {
            self.r0
        } else {
            self.half_width.or(match (self.x0_left, self.x0_right) {
                (Some(l), Some(r)) => Some(0.5 * (r - l).abs()),
                _ => None,
            })
        }
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
struct Window {
    t: Option<[f64; 2]>,
    front_mean: Option<FrontPositions>,
}

impl Window {
    /// The mean x0 over the window and a description of the window.
    fn mean_x0(&self, radial: bool) -> Option<(f64, String)> {
        let m = self.front_mean.as_ref()?;
        let x = m.x0(radial)?;
        let t = self
            .t
            .map_or(String::new(), |t| format!(" t = {}..{}", t[0], t[1]));
        Some((x, format!("{t}, {} rows", m.rows.unwrap_or(0))))
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
struct PhasesProfiles {
    front: Option<ProfileDoc>,
}

#[derive(Clone, Debug, Default, Deserialize)]
struct ProfileDoc {
    edge_mean: Option<f64>,
}

fn input(msg: String) -> TheoryError {
    TheoryError::Input(msg)
}

impl PhasesFile {
    /// The run's geometry (a strip unless it says `colony`); a periodic bulk run has no
    /// front to compare with.
    pub fn geometry(&self, source: &str) -> Result<Geometry> {
        match self.geometry.as_deref().unwrap_or("strip") {
            "bulk" => Err(input(format!(
                "{source}: a periodic bulk run has no front to compare with"
            ))),
            "colony" => Ok(Geometry::Colony),
            _ => Ok(Geometry::Strip),
        }
    }

    /// The factor of the analysis' velocities, v_out = v·v_scale: 1 in simulation units,
    /// 1/k_a in reduced units (the default).
    pub fn v_scale(&self, k_a: f64, source: &str) -> Result<f64> {
        let v_scale = self.units.v_scale.unwrap_or_else(|| {
            if self.units.system.as_deref() == Some("simulation") {
                1.0
            } else {
                1.0 / k_a
            }
        });
        if !(v_scale.is_finite() && v_scale > 0.0) {
            return Err(input(format!(
                "{source}: units.v_scale = {v_scale} is not usable"
            )));
        }
        Ok(v_scale)
    }

    /// The expansion speed and its error in simulation units (σ/τ), if measured.
    pub fn speed(&self, v_scale: f64) -> Option<(f64, f64)> {
        match &self.speed.value {
            Some(s) if s.value.is_finite() => Some((s.value / v_scale, s.err_or_zero() / v_scale)),
            _ => None,
        }
    }

    /// The half-width (strip) or radius (colony) that belongs with the speed: its mean over
    /// the fit window, not the final frame (the width can change a lot over the window);
    /// without one, the strip's mean half-width over the front profile's samples; last, the
    /// final frame.
    pub fn x0(&self, geometry: Geometry) -> Option<MeasuredX0> {
        let radial = geometry == Geometry::Colony;
        let what = if radial { "radius r0" } else { "half width" };
        let last = self.last.as_ref().and_then(|f| f.x0(radial));
        let final_note = last.map_or(String::new(), |x| format!(" (final frame: {x:.3}σ)"));
        if let Some((x, how)) = self.fit_window.as_ref().and_then(|w| w.mean_x0(radial)) {
            Some(MeasuredX0 {
                value: x,
                how: format!("mean {what} over the fit window (the speed's){how}{final_note}"),
            })
        } else if let (false, Some(x)) = (
            radial,
            self.profiles.front.as_ref().and_then(|p| p.edge_mean),
        ) {
            Some(MeasuredX0 {
                value: x,
                how: format!(
                    "mean half width over the front profile's samples (the profile window){final_note}"
                ),
            })
        } else {
            last.map(|x| MeasuredX0 {
                value: x,
                how: format!("{what} of the final frame (phases.json has no window means)"),
            })
        }
    }

    /// The measured run without its profiles, and how to fold the profiles into the front
    /// frame. Notes what is missing (speed, r0 of radial profiles).
    pub fn measured_run(
        &self,
        source: &str,
        k_a: f64,
        notes: &mut Vec<String>,
    ) -> Result<(MeasuredRun, ProfileFolding)> {
        let geometry = self.geometry(source)?;
        let v_scale = self.v_scale(k_a, source)?;
        let speed = self.speed(v_scale);
        if speed.is_none() {
            notes.push(format!(
                "{source}: no expansion speed (speed.value is missing or null)"
            ));
        }
        let x0 = self.x0(geometry);
        // Radial profiles are put in the front frame with r0 of their own window.
        let r0 = self
            .window
            .as_ref()
            .and_then(|w| w.mean_x0(true))
            .map(|m| m.0)
            .or(x0.as_ref().map(|x| x.value));
        let folding = ProfileFolding::new(geometry, r0, v_scale);
        if !folding.placeable() {
            notes.push(
                "phases.json has no r0 (final or window mean): radial profiles cannot be put in the front frame".into(),
            );
        }
        let run = MeasuredRun {
            geometry,
            speed,
            x0,
            p_x: None,
            v: None,
            polarization: None,
        };
        Ok((run, folding))
    }
}

/// Which measured profile a CSV holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeasuredField {
    /// Normal (strip) or radial (colony) pressure.
    Pressure,
    /// Outward velocity.
    Velocity,
    Polarization,
}

/// How an analysis' profile CSVs are put into the front frame u = x − x0 (≤ 0 inside,
/// increasing) in simulation units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileFolding {
    geometry: Geometry,
    /// r0 of a colony's profiles; without it they cannot be placed.
    r0: Option<f64>,
    /// The analysis' velocity factor (see [`PhasesFile::v_scale`]).
    v_scale: f64,
}

impl ProfileFolding {
    pub fn new(geometry: Geometry, r0: Option<f64>, v_scale: f64) -> Self {
        ProfileFolding {
            geometry,
            r0,
            v_scale,
        }
    }

    /// False for a colony without r0.
    pub fn placeable(&self) -> bool {
        self.geometry == Geometry::Strip || self.r0.is_some()
    }

    /// The profile CSVs of this geometry, as `colony analyze` names them.
    pub fn files(&self) -> [(MeasuredField, String); 3] {
        let (prefix, names) = match self.geometry {
            Geometry::Colony => ("radial", ["P_r", "v_r", "polarization"]),
            Geometry::Strip => ("front", ["P_x", "v_out", "polarization"]),
        };
        let fields = [
            MeasuredField::Pressure,
            MeasuredField::Velocity,
            MeasuredField::Polarization,
        ];
        std::array::from_fn(|k| (fields[k], format!("{prefix}_{}.csv", names[k])))
    }

    /// u of a bin centre: strip profiles are binned by the distance d from the front
    /// (positive inside), u = −d; colony profiles by the radius, u = r − r0.
    pub fn u(&self, centre: f64) -> f64 {
        match self.geometry {
            Geometry::Strip => -centre,
            Geometry::Colony => centre - self.r0.unwrap_or(0.0),
        }
    }

    /// A profile CSV (columns `bin_centre`, `value`, `error`; others ignored) in the front
    /// frame, sorted by u; velocities in σ/τ. Rows without a finite centre or value are
    /// left out, a non-finite error counts as 0.
    pub fn fold(&self, field: MeasuredField, csv: &str) -> Result<Profile> {
        let scale = if field == MeasuredField::Velocity {
            1.0 / self.v_scale
        } else {
            1.0
        };
        let mut lines = csv.lines();
        let header = lines.next().unwrap_or_default();
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        let idx = |n: &str| {
            cols.iter()
                .position(|c| *c == n)
                .ok_or_else(|| input(format!("no `{n}` column in `{header}`")))
        };
        let (ic, iv, ie) = (idx("bin_centre")?, idx("value")?, idx("error")?);
        let mut rows = Vec::new();
        for (k, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            let get = |i: usize| -> Result<f64> {
                f.get(i)
                    .and_then(|s| s.trim().parse::<f64>().ok())
                    .ok_or_else(|| input(format!("line {}: not a number in column {i}", k + 2)))
            };
            let (c, v, e) = (get(ic)?, get(iv)?, get(ie)?);
            if c.is_finite() && v.is_finite() {
                let e = if e.is_finite() { e.abs() * scale } else { 0.0 };
                rows.push((self.u(c), v * scale, e));
            }
        }
        // Fits and plots want increasing u.
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Profile {
            u: rows.iter().map(|r| r.0).collect(),
            value: rows.iter().map(|r| r.1).collect(),
            error: rows.iter().map(|r| r.2).collect(),
        })
    }
}

impl MeasuredRun {
    /// Sets the profile of `field`.
    pub fn set_profile(&mut self, field: MeasuredField, p: Profile) {
        match field {
            MeasuredField::Pressure => self.p_x = Some(p),
            MeasuredField::Velocity => self.v = Some(p),
            MeasuredField::Polarization => self.polarization = Some(p),
        }
    }

    /// Whether the measured velocity was sampled at the pressure's bins (then it is drawn
    /// with the pressure); `None` without both.
    pub fn velocity_on_pressure_bins(&self) -> Option<bool> {
        match (&self.p_x, &self.v) {
            (Some(p), Some(v)) => Some(p.u == v.u),
            _ => None,
        }
    }

    /// The measured velocity and its error in reduced units σ·k_a, where it was sampled at
    /// the pressure's bins.
    pub fn velocity_reduced(&self, k_a: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let v = self
            .v
            .as_ref()
            .filter(|_| self.velocity_on_pressure_bins() == Some(true))?;
        Some((
            v.value.iter().map(|x| x / k_a).collect(),
            v.error.iter().map(|x| x / k_a).collect(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phases(json: &str) -> PhasesFile {
        serde_json::from_str(json).unwrap()
    }

    #[test]
    fn strip_profile_is_folded_onto_minus_the_distance_and_sorted() {
        let f = ProfileFolding::new(Geometry::Strip, None, 100.0);
        let csv = "bin_centre,value,error,samples\n0.5,-0.1,0.02,10\n2.5,-0.3,NaN,10\n\n1.5,-0.2,-0.01,10\nNaN,1,1,1\n";
        let p = f.fold(MeasuredField::Pressure, csv).unwrap();
        assert_eq!(p.u, [-2.5, -1.5, -0.5]);
        assert_eq!(p.value, [-0.3, -0.2, -0.1]);
        assert_eq!(p.error, [0.0, 0.01, 0.02]);
        // Velocities are divided by v_scale: reduced → simulation units.
        let v = f.fold(MeasuredField::Velocity, csv).unwrap();
        assert_eq!(v.value, [-0.003, -0.002, -0.001]);
        assert!((v.error[2] - 0.0002).abs() < 1e-18);
        assert!((p.extent() - 2.5).abs() < 1e-15);
    }

    #[test]
    fn radial_profile_is_shifted_by_r0() {
        let f = ProfileFolding::new(Geometry::Colony, Some(40.0), 1.0);
        let p = f
            .fold(
                MeasuredField::Pressure,
                "value,bin_centre,error\n1,39,0\n2,10,0\n",
            )
            .unwrap();
        assert_eq!(p.u, [-30.0, -1.0]);
        assert_eq!(p.value, [2.0, 1.0]);
        assert_eq!(
            f.files()[1],
            (MeasuredField::Velocity, "radial_v_r.csv".into())
        );
        assert!(!ProfileFolding::new(Geometry::Colony, None, 1.0).placeable());
    }

    #[test]
    fn bad_profile_csv_names_the_column_or_line() {
        let f = ProfileFolding::new(Geometry::Strip, None, 1.0);
        let e = f.fold(MeasuredField::Pressure, "bin_centre,value\n1,2\n");
        assert!(e.unwrap_err().to_string().contains("no `error` column"));
        let e = f.fold(
            MeasuredField::Pressure,
            "bin_centre,value,error\n1,2,0\n1,x,0\n",
        );
        assert_eq!(
            e.unwrap_err().to_string(),
            "line 3: not a number in column 1"
        );
    }

    #[test]
    fn x0_is_the_fit_window_mean_then_the_profile_then_the_final_frame() {
        let all = phases(
            r#"{"final": {"x0_left": -150, "x0_right": 150},
                "profiles": {"front": {"edge_mean": 120}},
                "fit_window": {"t": [1, 2], "front_mean": {"half_width": 100, "rows": 11}}}"#,
        );
        let x = all.x0(Geometry::Strip).unwrap();
        assert_eq!(x.value, 100.0);
        assert!(
            x.how.contains("fit window") && x.how.contains("150.000σ"),
            "{}",
            x.how
        );
        let profile = phases(
            r#"{"final": {"x0_left": -150, "x0_right": 150}, "profiles": {"front": {"edge_mean": 120}}}"#,
        );
        assert_eq!(profile.x0(Geometry::Strip).unwrap().value, 120.0);
        // A colony's radius never comes from the strip profile's edge.
        assert_eq!(profile.x0(Geometry::Colony), None);
        let last = phases(r#"{"final": {"x0_left": -150, "x0_right": 110}}"#);
        let x = last.x0(Geometry::Strip).unwrap();
        assert_eq!(x.value, 130.0);
        assert!(x.how.contains("final frame"), "{}", x.how);
    }

    #[test]
    fn measured_run_converts_the_speed_and_notes_what_is_missing() {
        let p = phases(
            r#"{"geometry": "colony", "speed": {"value": {"value": 2.5, "error": 0.2}},
                "window": {"front_mean": {"r0": 45}}, "final": {"r0": 50}}"#,
        );
        let mut notes = Vec::new();
        let (m, f) = p.measured_run("p.json", 0.01, &mut notes).unwrap();
        assert_eq!(m.geometry, Geometry::Colony);
        let (v, e) = m.speed.unwrap();
        assert!((v - 0.025).abs() < 1e-15 && (e - 0.002).abs() < 1e-15);
        assert_eq!(m.x0.unwrap().value, 50.0);
        // The profiles use r0 of their own window.
        assert_eq!(f.u(45.0), 0.0);
        assert!(notes.is_empty(), "{notes:?}");

        let sim = phases(r#"{"units": {"system": "simulation"}, "geometry": "colony"}"#);
        let (m, f) = sim.measured_run("p.json", 0.01, &mut notes).unwrap();
        assert_eq!((m.speed, m.x0, f.placeable()), (None, None, false));
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(notes[0].starts_with("p.json: no expansion speed"));

        let e = phases(r#"{"geometry": "bulk"}"#).measured_run("p.json", 0.01, &mut notes);
        assert!(e.unwrap_err().to_string().contains("no front"));
        let e = phases(r#"{"units": {"v_scale": -1}}"#).measured_run("p.json", 0.01, &mut notes);
        assert!(e.unwrap_err().to_string().contains("units.v_scale = -1"));
    }

    #[test]
    fn velocity_is_overlaid_only_on_the_pressure_bins() {
        let prof = |u: Vec<f64>| Profile {
            value: vec![0.02; u.len()],
            error: vec![0.01; u.len()],
            u,
        };
        let mut m = MeasuredRun {
            geometry: Geometry::Strip,
            speed: None,
            x0: None,
            p_x: None,
            v: None,
            polarization: None,
        };
        m.set_profile(MeasuredField::Velocity, prof(vec![-1.0, 0.0]));
        assert_eq!(m.velocity_on_pressure_bins(), None);
        m.set_profile(MeasuredField::Pressure, prof(vec![-1.0, 0.0]));
        let (v, e) = m.velocity_reduced(0.01).unwrap();
        assert!((v[0] - 2.0).abs() < 1e-12 && (e[1] - 1.0).abs() < 1e-12);
        m.set_profile(MeasuredField::Pressure, prof(vec![-2.0, 0.0]));
        assert_eq!(m.velocity_on_pressure_bins(), Some(false));
        assert_eq!(m.velocity_reduced(0.01), None);
    }
}
