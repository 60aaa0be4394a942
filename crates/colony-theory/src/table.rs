//! Profile tables for the CLI: sample any model in the front frame and write CSV.

use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::error::{Result, TheoryError, positive};
use crate::motile::StripFront;
use crate::radial::RadialSolution;
use crate::strip::{DeltaStrip, PiecewiseStrip};
use crate::units::PhysicalUnits;

/// A model evaluated in the front frame u = x − x0 (u ≤ 0 inside the colony, 0 at the front).
///
/// Outside the colony (u > 0) there are no cells, so pressure and velocity are 0.
pub trait FrontProfile {
    /// P_x = −σ_xx at u.
    fn p_x_front(&self, u: f64) -> f64;
    /// Outward velocity at u (inside; the front itself moves at [`FrontProfile::front_speed`]).
    fn v_front(&self, u: f64) -> f64;
    /// Expansion speed dx0/dt.
    fn front_speed(&self) -> f64;
}

/// The strip models are functions of x: the front frame is x shifted by their x0.
macro_rules! strip_front_profile {
    ($($strip:ty),*) => {$(
        impl FrontProfile for $strip {
            fn p_x_front(&self, u: f64) -> f64 {
                self.p_x(self.x0() + u)
            }
            fn v_front(&self, u: f64) -> f64 {
                self.v(self.x0() + u)
            }
            fn front_speed(&self) -> f64 {
                <$strip>::front_speed(self)
            }
        }
    )*};
}

strip_front_profile!(DeltaStrip, PiecewiseStrip);

impl FrontProfile for StripFront {
    fn p_x_front(&self, u: f64) -> f64 {
        self.p_x(u)
    }
    fn v_front(&self, u: f64) -> f64 {
        self.v(u)
    }
    fn front_speed(&self) -> f64 {
        StripFront::front_speed(self)
    }
}

/// Columns (x − x0, P_x, v) of a theory profile.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ProfileTable {
    /// Position relative to the front, x − x0 (≤ 0 inside).
    pub x_minus_x0: Vec<f64>,
    /// P_x = −σ_xx.
    pub p_x: Vec<f64>,
    /// Outward velocity.
    pub v: Vec<f64>,
}

impl ProfileTable {
    /// The columns in physical units: x − x0 in µm, P_x in mN/m, v in µm/h (the table's
    /// lengths in σ, stresses in ε/σ², velocities in σ·k_a).
    pub fn physical_columns(&self, pu: &PhysicalUnits) -> [Vec<f64>; 3] {
        [
            self.x_minus_x0
                .iter()
                .map(|x| pu.length_m(*x) * 1e6)
                .collect(),
            self.p_x
                .iter()
                .map(|x| pu.stress_2d_n_per_m(*x) * 1e3)
                .collect(),
            self.v.iter().map(|x| pu.velocity_um_per_h(*x)).collect(),
        ]
    }

    /// Writes `x_minus_x0,p_x,v` CSV with a header line.
    pub fn write_csv<W: Write>(&self, w: W) -> Result<()> {
        write_csv(
            w,
            &["x_minus_x0", "p_x", "v"],
            &[&self.x_minus_x0, &self.p_x, &self.v],
        )
    }
}

/// Samples `model` at the front-frame points `u` (any order; must be finite).
pub fn profile_table(model: &dyn FrontProfile, u: &[f64]) -> Result<ProfileTable> {
    if let Some(&bad) = u.iter().find(|x| !x.is_finite()) {
        return Err(TheoryError::InvalidParameter {
            name: "u",
            value: bad,
            reason: "profile positions must be finite".to_string(),
        });
    }
    Ok(ProfileTable {
        x_minus_x0: u.to_vec(),
        p_x: u.iter().map(|&x| model.p_x_front(x)).collect(),
        v: u.iter().map(|&x| model.v_front(x)).collect(),
    })
}

/// `n` ≥ 2 evenly spaced points from −depth to 0 (the front).
pub fn front_grid(depth: f64, n: usize) -> Result<Vec<f64>> {
    positive("depth", depth, "how far into the colony to sample")?;
    if n < 2 {
        return Err(TheoryError::InvalidParameter {
            name: "n",
            value: n as f64,
            reason: "need at least 2 points".to_string(),
        });
    }
    let step = depth / (n - 1) as f64;
    Ok((0..n)
        .map(|i| {
            if i + 1 == n {
                0.0
            } else {
                -depth + i as f64 * step
            }
        })
        .collect())
}

impl RadialSolution {
    /// Writes `r,p,sigma_rr,sigma_tt,v` CSV with a header line.
    pub fn write_csv<W: Write>(&self, w: W) -> Result<()> {
        write_csv(
            w,
            &["r", "p", "sigma_rr", "sigma_tt", "v"],
            &[&self.r, &self.p, &self.sigma_rr, &self.sigma_tt, &self.v],
        )
    }
}

/// Writes equal-length columns as CSV (shortest round-trip float formatting).
pub fn write_csv<W: Write>(mut w: W, headers: &[&str], cols: &[&[f64]]) -> Result<()> {
    if headers.len() != cols.len() {
        return Err(TheoryError::LengthMismatch {
            what: "csv columns",
            detail: format!("{} headers, {} columns", headers.len(), cols.len()),
        });
    }
    let n = cols.first().map_or(0, |c| c.len());
    if let Some(c) = cols.iter().find(|c| c.len() != n) {
        return Err(TheoryError::LengthMismatch {
            what: "csv columns",
            detail: format!("column lengths {n} and {}", c.len()),
        });
    }
    writeln!(w, "{}", headers.join(","))?;
    for i in 0..n {
        let row: Vec<String> = cols.iter().map(|c| c[i].to_string()).collect();
        writeln!(w, "{}", row.join(","))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_columns_convert_each_column() {
        let t = ProfileTable {
            x_minus_x0: vec![-2.0, 0.0],
            p_x: vec![-0.5, 0.0],
            v: vec![1.0, 3.0],
        };
        // σ = 20 µm, ε/σ² = 5 mN/m, σ·k_a = 1/6 µm/h.
        let [x, p, v] = t.physical_columns(&PhysicalUnits::paper_experiment());
        assert!((x[0] + 40.0).abs() < 1e-12 && x[1] == 0.0);
        assert!((p[0] + 2.5).abs() < 1e-12 && p[1] == 0.0);
        assert!((v[0] - 1.0 / 6.0).abs() < 1e-12 && (v[1] - 0.5).abs() < 1e-12);
    }
}
