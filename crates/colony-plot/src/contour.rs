//! Contour lines by marching squares, and the figure builders made from the basic plots:
//! superimposed snapshots coloured by time, N(t) in log-log with a t² guide.

use crate::line::{LinePlot, LineStyle, Series};
use crate::scatter::{ColorMap, ScatterPlot};

/// Segments of the level-`level` contour of `z` on the grid `xs` × `ys` (`z[j][i]` at
/// (`xs[i]`, `ys[j]`)), linearly interpolated along cell edges. Cells with a non-finite
/// corner are skipped; a saddle cell is split by its centre value.
pub fn marching_squares(
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<f64>],
    level: f64,
) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    if xs.len() < 2 || ys.len() < 2 || z.len() != ys.len() {
        return out;
    }
    for j in 0..ys.len() - 1 {
        for i in 0..xs.len() - 1 {
            let get = |jj: usize, ii: usize| z.get(jj).and_then(|r| r.get(ii)).copied();
            let (Some(a), Some(b), Some(c), Some(d)) =
                (get(j, i), get(j, i + 1), get(j + 1, i + 1), get(j + 1, i))
            else {
                continue;
            };
            if ![a, b, c, d].iter().all(|v| v.is_finite()) {
                continue;
            }
            // Corners counter-clockwise: (i,j) a, (i+1,j) b, (i+1,j+1) c, (i,j+1) d.
            let p = [
                (xs[i], ys[j], a),
                (xs[i + 1], ys[j], b),
                (xs[i + 1], ys[j + 1], c),
                (xs[i], ys[j + 1], d),
            ];
            let cross = |k: usize| -> Option<(f64, f64)> {
                let (x0, y0, v0) = p[k];
                let (x1, y1, v1) = p[(k + 1) % 4];
                if (v0 < level) == (v1 < level) {
                    return None;
                }
                let t = (level - v0) / (v1 - v0);
                Some((x0 + t * (x1 - x0), y0 + t * (y1 - y0)))
            };
            let pts: Vec<(usize, (f64, f64))> =
                (0..4).filter_map(|k| cross(k).map(|q| (k, q))).collect();
            match pts.len() {
                2 => out.push(vec![pts[0].1, pts[1].1]),
                4 => {
                    // Saddle: pair the edges so the centre's side stays connected.
                    let centre = 0.25 * (a + b + c + d);
                    if (centre < level) == (a < level) {
                        out.push(vec![pts[0].1, pts[1].1]);
                        out.push(vec![pts[2].1, pts[3].1]);
                    } else {
                        out.push(vec![pts[0].1, pts[3].1]);
                        out.push(vec![pts[1].1, pts[2].1]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Snapshots at several times in one picture, each particle coloured by the time of its
/// frame. Frames are drawn latest first, so an earlier (smaller) colony stays visible on
/// top of the later ones, as in the paper's Fig. 1a.
pub fn superimposed_snapshots(
    title: &str,
    time_label: &str,
    frames: &[(f64, Vec<f64>, Vec<f64>)],
) -> ScatterPlot {
    let mut order: Vec<usize> = (0..frames.len()).collect();
    order.sort_by(|&a, &b| frames[b].0.total_cmp(&frames[a].0));
    let (mut x, mut y, mut c) = (Vec::new(), Vec::new(), Vec::new());
    for &k in &order {
        let (t, fx, fy) = &frames[k];
        x.extend_from_slice(fx);
        y.extend_from_slice(fy);
        c.extend(std::iter::repeat_n(*t, fx.len()));
    }
    let (lo, hi) = frames
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), f| {
            (l.min(f.0), h.max(f.0))
        });
    let mut p = ScatterPlot::new(title)
        .points(x, y, c)
        .color_map(ColorMap::Viridis)
        .value_label(time_label)
        .radius(0.5);
    if hi > lo {
        p = p.value_range(lo, hi);
    }
    p
}

/// N(t) of several runs in log-log with a dashed t² guide through the median end point.
pub fn growth_loglog(title: &str, runs: &[(String, Vec<f64>, Vec<f64>)]) -> LinePlot {
    let mut plot = LinePlot::new(title)
        .x_label("t·k_a")
        .y_label("cells N")
        .log_x(true)
        .log_y(true);
    let (mut t_end, mut n_end) = (Vec::new(), Vec::new());
    let (mut t_lo, mut t_hi) = (f64::INFINITY, 0.0f64);
    for (label, t, n) in runs {
        plot = plot.series(Series::new(label.clone(), t.clone(), n.clone()));
        if let (Some(&te), Some(&ne)) = (t.last(), n.last())
            && te > 0.0
            && ne > 0.0
        {
            t_end.push(te);
            n_end.push(ne);
        }
        for &v in t.iter().filter(|v| **v > 0.0) {
            t_lo = t_lo.min(v);
            t_hi = t_hi.max(v);
        }
    }
    if !t_end.is_empty() && t_hi > t_lo {
        let mut order: Vec<usize> = (0..t_end.len()).collect();
        order.sort_by(|&a, &b| n_end[a].total_cmp(&n_end[b]));
        let k = order[order.len() / 2];
        let a = n_end[k] / t_end[k].powi(2);
        // Over the late part only (the asymptotic regime), from a decade before the end.
        let t0 = t_lo.max(t_hi / 10.0);
        let tg: Vec<f64> = (0..=20)
            .map(|i| t0 * (t_hi / t0).powf(i as f64 / 20.0))
            .collect();
        let ng: Vec<f64> = tg.iter().map(|t| a * t * t).collect();
        plot = plot.series(
            Series::new("N ∝ t²", tg, ng)
                .style(LineStyle::Dashed)
                .color(crate::Rgb(90, 90, 90)),
        );
    }
    plot
}

/// One measured series of a [`sweep_1d`] plot: label, x, y, error of y.
pub type Measured1d = (String, Vec<f64>, Vec<f64>, Vec<f64>);
/// A fitted curve of a [`sweep_1d`] plot: label, x, y.
pub type Curve1d = (String, Vec<f64>, Vec<f64>);

/// A measured quantity against one swept parameter: points with error bars, one series per
/// entry of `data` (label, x, y, error), each with an optional fitted curve (x, y) drawn
/// dashed in the same colour.
pub fn sweep_1d(
    title: &str,
    x_label: &str,
    y_label: &str,
    data: &[Measured1d],
    fits: &[Option<Curve1d>],
) -> LinePlot {
    let mut p = LinePlot::new(title).x_label(x_label).y_label(y_label);
    for (k, (label, x, y, e)) in data.iter().enumerate() {
        let c = crate::palette(k);
        p = p.series(
            Series::new(label.clone(), x.clone(), y.clone())
                .style(LineStyle::Points)
                .error_bars(e.clone())
                .width(4)
                .color(c),
        );
        if let Some(Some((fl, fx, fy))) = fits.get(k) {
            p = p.series(
                Series::new(fl.clone(), fx.clone(), fy.clone())
                    .style(LineStyle::Dashed)
                    .color(c),
            );
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_contour_is_a_straight_line() {
        // z = x − 1.5: the zero contour is x = 1.5 across every row of cells.
        let xs = [0.0, 1.0, 2.0, 3.0];
        let ys = [0.0, 1.0, 2.0];
        let z: Vec<Vec<f64>> = ys
            .iter()
            .map(|_| xs.iter().map(|x| x - 1.5).collect())
            .collect();
        let segs = marching_squares(&xs, &ys, &z, 0.0);
        assert_eq!(segs.len(), 2);
        for s in &segs {
            for &(x, _) in s {
                assert!((x - 1.5).abs() < 1e-12);
            }
        }
        let z_nan = vec![vec![f64::NAN; 4]; 3];
        assert!(marching_squares(&xs, &ys, &z_nan, 0.0).is_empty());
    }
}
