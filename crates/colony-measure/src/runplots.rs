//! Plots every run writes next to its tables: N(t), pressure and temperature against
//! t·k_a (one panel each: they differ by two orders of magnitude), and a snapshot of the
//! last frame coloured by cell age.

use crate::error::{MeasureError, Result};
use colony_core::gsd_io::Trajectory;
use colony_core::run::{TIMESERIES, TRAJECTORY};
use colony_plot::{ColorMap, LinePlot, LineStyle, Rgb, ScatterPlot, Series, save_grid_png};
use std::path::Path;

/// Draws `out/plots/{cells,pressure,snapshot}.png` from a run directory's time series and
/// last frame.
pub fn write(out: &Path, k_a: f64, dt: f64, target_kbt: f64) -> Result<()> {
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir).map_err(|e| MeasureError::io(&dir, e))?;
    let ts_path = out.join(TIMESERIES);
    let ts = std::fs::read_to_string(&ts_path).map_err(|e| MeasureError::io(&ts_path, e))?;
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); 10];
    for line in ts.lines().skip(1) {
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        if v.len() == cols.len() {
            for (c, x) in cols.iter_mut().zip(v) {
                c.push(x);
            }
        }
    }
    let (t, n, kbt, p) = (&cols[2], &cols[3], &cols[7], &cols[8]);
    if t.len() >= 2 {
        if let Some(plot) = cells_plot(t, n) {
            plot.save_png(dir.join("cells.png"))?;
        }
        let panels = pressure_panels(t, p, kbt, target_kbt);
        save_grid_png(dir.join("pressure.png"), &panels, 1, (900, 420))?;
    }
    let traj = Trajectory::open(&out.join(TRAJECTORY))?;
    let st = traj.read(-1)?;
    let p = &st.particles;
    let age: Vec<f64> = p
        .cell
        .iter()
        .map(|&c| (st.step.saturating_sub(st.cells.birth_step[c as usize])) as f64 * dt * k_a)
        .collect();
    let (x, y): (Vec<f64>, Vec<f64>) = p
        .pos
        .iter()
        .map(|r| st.sim_box.wrap(*r))
        .map(|r| (r[0], r[1]))
        .unzip();
    ScatterPlot::new(format!(
        "snapshot at t·k_a = {:.3}, {} cells",
        st.step as f64 * dt * k_a,
        st.cells.len()
    ))
    .labels("x (σ)", "y (σ)")
    .points(x, y, age)
    .radius(0.5)
    .color_map(ColorMap::Viridis)
    .value_label("cell age (t·k_a)")
    .save_png(dir.join("snapshot.png"))?;
    Ok(())
}

/// N(t) on log-log axes with an N ∝ t² guide through the last point; `None` without a
/// positive point.
fn cells_plot(t: &[f64], n: &[f64]) -> Option<LinePlot> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(n)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (*a, *b))
        .collect();
    if pts.is_empty() {
        return None;
    }
    let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let (gx, gy) = t2_guide(&pts);
    Some(
        LinePlot::new("cells N(t)")
            .x_label("t·k_a")
            .y_label("N (cells)")
            .log_x(true)
            .log_y(true)
            .series(Series::new("N", x, y))
            .series(
                Series::new("∝ t²", gx, gy)
                    .style(LineStyle::Dashed)
                    .color(Rgb(120, 120, 120)),
            ),
    )
}

/// The N ∝ t² guide through the last point, kept where it lies within the data's range of N
/// (a guide through 160 cells at t = 6 reaches 1e-4 cells at t = 0.005 otherwise).
fn t2_guide(pts: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let Some(&(tl, nl)) = pts.last() else {
        return (Vec::new(), Vec::new());
    };
    let nmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    pts.iter()
        .map(|&(t, _)| (t, nl * (t / tl).powi(2)))
        .filter(|&(_, g)| g >= nmin)
        .unzip()
}

/// Centred running mean of `v` over `w` rows (fewer at the ends) and the standard error of
/// each mean, taking the rows in a window as independent samples.
fn running_mean(v: &[f64], w: usize) -> (Vec<f64>, Vec<f64>) {
    let h = w / 2;
    (0..v.len())
        .map(|i| {
            let win: Vec<f64> = v[i.saturating_sub(h)..(i + h + 1).min(v.len())]
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .collect();
            let n = win.len() as f64;
            if win.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            let m = win.iter().sum::<f64>() / n;
            let var = if win.len() > 1 {
                win.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
            } else {
                0.0
            };
            (m, (var / n).sqrt())
        })
        .unzip()
}

/// Rows in the running mean of the pressure: about a thirtieth of the run, odd, at least 5.
fn mean_window(rows: usize) -> usize {
    ((rows / 30).max(5)) | 1
}

/// The one-step virial pressure is noisy (tens of ε/σ² in a small colony): the top panel
/// shows its running mean with the standard error as a band, the bottom panel the kinetic
/// temperature on its own axis with the thermostat's k_BT.
fn pressure_panels(t: &[f64], p: &[f64], kbt: &[f64], target: f64) -> [LinePlot; 2] {
    let w = mean_window(p.len());
    let (m, e) = running_mean(p, w);
    let span = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) * (w - 1) as f64 / (t.len() - 1) as f64
    } else {
        0.0
    };
    let finite: Vec<f64> = p.iter().copied().filter(|x| x.is_finite()).collect();
    let sd = if finite.len() > 1 {
        let mu = finite.iter().sum::<f64>() / finite.len() as f64;
        (finite.iter().map(|x| (x - mu).powi(2)).sum::<f64>() / (finite.len() - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    let top = LinePlot::new(format!(
        "virial pressure: running mean over {w} rows (Δt·k_a = {span:.2}); one-step values scatter by ±{sd:.2}"
    ))
    .x_label("t·k_a")
    .y_label("P (ε/σ²)")
    .hline(0.0, None)
    .series(Series::new("running mean ± standard error", t.to_vec(), m).band(e));
    let bottom = LinePlot::new("kinetic temperature")
        .x_label("t·k_a")
        .y_label("k_BT (ε)")
        .series(Series::new("kinetic k_BT", t.to_vec(), kbt.to_vec()).color(Rgb(255, 127, 14)))
        .ref_line(
            colony_plot::RefLine {
                value: target,
                label: Some(format!("thermostat k_BT = {target}")),
                color: Rgb(110, 110, 110),
            },
            true,
        );
    [top, bottom]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t2_guide_stays_within_the_data_range() {
        // 1 cell until t = 0.1, then quadratic growth to 160 cells at t = 6.
        let pts: Vec<(f64, f64)> = (1..=600)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, (160.0 * (t / 6.0).powi(2)).max(1.0).round())
            })
            .collect();
        let (gx, gy) = t2_guide(&pts);
        assert!(!gx.is_empty());
        let nmin = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert!(gy.iter().all(|&g| g >= nmin), "guide below the data range");
        assert_eq!(
            *gy.last().unwrap(),
            160.0,
            "guide passes through the last point"
        );
        assert!(
            gx[0] > 0.4,
            "guide starts where it reaches N = 1, got t = {}",
            gx[0]
        );
    }

    /// A small colony's time series: k_BT ≈ 0.1 beside a one-step virial of ±40.
    fn noisy_series() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (1..=1200).map(|i| i as f64 * 0.005).collect();
        let n: Vec<f64> = t
            .iter()
            .map(|&x| (160.0 * (x / 6.0).powi(2)).max(1.0).round())
            .collect();
        let p: Vec<f64> = (0..1200)
            .map(|i| 40.0 * ((i as f64 * 12.9898).sin() * 43758.5453).fract())
            .collect();
        let kbt: Vec<f64> = (0..1200)
            .map(|i| 0.1 + 0.01 * ((i as f64 * 78.233).sin() * 12345.678).fract())
            .collect();
        (t, n, p, kbt)
    }

    #[test]
    fn temperature_has_its_own_axis_and_the_pressure_its_running_mean() {
        let (t, _, p, kbt) = noisy_series();
        let [top, bottom] = pressure_panels(&t, &p, &kbt, 0.1);
        let lt = bottom.layout().unwrap();
        // The temperature axis spans the temperature, not the ±40 of the pressure.
        assert!(
            lt.y_range.0 > 0.05 && lt.y_range.1 < 0.2,
            "{:?}",
            lt.y_range
        );
        let lp = top.layout().unwrap();
        // The running mean of ±40 noise over 41 rows stays well inside ±40.
        assert!(lp.y_range.1 - lp.y_range.0 < 40.0, "{:?}", lp.y_range);
        for l in [lt, lp] {
            assert!(!l.legend.unwrap().covers_data);
        }
    }

    #[test]
    fn cells_axis_stays_near_the_data() {
        let (t, n, _, _) = noisy_series();
        let l = cells_plot(&t, &n).unwrap().layout().unwrap();
        // N ≥ 1: the axis may pad a little below, not reach down to 1e-4 for the guide.
        assert!(l.y_range.0 > 0.5, "{:?}", l.y_range);
        assert!(!l.legend.unwrap().covers_data);
    }

    #[test]
    fn running_mean_and_error() {
        let v: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let (m, e) = running_mean(&v, 21);
        assert_eq!(m.len(), 100);
        assert!(
            m[50].abs() < 0.05 + 1e-12,
            "mean of ±1 alternation: {}",
            m[50]
        );
        assert!(
            (e[50] - (1.0f64 / 21.0).sqrt()).abs() < 0.02,
            "error: {}",
            e[50]
        );
        assert_eq!(mean_window(1200), 41);
        assert_eq!(mean_window(10), 5);
        let (m, _) = running_mean(&[f64::NAN, 2.0, 4.0], 3);
        assert_eq!(m, vec![2.0, 3.0, 3.0]);
    }
}
