//! Line plots: profiles and time series with error bands, reference lines and log axes.
//! The frame (title, axes, legend) comes from [`crate::frame`] and [`crate::legend`];
//! this module draws the series.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::frame::{
    Axes, Bounds, Chart, Frame, LINE_AXES, Map, Scale, Title, frame_methods, setters,
};
use crate::legend::{self, Entry, Glyph, Legend, LegendBox, LegendPlan, Obstacles, Shape};
use crate::{
    PlotError, RenderReport, Rgb, check_size, ensure_font, palette, render_err, save_atomic,
};

/// How a series is drawn. Matches the paper's convention: measured solid, theory dashed,
/// velocity dotted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// Continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
    /// Markers only, no connecting line.
    Points,
}

/// One data series of a [`LinePlot`].
#[derive(Debug, Clone)]
pub struct Series {
    label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    band: Option<Vec<f64>>,
    /// Draw the band as vertical error bars instead of a filled area.
    bars: bool,
    color: Option<Rgb>,
    style: LineStyle,
    width: u32,
}

impl Series {
    /// A solid series; an empty `label` keeps it out of the legend.
    pub fn new(label: impl Into<String>, x: impl Into<Vec<f64>>, y: impl Into<Vec<f64>>) -> Self {
        Self {
            label: label.into(),
            x: x.into(),
            y: y.into(),
            band: None,
            bars: false,
            color: None,
            style: LineStyle::Solid,
            width: 2,
        }
    }

    /// Symmetric error bars y ± err (same length as y), drawn as vertical bars at each
    /// point: for measured values against a swept parameter.
    pub fn error_bars(mut self, err: impl Into<Vec<f64>>) -> Self {
        self.band = Some(err.into());
        self.bars = true;
        self
    }

    setters! {
        /// Colour; by default the plot's palette colour for the series index.
        color(c: Rgb) => color = Some(c);
        /// Line style.
        style(s: LineStyle) => style = s;
        /// Symmetric error band y ± err (same length as y), drawn filled and translucent.
        band(err: impl Into<Vec<f64>>) => band = Some(err.into());
        /// Line width (or marker radius for [`LineStyle::Points`]) in pixels.
        width(w: u32) => width = w.max(1);
    }

    /// The colour drawn for the series at index `i` of its plot.
    fn color_at(&self, i: usize) -> Rgb {
        self.color.unwrap_or_else(|| palette(i))
    }
}

/// A horizontal or vertical reference line (e.g. P = 0, P = P_H, the front position).
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Position in data units.
    pub value: f64,
    /// Legend label; `None` keeps it out of the legend.
    pub label: Option<String>,
    /// Colour (grey by default).
    pub color: Rgb,
}

/// Builder for a 2D line plot written as PNG.
///
/// ```no_run
/// use colony_plot::{LinePlot, LineStyle, Series};
/// let x = vec![0.0, 1.0, 2.0];
/// LinePlot::new("pressure profile")
///     .x_label("distance from front x − x0 [σ]")
///     .y_label("P_x [ε/σ²]")
///     .series(Series::new("measured", x.clone(), vec![0.0, -0.2, -0.3]).band(vec![0.05; 3]))
///     .series(Series::new("theory", x, vec![0.0, -0.25, -0.3]).style(LineStyle::Dashed))
///     .hline(0.0, None)
///     .save_png("profile.png")
///     .unwrap();
/// ```
#[derive(Debug, Clone)]
pub struct LinePlot {
    frame: Frame,
    log_x: bool,
    log_y: bool,
    series: Vec<Series>,
    hlines: Vec<RefLine>,
    vlines: Vec<RefLine>,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    legend: Legend,
}

const GREY: Rgb = Rgb(110, 110, 110);

impl LinePlot {
    /// An empty plot with a title; 900×600 px by default.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            frame: Frame::new(title.into(), (900, 600)),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            x_range: None,
            y_range: None,
            legend: Legend::Best,
        }
    }

    frame_methods!(frame);

    setters! {
        /// x-axis label; give the quantity and its unit, e.g. `"t·k_a"` or `"x [σ]"`.
        x_label(s: impl Into<String>) => frame.x_label = s.into();
        /// y-axis label with unit.
        y_label(s: impl Into<String>) => frame.y_label = s.into();
        /// Logarithmic x axis (points with x ≤ 0 are skipped).
        log_x(on: bool) => log_x = on;
        /// Logarithmic y axis (points with y ≤ 0 are skipped; band edges ≤ 0 are clipped).
        log_y(on: bool) => log_y = on;
        /// Fixed x range instead of the data range.
        x_range(lo: f64, hi: f64) => x_range = Some((lo, hi));
        /// Fixed y range instead of the data range.
        y_range(lo: f64, hi: f64) => y_range = Some((lo, hi));
        /// Legend placement.
        legend(l: Legend) => legend = l;
    }

    /// Adds a series.
    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a grey dashed horizontal reference line at `y`.
    pub fn hline(self, y: f64, label: Option<&str>) -> Self {
        self.ref_line(Self::grey_line(y, label), true)
    }

    /// Adds a grey dashed vertical reference line at `x`.
    pub fn vline(self, x: f64, label: Option<&str>) -> Self {
        self.ref_line(Self::grey_line(x, label), false)
    }

    fn grey_line(value: f64, label: Option<&str>) -> RefLine {
        RefLine {
            value,
            label: label.map(str::to_string),
            color: GREY,
        }
    }

    /// Adds a reference line with full control (horizontal when `horizontal`).
    pub fn ref_line(mut self, line: RefLine, horizontal: bool) -> Self {
        if horizontal {
            self.hlines.push(line);
        } else {
            self.vlines.push(line);
        }
        self
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport, PlotError> {
        let prepared = self.prepare()?;
        save_atomic(path.as_ref(), self.frame.size, |root| {
            self.draw_prepared(&prepared, root)
        })?;
        Ok(self.frame.report(prepared.skipped))
    }

    /// The reference lines that can be drawn (finite, and positive on a log axis), each
    /// with whether it is horizontal.
    fn drawn_refs(&self) -> impl Iterator<Item = (&RefLine, bool)> {
        let h = self.hlines.iter().map(|l| (l, true));
        let v = self.vlines.iter().map(|l| (l, false));
        h.chain(v).filter(|(l, horizontal)| {
            let log = if *horizontal { self.log_y } else { self.log_x };
            l.value.is_finite() && (!log || l.value > 0.0)
        })
    }

    /// Validates data and computes the drawable points and axis ranges.
    fn prepare(&self) -> Result<Prepared, PlotError> {
        let title = &self.frame.title;
        if self.series.is_empty() {
            return Err(PlotError::Empty(format!(
                "line plot '{title}' has no series"
            )));
        }
        let mut out = Vec::with_capacity(self.series.len());
        let mut skipped = 0usize;
        let mut total = 0usize;
        let (mut xb, mut yb) = (Bounds::new(), Bounds::new());
        for (i, s) in self.series.iter().enumerate() {
            let what = format!("series '{}' (#{i}) of '{title}'", s.label);
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    what,
                    detail: format!("x has {}, y has {}", s.x.len(), s.y.len()),
                });
            }
            if let Some(b) = &s.band
                && b.len() != s.y.len()
            {
                return Err(PlotError::LengthMismatch {
                    what,
                    detail: format!("band has {}, y has {}", b.len(), s.y.len()),
                });
            }
            total += s.x.len();
            // Segments of consecutive valid points: a gap breaks the line.
            let mut segments: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new()];
            for k in 0..s.x.len() {
                let (x, y) = (s.x[k], s.y[k]);
                let e = s.band.as_ref().map_or(0.0, |b| b[k].abs());
                let ok = x.is_finite()
                    && y.is_finite()
                    && e.is_finite()
                    && (!self.log_x || x > 0.0)
                    && (!self.log_y || y > 0.0);
                if ok {
                    segments.last_mut().expect("non-empty").push((x, y, e));
                    xb.add(x);
                    yb.add(y + e);
                    yb.add(if !self.log_y || y - e > 0.0 { y - e } else { y });
                } else {
                    skipped += 1;
                    if !segments.last().expect("non-empty").is_empty() {
                        segments.push(Vec::new());
                    }
                }
            }
            segments.retain(|seg| !seg.is_empty());
            out.push(segments);
        }
        if !xb.is_set() {
            return Err(PlotError::NoFiniteData {
                what: format!("line plot '{title}' ({total} points)"),
                skipped,
            });
        }
        for (l, horizontal) in self.drawn_refs() {
            if horizontal { &mut yb } else { &mut xb }.add(l.value);
        }
        let x_range = match self.x_range {
            Some(r) => check_range(r, self.log_x, "x")?,
            None => xb.padded(self.log_x),
        };
        let y_range = match self.y_range {
            Some(r) => check_range(r, self.log_y, "y")?,
            None => yb.padded(self.log_y),
        };
        Ok(Prepared {
            segments: out,
            x_range,
            y_range,
            skipped,
        })
    }

    /// How the figure will be laid out: the title's lines, the axis ranges and where the
    /// legend goes, computed exactly as [`LinePlot::save_png`] draws it (for checks).
    pub fn layout(&self) -> Result<Layout, PlotError> {
        let p = self.prepare()?;
        ensure_font()?;
        let size = self.frame.size;
        check_size(size)?;
        let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        let plan = self.plan(&p, &root)?;
        Ok(Layout {
            title_lines: plan.title.lines.clone(),
            x_range: plan.axes.x,
            y_range: plan.axes.y,
            legend: plan.legend.as_ref().map(LegendPlan::public),
        })
    }

    fn entries(&self, p: &Prepared) -> Vec<Entry> {
        let mut e = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            if s.label.is_empty() || p.segments[i].is_empty() {
                continue;
            }
            e.push(Entry {
                label: s.label.clone(),
                glyph: Glyph::Line(s.style),
                color: s.color_at(i),
                width: s.width,
            });
        }
        for (l, _) in self.drawn_refs() {
            if let Some(lbl) = &l.label {
                e.push(Entry {
                    label: lbl.clone(),
                    glyph: Glyph::Line(LineStyle::Dashed),
                    color: l.color,
                    width: 1,
                });
            }
        }
        e
    }

    /// The data (series, markers, error bands) and the reference lines, in pixels.
    fn obstacles(&self, p: &Prepared, m: &Map) -> Obstacles {
        let mut data = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            for seg in &p.segments[i] {
                let pts: Vec<(f64, f64)> = seg.iter().map(|&(x, y, _)| m.to_px(x, y)).collect();
                if s.bars {
                    data.extend(
                        seg.iter()
                            .map(|&(x, y, e)| Shape::Seg(m.to_px(x, y - e), m.to_px(x, y + e))),
                    );
                } else if s.band.is_some() && seg.len() >= 2 {
                    let mut poly: Vec<(f64, f64)> =
                        seg.iter().map(|&(x, y, e)| m.to_px(x, y + e)).collect();
                    poly.extend(seg.iter().rev().map(|&(x, y, e)| {
                        let lo = y - e;
                        let lo = if self.log_y && lo <= 0.0 { m.yr.0 } else { lo };
                        m.to_px(x, lo)
                    }));
                    data.push(Shape::Poly(poly));
                }
                if s.style == LineStyle::Points || pts.len() == 1 {
                    let r = s.width as f64 + 1.0;
                    data.extend(pts.iter().map(|&q| Shape::Dot(q, r)));
                } else {
                    data.extend(pts.windows(2).map(|w| Shape::Seg(w[0], w[1])));
                }
            }
        }
        let refs = self
            .drawn_refs()
            .map(|(l, horizontal)| {
                if horizontal {
                    Shape::Seg(m.to_px(m.xr.0, l.value), m.to_px(m.xr.1, l.value))
                } else {
                    Shape::Seg(m.to_px(l.value, m.yr.0), m.to_px(l.value, m.yr.1))
                }
            })
            .collect();
        (data, refs)
    }

    /// Title lines, final axes and the legend box (see [`legend::Request::place`]).
    fn plan<DB: DrawingBackend>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<Plan<'_>, PlotError> {
        let scale = Scale::of(area);
        let title = Title::layout(&self.frame.title, area.dim_in_pixel().0, scale);
        let body = area.split_vertically(title.height).1;
        let mut axes = Axes {
            log_x: self.log_x,
            log_y: self.log_y,
            ..Axes::linear(&self.frame, LINE_AXES, scale, (p.x_range, p.y_range))
        };
        let px = axes.pixels(&body)?;
        let legend = legend::Request {
            wanted: self.legend,
            entries: self.entries(p),
            headroom: self.y_range.is_none(),
            scale,
        }
        .place(&mut axes, &px, |m| self.obstacles(p, m));
        Ok(Plan {
            title,
            axes,
            legend,
        })
    }

    fn draw_prepared<DB: DrawingBackend>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let plan = self.plan(p, area)?;
        let body = plan.title.draw(area)?;
        let mut chart = plan.axes.draw(&body)?;
        self.draw_marks(&mut chart, p, &plan.axes)?;
        if let Some(lg) = &plan.legend {
            lg.draw(area)?;
        }
        Ok(())
    }

    /// The series and reference lines, drawn into the chart of `axes` (the final ranges).
    fn draw_marks<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        p: &Prepared,
        axes: &Axes<'_>,
    ) -> Result<(), PlotError> {
        let plot = self;
        let fs = |b: f64| axes.scale.px(b);
        let ((x0, x1), (y0, y1)) = (axes.x, axes.y);
        // A band's lower edge, clipped to the axis (at its bottom where ≤ 0 on a log axis).
        let lower = |y: f64, e: f64| {
            let lo = y - e;
            if plot.log_y && lo <= 0.0 {
                y0
            } else {
                lo.max(y0)
            }
        };
        // Bands first so lines stay visible on top.
        for (i, s) in plot.series.iter().enumerate() {
            if s.band.is_none() {
                continue;
            }
            let c = s.color_at(i).to_plotters();
            for seg in &p.segments[i] {
                if s.bars {
                    for &(x, y, e) in seg {
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(x, lower(y, e)), (x, (y + e).min(y1))],
                                c.stroke_width(s.width.max(1)),
                            )))
                            .map_err(render_err)?;
                    }
                    continue;
                }
                if seg.len() < 2 {
                    continue;
                }
                let mut poly: Vec<(f64, f64)> =
                    seg.iter().map(|&(x, y, e)| (x, (y + e).min(y1))).collect();
                poly.extend(seg.iter().rev().map(|&(x, y, e)| (x, lower(y, e))));
                chart
                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))
                    .map_err(render_err)?;
            }
        }

        for (i, s) in plot.series.iter().enumerate() {
            let style = s.color_at(i).to_plotters().stroke_width(s.width);
            for seg in &p.segments[i] {
                let pts: Vec<(f64, f64)> = seg.iter().map(|&(x, y, _)| (x, y)).collect();
                match s.style {
                    LineStyle::Solid => chart.draw_series(LineSeries::new(pts, style)),
                    LineStyle::Dashed => {
                        chart.draw_series(DashedLineSeries::new(pts, fs(9.0), fs(6.0), style))
                    }
                    LineStyle::Dotted => {
                        chart.draw_series(DashedLineSeries::new(pts, fs(2.5), fs(4.0), style))
                    }
                    LineStyle::Points => chart.draw_series(
                        pts.into_iter()
                            .map(|q| Circle::new(q, s.width as i32 + 1, style.filled())),
                    ),
                }
                .map_err(render_err)?;
            }
        }

        for (l, horizontal) in plot.drawn_refs() {
            let pts = if horizontal {
                vec![(x0, l.value), (x1, l.value)]
            } else {
                vec![(l.value, y0), (l.value, y1)]
            };
            let style = l.color.to_plotters().stroke_width(1);
            chart
                .draw_series(DashedLineSeries::new(pts, fs(5.0), fs(5.0), style))
                .map_err(render_err)?;
        }
        Ok(())
    }
}

struct Prepared {
    /// Per series, the runs of drawable (x, y, err) points.
    segments: Vec<Vec<Vec<(f64, f64, f64)>>>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    skipped: usize,
}

/// How a figure is laid out (see [`LinePlot::layout`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The title, wrapped into lines that fit the image width.
    pub title_lines: Vec<String>,
    /// The x axis range drawn.
    pub x_range: (f64, f64),
    /// The y axis range drawn (with headroom for the legend where it needed it).
    pub y_range: (f64, f64),
    /// The legend box, if a legend is drawn.
    pub legend: Option<LegendBox>,
}

struct Plan<'a> {
    title: Title,
    axes: Axes<'a>,
    legend: Option<LegendPlan>,
}

fn check_range(r: (f64, f64), log: bool, axis: &str) -> Result<(f64, f64), PlotError> {
    let (lo, hi) = r;
    if !(lo.is_finite() && hi.is_finite() && hi > lo) || (log && lo <= 0.0) {
        return Err(PlotError::InvalidArgument(format!(
            "{axis} range ({lo}, {hi}) must be finite with hi > lo{}",
            if log { " and lo > 0 on a log axis" } else { "" }
        )));
    }
    Ok((lo, hi))
}

/// Renders several line plots into one PNG, `cols` per row, each panel `panel` pixels.
///
/// Used for stacked figures such as pressure above velocity with a shared x range.
pub fn save_grid_png(
    path: impl AsRef<Path>,
    plots: &[LinePlot],
    cols: usize,
    panel: (u32, u32),
) -> Result<RenderReport, PlotError> {
    if plots.is_empty() {
        return Err(PlotError::Empty("grid has no panels".to_string()));
    }
    if cols == 0 {
        return Err(PlotError::InvalidArgument(
            "grid needs cols ≥ 1".to_string(),
        ));
    }
    check_size(panel)?;
    let rows = plots.len().div_ceil(cols);
    let size = (panel.0 * cols as u32, panel.1 * rows as u32);
    let prepared = plots
        .iter()
        .map(LinePlot::prepare)
        .collect::<Result<Vec<_>, _>>()?;
    save_atomic(path.as_ref(), size, |root| {
        let areas = root.split_evenly((rows, cols));
        for ((plot, p), area) in plots.iter().zip(&prepared).zip(areas.iter()) {
            plot.draw_prepared(p, area)?;
        }
        Ok(())
    })?;
    Ok(RenderReport {
        width: size.0,
        height: size.1,
        skipped_points: prepared.iter().map(|p| p.skipped).sum(),
    })
}
