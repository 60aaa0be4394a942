//! Line plots: profiles and time series with error bands, reference lines and log axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::{
    Bounds, FONT, PlotError, RenderReport, Rgb, Title, check_size, draw_title, ensure_font,
    fmt_tick, layout_title, padded_range, palette, render_err, save_atomic, scaled_px, text_width,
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
    /// The first corner the data leave free (upper right, upper left, lower right, lower
    /// left); when none is free and the y range is not fixed, headroom is added above the
    /// data so the legend never covers it. Scatter plots treat it as upper right.
    #[default]
    Best,
    /// Upper right corner of the plotting area.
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
            legend: Legend::Best,
        }
    }

    /// The title as it will be drawn: wrapped into lines that fit the image width.
    pub fn title_lines(&self) -> Vec<String> {
        layout_title(&self.title, self.size.0, scaled_px(self.size, 22.0)).lines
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

    /// How the figure will be laid out: the title's lines, the axis ranges and where the
    /// legend goes, computed exactly as [`LinePlot::save_png`] draws it (for checks).
    pub fn layout(&self) -> Result<Layout, PlotError> {
        let p = self.prepare()?;
        ensure_font()?;
        check_size(self.size)?;
        let mut buf = vec![0u8; self.size.0 as usize * self.size.1 as usize * 3];
        let root = BitMapBackend::with_buffer(&mut buf, self.size).into_drawing_area();
        let plan = self.plan(&p, &root)?;
        Ok(plan.public())
    }

    /// Chart geometry shared by the layout probe and the drawing, so both see one plot area.
    fn builder<'a, 'b, DB: DrawingBackend>(
        area: &'a DrawingArea<DB, Shift>,
        fs: &dyn Fn(f64) -> i32,
    ) -> ChartBuilder<'a, 'b, DB> {
        let mut b = ChartBuilder::on(area);
        // A wider right margin keeps the last x tick label (centred on the edge) inside.
        b.margin(fs(12.0))
            .margin_right(fs(30.0))
            .x_label_area_size(fs(50.0))
            .y_label_area_size(fs(75.0));
        b
    }

    fn entries(&self, p: &Prepared) -> Vec<Entry> {
        let mut e = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            if s.label.is_empty() || p.segments[i].is_empty() {
                continue;
            }
            e.push(Entry {
                label: s.label.clone(),
                style: s.style,
                color: s.color.unwrap_or_else(|| palette(i)),
                width: s.width,
            });
        }
        for (lines, log) in [(&self.hlines, self.log_y), (&self.vlines, self.log_x)] {
            for l in lines {
                if let Some(lbl) = &l.label
                    && l.value.is_finite()
                    && (!log || l.value > 0.0)
                {
                    e.push(Entry {
                        label: lbl.clone(),
                        style: LineStyle::Dashed,
                        color: l.color,
                        width: 1,
                    });
                }
            }
        }
        e
    }

    /// The data (series, markers, error bands) and the reference lines, in pixels.
    fn obstacles(&self, p: &Prepared, m: &Map) -> (Vec<Shape>, Vec<Shape>) {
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
        let mut refs = Vec::new();
        for l in &self.hlines {
            if l.value.is_finite() && (!self.log_y || l.value > 0.0) {
                refs.push(Shape::Seg(
                    m.to_px(m.xr.0, l.value),
                    m.to_px(m.xr.1, l.value),
                ));
            }
        }
        for l in &self.vlines {
            if l.value.is_finite() && (!self.log_x || l.value > 0.0) {
                refs.push(Shape::Seg(
                    m.to_px(l.value, m.yr.0),
                    m.to_px(l.value, m.yr.1),
                ));
            }
        }
        (data, refs)
    }

    /// Title lines, final axis ranges and the legend box. With [`Legend::Best`] the legend goes
    /// into the first corner (upper right, upper left, lower right, lower left) that no data
    /// and no reference line crosses, else one no data crosses; when every corner holds data
    /// and the y range is free, the y axis gets headroom above the data for the legend.
    fn plan<DB: DrawingBackend>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<Plan, PlotError> {
        let (w, h) = area.dim_in_pixel();
        let big = (w.min(h) as f64 / 600.0).clamp(0.6, 2.0);
        let fs = move |base: f64| (base * big).round() as i32;
        let title = layout_title(&self.title, w, fs(22.0) as u32);
        let body = area.split_vertically(title.height).1;
        let probe = Self::builder(&body, &fs)
            .build_cartesian_2d(0f64..1f64, 0f64..1f64)
            .map_err(render_err)?;
        let (pxr, pyr) = probe.plotting_area().get_pixel_range();
        let mut plan = Plan {
            title,
            x_range: p.x_range,
            y_range: p.y_range,
            legend: None,
        };
        let entries = self.entries(p);
        if entries.is_empty() || self.legend == Legend::Hidden {
            return Ok(plan);
        }
        let font_px = fs(15.0).max(6) as u32;
        let text_w = entries
            .iter()
            .map(|e| text_width(&e.label, font_px).unwrap_or(0))
            .max()
            .unwrap_or(0) as i32;
        let (pad, glyph, gap, inset) = (fs(8.0), fs(24.0), fs(8.0), fs(8.0));
        let row_h = (font_px as f64 * 1.45).round() as i32;
        let bw = pad + glyph + gap + text_w + pad;
        let bh = 2 * pad + row_h * entries.len() as i32;
        let rect = |c: Legend| -> Rect {
            let (l, r, t, b) = (pxr.start, pxr.end, pyr.start, pyr.end);
            let x0 = match c {
                Legend::UpperLeft | Legend::LowerLeft => l + inset,
                _ => r - inset - bw,
            };
            let y0 = match c {
                Legend::LowerLeft | Legend::LowerRight => b - inset - bh,
                _ => t + inset,
            };
            Rect {
                x0: x0 as f64,
                y0: y0 as f64,
                x1: (x0 + bw) as f64,
                y1: (y0 + bh) as f64,
            }
        };
        let corners: Vec<Legend> = match self.legend {
            Legend::Best => vec![
                Legend::UpperRight,
                Legend::UpperLeft,
                Legend::LowerRight,
                Legend::LowerLeft,
            ],
            c => vec![c],
        };
        let plot_h = (pyr.end - pyr.start).max(1) as f64;
        let mut chosen = None;
        for attempt in 0..2 {
            let m = Map::new(
                &pxr,
                &pyr,
                plan.x_range,
                plan.y_range,
                self.log_x,
                self.log_y,
            );
            let (data, refs) = self.obstacles(p, &m);
            let hits = |c: Legend, shapes: &[Shape]| {
                let r = rect(c).grown(2.0);
                shapes.iter().filter(|s| s.hits(&r)).count()
            };
            let free = corners
                .iter()
                .find(|&&c| hits(c, &data) == 0 && hits(c, &refs) == 0)
                .or_else(|| corners.iter().find(|&&c| hits(c, &data) == 0));
            if let Some(&c) = free {
                chosen = Some((c, false, m));
                break;
            }
            let q = (bh + 2 * inset + 4) as f64 / plot_h;
            if attempt == 0 && self.legend == Legend::Best && self.y_range.is_none() && q < 0.6 {
                let (y0, y1) = plan.y_range;
                plan.y_range = if self.log_y {
                    let (l0, l1) = (y0.log10(), y1.log10());
                    (y0, 10f64.powf(l0 + (l1 - l0) / (1.0 - q)))
                } else {
                    (y0, y0 + (y1 - y0) / (1.0 - q))
                };
                continue;
            }
            let c = *corners
                .iter()
                .min_by_key(|&&c| hits(c, &data))
                .expect("at least one corner");
            chosen = Some((c, true, m));
            break;
        }
        let (corner, covers, m) = chosen.expect("a corner is always chosen");
        plan.legend = Some(LegendPlan {
            corner,
            rect: rect(corner),
            covers_data: covers,
            data_box: m.rect_to_data(&rect(corner)),
            entries,
            font_px,
            row_h,
            pad,
            glyph,
            gap,
        });
        Ok(plan)
    }

    fn draw_prepared<DB: DrawingBackend>(
        &self,
        p: &Prepared,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<usize, PlotError> {
        let plan = self.plan(p, area)?;
        let (x0, x1) = plan.x_range;
        let (y0, y1) = plan.y_range;
        match (self.log_x, self.log_y) {
            (false, false) => self.draw_in(p, &plan, area, x0..x1, y0..y1)?,
            (true, false) => self.draw_in(p, &plan, area, (x0..x1).log_scale(), y0..y1)?,
            (false, true) => self.draw_in(p, &plan, area, x0..x1, (y0..y1).log_scale())?,
            (true, true) => {
                self.draw_in(p, &plan, area, (x0..x1).log_scale(), (y0..y1).log_scale())?
            }
        }
        Ok(p.skipped)
    }

    fn draw_in<DB, X, Y>(
        &self,
        p: &Prepared,
        plan: &Plan,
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
        let fs = move |base: f64| (base * big).round() as i32;
        let (x0, x1) = plan.x_range;
        let (y0, y1) = plan.y_range;
        let xspan = x1 - x0;
        let yspan = y1 - y0;
        let body = draw_title(area, &plan.title)?;
        let mut chart = Self::builder(&body, &fs)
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

        // Bands first so lines stay visible on top.
        for (i, s) in self.series.iter().enumerate() {
            if s.band.is_none() {
                continue;
            }
            if s.bars {
                let c = s.color.unwrap_or_else(|| palette(i)).to_plotters();
                for seg in &p.segments[i] {
                    for &(x, y, e) in seg {
                        let lo = y - e;
                        let lo = if self.log_y && lo <= 0.0 {
                            y0
                        } else {
                            lo.max(y0)
                        };
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(x, lo), (x, (y + e).min(y1))],
                                c.stroke_width(s.width.max(1)),
                            )))
                            .map_err(render_err)?;
                    }
                }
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
                chart
                    .draw_series(DashedLineSeries::new(pts, fs(5.0), fs(5.0), style))
                    .map_err(render_err)?;
            }
        }

        if let Some(lg) = &plan.legend {
            draw_legend(area, lg)?;
        }
        Ok(())
    }
}

/// Draws the legend box of a plan onto `area` (the rectangle is in backend pixels).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lg: &LegendPlan,
) -> Result<(), PlotError> {
    let (bx, by) = area.get_base_pixel();
    let r = &lg.rect;
    let (x0, y0, x1, y1) = (
        r.x0 as i32 - bx,
        r.y0 as i32 - by,
        r.x1 as i32 - bx,
        r.y1 as i32 - by,
    );
    area.draw(&Rectangle::new(
        [(x0, y0), (x1, y1)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(render_err)?;
    area.draw(&Rectangle::new(
        [(x0, y0), (x1, y1)],
        RGBColor(160, 160, 160).stroke_width(1),
    ))
    .map_err(render_err)?;
    let text = TextStyle::from((FONT, lg.font_px as f64).into_font())
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (k, e) in lg.entries.iter().enumerate() {
        let y = y0 + lg.pad + k as i32 * lg.row_h + lg.row_h / 2;
        let style = e.color.to_plotters().stroke_width(e.width);
        area.draw(&legend_glyph::<DB>(
            e.style,
            style,
            x0 + lg.pad,
            y,
            lg.glyph,
        ))
        .map_err(render_err)?;
        area.draw_text(&e.label, &text, (x0 + lg.pad + lg.glyph + lg.gap, y))
            .map_err(render_err)?;
    }
    Ok(())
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

/// Where the legend of a [`LinePlot`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegendBox {
    /// The corner it sits in.
    pub corner: Legend,
    /// Its extent along x in data units.
    pub x: (f64, f64),
    /// Its extent along y in data units.
    pub y: (f64, f64),
    /// True when no placement kept it off the data (only with a fixed y range or an
    /// explicitly chosen corner).
    pub covers_data: bool,
}

struct Entry {
    label: String,
    style: LineStyle,
    color: Rgb,
    width: u32,
}

struct LegendPlan {
    corner: Legend,
    rect: Rect,
    covers_data: bool,
    data_box: ((f64, f64), (f64, f64)),
    entries: Vec<Entry>,
    font_px: u32,
    row_h: i32,
    pad: i32,
    glyph: i32,
    gap: i32,
}

struct Plan {
    title: Title,
    x_range: (f64, f64),
    y_range: (f64, f64),
    legend: Option<LegendPlan>,
}

impl Plan {
    fn public(&self) -> Layout {
        Layout {
            title_lines: self.title.lines.clone(),
            x_range: self.x_range,
            y_range: self.y_range,
            legend: self.legend.as_ref().map(|l| LegendBox {
                corner: l.corner,
                x: l.data_box.0,
                y: l.data_box.1,
                covers_data: l.covers_data,
            }),
        }
    }
}

/// A rectangle in backend pixels (y down).
#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn grown(self, d: f64) -> Self {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }
}

/// Something drawn, in backend pixels: a line segment, a marker, a filled polygon (band).
enum Shape {
    Seg((f64, f64), (f64, f64)),
    Dot((f64, f64), f64),
    Poly(Vec<(f64, f64)>),
}

impl Shape {
    fn hits(&self, r: &Rect) -> bool {
        match self {
            Shape::Seg(a, b) => segment_hits(*a, *b, r),
            Shape::Dot(c, rad) => r.grown(*rad).contains(*c),
            Shape::Poly(pts) => {
                let n = pts.len();
                (0..n).any(|k| segment_hits(pts[k], pts[(k + 1) % n], r))
                    || point_in_polygon((0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1)), pts)
            }
        }
    }
}

/// Whether the segment a–b meets the rectangle (Liang–Barsky clipping).
fn segment_hits(a: (f64, f64), b: (f64, f64), r: &Rect) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return false;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

fn point_in_polygon(p: (f64, f64), poly: &[(f64, f64)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Data ↔ backend pixels for the plotting area, linear or logarithmic per axis.
struct Map {
    px: (f64, f64),
    py: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
    log_x: bool,
    log_y: bool,
}

impl Map {
    fn new(
        px: &std::ops::Range<i32>,
        py: &std::ops::Range<i32>,
        xr: (f64, f64),
        yr: (f64, f64),
        log_x: bool,
        log_y: bool,
    ) -> Self {
        Map {
            px: (px.start as f64, (px.end - 1) as f64),
            py: (py.start as f64, (py.end - 1) as f64),
            xr,
            yr,
            log_x,
            log_y,
        }
    }
    fn frac(v: f64, r: (f64, f64), log: bool) -> f64 {
        if log {
            (v.log10() - r.0.log10()) / (r.1.log10() - r.0.log10())
        } else {
            (v - r.0) / (r.1 - r.0)
        }
    }
    fn unfrac(f: f64, r: (f64, f64), log: bool) -> f64 {
        if log {
            10f64.powf(r.0.log10() + f * (r.1.log10() - r.0.log10()))
        } else {
            r.0 + f * (r.1 - r.0)
        }
    }
    fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = Self::frac(x, self.xr, self.log_x);
        let fy = Self::frac(y, self.yr, self.log_y);
        (
            self.px.0 + fx * (self.px.1 - self.px.0),
            self.py.1 - fy * (self.py.1 - self.py.0),
        )
    }
    fn rect_to_data(&self, r: &Rect) -> ((f64, f64), (f64, f64)) {
        let fx = |p: f64| (p - self.px.0) / (self.px.1 - self.px.0);
        let fy = |p: f64| (self.py.1 - p) / (self.py.1 - self.py.0);
        (
            (
                Self::unfrac(fx(r.x0), self.xr, self.log_x),
                Self::unfrac(fx(r.x1), self.xr, self.log_x),
            ),
            (
                Self::unfrac(fy(r.y1), self.yr, self.log_y),
                Self::unfrac(fy(r.y0), self.yr, self.log_y),
            ),
        )
    }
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
