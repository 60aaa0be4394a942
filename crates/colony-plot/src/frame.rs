//! The frame every figure shares: the title, the chart area with its margins, the axes with
//! their ticks and labels (linear or logarithmic) and the data ↔ pixel map. Each plot kind
//! only draws its own marks into the [`Chart`] it gets.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::{FONT, PlotError, RenderReport, ensure_font, render_err};

/// Text and margins scale with the area drawn on: 1 at 600 px on the short side.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scale(f64);

impl Scale {
    pub fn of_size(size: (u32, u32)) -> Self {
        Scale((size.0.min(size.1) as f64 / 600.0).clamp(0.6, 2.0))
    }

    pub fn of<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Self {
        Self::of_size(area.dim_in_pixel())
    }

    /// `base` pixels at this scale.
    pub fn px(self, base: f64) -> i32 {
        (base * self.0).round() as i32
    }
}

/// Title, axis labels and image size: what every builder holds, set by its builder methods.
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub size: (u32, u32),
}

impl Frame {
    pub fn new(title: String, size: (u32, u32)) -> Self {
        Self {
            title,
            x_label: String::new(),
            y_label: String::new(),
            size,
        }
    }

    /// The title laid out for the whole image.
    pub fn title_lines(&self) -> Vec<String> {
        Title::layout(&self.title, self.size.0, Scale::of_size(self.size)).lines
    }

    pub fn report(&self, skipped_points: usize) -> RenderReport {
        RenderReport {
            width: self.size.0,
            height: self.size.1,
            skipped_points,
        }
    }
}

/// Builder methods that set one field: `/// doc` then `name(arg: Type) => field = value;`
/// gives `pub fn name(mut self, arg: Type) -> Self` that stores `value` in `self.field`.
macro_rules! setters {
    ($($(#[$doc:meta])* $name:ident($($arg:ident: $ty:ty),*) => $($field:ident).+ = $value:expr;)*) => {
        $(
            $(#[$doc])*
            pub fn $name(mut self, $($arg: $ty),*) -> Self {
                self.$($field).+ = $value;
                self
            }
        )*
    };
}
pub(crate) use setters;

/// Builder methods shared by the plot builders, written once. Each takes the name of the
/// builder's `Frame` field; `size` and `title_lines` come with every one, `labels` (both
/// axis labels at once) and `view` (a fixed window, kept in the builder's `view` field, with
/// its doc line) where asked.
macro_rules! frame_methods {
    ($frame:ident) => {
        /// Image size in pixels.
        pub fn size(mut self, width: u32, height: u32) -> Self {
            self.$frame.size = (width, height);
            self
        }

        /// The title as it will be drawn: wrapped into lines that fit the image width.
        pub fn title_lines(&self) -> Vec<String> {
            self.$frame.title_lines()
        }
    };
    ($frame:ident, labels, view: $view_doc:literal) => {
        $crate::frame::frame_methods!($frame);

        /// Axis labels.
        pub fn labels(mut self, x: impl Into<String>, y: impl Into<String>) -> Self {
            self.$frame.x_label = x.into();
            self.$frame.y_label = y.into();
            self
        }

        #[doc = $view_doc]
        pub fn view(mut self, x: (f64, f64), y: (f64, f64)) -> Self {
            self.view = Some((x, y));
            self
        }
    };
}
pub(crate) use frame_methods;

/// Splits a title into lines that each fit `max_w` pixels, as measured by `width`.
///
/// Breaks go after ", " or "; " (between the clauses of a title) where possible, else between
/// words; a single word wider than `max_w` stays whole on its own line. An empty title gives
/// no lines.
pub fn wrap_title(title: &str, max_w: u32, width: impl Fn(&str) -> u32) -> Vec<String> {
    let title = title.trim();
    if title.is_empty() {
        return Vec::new();
    }
    if width(title) <= max_w {
        return vec![title.to_string()];
    }
    // Clauses keep their trailing separator so a line ends in "," or ";".
    let mut clauses: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut it = title.chars().peekable();
    while let Some(c) = it.next() {
        cur.push(c);
        if (c == ',' || c == ';') && it.peek() == Some(&' ') {
            clauses.push(std::mem::take(&mut cur));
        }
    }
    if !cur.trim().is_empty() {
        clauses.push(cur);
    }
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    // Appends `piece` to the line when it fits (or the line is empty), else starts a new one.
    let mut push = |line: &mut String, piece: &str| {
        let joined = if line.is_empty() {
            piece.to_string()
        } else {
            format!("{line} {piece}")
        };
        if line.is_empty() || width(&joined) <= max_w {
            *line = joined;
        } else {
            lines.push(std::mem::replace(line, piece.to_string()));
        }
    };
    for clause in &clauses {
        let clause = clause.trim();
        if clause.is_empty() {
            continue;
        }
        if width(clause) <= max_w {
            push(&mut line, clause);
        } else {
            // The clause alone is too wide: pack it word by word.
            for word in clause.split_whitespace() {
                push(&mut line, word);
            }
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Width in pixels of `text` in the embedded font at `px` pixels.
pub fn text_width(text: &str, px: u32) -> Result<u32, PlotError> {
    ensure_font()?;
    let font: FontDesc<'_> = (FONT, px as f64).into_font();
    font.box_size(text)
        .map(|(w, _)| w)
        .map_err(|e| PlotError::Render(format!("{e:?}")))
}

/// A figure title laid out to fit its area: the lines and the height they take.
#[derive(Debug, Clone)]
pub(crate) struct Title {
    pub lines: Vec<String>,
    font_px: u32,
    line_h: u32,
    pub height: u32,
}

impl Title {
    /// Lays a title out for an area `area_w` pixels wide at 22 px scaled: wrapped to the
    /// width less a margin on each side, so no line is clipped at either end.
    pub fn layout(title: &str, area_w: u32, scale: Scale) -> Title {
        let font_px = scale.px(22.0) as u32;
        let margin = font_px;
        let max_w = area_w.saturating_sub(2 * margin).max(1);
        let lines = wrap_title(title, max_w, |s| text_width(s, font_px).unwrap_or(u32::MAX));
        let line_h = (font_px as f64 * 1.25).round() as u32;
        let pad = (font_px / 3).max(2);
        let height = if lines.is_empty() {
            pad
        } else {
            2 * pad + line_h * lines.len() as u32
        };
        Title {
            lines,
            font_px,
            line_h,
            height,
        }
    }

    /// Lays the title out for `area` and draws it centred at its top; returns the area below.
    pub fn draw_on<DB: DrawingBackend>(
        title: &str,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, PlotError> {
        let t = Self::layout(title, area.dim_in_pixel().0, Scale::of(area));
        t.draw(area)
    }

    /// Draws this title centred at the top of `area` and returns the area below it.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, PlotError> {
        let (w, _) = area.dim_in_pixel();
        let style = TextStyle::from((FONT, self.font_px as f64).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top));
        let pad = (self.font_px / 3).max(2) as i32;
        for (k, line) in self.lines.iter().enumerate() {
            area.draw_text(
                line,
                &style,
                ((w / 2) as i32, pad + (k as u32 * self.line_h) as i32),
            )
            .map_err(render_err)?;
        }
        Ok(area.split_vertically(self.height).1)
    }
}

/// Formats an axis tick compactly: plain for moderate magnitudes, scientific otherwise.
///
/// `span` is the axis extent; ticks within 1e-9·span of zero are round-off and print as "0".
pub(crate) fn fmt_tick(v: f64, span: f64) -> String {
    let v = if v.abs() <= 1e-9 * span.abs() { 0.0 } else { v };
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v}")
        };
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        // "1.0e3" -> "1e3"
        return s.replace(".0e", "e");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Range of finite values with padding; degenerate ranges are widened so axes are valid.
pub(crate) fn padded_range(lo: f64, hi: f64, log: bool) -> (f64, f64) {
    if log {
        let (l, h) = (lo.log10(), hi.log10());
        let (mut l, mut h) = padded_range(l, h, false);
        // A log axis labels powers of ten: reach the nearer one when none is inside.
        if l.is_finite() && h.is_finite() && l.ceil() > h {
            if l - l.floor() < h.ceil() - h {
                l = l.floor();
            } else {
                h = h.ceil();
            }
        }
        return (10f64.powf(l), 10f64.powf(h));
    }
    if hi > lo {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        let w = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - w, hi + w)
    }
}

/// Running min/max over finite values.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub lo: f64,
    pub hi: f64,
}

impl Bounds {
    pub fn new() -> Self {
        Self {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }
    /// Adds the interval v ± r.
    pub fn add_disk(&mut self, v: f64, r: f64) {
        self.add(v - r);
        self.add(v + r);
    }
    pub fn is_set(&self) -> bool {
        self.lo <= self.hi
    }
    /// The padded axis range over these values.
    pub fn padded(&self, log: bool) -> (f64, f64) {
        padded_range(self.lo, self.hi, log)
    }
}

/// Where the axes sit and how the grid looks; fixed per plot kind, so the plotting area is
/// known before anything is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxesStyle {
    margin_right: f64,
    y_label_area: f64,
    light_grid: u8,
    bold_grid: u8,
}

/// Line plots: a wider right margin keeps the last x tick label (centred on the edge) inside.
pub(crate) const LINE_AXES: AxesStyle = AxesStyle {
    margin_right: 30.0,
    y_label_area: 75.0,
    light_grid: 235,
    bold_grid: 215,
};

/// Scatter and categorical plots: a fainter grid under the coloured markers.
pub(crate) const SCATTER_AXES: AxesStyle = AxesStyle {
    margin_right: 12.0,
    y_label_area: 70.0,
    light_grid: 240,
    bold_grid: 220,
};

/// The axes of one chart: labels, ranges, scales, style and the text scale they use.
#[derive(Debug, Clone)]
pub(crate) struct Axes<'a> {
    pub style: AxesStyle,
    pub scale: Scale,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub log_x: bool,
    pub log_y: bool,
}

/// The plotting area of a chart in backend pixels.
pub(crate) type Pixels = (Range<i32>, Range<i32>);

impl<'a> Axes<'a> {
    /// Linear axes over `x` × `y` labelled from `frame`.
    pub fn linear(frame: &'a Frame, style: AxesStyle, scale: Scale, bounds: Bounds2) -> Self {
        Axes {
            style,
            scale,
            x_label: &frame.x_label,
            y_label: &frame.y_label,
            x: bounds.0,
            y: bounds.1,
            log_x: false,
            log_y: false,
        }
    }

    fn builder<'b, 'c, DB: DrawingBackend>(
        &self,
        area: &'b DrawingArea<DB, Shift>,
    ) -> ChartBuilder<'b, 'c, DB> {
        let s = self.scale;
        let mut b = ChartBuilder::on(area);
        b.margin(s.px(12.0))
            .margin_right(s.px(self.style.margin_right))
            .x_label_area_size(s.px(50.0))
            .y_label_area_size(s.px(self.style.y_label_area));
        b
    }

    /// The plotting area these axes leave on `area`.
    pub fn pixels<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<Pixels, PlotError> {
        // Building a chart without caption draws nothing: use it to learn the plot area.
        let probe = self
            .builder(area)
            .build_cartesian_2d(0f64..1f64, 0f64..1f64)
            .map_err(render_err)?;
        Ok(probe.plotting_area().get_pixel_range())
    }

    /// Widens the (linear) ranges about their centres so a data unit spans as many pixels
    /// along x as along y on `area`.
    pub fn equalize<DB: DrawingBackend>(
        &mut self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let (px, py) = self.pixels(area)?;
        let pw = (px.end - px.start).max(1) as f64;
        let ph = (py.end - py.start).max(1) as f64;
        let ((x0, x1), (y0, y1)) = (self.x, self.y);
        let s = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        self.x = (cx - 0.5 * s * pw, cx + 0.5 * s * pw);
        self.y = (cy - 0.5 * s * ph, cy + 0.5 * s * ph);
        Ok(())
    }

    /// A radius of `r` data units in pixels along x (equal to y when the aspect is equal);
    /// at least 1 px.
    pub fn radius_px(&self, px: &Pixels, r: f64) -> i32 {
        let ppu = (px.0.end - px.0.start) as f64 / (self.x.1 - self.x.0);
        ((r * ppu).round() as i32).max(1)
    }

    /// The data ↔ pixel map of these axes on a plotting area.
    pub fn map(&self, px: &Pixels) -> Map {
        Map {
            px: (px.0.start as f64, (px.0.end - 1) as f64),
            py: (px.1.start as f64, (px.1.end - 1) as f64),
            xr: self.x,
            yr: self.y,
            log_x: self.log_x,
            log_y: self.log_y,
        }
    }

    /// Draws the axes, grid and tick labels on `area`; the plot kind then draws its marks
    /// into the returned chart, in data units.
    pub fn draw<'b, DB: DrawingBackend>(
        &self,
        area: &'b DrawingArea<DB, Shift>,
    ) -> Result<Chart<'b, DB>, PlotError> {
        let s = self.scale;
        let xspan = self.x.1 - self.x.0;
        let yspan = self.y.1 - self.y.0;
        let mut chart = self
            .builder(area)
            .build_cartesian_2d(
                AxisCoord::new(self.x, self.log_x),
                AxisCoord::new(self.y, self.log_y),
            )
            .map_err(render_err)?;
        let grey = |v: u8| RGBColor(v, v, v);
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .x_label_formatter(&|v| fmt_tick(*v, xspan))
            .y_label_formatter(&|v| fmt_tick(*v, yspan))
            .label_style((FONT, s.px(15.0)))
            .axis_desc_style((FONT, s.px(17.0)))
            .light_line_style(grey(self.style.light_grid))
            .bold_line_style(grey(self.style.bold_grid))
            .draw()
            .map_err(render_err)?;
        Ok(chart)
    }
}

/// A chart of any plot kind, linear or logarithmic on either axis.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<AxisCoord, AxisCoord>>;

/// One axis, linear or logarithmic: a single coordinate type for every chart, so the marks
/// are drawn by the same code whatever the scales.
pub(crate) enum AxisCoord {
    Linear(RangedCoordf64),
    Log(LogCoord<f64>),
}

impl AxisCoord {
    fn new((lo, hi): (f64, f64), log: bool) -> Self {
        if log {
            AxisCoord::Log((lo..hi).log_scale().into())
        } else {
            AxisCoord::Linear((lo..hi).into())
        }
    }
}

impl Ranged for AxisCoord {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        match self {
            AxisCoord::Linear(c) => c.map(value, limit),
            AxisCoord::Log(c) => c.map(value, limit),
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match self {
            AxisCoord::Linear(c) => c.key_points(hint),
            AxisCoord::Log(c) => c.key_points(hint),
        }
    }

    fn range(&self) -> Range<f64> {
        match self {
            AxisCoord::Linear(c) => c.range(),
            AxisCoord::Log(c) => c.range(),
        }
    }
}

impl ValueFormatter<f64> for AxisCoord {
    fn format_ext(&self, value: &f64) -> String {
        match self {
            AxisCoord::Linear(c) => c.format_ext(value),
            AxisCoord::Log(c) => c.format_ext(value),
        }
    }
}

/// An x range and a y range.
pub(crate) type Bounds2 = ((f64, f64), (f64, f64));

/// A fixed view window, checked.
pub(crate) fn view_bounds(v: Bounds2) -> Result<Bounds2, PlotError> {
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

/// The window to show: the fixed view if any, else the padded range of the data.
pub(crate) fn window(view: Option<Bounds2>, xb: Bounds, yb: Bounds) -> Result<Bounds2, PlotError> {
    match view {
        Some(v) => view_bounds(v),
        None => Ok((xb.padded(false), yb.padded(false))),
    }
}

/// Draws filled dots of one radius in pixels, each with its colour, in order.
pub(crate) fn draw_dots<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    pts: impl IntoIterator<Item = ((f64, f64), RGBColor)>,
    r_px: i32,
) -> Result<(), PlotError> {
    chart
        .draw_series(
            pts.into_iter()
                .map(|(q, c)| Circle::new(q, r_px, c.filled())),
        )
        .map_err(render_err)?;
    Ok(())
}

/// A rectangle in backend pixels (y down).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl Rect {
    pub fn grown(self, d: f64) -> Self {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }
    pub fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }
}

/// Data ↔ backend pixels for the plotting area, linear or logarithmic per axis.
#[derive(Debug, Clone)]
pub(crate) struct Map {
    px: (f64, f64),
    py: (f64, f64),
    pub xr: (f64, f64),
    pub yr: (f64, f64),
    log_x: bool,
    log_y: bool,
}

impl Map {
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
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = Self::frac(x, self.xr, self.log_x);
        let fy = Self::frac(y, self.yr, self.log_y);
        (
            self.px.0 + fx * (self.px.1 - self.px.0),
            self.py.1 - fy * (self.py.1 - self.py.0),
        )
    }
    /// A pixel rectangle as (x range, y range) in data units.
    pub fn rect_to_data(&self, r: &Rect) -> Bounds2 {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_format() {
        assert_eq!(fmt_tick(0.0, 1.0), "0");
        assert_eq!(fmt_tick(1.5, 1.0), "1.5");
        assert_eq!(fmt_tick(-2.0, 1.0), "-2");
        assert_eq!(fmt_tick(1e6, 1.0), "1e6");
        assert_eq!(fmt_tick(0.25, 1.0), "0.25");
        assert_eq!(fmt_tick(-1.1e-16, 0.6), "0");
        assert_eq!(fmt_tick(1e-12, 1e-11), "1e-12");
    }

    #[test]
    fn padded_ranges_are_nondegenerate() {
        let (a, b) = padded_range(3.0, 3.0, false);
        assert!(b > a);
        let (a, b) = padded_range(0.0, 0.0, false);
        assert!(b > a);
        let (a, b) = padded_range(1.0, 100.0, true);
        assert!(a > 0.0 && a < 1.0 && b > 100.0);
    }
}
