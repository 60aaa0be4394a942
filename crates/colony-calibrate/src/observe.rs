//! Observables of one finished run: a result column, the phase, the cell diffusion constant
//! from the trajectory, or the distance of a measured profile from a reference.

use crate::spec::{Observable, Physical, unit_factor};
use colony_core::gsd_io::Trajectory;
use colony_sweep::Table;
use std::collections::HashMap;
use std::path::Path;

/// A measured value of one run; `phase` for phase observables.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measured {
    pub value: f64,
    pub error: f64,
    pub phase: Option<String>,
}

/// Measures `obs` for row `row` of a target sweep's results table, whose run directory is
/// `run_dir`. An error says why there is no value (missing column, failed run).
pub fn measure(
    obs: &Observable,
    table: &Table,
    row: usize,
    run_dir: &Path,
) -> Result<Measured, String> {
    match obs {
        Observable::Column { value, error } => {
            if table.column(value).is_none() {
                return Err(format!("the results have no column `{value}`"));
            }
            let v = match table.get(row, value) {
                None => return Err(format!("column `{value}` is empty for this run")),
                Some(s) => s
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| format!("column `{value}` holds `{s}`, not a finite number"))?,
            };
            let e = error
                .as_ref()
                .and_then(|c| table.get_f64(row, c))
                .filter(|e| e.is_finite() && *e >= 0.0)
                .unwrap_or(0.0);
            Ok(Measured {
                value: v,
                error: e,
                phase: None,
            })
        }
        Observable::Phase => {
            let p = table
                .get(row, "phase")
                .filter(|p| !p.is_empty())
                .ok_or("the run's analysis decided no phase")?;
            Ok(Measured {
                value: f64::NAN,
                error: 0.0,
                phase: Some(p.to_string()),
            })
        }
        Observable::Diffusion => {
            let (d, e) = diffusion(&run_dir.join("trajectory.gsd"))?;
            Ok(Measured {
                value: d,
                error: e,
                phase: None,
            })
        }
        Observable::Profile {
            profile, points, ..
        } => {
            let refpts = points;
            let f = run_dir.join("analysis").join(format!("{profile}.csv"));
            let text = std::fs::read_to_string(&f).map_err(|e| format!("{}: {e}", f.display()))?;
            let prof = read_profile(&text).map_err(|m| format!("{}: {m}", f.display()))?;
            let (rms, n) = profile_distance(&prof, refpts);
            if n > 0 && !rms.is_finite() {
                return Err(format!("{}: the distance is {rms}", f.display()));
            }
            if n == 0 {
                return Err(format!(
                    "{}: no reference point lies inside the measured range",
                    f.display()
                ));
            }
            Ok(Measured {
                value: rms,
                // The RMS of n unit-variance deviations scatters by about 1/sqrt(2n).
                error: 1.0 / (2.0 * n as f64).sqrt(),
                phase: None,
            })
        }
    }
}

/// Diffusion constant of cell centres (σ²/τ) with its error. With L a quarter of the
/// frames, each cell gives D_i = ⟨|Δr(2L)|² − |Δr(L)|²⟩/(4·L·Δt) averaged over every time
/// origin: the difference of two lags cancels the ballistic offset of the mean squared
/// displacement at short times, so D is unbiased once L is well above the velocity
/// relaxation time m/γ. Cells present in every frame count; the error is their scatter.
pub fn diffusion(path: &Path) -> Result<(f64, f64), String> {
    let traj = Trajectory::open(path).map_err(|e| e.to_string())?;
    let n = traj.n_frames() as usize;
    if n < 5 {
        return Err(format!(
            "{}: {n} frame(s); the diffusion constant needs at least 5 (lower output.trajectory_every)",
            path.display()
        ));
    }
    let dt = traj
        .config()
        .and_then(|c| colony_core::Config::from_toml_str(&c).ok())
        .map(|c| c.run.dt)
        .ok_or_else(|| {
            format!(
                "{}: no run config recorded in the trajectory",
                path.display()
            )
        })?;
    let mut times = Vec::with_capacity(n);
    let mut frames: Vec<HashMap<u64, [f64; 2]>> = Vec::with_capacity(n);
    for f in 0..n {
        let st = traj.read(f as i64).map_err(|e| e.to_string())?;
        times.push(st.step as f64 * dt);
        let p = &st.particles;
        let mut m = HashMap::new();
        for c in 0..st.cells.len() {
            let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
            m.insert(
                st.cells.id[c],
                [
                    0.5 * (p.pos[a][0] + p.pos[b][0]),
                    0.5 * (p.pos[a][1] + p.pos[b][1]),
                ],
            );
        }
        frames.push(m);
    }
    // Frames must be evenly spaced for the lags to mean one time.
    let step = times[1] - times[0];
    if step <= 0.0
        || times
            .windows(2)
            .any(|w| ((w[1] - w[0]) - step).abs() > 1e-9 * step)
    {
        return Err(format!(
            "{}: frames are not evenly spaced in time",
            path.display()
        ));
    }
    let lag = (n - 1) / 4;
    let mut per_cell = Vec::new();
    for id in frames[0].keys() {
        let Some(r): Option<Vec<[f64; 2]>> = frames.iter().map(|m| m.get(id).copied()).collect()
        else {
            continue;
        };
        let d2 = |i: usize, j: usize| (r[j][0] - r[i][0]).powi(2) + (r[j][1] - r[i][1]).powi(2);
        let origins = n - 2 * lag;
        let s: f64 = (0..origins)
            .map(|k| d2(k, k + 2 * lag) - d2(k, k + lag))
            .sum();
        per_cell.push(s / origins as f64 / (4.0 * lag as f64 * step));
    }
    if per_cell.len() < 2 {
        return Err(format!(
            "{}: fewer than 2 cells live through every frame",
            path.display()
        ));
    }
    let k = per_cell.len() as f64;
    let mean = per_cell.iter().sum::<f64>() / k;
    let var = per_cell.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (k - 1.0);
    Ok((mean, (var / k).sqrt()))
}

/// A profile or reference: (x, y, error) rows sorted by x.
pub type Points = Vec<(f64, f64, f64)>;

/// Reads a measured profile CSV (bin centre, value, error, samples).
pub fn read_profile(text: &str) -> Result<Points, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Vec<f64> = cols.iter().filter_map(|c| c.parse().ok()).collect();
        if nums.len() < 2 {
            if i == 0 || line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            return Err(format!("line {}: expected numbers", i + 1));
        }
        // A bin without samples has no value: it is left out, never compared as NaN.
        let e = nums.get(2).copied().unwrap_or(0.0);
        if nums[0].is_finite() && nums[1].is_finite() {
            out.push((nums[0], nums[1], if e.is_finite() { e.abs() } else { 0.0 }));
        }
    }
    if out.len() < 2 {
        return Err("fewer than 2 rows with a finite value".into());
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Parses a reference CSV strictly: an optional header line, then rows of 2 or 3 finite
/// numbers `x, y[, error]` with error >= 0. A NaN error would make every distance huge,
/// a NaN value every distance NaN, so neither is read as data.
pub fn parse_reference(text: &str) -> Result<Points, String> {
    let mut out = Vec::new();
    let mut header = false;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = l.split(',').map(str::trim).collect();
        let nums: Vec<Option<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
        if out.is_empty() && !header && nums.iter().all(Option::is_none) {
            header = true;
            continue;
        }
        let at = format!("line {}", i + 1);
        if !(2..=3).contains(&cols.len()) {
            return Err(format!(
                "{at}: {} column(s); a reference row is x, y or x, y, error",
                cols.len()
            ));
        }
        let mut v = [0.0; 3];
        for (k, (c, n)) in cols.iter().zip(&nums).enumerate() {
            let what = ["x", "y", "error"][k];
            let x = n.filter(|x| x.is_finite()).ok_or_else(|| {
                format!("{at}: {what} `{c}` is not a finite number (every x, y and error must be)")
            })?;
            if k == 2 && x < 0.0 {
                return Err(format!("{at}: error `{c}` is negative: errors are >= 0"));
            }
            v[k] = x;
        }
        out.push((v[0], v[1], v[2]));
    }
    if out.len() < 2 {
        return Err(format!(
            "{} data row(s): a reference needs at least 2 rows of x, y[, error]",
            out.len()
        ));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// Reads a reference CSV (x, y[, error] in the given units) into reduced units.
pub fn read_reference(
    path: &Path,
    x_unit: &str,
    y_unit: &str,
    ph: Option<&Physical>,
) -> Result<Points, String> {
    let fx = unit_factor(x_unit, ph, "x")?;
    let fy = unit_factor(y_unit, ph, "y")?;
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("reference {}: {e}", path.display()))?;
    let pts = parse_reference(&text).map_err(|m| format!("reference {}: {m}", path.display()))?;
    let out: Points = pts
        .into_iter()
        .map(|(x, y, e)| (x / fx, y / fy, e / fy))
        .collect();
    Ok(out)
}

/// RMS of (measured − reference)/combined error over reference points inside the measured
/// x range (measured values interpolated linearly), and how many points were compared.
pub fn profile_distance(measured: &Points, reference: &Points) -> (f64, usize) {
    let (lo, hi) = (measured[0].0, measured[measured.len() - 1].0);
    let mut sum = 0.0;
    let mut n = 0;
    for &(x, y, e) in reference {
        if x < lo || x > hi {
            continue;
        }
        let k = measured
            .partition_point(|p| p.0 <= x)
            .clamp(1, measured.len() - 1);
        let (a, b) = (measured[k - 1], measured[k]);
        let w = if b.0 > a.0 {
            (x - a.0) / (b.0 - a.0)
        } else {
            0.0
        };
        let m = a.1 + w * (b.1 - a.1);
        let me = a.2 + w * (b.2 - a.2);
        let s = (me * me + e * e).sqrt().max(1e-12);
        sum += ((m - y) / s).powi(2);
        n += 1;
    }
    if n == 0 {
        (f64::NAN, 0)
    } else {
        ((sum / n as f64).sqrt(), n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reference_is_read_strictly() {
        let ok = parse_reference("x,y,err\n2,1.5,0.1\n1,1.0,0.2\n").unwrap();
        assert_eq!(ok, vec![(1.0, 1.0, 0.2), (2.0, 1.5, 0.1)]);
        assert_eq!(parse_reference("# c\n0,1\n1,2\n").unwrap().len(), 2);
        for (text, want) in [
            (
                "x,y,e\n0,1,nan\n1,2,0.1\n",
                "line 2: error `nan` is not a finite number",
            ),
            (
                "x,y,e\n0,nan,0.1\n1,2,0.1\n",
                "line 2: y `nan` is not a finite number",
            ),
            ("x,y\n0,1\n1,inf\n", "line 3: y `inf`"),
            (
                "x,y,e\n0,1,-0.1\n1,2,0.1\n",
                "line 2: error `-0.1` is negative",
            ),
            ("x,y\n0,1\n1,two\n", "line 3: y `two`"),
            ("x,y\n0,1,2,3\n1,2\n", "line 2: 4 column(s)"),
            ("x,y\n0,1\n", "1 data row(s)"),
            ("", "0 data row(s)"),
        ] {
            let e = parse_reference(text).unwrap_err();
            assert!(e.contains(want), "`{e}` lacks `{want}`");
        }
    }

    #[test]
    fn a_measured_profile_leaves_out_empty_bins() {
        let p = read_profile("x,y,e,n\n0,1,0.1,3\n1,NaN,NaN,0\n2,3,0.1,3\n").unwrap();
        assert_eq!(p.len(), 2);
        assert!(read_profile("x,y\n0,NaN\n1,2\n").is_err());
    }
}
