//! Plots every run writes next to its tables: N(t), pressure and temperature against
//! t·k_a, and a snapshot of the last frame coloured by cell age.

use anyhow::{Context, Result};
use colony_core::gsd_io::Trajectory;
use colony_core::run::{TIMESERIES, TRAJECTORY};
use colony_plot::{ColorMap, LinePlot, LineStyle, Rgb, ScatterPlot, Series};
use std::path::Path;

pub fn write(out: &Path, k_a: f64, dt: f64) -> Result<()> {
    let dir = out.join("plots");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let ts = std::fs::read_to_string(out.join(TIMESERIES))?;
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
        // N(t) on log-log axes with an N ∝ t² guide through the last point.
        let pts: Vec<(f64, f64)> = t
            .iter()
            .zip(n)
            .filter(|(a, b)| **a > 0.0 && **b > 0.0)
            .map(|(a, b)| (*a, *b))
            .collect();
        if let Some(&(tl, nl)) = pts.last() {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let guide: Vec<f64> = x.iter().map(|&a| nl * (a / tl).powi(2)).collect();
            LinePlot::new("cells N(t)")
                .x_label("t·k_a")
                .y_label("N (cells)")
                .log_x(true)
                .log_y(true)
                .series(Series::new("N", x.clone(), y))
                .series(
                    Series::new("∝ t²", x, guide)
                        .style(LineStyle::Dashed)
                        .color(Rgb(120, 120, 120)),
                )
                .save_png(dir.join("cells.png"))?;
        }
        LinePlot::new("virial pressure and kinetic temperature")
            .x_label("t·k_a")
            .y_label("P (ε/σ²), k_BT (ε)")
            .series(Series::new("P (virial)", t.clone(), p.clone()))
            .series(Series::new("k_BT (kinetic)", t.clone(), kbt.clone()).style(LineStyle::Dashed))
            .save_png(dir.join("pressure.png"))?;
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
