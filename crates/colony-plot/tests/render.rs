//! Renders small plots into a temp dir and checks that real, decodable PNGs come out.

use std::path::Path;

use colony_plot::{
    CategoricalPlot, ColorMap, Legend, LinePlot, LineStyle, Marker, PlotError, Rgb, ScatterPlot,
    Series, save_grid_png,
};

/// Decodes the PNG, checks its size, and returns its RGB pixels.
fn decode(path: &Path, w: u32, h: u32) -> image::RgbImage {
    let bytes = std::fs::read(path).expect("png written");
    assert!(bytes.len() > 100, "png too small: {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    // IHDR: width and height big-endian at bytes 16..24.
    let iw = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let ih = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((iw, ih), (w, h));
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .expect("decodes")
        .to_rgb8();
    assert_eq!(img.dimensions(), (w, h));
    img
}

/// Number of pixels within `tol` of colour `c` per channel.
fn count_near(img: &image::RgbImage, c: Rgb, tol: i32) -> usize {
    img.pixels()
        .filter(|p| {
            (p[0] as i32 - c.0 as i32).abs() <= tol
                && (p[1] as i32 - c.1 as i32).abs() <= tol
                && (p[2] as i32 - c.2 as i32).abs() <= tol
        })
        .count()
}

fn no_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        assert!(!name.contains(".tmp"), "left a temp file: {name}");
    }
}

const RED: Rgb = Rgb(220, 0, 0);
const BLUE: Rgb = Rgb(0, 0, 220);

#[test]
fn line_plot_with_bands_styles_and_ref_lines() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("profile.png");
    let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.2).collect();
    let y: Vec<f64> = x.iter().map(|x| -(1.0 - (-x).exp())).collect();
    let v: Vec<f64> = x.iter().map(|x| 0.3 * (-x).exp()).collect();
    let rep = LinePlot::new("P_x profile (λ = 1 σ)")
        .x_label("x0 − x [σ]")
        .y_label("P_x [ε/σ²]")
        .size(400, 300)
        .series(
            Series::new("measured", x.clone(), y.clone())
                .color(RED)
                .band(vec![0.08; 50]),
        )
        .series(
            Series::new("theory", x.clone(), y)
                .color(BLUE)
                .style(LineStyle::Dashed),
        )
        .series(Series::new("v", x.clone(), v.clone()).style(LineStyle::Dotted))
        .series(Series::new("", x, v).style(LineStyle::Points))
        .hline(0.0, Some("P = 0"))
        .vline(1.0, None)
        .save_png(&path)
        .unwrap();
    assert_eq!(rep.skipped_points, 0);
    assert_eq!((rep.width, rep.height), (400, 300));
    let img = decode(&path, 400, 300);
    assert!(count_near(&img, RED, 10) > 50, "measured line drawn");
    assert!(count_near(&img, BLUE, 10) > 20, "theory line drawn");
    // The translucent band: a light red, neither white nor the line colour.
    let band = img
        .pixels()
        .filter(|p| p[0] > 230 && p[1] > 150 && p[1] < 215 && p[2] > 150 && p[2] < 215)
        .count();
    assert!(band > 200, "error band filled ({band} px)");
    // Text got rendered (dark grey anti-aliased glyphs exist beyond the axes).
    assert!(count_near(&img, Rgb(0, 0, 0), 40) > 200);
    no_temp_files(dir.path());
}

#[test]
fn log_axes_and_nonfinite_points_are_skipped_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("growth.png");
    let t = vec![0.0, 1.0, 2.0, 4.0, 8.0, f64::NAN, 16.0];
    let n = vec![1.0, 2.0, 4.0, 16.0, 64.0, 100.0, f64::INFINITY];
    let rep = LinePlot::new("N(t)")
        .x_label("t·k_a")
        .y_label("N")
        .log_x(true)
        .log_y(true)
        .size(320, 240)
        .series(Series::new("N", t, n).style(LineStyle::Points))
        .save_png(&path)
        .unwrap();
    // t = 0 (log axis), NaN and inf.
    assert_eq!(rep.skipped_points, 3);
    decode(&path, 320, 240);
}

#[test]
fn bad_inputs_are_errors_not_panics_and_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.png");
    let e = LinePlot::new("empty").save_png(&path).unwrap_err();
    assert!(matches!(e, PlotError::Empty(_)), "{e}");
    let e = LinePlot::new("nan")
        .series(Series::new("a", vec![f64::NAN, 1.0], vec![1.0, f64::NAN]))
        .save_png(&path)
        .unwrap_err();
    assert!(
        matches!(e, PlotError::NoFiniteData { skipped: 2, .. }),
        "{e}"
    );
    let e = LinePlot::new("len")
        .series(Series::new("a", vec![0.0, 1.0], vec![1.0]))
        .save_png(&path)
        .unwrap_err();
    assert!(matches!(e, PlotError::LengthMismatch { .. }), "{e}");
    let e = LinePlot::new("band")
        .series(Series::new("a", vec![0.0, 1.0], vec![1.0, 2.0]).band(vec![0.1]))
        .save_png(&path)
        .unwrap_err();
    assert!(matches!(e, PlotError::LengthMismatch { .. }), "{e}");
    let e = LinePlot::new("range")
        .log_y(true)
        .y_range(-1.0, 1.0)
        .series(Series::new("a", vec![0.0, 1.0], vec![1.0, 2.0]))
        .save_png(&path)
        .unwrap_err();
    assert!(matches!(e, PlotError::InvalidArgument(_)), "{e}");
    let ok = LinePlot::new("ok").series(Series::new("a", vec![0.0, 1.0], vec![1.0, 2.0]));
    let e = ok.save_png(dir.path().join("x.jpg")).unwrap_err();
    assert!(matches!(e, PlotError::InvalidArgument(_)), "{e}");
    let e = ok
        .save_png(dir.path().join("missing/dir/x.png"))
        .unwrap_err();
    assert!(matches!(e, PlotError::Io { .. }), "{e}");
    let e = ok.clone().size(10, 10).save_png(&path).unwrap_err();
    assert!(matches!(e, PlotError::InvalidArgument(_)), "{e}");
    assert!(!path.exists());
    no_temp_files(dir.path());
    let e = ScatterPlot::new("s").save_png(&path).unwrap_err();
    assert!(matches!(e, PlotError::Empty(_)), "{e}");
    let e = ScatterPlot::new("s")
        .points(vec![f64::NAN], vec![0.0], vec![0.0])
        .save_png(&path)
        .unwrap_err();
    assert!(matches!(e, PlotError::NoFiniteData { .. }), "{e}");
    let e = ScatterPlot::new("s")
        .points(vec![0.0], vec![0.0], vec![0.0])
        .radius(-1.0)
        .save_png(&path)
        .unwrap_err();
    assert!(matches!(e, PlotError::InvalidArgument(_)), "{e}");
    let e = CategoricalPlot::new("c").save_png(&path).unwrap_err();
    assert!(matches!(e, PlotError::Empty(_)), "{e}");
    assert!(!path.exists());
    no_temp_files(dir.path());
}

#[test]
fn overwrite_replaces_the_file_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.png");
    std::fs::write(&path, b"old junk").unwrap();
    LinePlot::new("p")
        .size(200, 150)
        .series(Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0]))
        .save_png(&path)
        .unwrap();
    decode(&path, 200, 150);
    no_temp_files(dir.path());
}

#[test]
fn diverging_snapshot_with_colorbar() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("snap.png");
    let mut x = Vec::new();
    let mut y = Vec::new();
    let mut p = Vec::new();
    for i in 0..20 {
        for j in 0..10 {
            x.push(i as f64);
            y.push(j as f64);
            p.push(i as f64 - 5.0); // mostly positive: red dominates, blue on the left
        }
    }
    x.push(f64::NAN);
    y.push(0.0);
    p.push(1.0);
    let rep = ScatterPlot::new("pressure")
        .points(x, y, p)
        .radius(0.5)
        .color_map(ColorMap::Diverging)
        .value_label("P [ε/σ²]")
        .size(500, 300)
        .save_png(&path)
        .unwrap();
    assert_eq!(rep.skipped_points, 1);
    let img = decode(&path, 500, 300);
    assert!(
        count_near(&img, Rgb(180, 4, 38), 12) > 100,
        "red end present"
    );
    assert!(
        count_near(&img, Rgb(59, 76, 192), 12) > 30,
        "blue end present"
    );
    no_temp_files(dir.path());
}

#[test]
fn viridis_snapshot_and_phase_diagram_and_grid() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("viridis.png");
    let x: Vec<f64> = (0..100)
        .map(|i| (i as f64 * 0.3).cos() * i as f64 * 0.1)
        .collect();
    let y: Vec<f64> = (0..100)
        .map(|i| (i as f64 * 0.3).sin() * i as f64 * 0.1)
        .collect();
    let c: Vec<f64> = (0..100).map(|i| i as f64).collect();
    ScatterPlot::new("density")
        .points(x.clone(), y.clone(), c)
        .radius(0.4)
        .size(400, 400)
        .save_png(&path)
        .unwrap();
    let img = decode(&path, 400, 400);
    assert!(
        count_near(&img, Rgb(253, 231, 37), 12) > 10,
        "bright end present"
    );

    let path = dir.path().join("phases.png");
    CategoricalPlot::new("phases at ε* = 1")
        .labels("G*", "v0*")
        .category("I finite", vec![1.0, 2.0], vec![0.0, 10.0])
        .category("II tension", vec![3.0], vec![20.0])
        .category("III pressure", Vec::<f64>::new(), Vec::<f64>::new())
        .category_with(colony_plot::Category {
            label: "IV scattered".into(),
            color: Some(RED),
            x: vec![4.0],
            y: vec![40.0],
        })
        .marker(Marker::Pixels(8))
        .legend(Legend::LowerRight)
        .size(400, 300)
        .save_png(&path)
        .unwrap();
    let img = decode(&path, 400, 300);
    assert!(count_near(&img, RED, 10) > 30, "custom category colour");

    let path = dir.path().join("cells.png");
    CategoricalPlot::new("clusters")
        .category("0", x, y)
        .marker(Marker::DataRadius(0.5))
        .equal_aspect(true)
        .size(300, 300)
        .save_png(&path)
        .unwrap();
    decode(&path, 300, 300);

    let path = dir.path().join("grid.png");
    let a = LinePlot::new("a").series(Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0]));
    let b = LinePlot::new("b").series(Series::new("b", vec![0.0, 1.0], vec![f64::NAN, 1.0]));
    let rep = save_grid_png(&path, &[a, b], 1, (300, 200)).unwrap();
    assert_eq!(rep.skipped_points, 1);
    decode(&path, 300, 400);
    no_temp_files(dir.path());
}

#[test]
fn marker_radius_is_in_data_units() {
    // One point of radius r and one of radius 2r in the same view: 4× the pixels.
    let dir = tempfile::tempdir().unwrap();
    let count = |r: f64| {
        let path = dir.path().join(format!("r{r}.png"));
        ScatterPlot::new("")
            .points(vec![5.0], vec![5.0], vec![1.0])
            .radius(r)
            .view((0.0, 10.0), (0.0, 10.0))
            .value_range(0.0, 1.0)
            .size(500, 400)
            .save_png(&path)
            .unwrap();
        let img = decode(&path, 500, 400);
        // The marker is the bright end of viridis; the colour bar holds a few such pixels too.
        count_near(&img, Rgb(253, 231, 37), 6)
    };
    let (a, b) = (count(0.5), count(1.0));
    let ratio = b as f64 / a as f64;
    assert!(a > 100, "marker too small: {a} px");
    assert!((ratio - 4.0).abs() < 0.5, "pixel ratio {ratio} ({a}, {b})");
}

#[test]
fn categorical_best_legend_takes_a_free_corner() {
    // Points fill the upper right quarter; the upper left is empty.
    let dir = tempfile::tempdir().unwrap();
    let (mut x, mut y) = (vec![0.0], vec![0.0]);
    for i in 0..=10 {
        for j in 0..=10 {
            x.push(5.0 + 0.5 * i as f64);
            y.push(5.0 + 0.5 * j as f64);
        }
    }
    // The legend's border is nearly all the pure (160, 160, 160) grey: count it per half.
    let border_halves = |legend: Legend| {
        let path = dir.path().join(format!("{legend:?}.png"));
        CategoricalPlot::new("corner")
            .category("data", x.clone(), y.clone())
            .curve(colony_plot::Curve {
                label: "guide".into(),
                color: BLUE,
                dashed: true,
                lines: vec![vec![(5.0, 5.0), (10.0, 10.0)]],
            })
            .legend(legend)
            .size(400, 300)
            .save_png(&path)
            .unwrap();
        let img = decode(&path, 400, 300);
        let grey = |p: &&image::Rgb<u8>| p.0 == [160, 160, 160];
        let left = (0..200)
            .flat_map(|i| (0..300).map(move |j| (i, j)))
            .filter(|&(i, j)| grey(&img.get_pixel(i, j)))
            .count();
        (left, img.pixels().filter(grey).count() - left)
    };
    let (left, right) = border_halves(Legend::Best);
    assert!(
        left > 50 && right * 20 < left,
        "Best: border px left {left}, right {right}"
    );
    let (left, right) = border_halves(Legend::UpperRight);
    assert!(
        right > 50 && left * 20 < right,
        "UpperRight: border px left {left}, right {right}"
    );
}
