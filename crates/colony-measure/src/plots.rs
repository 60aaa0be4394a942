//! PNG plots of an analysis, drawn with `colony-plot`. A plot that cannot be drawn (no
//! data) is reported as a warning in `phases.json`, never silently skipped.

use crate::analysis::Analysis;
use crate::error::Result;
use crate::options::{Geometry, ProfileKind};
use crate::output::coordinate;
use crate::profile::{Profile, Row};
use crate::traction::Balance;
use colony_plot::{
    CategoricalPlot, Category, ColorMap, Curve, Legend, LinePlot, LineStyle, Marker, Rgb,
    ScatterPlot, Series, palette, save_grid_png,
};
use std::path::{Path, PathBuf};

const BLACK: Rgb = Rgb(20, 20, 20);

/// x of a profile row in the plot: the front profile is drawn as x − x0 = −d, so the
/// front is at 0 and the bulk to the left, as in the paper.
fn px(kind: ProfileKind, r: &Row) -> f64 {
    if kind == ProfileKind::Front {
        -r.centre
    } else {
        r.centre
    }
}

fn series_of(kind: ProfileKind, label: &str, rows: &[Row]) -> Series {
    let x: Vec<f64> = rows.iter().map(|r| px(kind, r)).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.value).collect();
    let e: Vec<f64> = rows.iter().map(|r| r.error).collect();
    Series::new(label, x, y).band(e)
}

struct Out {
    files: Vec<PathBuf>,
    warnings: Vec<String>,
}

impl Out {
    fn record(
        &mut self,
        path: PathBuf,
        r: std::result::Result<colony_plot::RenderReport, colony_plot::PlotError>,
    ) {
        match r {
            Ok(rep) => {
                if rep.skipped_points > 0 {
                    self.warnings.push(format!(
                        "{}: {} point(s) not drawn (non-finite or not positive on a log axis)",
                        path.display(),
                        rep.skipped_points
                    ));
                }
                self.files.push(path);
            }
            Err(e) => self.warnings.push(format!("{}: {e}", path.display())),
        }
    }
}

/// Draws every plot; returns the files and the warnings.
pub fn draw_all(a: &Analysis, dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let mut out = Out {
        files: Vec::new(),
        warnings: Vec::new(),
    };
    snapshots(a, dir, &mut out);
    edge_plot(a, dir, &mut out);
    for (p, b) in &a.profiles {
        stress_plot(a, p, dir, &mut out);
        if let Some(b) = b {
            balance_plot(a, p, b, dir, &mut out);
        }
        motion_plot(a, p, dir, &mut out);
        density_plot(a, p, dir, &mut out);
    }
    growth_plots(a, dir, &mut out);
    Ok((out.files, out.warnings))
}

fn title_time(a: &Analysis) -> String {
    let c = &a.ctx;
    format!(
        "averaged over {} = {:.3}..{:.3}",
        c.units.time_label,
        c.time_of(a.window[0]),
        c.time_of(a.window[1])
    )
}

fn snapshots(a: &Analysis, dir: &Path, out: &mut Out) {
    let Some(s) = &a.snapshot else { return };
    let u = &a.ctx.units;
    let x: Vec<f64> = s.pos.iter().map(|p| p[0]).collect();
    let y: Vec<f64> = s.pos.iter().map(|p| p[1]).collect();
    let head = format!(
        "{} = {:.3}, N = {} cells",
        u.time_label,
        s.t,
        s.pos.len() / 2
    );
    // Colour range from the 98th percentile of |P|, so a few noisy particles do not wash it out.
    let mut absp: Vec<f64> = s
        .local_pressure
        .iter()
        .map(|v| v.abs())
        .filter(|v| v.is_finite())
        .collect();
    absp.sort_by(f64::total_cmp);
    let pmax = absp
        .get((absp.len() as f64 * 0.98) as usize)
        .copied()
        .unwrap_or(1.0)
        .max(1e-12);
    let path = dir.join("snapshot_pressure.png");
    let r = ScatterPlot::new(format!(
        "local pressure (disk of {} σ, mean of {} samples), {head}",
        a.ctx.opts.snapshot_radius, s.averaged_over
    ))
    .points(x.clone(), y.clone(), s.local_pressure.clone())
    .color_map(ColorMap::Diverging)
    .value_range(-pmax, pmax)
    .value_label(format!("P [{}]  (< 0: tension)", u.stress_label))
    .save_png(&path);
    out.record(path, r);
    if a.ctx.params.v0 > 0.0 {
        let path = dir.join("snapshot_polarization.png");
        let r = ScatterPlot::new(format!("polarization p·n (n outward), {head}"))
            .points(x.clone(), y.clone(), s.polarization.clone())
            .color_map(ColorMap::Diverging)
            .value_range(-1.0, 1.0)
            // A word, not "p·n": the bar label is drawn rotated, and p, n turned read as d, u.
            .value_label("polarization (outward)")
            .save_png(&path);
        out.record(path, r);
    }
    let path = dir.join("snapshot_age.png");
    let r = ScatterPlot::new(format!("cell age, {head}"))
        .points(x, y, s.age.clone())
        .value_label(format!("age [{}]", u.time_label))
        .save_png(&path);
    out.record(path, r);
}

/// `edge.png`: the last frame's particles with the outer edge and the hole contours.
fn edge_plot(a: &Analysis, dir: &Path, out: &mut Out) {
    let Some(s) = &a.snapshot else { return };
    let Some(e) = &s.edge else { return };
    let (x, y): (Vec<f64>, Vec<f64>) = s.pos.iter().map(|p| (p[0], p[1])).unzip();
    let Some(view) = view_with_room_right(&x, &y) else {
        return;
    };
    let o = &a.ctx.opts;
    let hole_lines: Vec<Vec<(f64, f64)>> = e
        .holes
        .iter()
        .flat_map(|h| crate::edge::polylines(&h.links, &s.pos))
        .collect();
    let title = format!(
        "outer edge and holes (alpha shape, link {} σ), {} = {:.3}: N_b = {} of {} cells, r0 = {}, \
         {} hole(s) ≥ {:.2} σ² (area {:.1} σ², {} cells)",
        o.edge_link(),
        a.ctx.units.time_label,
        s.t,
        e.cells,
        e.outer_cell.len(),
        e.r0.map_or("–".into(), |r| format!("{r:.2} σ")),
        e.holes.len(),
        o.hole_min_area(),
        e.hole_area(),
        e.hole_cells()
    );
    let plot = CategoricalPlot::new(title)
        .labels("x [σ]", "y [σ]")
        .category_with(Category {
            label: "particles".into(),
            color: Some(Rgb(185, 185, 185)),
            x,
            y,
        })
        .marker(Marker::DataRadius(0.5))
        .equal_aspect(true)
        .view(view.0, view.1)
        .legend(Legend::UpperRight)
        .curve(Curve {
            label: "outer edge".into(),
            color: Rgb(31, 90, 180),
            dashed: false,
            lines: crate::edge::polylines(&e.outer_links, &s.pos),
        })
        .curve(Curve {
            label: "holes".into(),
            color: Rgb(215, 48, 39),
            dashed: false,
            lines: hole_lines,
        });
    let path = dir.join("edge.png");
    let r = plot.save_png(&path);
    out.record(path, r);
}

/// The data extent padded by a particle, with a third more on the right for the legend.
fn view_with_room_right(x: &[f64], y: &[f64]) -> Option<((f64, f64), (f64, f64))> {
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo.is_finite() && hi.is_finite()).then_some((lo - 1.0, hi + 1.0))
    };
    let ((x0, x1), (y0, y1)) = (range(x)?, range(y)?);
    Some(((x0, x1 + 0.45 * (x1 - x0)), (y0, y1)))
}

fn stress_plot(a: &Analysis, p: &Profile, dir: &Path, out: &mut Out) {
    let k = p.kind;
    let u = &a.ctx.units;
    let names: &[(&str, &str)] = if k == ProfileKind::Radial {
        &[("P", "P"), ("P_r", "P_r = −σ_rr"), ("sigma_tt", "−σ_θθ")]
    } else {
        &[
            ("P", "P"),
            ("P_x", "P_x = −σ_xx"),
            ("sigma_yy", "P_y = −σ_yy"),
        ]
    };
    let mut plot = LinePlot::new(format!("stress, {} profile, {}", k.name(), title_time(a)))
        .x_label(coordinate(k).1)
        .y_label(format!("pressure [{}]", u.stress_label))
        .hline(0.0, None)
        .legend(Legend::Best);
    for (i, (q, label)) in names.iter().enumerate() {
        let Some(rows) = p.quantities.get(*q) else {
            continue;
        };
        // σ components are drawn as pressures (−σ) so all curves share the sign convention.
        let rows: Vec<Row> = if q.starts_with("sigma") {
            rows.iter()
                .map(|r| Row {
                    value: -r.value,
                    ..r.clone()
                })
                .collect()
        } else {
            rows.clone()
        };
        plot = plot.series(series_of(k, label, &rows).color(palette(i)));
    }
    if k == ProfileKind::Front {
        plot = plot.vline(0.0, Some("front x0"));
    }
    let path = dir.join(format!("stress_{}.png", k.name()));
    let r = plot.save_png(&path);
    out.record(path, r);
}

fn balance_plot(a: &Analysis, p: &Profile, b: &Balance, dir: &Path, out: &mut Out) {
    let k = p.kind;
    let u = &a.ctx.units;
    let p1 = if k == ProfileKind::Radial {
        "P_r"
    } else {
        "P_x"
    };
    let mut plot = LinePlot::new(format!(
        "traction balance, {} profile, {}",
        k.name(),
        title_time(a)
    ))
    .x_label(coordinate(k).1)
    .y_label(format!("{p1} [{}]", u.stress_label))
    .hline(0.0, None)
    .legend(Legend::Best);
    let parts: [(&str, String, LineStyle, Rgb); 5] = [
        (
            "virial",
            format!("virial {p1}"),
            LineStyle::Solid,
            palette(0),
        ),
        (
            "friction",
            "friction part −∫f_fric".into(),
            LineStyle::Dashed,
            palette(1),
        ),
        (
            "motility",
            "motility part −∫f_mot".into(),
            LineStyle::Dotted,
            palette(2),
        ),
        (
            "hoop",
            "hoop part −∫(σ_rr−σ_θθ)/r".into(),
            LineStyle::Dotted,
            palette(4),
        ),
        ("sum", "sum of the parts".into(), LineStyle::Dashed, BLACK),
    ];
    for (key, label, style, color) in parts {
        let Some(rows) = b.parts.get(key) else {
            continue;
        };
        let mut s = series_of(k, &label, rows).style(style).color(color);
        if key != "virial" && key != "sum" {
            // Bands only on the two curves that are compared, to keep the figure legible.
            let x: Vec<f64> = rows.iter().map(|r| px(k, r)).collect();
            let y: Vec<f64> = rows.iter().map(|r| r.value).collect();
            s = Series::new(label, x, y).style(style).color(color);
        }
        plot = plot.series(s);
    }
    // The motility tension line only where there is motility (T = 0 otherwise).
    if let Some(t) = b.tension
        && t.0 != 0.0
    {
        plot = plot.hline(-t.0, Some("−T"));
    }
    let path = dir.join(format!("traction_balance_{}.png", k.name()));
    let r = plot.save_png(&path);
    out.record(path, r);
}

fn motion_plot(a: &Analysis, p: &Profile, dir: &Path, out: &mut Out) {
    let k = p.kind;
    let u = &a.ctx.units;
    let (vq, vl) = if k == ProfileKind::Radial {
        ("v_r", "v_r")
    } else {
        ("v_out", "outward velocity v·n")
    };
    let mut panels = Vec::new();
    if let Some(rows) = p.quantities.get(vq) {
        panels.push(
            LinePlot::new(format!("velocity, {} profile, {}", k.name(), title_time(a)))
                .x_label(coordinate(k).1)
                .y_label(format!("{vl} [{}]", u.v_label))
                .hline(0.0, None)
                .legend(Legend::Hidden)
                .series(series_of(k, vl, rows).style(LineStyle::Dotted).width(2)),
        );
    }
    // Without motility the polarity does nothing: no polarization panel.
    if a.ctx.params.v0 > 0.0
        && let Some(rows) = p.quantities.get("polarization")
    {
        panels.push(
            LinePlot::new(format!("polarization, {} profile", k.name()))
                .x_label(coordinate(k).1)
                .y_label("⟨p·n⟩ (n outward)")
                .hline(0.0, None)
                .legend(Legend::Hidden)
                .series(series_of(k, "⟨p·n⟩", rows).color(palette(2))),
        );
    }
    if panels.is_empty() {
        return;
    }
    let path = dir.join(format!("velocity_polarization_{}.png", k.name()));
    let r = save_grid_png(&path, &panels, 1, (900, 450));
    out.record(path, r);
}

fn density_plot(a: &Analysis, p: &Profile, dir: &Path, out: &mut Out) {
    let k = p.kind;
    let u = &a.ctx.units;
    let mut panels = Vec::new();
    if let Some(rows) = p.quantities.get("rho") {
        panels.push(
            LinePlot::new(format!(
                "cell density, {} profile, {}",
                k.name(),
                title_time(a)
            ))
            .x_label(coordinate(k).1)
            .y_label(format!("ρ [{}]", u.density_label))
            .legend(Legend::Hidden)
            .series(series_of(k, "ρ", rows)),
        );
    }
    let mut rates = LinePlot::new("division and apoptosis rates")
        .x_label(coordinate(k).1)
        .y_label(format!("rate per cell [{}]", u.rate_label))
        .legend(Legend::Best);
    let mut any = false;
    for (i, (q, l)) in [
        ("division_rate", "divisions"),
        ("apoptosis_rate", "apoptoses"),
    ]
    .iter()
    .enumerate()
    {
        if let Some(rows) = p.quantities.get(*q).filter(|r| !r.is_empty()) {
            rates = rates.series(series_of(k, l, rows).color(palette(i + 1)));
            any = true;
        }
    }
    if any {
        panels.push(rates);
    }
    if panels.is_empty() {
        return;
    }
    let path = dir.join(format!("density_rates_{}.png", k.name()));
    let r = save_grid_png(&path, &panels, 1, (900, 450));
    out.record(path, r);
}

/// Whole decades around the positive values: colony-plot labels only decade ticks on a
/// log axis, so a range narrower than a decade would carry no numbers.
fn decades(v: &[f64]) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .iter()
        .filter(|x| x.is_finite() && **x > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    if lo > hi {
        return None;
    }
    let (l, h) = (lo.log10().floor(), hi.log10().ceil());
    Some((10f64.powf(l), 10f64.powf(if h > l { h } else { l + 1.0 })))
}

/// A fit or power-law guide over the data: dashed, black.
fn guide_line(label: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
    Series::new(label, x, y)
        .style(LineStyle::Dashed)
        .color(BLACK)
}

fn log_ranges(mut p: LinePlot, x: &[f64], y: &[f64]) -> LinePlot {
    if let Some((a, b)) = decades(x) {
        p = p.x_range(a, b);
    }
    if let Some((a, b)) = decades(y) {
        p = p.y_range(a, b);
    }
    p
}

fn growth_plots(a: &Analysis, dir: &Path, out: &mut Out) {
    let u = &a.ctx.units;
    let rows: Vec<_> = a
        .series
        .iter()
        .filter(|r| r.t > 0.0 && r.cells > 0)
        .collect();
    if rows.len() >= 2 {
        let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
        let n: Vec<f64> = rows.iter().map(|r| r.cells as f64).collect();
        // Guide N ∝ t² through the last point, over the late half of the times shown.
        let (tl, nl) = (t[t.len() - 1], n[n.len() - 1]);
        let tg: Vec<f64> = t.iter().copied().filter(|x| *x >= 0.5 * tl).collect();
        let guide: Vec<f64> = tg.iter().map(|x| nl * (x / tl).powi(2)).collect();
        let fmt = |e: &Option<crate::stats::Estimate>, name: &str| {
            e.as_ref()
                .map(|e| match e.error {
                    Some(err) => format!(", late {name} = {:.2} ± {:.2}", e.value, err),
                    None => format!(", late {name} = {:.2}", e.value),
                })
                .unwrap_or_default()
        };
        let all_n: Vec<f64> = n.iter().chain(&guide).copied().collect();
        let path = dir.join("n_of_t.png");
        let plot = LinePlot::new(format!("number of cells{}", fmt(&a.fits.alpha, "α")))
            .x_label(u.time_label.clone())
            .y_label("N (cells)")
            .log_x(true)
            .log_y(true)
            .legend(Legend::Best)
            .series(Series::new("N(t)", t.clone(), n.clone()))
            .series(guide_line("N ∝ t²", tg, guide));
        let r = log_ranges(plot, &t, &all_n).save_png(&path);
        out.record(path, r);
        let nb: Vec<f64> = rows.iter().map(|r| r.boundary_cells as f64).collect();
        let (nn, bl) = (n[n.len() - 1], nb[nb.len() - 1].max(1.0));
        // The guide is drawn along N in increasing order: N(t) is not monotonic (apoptosis), and
        // a dashed line drawn back and forth in time order reads as solid.
        let mut gn = n.clone();
        gn.sort_by(f64::total_cmp);
        gn.dedup();
        let guide: Vec<f64> = gn.iter().map(|x| bl * (x / nn).sqrt()).collect();
        let o = &a.ctx.opts;
        let gap_rule = format!("gap > {}° within {} σ", o.boundary_angle, o.boundary_radius);
        // A colony's N_b is its outer edge; the angular-gap count (holes too) is shown beside it.
        let colony = a.ctx.geometry == Geometry::Colony;
        let nb_all: Vec<f64> = rows.iter().map(|r| r.boundary_cells_all as f64).collect();
        let mut all_b: Vec<f64> = nb.iter().chain(&guide).copied().collect();
        if colony {
            all_b.extend(&nb_all);
        }
        let path = dir.join("nb_vs_n.png");
        let what = if colony {
            format!("outer-edge cells (alpha shape, link {} σ)", o.edge_link())
        } else {
            format!("boundary cells ({gap_rule})")
        };
        let mut plot = LinePlot::new(format!("{what}{}", fmt(&a.fits.beta, "β")))
            .x_label("N (cells)")
            .y_label("N_b (boundary cells)")
            .log_x(true)
            .log_y(true)
            .legend(Legend::Best);
        // Drawn first, so the outer edge shows on top where the two agree (no holes).
        if colony {
            plot = plot.series(
                Series::new(format!("all contours ({gap_rule})"), n.clone(), nb_all)
                    .style(LineStyle::Points)
                    .color(palette(1))
                    .width(3),
            );
        }
        let plot = plot
            .series(
                Series::new(
                    if colony {
                        "outer edge N_b(N)"
                    } else {
                        "N_b(N)"
                    },
                    n.clone(),
                    nb,
                )
                .style(LineStyle::Points)
                .color(palette(0))
                .width(3),
            )
            .series(guide_line("N_b ∝ N^(1/2)", gn, guide));
        let r = log_ranges(plot, &n, &all_b).save_png(&path);
        out.record(path, r);
    }
    let (label, vals): (&str, Vec<(f64, f64)>) = match a.ctx.geometry {
        Geometry::Strip => (
            "half width (x0_right − x0_left)/2 [σ]",
            a.series
                .iter()
                .filter_map(|r| r.half_width.map(|v| (r.t, v)))
                .collect(),
        ),
        Geometry::Colony => (
            "r0 [σ]",
            a.series
                .iter()
                .filter_map(|r| r.r0.map(|v| (r.t, v)))
                .collect(),
        ),
        Geometry::Bulk => return,
    };
    if vals.len() < 2 {
        return;
    }
    let (t, x): (Vec<f64>, Vec<f64>) = vals.into_iter().unzip();
    let mut plot = LinePlot::new(match &a.fits.speed {
        Some(e) => format!(
            "front position; speed {:.4}{} {}",
            e.value,
            e.error.map_or(String::new(), |v| format!(" ± {v:.4}")),
            u.v_label
        ),
        None => "front position".into(),
    })
    .x_label(u.time_label.clone())
    .y_label(label)
    .legend(Legend::Best)
    .series(Series::new("measured", t.clone(), x.clone()));
    let fw = [
        a.ctx.time_of(a.fit_window[0]),
        a.ctx.time_of(a.fit_window[1]),
    ];
    let sel: (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(&x)
        .filter(|(tt, _)| **tt >= fw[0] && **tt <= fw[1])
        .map(|(a, b)| (*a, *b))
        .unzip();
    if let Some((b, c)) = crate::stats::linear_fit(&sel.0, &sel.1) {
        let y: Vec<f64> = sel.0.iter().map(|v| c + b * v).collect();
        plot = plot.series(guide_line(
            "least-squares fit (fit window)",
            sel.0.clone(),
            y,
        ));
    }
    let path = dir.join("front.png");
    let r = plot.save_png(&path);
    out.record(path, r);
}
