//! Scatter plots: colony snapshots coloured by a scalar, and categorical maps (phase diagrams).

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::line::Legend;
use crate::{
    Bounds, FONT, PlotError, RenderReport, Rgb, check_size, draw_title, ensure_font, fmt_tick,
    layout_title, padded_range, palette, render_err, save_atomic, scaled_px,
};

/// Maps a scalar to a colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Perceptually uniform dark-blue → green → yellow (matplotlib's viridis, interpolated).
    #[default]
    Viridis,
    /// Blue (negative) → near-white (0) → red (positive), always centred at 0 so tension and
    /// pressure read at a glance.
    Diverging,
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 82, 139),
    (44, 114, 142),
    (33, 145, 140),
    (40, 174, 128),
    (94, 201, 98),
    (173, 220, 48),
    (253, 231, 37),
];

const DIVERGING: [(u8, u8, u8); 3] = [(59, 76, 192), (238, 238, 238), (180, 4, 38)];

impl ColorMap {
    /// Colour at `t` in [0, 1] (clamped; NaN maps to the low end).
    pub fn at(self, t: f64) -> Rgb {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let table: &[(u8, u8, u8)] = match self {
            ColorMap::Viridis => &VIRIDIS,
            ColorMap::Diverging => &DIVERGING,
        };
        let n = table.len() - 1;
        let pos = t * n as f64;
        let i = (pos.floor() as usize).min(n - 1);
        let f = pos - i as f64;
        let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
        let (a, b) = (table[i], table[i + 1]);
        Rgb(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
    }

    /// The value range the colours span: as given, except that the diverging map is made
    /// symmetric about 0.
    fn span(self, lo: f64, hi: f64) -> (f64, f64) {
        match self {
            ColorMap::Viridis => {
                if hi > lo {
                    (lo, hi)
                } else {
                    padded_range(lo, hi, false)
                }
            }
            ColorMap::Diverging => {
                let m = lo.abs().max(hi.abs());
                let m = if m > 0.0 { m } else { 1.0 };
                (-m, m)
            }
        }
    }
}

/// A snapshot: points coloured by a scalar, with a colour bar and equal aspect ratio.
///
/// Marker radius is in data units (e.g. 0.5σ draws particles at their size).
#[derive(Debug, Clone)]
pub struct ScatterPlot {
    title: String,
    x_label: String,
    y_label: String,
    x: Vec<f64>,
    y: Vec<f64>,
    c: Vec<f64>,
    radius: f64,
    cmap: ColorMap,
    value_label: String,
    value_range: Option<(f64, f64)>,
    size: (u32, u32),
    view: Option<((f64, f64), (f64, f64))>,
}

impl ScatterPlot {
    /// An empty snapshot; 900×800 px, viridis, radius 0.5 by default.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "x [σ]".to_string(),
            y_label: "y [σ]".to_string(),
            x: Vec::new(),
            y: Vec::new(),
            c: Vec::new(),
            radius: 0.5,
            cmap: ColorMap::Viridis,
            value_label: String::new(),
            value_range: None,
            size: (900, 800),
            view: None,
        }
    }

    /// Axis labels.
    pub fn labels(mut self, x: impl Into<String>, y: impl Into<String>) -> Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self
    }

    /// The points and the scalar each is coloured by (three equal-length arrays).
    pub fn points(
        mut self,
        x: impl Into<Vec<f64>>,
        y: impl Into<Vec<f64>>,
        value: impl Into<Vec<f64>>,
    ) -> Self {
        self.x = x.into();
        self.y = y.into();
        self.c = value.into();
        self
    }

    /// Marker radius in data units.
    pub fn radius(mut self, r: f64) -> Self {
        self.radius = r;
        self
    }

    /// Colour map.
    pub fn color_map(mut self, m: ColorMap) -> Self {
        self.cmap = m;
        self
    }

    /// Colour-bar label (quantity and unit, e.g. "P [ε/σ²]").
    pub fn value_label(mut self, s: impl Into<String>) -> Self {
        self.value_label = s.into();
        self
    }

    /// Fixed colour range (for comparable frames); the diverging map widens it to ±max|·|.
    pub fn value_range(mut self, lo: f64, hi: f64) -> Self {
        self.value_range = Some((lo, hi));
        self
    }

    /// Image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Fixed view window instead of the data extent (the aspect is still made equal).
    pub fn view(mut self, x: (f64, f64), y: (f64, f64)) -> Self {
        self.view = Some((x, y));
        self
    }

    /// The title as it will be drawn: wrapped into lines that fit the image width.
    pub fn title_lines(&self) -> Vec<String> {
        layout_title(&self.title, self.size.0, scaled_px(self.size, 22.0)).lines
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport, PlotError> {
        let p = self.prepare(false)?;
        save_atomic(path.as_ref(), self.size, |root| self.draw(root, &p))?;
        Ok(self.report(&p))
    }

    /// Renders into memory: `width × height × 3` bytes of RGB, row by row (movie frames).
    ///
    /// Unlike [`ScatterPlot::save_png`], a plot without points is drawn (axes and colour
    /// bar only) when both the view and the colour range are fixed: a movie's frame after
    /// the colony died out.
    pub fn render_rgb(&self) -> Result<(Vec<u8>, RenderReport), PlotError> {
        ensure_font()?;
        check_size(self.size)?;
        let p = self.prepare(self.view.is_some() && self.value_range.is_some())?;
        let mut buf = vec![255u8; self.size.0 as usize * self.size.1 as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, self.size).into_drawing_area();
            root.fill(&WHITE).map_err(render_err)?;
            self.draw(&root, &p)?;
            root.present().map_err(render_err)?;
        }
        Ok((buf, self.report(&p)))
    }

    fn report(&self, p: &PreparedScatter) -> RenderReport {
        RenderReport {
            width: self.size.0,
            height: self.size.1,
            skipped_points: p.skipped,
        }
    }

    /// Checks the inputs and works out the drawable points, the colour span and the view.
    fn prepare(&self, allow_empty: bool) -> Result<PreparedScatter, PlotError> {
        if self.x.is_empty() && !allow_empty {
            return Err(PlotError::Empty(format!(
                "scatter plot '{}' has no points",
                self.title
            )));
        }
        if self.x.len() != self.y.len() || self.x.len() != self.c.len() {
            return Err(PlotError::LengthMismatch {
                what: format!("scatter plot '{}'", self.title),
                detail: format!(
                    "x has {}, y has {}, values have {}",
                    self.x.len(),
                    self.y.len(),
                    self.c.len()
                ),
            });
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(PlotError::InvalidArgument(format!(
                "marker radius {} must be finite and > 0",
                self.radius
            )));
        }
        let pts: Vec<(f64, f64, f64)> = (0..self.x.len())
            .map(|i| (self.x[i], self.y[i], self.c[i]))
            .filter(|(x, y, c)| x.is_finite() && y.is_finite() && c.is_finite())
            .collect();
        let skipped = self.x.len() - pts.len();
        if pts.is_empty() && !(allow_empty && skipped == 0) {
            return Err(PlotError::NoFiniteData {
                what: format!("scatter plot '{}'", self.title),
                skipped,
            });
        }
        let (mut xb, mut yb, mut cb) = (Bounds::new(), Bounds::new(), Bounds::new());
        for &(x, y, c) in &pts {
            xb.add(x - self.radius);
            xb.add(x + self.radius);
            yb.add(y - self.radius);
            yb.add(y + self.radius);
            cb.add(c);
        }
        let (clo, chi) = match self.value_range {
            Some((lo, hi)) if lo.is_finite() && hi.is_finite() && hi > lo => (lo, hi),
            Some((lo, hi)) => {
                return Err(PlotError::InvalidArgument(format!(
                    "colour range ({lo}, {hi}) must be finite with hi > lo"
                )));
            }
            None => (cb.lo, cb.hi),
        };
        let (clo, chi) = self.cmap.span(clo, chi);
        let bounds = match self.view {
            Some(v) => view_bounds(v)?,
            None => (
                padded_range(xb.lo, xb.hi, false),
                padded_range(yb.lo, yb.hi, false),
            ),
        };
        Ok(PreparedScatter {
            pts,
            skipped,
            clo,
            chi,
            bounds,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        p: &PreparedScatter,
    ) -> Result<(), PlotError> {
        let (clo, chi) = (p.clo, p.chi);
        let (w, _) = root.dim_in_pixel();
        let fs = font_scale(root);
        let bar_w = (fs(115.0) as u32).min(w / 3);
        let title = layout_title(&self.title, w, fs(22.0) as u32);
        let area = draw_title(root, &title)?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - bar_w);
        let mut chart = build_axes(&main, p.bounds, true, &self.x_label, &self.y_label)?;
        let r_px = radius_px(&chart, self.radius);
        let cmap = self.cmap;
        chart
            .draw_series(p.pts.iter().map(|&(x, y, c)| {
                let t = (c - clo) / (chi - clo);
                Circle::new((x, y), r_px, cmap.at(t).to_plotters().filled())
            }))
            .map_err(render_err)?;
        draw_colorbar(&bar, &fs, cmap, clo, chi, &self.value_label)?;
        Ok(())
    }
}

/// What [`ScatterPlot::prepare`] worked out for drawing.
struct PreparedScatter {
    pts: Vec<(f64, f64, f64)>,
    skipped: usize,
    clo: f64,
    chi: f64,
    bounds: Bounds2,
}

/// How categorical markers are sized.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    /// Fixed radius in pixels (phase diagrams).
    Pixels(u32),
    /// Radius in data units (cell snapshots coloured by cluster, say).
    DataRadius(f64),
}

/// One category of a [`CategoricalPlot`]: a label, its colour, its points.
#[derive(Debug, Clone)]
pub struct Category {
    /// Legend label (e.g. "I finite").
    pub label: String,
    /// Colour; palette colour of the category index when `None`.
    pub color: Option<Rgb>,
    /// x coordinates.
    pub x: Vec<f64>,
    /// y coordinates.
    pub y: Vec<f64>,
}

/// Points coloured by category with a legend; e.g. a phase diagram over (G*, v0*).
///
/// An empty category still appears in the legend, so the same phases read the same way
/// across figures.
#[derive(Debug, Clone)]
pub struct CategoricalPlot {
    title: String,
    x_label: String,
    y_label: String,
    cats: Vec<Category>,
    marker: Marker,
    equal_aspect: bool,
    size: (u32, u32),
    legend: Legend,
    view: Option<((f64, f64), (f64, f64))>,
    curves: Vec<Curve>,
}

/// A line drawn over a categorical plot (e.g. a contour on a phase diagram): polylines in
/// data units, one legend entry.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub color: Rgb,
    pub dashed: bool,
    pub lines: Vec<Vec<(f64, f64)>>,
}

impl CategoricalPlot {
    /// Adds a curve drawn over the points (it does not widen the axes).
    pub fn curve(mut self, c: Curve) -> Self {
        self.curves.push(c);
        self
    }

    /// An empty plot; 900×700 px, 6 px markers, free aspect by default.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: String::new(),
            y_label: String::new(),
            cats: Vec::new(),
            marker: Marker::Pixels(6),
            equal_aspect: false,
            size: (900, 700),
            legend: Legend::UpperRight,
            view: None,
            curves: Vec::new(),
        }
    }

    /// Axis labels.
    pub fn labels(mut self, x: impl Into<String>, y: impl Into<String>) -> Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self
    }

    /// Adds a category with the next palette colour.
    pub fn category(
        mut self,
        label: impl Into<String>,
        x: impl Into<Vec<f64>>,
        y: impl Into<Vec<f64>>,
    ) -> Self {
        self.cats.push(Category {
            label: label.into(),
            color: None,
            x: x.into(),
            y: y.into(),
        });
        self
    }

    /// Adds a fully specified category (own colour).
    pub fn category_with(mut self, c: Category) -> Self {
        self.cats.push(c);
        self
    }

    /// Marker size.
    pub fn marker(mut self, m: Marker) -> Self {
        self.marker = m;
        self
    }

    /// Equal data units per pixel on both axes (for spatial maps).
    pub fn equal_aspect(mut self, on: bool) -> Self {
        self.equal_aspect = on;
        self
    }

    /// Legend placement.
    pub fn legend(mut self, l: Legend) -> Self {
        self.legend = l;
        self
    }

    /// Image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Fixed view window instead of the data extent.
    pub fn view(mut self, x: (f64, f64), y: (f64, f64)) -> Self {
        self.view = Some((x, y));
        self
    }

    /// The title as it will be drawn: wrapped into lines that fit the image width.
    pub fn title_lines(&self) -> Vec<String> {
        layout_title(&self.title, self.size.0, scaled_px(self.size, 22.0)).lines
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport, PlotError> {
        if self.cats.is_empty() {
            return Err(PlotError::Empty(format!(
                "categorical plot '{}' has no categories",
                self.title
            )));
        }
        if let Marker::DataRadius(r) = self.marker
            && !(r.is_finite() && r > 0.0)
        {
            return Err(PlotError::InvalidArgument(format!(
                "marker radius {r} must be finite and > 0"
            )));
        }
        let pad_r = match self.marker {
            Marker::DataRadius(r) => r,
            Marker::Pixels(_) => 0.0,
        };
        let (mut xb, mut yb) = (Bounds::new(), Bounds::new());
        let mut skipped = 0;
        let mut total = 0;
        let mut cats: Vec<Vec<(f64, f64)>> = Vec::with_capacity(self.cats.len());
        for c in &self.cats {
            if c.x.len() != c.y.len() {
                return Err(PlotError::LengthMismatch {
                    what: format!("category '{}' of '{}'", c.label, self.title),
                    detail: format!("x has {}, y has {}", c.x.len(), c.y.len()),
                });
            }
            total += c.x.len();
            let pts: Vec<(f64, f64)> =
                c.x.iter()
                    .zip(&c.y)
                    .map(|(&x, &y)| (x, y))
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .collect();
            skipped += c.x.len() - pts.len();
            for &(x, y) in &pts {
                xb.add(x - pad_r);
                xb.add(x + pad_r);
                yb.add(y - pad_r);
                yb.add(y + pad_r);
            }
            cats.push(pts);
        }
        if total == 0 {
            return Err(PlotError::Empty(format!(
                "categorical plot '{}' has no points",
                self.title
            )));
        }
        if !xb.is_set() {
            return Err(PlotError::NoFiniteData {
                what: format!("categorical plot '{}'", self.title),
                skipped,
            });
        }
        let bounds = match self.view {
            Some(v) => view_bounds(v)?,
            None => (
                padded_range(xb.lo, xb.hi, false),
                padded_range(yb.lo, yb.hi, false),
            ),
        };
        save_atomic(path.as_ref(), self.size, |root| {
            let fs = font_scale(root);
            let title = layout_title(&self.title, root.dim_in_pixel().0, fs(22.0) as u32);
            let area = draw_title(root, &title)?;
            let mut chart = build_axes(
                &area,
                bounds,
                self.equal_aspect,
                &self.x_label,
                &self.y_label,
            )?;
            let r_px = match self.marker {
                Marker::Pixels(p) => p.max(1) as i32,
                Marker::DataRadius(r) => radius_px(&chart, r),
            };
            for (i, (c, pts)) in self.cats.iter().zip(&cats).enumerate() {
                let col = c.color.unwrap_or_else(|| palette(i)).to_plotters();
                chart
                    .draw_series(pts.iter().map(|&q| Circle::new(q, r_px, col.filled())))
                    .map_err(render_err)?
                    .label(c.label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 5, col.filled()));
            }
            for c in &self.curves {
                let col = c.color.to_plotters();
                let style = col.stroke_width(3);
                let mut labelled = false;
                for line in c.lines.iter().filter(|l| l.len() >= 2) {
                    let pts = line.clone();
                    let el = if c.dashed {
                        chart.draw_series(DashedLineSeries::new(pts, fs(9.0), fs(6.0), style))
                    } else {
                        chart.draw_series(LineSeries::new(pts, style))
                    }
                    .map_err(render_err)?;
                    if !labelled {
                        el.label(c.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(3))
                        });
                        labelled = true;
                    }
                }
            }
            let pos = match self.legend {
                Legend::UpperRight | Legend::Best => Some(SeriesLabelPosition::UpperRight),
                Legend::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
                Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
                Legend::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
                Legend::Hidden => None,
            };
            if let Some(pos) = pos {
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
        })?;
        Ok(RenderReport {
            width: self.size.0,
            height: self.size.1,
            skipped_points: skipped,
        })
    }
}

type Bounds2 = ((f64, f64), (f64, f64));

fn view_bounds(v: Bounds2) -> Result<Bounds2, PlotError> {
    let ((x0, x1), (y0, y1)) = v;
    let ok = |a: f64, b: f64| a.is_finite() && b.is_finite() && b > a;
    if ok(x0, x1) && ok(y0, y1) {
        Ok(v)
    } else {
        Err(PlotError::InvalidArgument(format!(
            "view ({x0}, {x1}) × ({y0}, {y1}) must be finite with hi > lo"
        )))
    }
}

fn font_scale<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> impl Fn(f64) -> i32 {
    let (w, h) = area.dim_in_pixel();
    let big = (w.min(h) as f64 / 600.0).clamp(0.6, 2.0);
    move |base: f64| (base * big).round() as i32
}

/// Axis sizes used by both scatter kinds (fixed, so the plotting area is known in advance).
fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
) -> ChartBuilder<'a, 'b, DB> {
    let fs = font_scale(area);
    let mut b = ChartBuilder::on(area);
    b.margin(fs(12.0))
        .x_label_area_size(fs(50.0))
        .y_label_area_size(fs(70.0));
    b
}

/// Builds a linear chart over `bounds`, widened to equal aspect if asked, with a drawn mesh.
fn build_axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    bounds: Bounds2,
    equal_aspect: bool,
    x_label: &str,
    y_label: &str,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, PlotError> {
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds;
    if equal_aspect {
        // Building a chart without caption draws nothing: use it to learn the plot area.
        let probe = chart_builder(area)
            .build_cartesian_2d(0f64..1f64, 0f64..1f64)
            .map_err(render_err)?;
        let (pw, ph) = probe.plotting_area().dim_in_pixel();
        let (pw, ph) = (pw.max(1) as f64, ph.max(1) as f64);
        let s = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - 0.5 * s * pw, cx + 0.5 * s * pw);
        (y0, y1) = (cy - 0.5 * s * ph, cy + 0.5 * s * ph);
    }
    let fs = font_scale(area);
    let mut chart = chart_builder(area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(render_err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| fmt_tick(*v, x1 - x0))
        .y_label_formatter(&|v| fmt_tick(*v, y1 - y0))
        .label_style((FONT, fs(15.0)))
        .axis_desc_style((FONT, fs(17.0)))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(220, 220, 220))
        .draw()
        .map_err(render_err)?;
    Ok(chart)
}

/// Data radius → pixels along x (equal to y when the aspect is equal); at least 1 px.
fn radius_px<DB: DrawingBackend>(
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    r: f64,
) -> i32 {
    let xr = chart.x_range();
    let (pw, _) = chart.plotting_area().dim_in_pixel();
    let ppu = pw as f64 / (xr.end - xr.start);
    ((r * ppu).round() as i32).max(1)
}

/// Vertical colour bar with ticks; `fs` is the figure's font scale so text matches the plot.
fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fs: &dyn Fn(f64) -> i32,
    cmap: ColorMap,
    lo: f64,
    hi: f64,
    label: &str,
) -> Result<(), PlotError> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(fs(12.0))
        .margin_bottom(fs(62.0))
        .margin_left(fs(4.0))
        .margin_right(fs(2.0))
        .set_label_area_size(LabelAreaPosition::Right, fs(80.0))
        .build_cartesian_2d(0f64..1f64, lo..hi)
        .map_err(render_err)?;
    let n = 128;
    let step = (hi - lo) / n as f64;
    chart
        .draw_series((0..n).map(|k| {
            let v0 = lo + k as f64 * step;
            let t = (k as f64 + 0.5) / n as f64;
            Rectangle::new(
                [(0.0, v0), (1.0, v0 + step)],
                cmap.at(t).to_plotters().filled(),
            )
        }))
        .map_err(render_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        // Leading spaces keep the labels clear of the tick marks and the bar: plotters
        // right-aligns labels of similar width by an estimate that runs a little short.
        .y_label_formatter(&|v| format!("  {}", fmt_tick(*v, hi - lo)))
        .label_style((FONT, fs(14.0)))
        .axis_desc_style((FONT, fs(16.0)))
        .draw()
        .map_err(render_err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colormaps_hit_their_ends() {
        assert_eq!(ColorMap::Viridis.at(0.0), Rgb(68, 1, 84));
        assert_eq!(ColorMap::Viridis.at(1.0), Rgb(253, 231, 37));
        assert_eq!(ColorMap::Diverging.at(0.5), Rgb(238, 238, 238));
        assert_eq!(ColorMap::Diverging.at(f64::NAN), Rgb(59, 76, 192));
        assert_eq!(ColorMap::Diverging.span(-1.0, 3.0), (-3.0, 3.0));
    }
}
