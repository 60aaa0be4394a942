//! Layout checks from the plot's own data, not from pixels: titles fit the image, legends
//! stay off the data.

use colony_plot::{
    Layout, Legend, LinePlot, LineStyle, ScatterPlot, Series, text_width, wrap_title,
};

/// Points along every series (and its error band edges) densely enough that a legend box
/// a few pixels high cannot sit between two of them unnoticed.
fn samples(xs: &[f64], ys: &[f64], band: Option<&[f64]>, log: (bool, bool)) -> Vec<(f64, f64)> {
    let lerp = |a: f64, b: f64, t: f64, lg: bool| {
        if lg {
            10f64.powf(a.log10() + t * (b.log10() - a.log10()))
        } else {
            a + t * (b - a)
        }
    };
    let mut out = Vec::new();
    for k in 0..xs.len().saturating_sub(1) {
        for j in 0..=200 {
            let t = j as f64 / 200.0;
            let x = lerp(xs[k], xs[k + 1], t, log.0);
            let y = lerp(ys[k], ys[k + 1], t, log.1);
            out.push((x, y));
            if let Some(b) = band {
                let e = b[k] + t * (b[k + 1] - b[k]);
                // The whole band column counts as data.
                for i in 0..=20 {
                    out.push((x, y - e + 2.0 * e * i as f64 / 20.0));
                }
            }
        }
    }
    out
}

fn inside(l: &Layout, p: (f64, f64)) -> bool {
    let b = l.legend.expect("legend drawn");
    p.0 >= b.x.0 && p.0 <= b.x.1 && p.1 >= b.y.0 && p.1 <= b.y.1
}

fn assert_off_data(l: &Layout, pts: &[(f64, f64)]) {
    let b = l.legend.expect("legend drawn");
    assert!(!b.covers_data, "legend reports covering data: {b:?}");
    let hit: Vec<_> = pts.iter().filter(|&&p| inside(l, p)).collect();
    assert!(
        hit.is_empty(),
        "{} data point(s) under the legend {b:?}, e.g. {:?}",
        hit.len(),
        hit.first()
    );
}

#[test]
fn legend_moves_to_a_free_corner() {
    // Rising data fill the upper right and the lower left: the legend must take another corner.
    let x: Vec<f64> = (0..=40).map(|i| i as f64 * 0.25).collect();
    let y: Vec<f64> = x.iter().map(|v| v * v).collect();
    let plot = LinePlot::new("rising")
        .series(Series::new("y = x²", x.clone(), y.clone()))
        .series(Series::new("guide", x.clone(), y.clone()).style(LineStyle::Dashed));
    let l = plot.layout().unwrap();
    let b = l.legend.unwrap();
    assert!(
        matches!(b.corner, Legend::UpperLeft | Legend::LowerRight),
        "{b:?}"
    );
    assert_off_data(&l, &samples(&x, &y, None, (false, false)));
    // The old fixed upper-right placement would have covered the curve.
    let fixed = plot.clone().legend(Legend::UpperRight).layout().unwrap();
    assert!(fixed.legend.unwrap().covers_data);
}

#[test]
fn legend_gets_headroom_when_every_corner_holds_data() {
    // A zigzag with a wide band over the whole x range, like a noisy stress profile.
    let x: Vec<f64> = (0..=16).map(|i| i as f64 - 8.0).collect();
    let y: Vec<f64> = (0..=16)
        .map(|i| if i % 2 == 0 { 3.0 } else { -3.0 })
        .collect();
    let e = vec![1.0; x.len()];
    let plot = LinePlot::new("zigzag")
        .series(Series::new("P", x.clone(), y.clone()).band(e.clone()))
        .series(Series::new(
            "P_x = −σ_xx",
            x.clone(),
            y.iter().map(|v| -v).collect::<Vec<_>>(),
        ))
        .hline(0.0, None);
    let l = plot.layout().unwrap();
    assert!(l.y_range.1 > 4.0 * 1.05, "headroom added: {:?}", l.y_range);
    let mut pts = samples(&x, &y, Some(&e), (false, false));
    let neg: Vec<f64> = y.iter().map(|v| -v).collect();
    pts.extend(samples(&x, &neg, None, (false, false)));
    assert_off_data(&l, &pts);
}

#[test]
fn legend_on_log_axes_stays_off_the_data() {
    let t: Vec<f64> = (1..=60).map(|i| 0.01 * 1.12f64.powi(i)).collect();
    let n: Vec<f64> = t.iter().map(|v| 1.0 + 20.0 * v * v).collect();
    let plot = LinePlot::new("N(t)")
        .log_x(true)
        .log_y(true)
        .series(Series::new("N", t.clone(), n.clone()));
    let l = plot.layout().unwrap();
    assert_off_data(&l, &samples(&t, &n, None, (true, true)));
}

#[test]
fn a_fixed_y_range_is_kept_and_the_overlap_reported() {
    let x = vec![0.0, 1.0, 2.0, 3.0];
    let y = vec![1.0, -1.0, 1.0, -1.0];
    let l = LinePlot::new("fixed")
        .y_range(-1.0, 1.0)
        .series(Series::new("a long label for a wide legend box", x, y).band(vec![1.0; 4]))
        .layout()
        .unwrap();
    assert_eq!(l.y_range, (-1.0, 1.0));
    assert!(l.legend.unwrap().covers_data);
}

#[test]
fn hidden_or_unlabelled_legends_are_not_drawn() {
    let s = Series::new("", vec![0.0, 1.0], vec![0.0, 1.0]);
    assert!(
        LinePlot::new("a")
            .series(s.clone())
            .layout()
            .unwrap()
            .legend
            .is_none()
    );
    let s = Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0]);
    let l = LinePlot::new("a")
        .legend(Legend::Hidden)
        .series(s)
        .layout()
        .unwrap();
    assert!(l.legend.is_none());
}

#[test]
fn long_titles_wrap_inside_the_image() {
    let title = "local pressure (disk of 2.5 σ, mean of 300 samples), t·k_a = 6.000, N = 164 cells";
    let sp = ScatterPlot::new(title).points(vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]);
    let lines = sp.title_lines();
    assert!(lines.len() >= 2, "{lines:?}");
    // The scatter default is 900×800 px: titles are 22 px scaled by min(900, 800)/600.
    let font = 29;
    for l in &lines {
        assert!(
            text_width(l, font).unwrap() + 2 * font <= 900,
            "line '{l}' wider than the image"
        );
    }
    assert_eq!(
        lines.join(" ").split_whitespace().collect::<Vec<_>>(),
        title.split_whitespace().collect::<Vec<_>>(),
        "no word lost"
    );
    // A short title stays on one line.
    let lp = LinePlot::new("cells N(t)").series(Series::new("N", vec![1.0, 2.0], vec![1.0, 2.0]));
    assert_eq!(lp.title_lines(), vec!["cells N(t)".to_string()]);
    assert_eq!(lp.layout().unwrap().title_lines, lp.title_lines());
}

#[test]
fn wrap_prefers_clause_breaks() {
    let w = |s: &str| s.chars().count() as u32;
    assert_eq!(
        wrap_title("aaaa bbbb, cccc dddd", 12, w),
        vec!["aaaa bbbb,".to_string(), "cccc dddd".to_string()]
    );
    assert_eq!(
        wrap_title("aaaa bbbb cccc dddd", 10, w),
        vec!["aaaa bbbb".to_string(), "cccc dddd".to_string()]
    );
    assert_eq!(wrap_title("short", 10, w), vec!["short".to_string()]);
    assert_eq!(wrap_title("averyveryverylongword x", 5, w).len(), 2);
    assert!(wrap_title("  ", 10, w).is_empty());
}
