//! Line plots: profiles and time series with error bands, reference lines and log axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::{
    Bounds, FONT, PlotError, RenderReport, Rgb, check_size, fmt_tick, padded_range, palette,
    render_err, save_atomic,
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

/// Where the legend goes (or none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right corner of the plotting area.
    #[default]
    UpperRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower right corner.
    LowerRight,
    /// Lower left corner.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// One data series of a [`LinePlot`].
#[derive(Debug, Clone)]
pub struct Series {
    label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    band: Option<Vec<f64>>,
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
            color: None,
            style: LineStyle::Solid,
            width: 2,
        }
    }

    /// Colour; by default the plot's palette colour for the series index.
    pub fn color(mut self, c: Rgb) -> Self {
        self.color = Some(c);
        self
    }

    /// Line style.
    pub fn style(mut self, s: LineStyle) -> Self {
        self.style = s;
        self
    }

    /// Symmetric error band y ± err (same length as y), drawn filled and translucent.
    pub fn band(mut self, err: impl Into<Vec<f64>>) -> Self {
        self.band = Some(err.into());
        self
    }

    /// Line width (or marker radius for [`LineStyle::Points`]) in pixels.
    pub fn width(mut self, w: u32) -> Self {
        self.width = w.max(1);
        self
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
    title: String,
    x_label: String,
    y_label: String,
    log_x: bool,
    log_y: bool,
    series: Vec<Series>,
    hlines: Vec<RefLine>,
    vlines: Vec<RefLine>,
    size: (u32, u32),
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    legend: Legend,
}

const GREY: Rgb = Rgb(110, 110, 110);

impl LinePlot {
    /// An empty plot with a title; 900×600 px by default.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            size: (900, 600),
            x_range: None,
            y_range: None,
            legend: Legend::UpperRight,
        }
    }

    /// x-axis label; give the quantity and its unit, e.g. `"t·k_a"` or `"x [σ]"`.
    pub fn x_label(mut self, s: impl Into<String>) -> Self {
        self.x_label = s.into();
        self
    }

    /// y-axis label with unit.
    pub fn y_label(mut self, s: impl Into<String>) -> Self {
        self.y_label = s.into();
        self
    }

    /// Logarithmic x axis (points with x ≤ 0 are skipped).
    pub fn log_x(mut self, on: bool) -> Self {
        self.log_x = on;
        self
    }

    /// Logarithmic y axis (points with y ≤ 0 are skipped; band edges ≤ 0 are clipped).
    pub fn log_y(mut self, on: bool) -> Self {
        self.log_y = on;
        self
    }

    /// Image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Fixed x range instead of the data range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixed y range instead of the data range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Legend placement.
    pub fn legend(mut self, l: Legend) -> Self {
        self.legend = l;
        self
    }

    /// Adds a series.
    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a grey dashed horizontal reference line at `y`.
    pub fn hline(mut self, y: f64, label: Option<&str>) -> Self {
        self.hlines.push(RefLine {
            value: y,
            label: label.map(str::to_string),
            color: GREY,
        });
        self
    }

    /// Adds a grey dashed vertical reference line at `x`.
    pub fn vline(mut self, x: f64, label: Option<&str>) -> Self {
        self.vlines.push(RefLine {
            value: x,
            label: label.map(str::to_string),
            color: GREY,
        });
        self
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
        let mut skipped = 0;
        save_atomic(path.as_ref(), self.size, |root| {
            skipped = self.draw_prepared(&prepared, root)?;
            Ok(())
        })?;
        Ok(RenderReport {
            width: self.size.0,
            height: self.size.1,
            skipped_points: skipped,
        })
    }

    /// Validates data and computes the drawable points and axis ranges.
    fn prepare(&self) -> Result<Prepared, PlotError> {
        if self.series.is_empty() {
            return Err(PlotError::Empty(format!(
                "line plot '{}' has no series",
                self.title
            )));
        }
        let mut out = Vec::with_capacity(self.series.len());
        let mut skipped = 0usize;
        let mut total = 0usize;
        let (mut xb, mut yb) = (Bounds::new(), Bounds::new());
        for (i, s) in self.series.iter().enumerate() {
            let what = format!("series '{}' (#{i}) of '{}'", s.label, self.title);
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
                    if !self.log_y || y - e > 0.0 {
                        yb.add(y - e);
                    } else {
                        yb.add(y);
                    }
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
                what: format!("line plot '{}' ({total} points)", self.title),
                skipped,
            });
        }
        for l in &self.hlines {
            if l.value.is_finite() && (!self.log_y || l.value > 0.0) {
                yb.add(l.value);
            }
        }
        for l in &self.vlines {
            if l.value.is_finite() && (!self.log_x || l.value > 0.0) {
                xb.add(l.value);
            }
        }
        let x_range = match self.x_range {
            Some(r) => check_range(r, self.log_x, "x")?,
            None => padded_range(xb.lo, xb.hi, self.log_x),
        };
        let y_range = match self.y_range {
            Some(r) => check_range(r, self.log_y, "y")?,
            None => padded_range(yb.lo, yb.hi, self.log_y),
        };
        Ok(Prepared {
            segments: out,
            x_range,
            y_range,
            skipped,
        })
    }

    fn draw_prepared<DB: DrawingBackend>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<usize, PlotError> {
        let (x0, x1) = p.x_range;
        let (y0, y1) = p.y_range;
        match (self.log_x, self.log_y) {
            (false, false) => self.draw_in(p, area, x0..x1, y0..y1)?,
            (true, false) => self.draw_in(p, area, (x0..x1).log_scale(), y0..y1)?,
            (false, true) => self.draw_in(p, area, x0..x1, (y0..y1).log_scale())?,
            (true, true) => self.draw_in(p, area, (x0..x1).log_scale(), (y0..y1).log_scale())?,
        }
        Ok(p.skipped)
    }

    fn draw_in<DB, X, Y>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
        xs: X,
        ys: Y,
    ) -> Result<(), PlotError>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let (w, h) = area.dim_in_pixel();
        let big = (w.min(h) as f64 / 600.0).clamp(0.6, 2.0);
        let fs = |base: f64| (base * big).round() as i32;
        let xspan = p.x_range.1 - p.x_range.0;
        let yspan = p.y_range.1 - p.y_range.0;
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, (FONT, fs(22.0)))
            .margin(fs(12.0))
            .x_label_area_size(fs(50.0))
            .y_label_area_size(fs(75.0))
            .build_cartesian_2d(xs, ys)
            .map_err(render_err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&|v| fmt_tick(*v, xspan))
            .y_label_formatter(&|v| fmt_tick(*v, yspan))
            .label_style((FONT, fs(15.0)))
            .axis_desc_style((FONT, fs(17.0)))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(render_err)?;

        let (x0, x1) = p.x_range;
        let (y0, y1) = p.y_range;
        let mut any_label = false;

        // Bands first so lines stay visible on top.
        for (i, s) in self.series.iter().enumerate() {
            if s.band.is_none() {
                continue;
            }
            let c = s.color.unwrap_or_else(|| palette(i)).to_plotters();
            for seg in &p.segments[i] {
                if seg.len() < 2 {
                    continue;
                }
                let mut poly: Vec<(f64, f64)> =
                    seg.iter().map(|&(x, y, e)| (x, (y + e).min(y1))).collect();
                poly.extend(seg.iter().rev().map(|&(x, y, e)| {
                    let lo = y - e;
                    let lo = if self.log_y && lo <= 0.0 { y0 } else { lo };
                    (x, lo.max(y0))
                }));
                chart
                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.22).filled())))
                    .map_err(render_err)?;
            }
        }

        for (i, s) in self.series.iter().enumerate() {
            let c = s.color.unwrap_or_else(|| palette(i)).to_plotters();
            let style = c.stroke_width(s.width);
            let mut labelled = s.label.is_empty();
            for seg in &p.segments[i] {
                let pts: Vec<(f64, f64)> = seg.iter().map(|&(x, y, _)| (x, y)).collect();
                let anno = match s.style {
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
                if !labelled {
                    labelled = true;
                    any_label = true;
                    let (st, ls, len) = (style, s.style, fs(24.0));
                    anno.label(s.label.as_str())
                        .legend(move |(x, y)| legend_glyph(ls, st, x, y, len));
                }
            }
        }

        for (lines, horizontal) in [(&self.hlines, true), (&self.vlines, false)] {
            for l in lines {
                let ok = l.value.is_finite()
                    && (if horizontal { !self.log_y } else { !self.log_x } || l.value > 0.0);
                if !ok {
                    continue;
                }
                let pts = if horizontal {
                    vec![(x0, l.value), (x1, l.value)]
                } else {
                    vec![(l.value, y0), (l.value, y1)]
                };
                let style = l.color.to_plotters().stroke_width(1);
                let anno = chart
                    .draw_series(DashedLineSeries::new(pts, fs(5.0), fs(5.0), style))
                    .map_err(render_err)?;
                if let Some(lbl) = &l.label {
                    any_label = true;
                    let len = fs(24.0);
                    anno.label(lbl.as_str())
                        .legend(move |(x, y)| legend_glyph(LineStyle::Dashed, style, x, y, len));
                }
            }
        }

        let pos = match self.legend {
            Legend::UpperRight => Some(SeriesLabelPosition::UpperRight),
            Legend::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
            Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
            Legend::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
            Legend::Hidden => None,
        };
        if let Some(pos) = pos
            && any_label
        {
            chart
                .configure_series_labels()
                .position(pos)
                .label_font((FONT, fs(15.0)))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(160, 160, 160))
                .draw()
                .map_err(render_err)?;
        }
        Ok(())
    }
}

/// The little sample drawn in the legend, matching the series style.
fn legend_glyph<DB: DrawingBackend>(
    ls: LineStyle,
    style: ShapeStyle,
    x: i32,
    y: i32,
    len: i32,
) -> DynElement<'static, DB, (i32, i32)> {
    match ls {
        LineStyle::Solid => PathElement::new(vec![(x, y), (x + len, y)], style).into_dyn(),
        LineStyle::Dashed => {
            DashedPathElement::new(vec![(x, y), (x + len, y)], 6, 4, style).into_dyn()
        }
        LineStyle::Dotted => {
            DashedPathElement::new(vec![(x, y), (x + len, y)], 2, 3, style).into_dyn()
        }
        LineStyle::Points => Circle::new((x + len / 2, y), 3, style.filled()).into_dyn(),
    }
}

struct Prepared {
    /// Per series, the runs of drawable (x, y, err) points.
    segments: Vec<Vec<Vec<(f64, f64, f64)>>>,
    x_range: (f64, f64),
    y_range: (f64, f64),
    skipped: usize,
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
    let mut skipped = 0;
    save_atomic(path.as_ref(), size, |root| {
        let areas = root.split_evenly((rows, cols));
        for ((plot, p), area) in plots.iter().zip(&prepared).zip(areas.iter()) {
            skipped += plot.draw_prepared(p, area)?;
        }
        Ok(())
    })?;
    Ok(RenderReport {
        width: size.0,
        height: size.1,
        skipped_points: skipped,
    })
}
