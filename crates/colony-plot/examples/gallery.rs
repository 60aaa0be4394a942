//! Writes one figure of each kind into the directory given as the first argument
//! (default: the current directory), to eyeball the styling.
//!
//! `cargo run -p colony-plot --example gallery -- /tmp/gallery`

use colony_plot::{
    CategoricalPlot, ColorMap, LinePlot, LineStyle, Marker, ScatterPlot, Series, save_grid_png,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    let x: Vec<f64> = (0..120).map(|i| -12.0 + i as f64 * 0.1).collect();
    let p: Vec<f64> = x.iter().map(|x| -0.5 * (1.0 - (x / 2.0).exp())).collect();
    let noisy: Vec<f64> = p
        .iter()
        .enumerate()
        .map(|(i, p)| p + 0.03 * (i as f64).sin())
        .collect();
    let v: Vec<f64> = x.iter().map(|x| -0.2 * (x / 2.0).exp()).collect();
    let top = LinePlot::new("pressure: predicted v = 0.12, measured v = 0.13 ± 0.01")
        .x_label("x − x0 [σ]")
        .y_label("P_x [ε/σ²]")
        .series(Series::new("measured", x.clone(), noisy).band(vec![0.05; 120]))
        .series(Series::new("theory", x.clone(), p).style(LineStyle::Dashed))
        .hline(0.0, None);
    let bottom = LinePlot::new("velocity")
        .x_label("x − x0 [σ]")
        .y_label("v [σ/τ]")
        .series(Series::new("measured v", x.clone(), v.clone()).style(LineStyle::Dotted))
        .series(Series::new("theory v", x, v).style(LineStyle::Dashed));
    top.save_png(dir.join("line.png"))?;
    save_grid_png(dir.join("grid.png"), &[top, bottom], 1, (800, 450))?;

    let t: Vec<f64> = (1..60).map(|i| i as f64).collect();
    let n: Vec<f64> = t.iter().map(|t| 3.0 * t * t).collect();
    LinePlot::new("N(t)")
        .x_label("t·k_a")
        .y_label("N")
        .log_x(true)
        .log_y(true)
        .series(Series::new("N", t, n).style(LineStyle::Points))
        .save_png(dir.join("loglog.png"))?;

    let (mut sx, mut sy, mut sp) = (vec![], vec![], vec![]);
    for i in 0..40 {
        for j in 0..40 {
            let (x, y) = (i as f64 - 20.0, j as f64 - 20.0);
            if x * x + y * y < 400.0 {
                sx.push(x);
                sy.push(y);
                sp.push(1.0 - (x * x + y * y) / 150.0);
            }
        }
    }
    ScatterPlot::new("colony snapshot")
        .points(sx.clone(), sy.clone(), sp.clone())
        .color_map(ColorMap::Diverging)
        .value_label("P [ε/σ²]")
        .save_png(dir.join("snapshot.png"))?;
    ScatterPlot::new("colony density")
        .points(sx, sy, sp)
        .value_label("ρ [1/σ²]")
        .save_png(dir.join("viridis.png"))?;
    CategoricalPlot::new("phase diagram (ε* = 1)")
        .labels("G*", "v0*")
        .category("I finite", vec![5.0, 6.0, 5.0], vec![0.0, 0.0, 20.0])
        .category("II tension", vec![8.0, 9.0], vec![0.0, 20.0])
        .category("III pressure", vec![12.0, 14.0], vec![0.0, 20.0])
        .category("IV scattered", vec![8.0, 12.0], vec![60.0, 60.0])
        .marker(Marker::Pixels(9))
        .save_png(dir.join("phases.png"))?;
    Ok(())
}
