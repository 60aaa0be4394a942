//! Writes one figure of each kind into the directory given as the first argument
//! (default: the current directory), to eyeball the styling and to compare renders
//! before and after a change (`cmp` the two directories).
//!
//! `cargo run -p colony-plot --example gallery -- /tmp/gallery`

use colony_plot::{
    CategoricalPlot, Category, ColorMap, Curve, Legend, LinePlot, LineStyle, Marker, Rgb,
    ScatterPlot, Series, contour, save_grid_png,
};

/// A disk of lattice points of radius `r` around (cx, cy), each with `f(x, y)`.
fn disk(r: f64, c: (f64, f64), f: impl Fn(f64, f64) -> f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = r.ceil() as i32;
    let (mut xs, mut ys, mut vs) = (vec![], vec![], vec![]);
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = (i as f64, j as f64);
            if x * x + y * y < r * r {
                xs.push(x + c.0);
                ys.push(y + c.1);
                vs.push(f(x, y));
            }
        }
    }
    (xs, ys, vs)
}

fn lines(dir: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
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
        .hline(0.0, None)
        .vline(-2.0, Some("front"));
    let bottom = LinePlot::new("velocity")
        .x_label("x − x0 [σ]")
        .y_label("v [σ/τ]")
        .series(Series::new("measured v", x.clone(), v.clone()).style(LineStyle::Dotted))
        .series(Series::new("theory v", x.clone(), v.clone()).style(LineStyle::Dashed));
    top.save_png(dir.join("line.png"))?;
    top.clone()
        .legend(Legend::LowerLeft)
        .save_png(dir.join("line_lower_left.png"))?;
    bottom
        .clone()
        .legend(Legend::Hidden)
        .x_range(-6.0, 0.0)
        .save_png(dir.join("line_hidden_range.png"))?;
    save_grid_png(
        dir.join("grid.png"),
        &[top.clone(), bottom.clone()],
        1,
        (800, 450),
    )?;
    save_grid_png(
        dir.join("grid2x2.png"),
        &[top.clone(), bottom.clone(), bottom, top],
        2,
        (600, 400),
    )?;

    // Every corner holds data: the legend needs headroom above it.
    let zx: Vec<f64> = (0..=16).map(|i| i as f64 - 8.0).collect();
    let zy: Vec<f64> = (0..=16)
        .map(|i| if i % 2 == 0 { 3.0 } else { -3.0 })
        .collect();
    LinePlot::new(
        "zigzag with a wide band, long title that needs wrapping, t·k_a = 6.000, N = 164 cells",
    )
    .size(700, 500)
    .series(Series::new("P", zx.clone(), zy.clone()).band(vec![1.0; 17]))
    .series(Series::new(
        "P_x = −σ_xx",
        zx,
        zy.iter().map(|v| -v).collect::<Vec<_>>(),
    ))
    .hline(0.0, Some("P = 0"))
    .save_png(dir.join("headroom.png"))?;

    let t: Vec<f64> = (1..60).map(|i| i as f64).collect();
    let n: Vec<f64> = t.iter().map(|t| 3.0 * t * t).collect();
    LinePlot::new("N(t)")
        .x_label("t·k_a")
        .y_label("N")
        .log_x(true)
        .log_y(true)
        .series(Series::new("N", t.clone(), n.clone()).style(LineStyle::Points))
        .save_png(dir.join("loglog.png"))?;
    LinePlot::new("semi-log with a band clipped at 0")
        .x_label("t")
        .y_label("N")
        .log_y(true)
        .series(
            Series::new("N", t.clone(), n.clone())
                .band(n.iter().map(|v| 0.8 * v).collect::<Vec<_>>()),
        )
        .save_png(dir.join("semilog.png"))?;
    let runs: Vec<(String, Vec<f64>, Vec<f64>)> = (0..3)
        .map(|k| {
            let a = 1.0 + k as f64;
            let nk: Vec<f64> = t.iter().map(|t| a * (1.0 + t * t)).collect();
            (format!("seed {k}"), t.clone(), nk)
        })
        .collect();
    contour::growth_loglog("growth of three runs", &runs).save_png(dir.join("growth.png"))?;

    let gx: Vec<f64> = (0..8).map(|i| 0.5 + i as f64).collect();
    let data = vec![
        (
            "P_H".to_string(),
            gx.clone(),
            gx.iter().map(|g| 0.3 * g).collect(),
            vec![0.2; 8],
        ),
        (
            "v".to_string(),
            gx.clone(),
            gx.iter().map(|g| 2.0 - 0.1 * g * g).collect(),
            gx.iter().map(|g| 0.05 * g).collect(),
        ),
    ];
    let fits = vec![
        Some((
            "fit 0.3 G".to_string(),
            gx.clone(),
            gx.iter().map(|g| 0.3 * g).collect(),
        )),
        None,
    ];
    contour::sweep_1d("sweep over G*", "G*", "value", &data, &fits)
        .save_png(dir.join("sweep_errorbars.png"))?;
    Ok(())
}

fn scatters(dir: &std::path::Path) -> Result<(), Box<dyn std::error::Error>> {
    let (sx, sy, sp) = disk(20.0, (0.0, 0.0), |x, y| 1.0 - (x * x + y * y) / 150.0);
    ScatterPlot::new("colony snapshot")
        .points(sx.clone(), sy.clone(), sp.clone())
        .color_map(ColorMap::Diverging)
        .value_label("P [ε/σ²]")
        .save_png(dir.join("snapshot.png"))?;
    let density = ScatterPlot::new("colony density")
        .points(sx.clone(), sy.clone(), sp.clone())
        .value_label("ρ [1/σ²]");
    density.save_png(dir.join("viridis.png"))?;
    // A movie frame: fixed view and colour range, rendered into memory.
    let (rgb, _) = density
        .clone()
        .size(640, 480)
        .view((-30.0, 30.0), (-25.0, 25.0))
        .value_range(-2.0, 1.0)
        .render_rgb()?;
    image::RgbImage::from_raw(640, 480, rgb)
        .ok_or("frame buffer size")?
        .save(dir.join("frame_rgb.png"))?;
    let frames: Vec<(f64, Vec<f64>, Vec<f64>)> = [4.0, 8.0, 14.0]
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            let (x, y, _) = disk(r, (0.0, 0.0), |_, _| 0.0);
            (k as f64 * 2.0, x, y)
        })
        .collect();
    contour::superimposed_snapshots("superimposed snapshots", "t·k_a", &frames)
        .save_png(dir.join("superimposed.png"))?;

    CategoricalPlot::new("phase diagram (ε* = 1)")
        .labels("G*", "v0*")
        .category("I finite", vec![5.0, 6.0, 5.0], vec![0.0, 0.0, 20.0])
        .category("II tension", vec![8.0, 9.0], vec![0.0, 20.0])
        .category("III pressure", vec![12.0, 14.0], vec![0.0, 20.0])
        .category("IV scattered", vec![8.0, 12.0], vec![60.0, 60.0])
        .marker(Marker::Pixels(9))
        .save_png(dir.join("phases.png"))?;

    // A phase map on a grid with the zero contours of two fields drawn over it.
    let gs: Vec<f64> = (0..15).map(|i| i as f64).collect();
    let vs: Vec<f64> = (0..12).map(|j| j as f64 * 5.0).collect();
    let ph: Vec<Vec<f64>> = vs
        .iter()
        .map(|v| gs.iter().map(|g| g - 6.0 - 0.05 * v).collect())
        .collect();
    let vz: Vec<Vec<f64>> = vs
        .iter()
        .map(|v| gs.iter().map(|g| v - 30.0 - 1.5 * g).collect())
        .collect();
    let zero_line = |label: &str, color, dashed, z: &[Vec<f64>]| Curve {
        label: label.into(),
        color,
        dashed,
        lines: contour::marching_squares(&gs, &vs, z, 0.0),
    };
    let mut map = CategoricalPlot::new("phase map with contours")
        .labels("G*", "v0*")
        .marker(Marker::Pixels(9))
        .legend(Legend::LowerRight);
    let (mut ax, mut ay, mut bx, mut by) = (vec![], vec![], vec![], vec![]);
    for (j, v) in vs.iter().enumerate() {
        for (i, g) in gs.iter().enumerate() {
            let (xs, ys) = if ph[j][i] < 0.0 {
                (&mut ax, &mut ay)
            } else {
                (&mut bx, &mut by)
            };
            xs.push(*g);
            ys.push(*v);
        }
    }
    map = map
        .category_with(Category {
            label: "tension".into(),
            color: Some(Rgb(120, 170, 230)),
            x: ax,
            y: ay,
        })
        .category("pressure", bx, by)
        .curve(zero_line("P_H = 0", Rgb(0, 0, 0), false, &ph))
        .curve(zero_line("v = 0", Rgb(200, 30, 30), true, &vz));
    map.save_png(dir.join("phase_contours.png"))?;

    // Cells coloured by cluster, at their size, equal aspect.
    let (c1x, c1y, _) = disk(6.0, (-8.0, 0.0), |_, _| 0.0);
    let (c2x, c2y, _) = disk(4.0, (9.0, 3.0), |_, _| 0.0);
    CategoricalPlot::new("clusters")
        .labels("x [σ]", "y [σ]")
        .category("cluster 1", c1x, c1y)
        .category("cluster 2", c2x, c2y)
        .marker(Marker::DataRadius(0.5))
        .equal_aspect(true)
        .legend(Legend::UpperLeft)
        .size(800, 500)
        .save_png(dir.join("clusters.png"))?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    lines(&dir)?;
    scatters(&dir)?;
    Ok(())
}
