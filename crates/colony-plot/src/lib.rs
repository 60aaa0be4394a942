//! Small PNG plotting helpers for the `colony` project, on top of `plotters`.
//!
//! Every figure the project makes goes through three builders:
//!
//! - [`LinePlot`]: profiles and time series; several [`Series`] with a line style, an optional
//!   symmetric error band, reference lines, log axes and a legend placed where it covers no
//!   data ([`Legend::Best`]; [`LinePlot::layout`] tells where it went, for tests). [`save_grid_png`] stacks
//!   several line plots into one PNG (e.g. pressure above velocity).
//! - [`ScatterPlot`]: colony snapshots; points coloured by a scalar through a [`ColorMap`] with a
//!   colour bar, equal aspect ratio, marker radius in data units.
//! - [`CategoricalPlot`]: one colour per category with a legend (phase diagrams, cluster maps).
//!   [`Curve`]s draw lines over it (contours from [`contour::marching_squares`]).
//! - [`contour`]: marching squares and the figure builders made from the three: superimposed
//!   snapshots coloured by time, N(t) in log-log with a t² guide, 1-D sweeps with error bars and fits.
//!
//! Design choices, and why:
//! - The font (DejaVu Sans) is embedded and registered with plotters' `ab_glyph` backend, so
//!   rendering needs no system fonts (CI machines have none).
//! - PNGs are written atomically (temp file in the same directory, then `rename`), so an
//!   interrupted run never leaves a truncated figure that looks valid.
//! - Titles wrap at clause or word breaks to fit the image instead of running off both
//!   edges.
//! - Bad data never panics: an empty plot or one with no finite point is an error; non-finite
//!   points (and non-positive ones on a log axis) are skipped and counted in the returned
//!   [`RenderReport`], so callers can tell the user.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;

pub mod contour;
mod line;
mod scatter;

pub use line::{Layout, Legend, LegendBox, LinePlot, LineStyle, RefLine, Series, save_grid_png};
pub use scatter::{CategoricalPlot, Category, ColorMap, Curve, Marker, ScatterPlot};

/// The embedded font; registered once under plotters' "sans-serif" family.
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// Font family name used for all text (the family the embedded font is registered under).
pub(crate) const FONT: &str = "sans-serif";

/// Errors from building or writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure has nothing to draw (no series, no points, no categories).
    #[error("nothing to plot: {0}")]
    Empty(String),
    /// Data were given, but not a single point is drawable (all NaN/inf, or all ≤ 0 on a log axis).
    #[error(
        "no finite data to plot in {what}: {skipped} point(s) skipped as non-finite or not positive on a log axis"
    )]
    NoFiniteData {
        /// Which plot or series.
        what: String,
        /// How many points were rejected.
        skipped: usize,
    },
    /// Two arrays that must have the same length do not.
    #[error("length mismatch in {what}: {detail}")]
    LengthMismatch {
        /// Which series or point set.
        what: String,
        /// The lengths found.
        detail: String,
    },
    /// An argument out of its valid range (size, radius, axis range, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// The embedded font could not be registered (should not happen; the font is bundled).
    #[error("could not register the embedded font")]
    Font,
    /// plotters failed while drawing.
    #[error("rendering failed: {0}")]
    Render(String),
    /// Creating, writing or renaming the output file failed.
    #[error("could not write {path}: {source}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// What a successful render did, so callers can report skipped data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RenderReport {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Points not drawn because a coordinate (or error bar, or colour value) was non-finite,
    /// or not positive on a log axis.
    pub skipped_points: usize,
}

/// An opaque RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub(crate) fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// A qualitative palette (matplotlib "tab10"): distinct colours for series and categories.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// The `i`-th palette colour, cycling.
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// Registers the embedded font once per process.
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Converts any plotters drawing error into [`PlotError::Render`].
pub(crate) fn render_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Render(e.to_string())
}

pub(crate) fn check_size(size: (u32, u32)) -> Result<(), PlotError> {
    let ok = |v: u32| (64..=16384).contains(&v);
    if ok(size.0) && ok(size.1) {
        Ok(())
    } else {
        Err(PlotError::InvalidArgument(format!(
            "image size {}x{} px: each side must be in 64..=16384",
            size.0, size.1
        )))
    }
}

/// Renders through `draw` into a temporary PNG next to `path`, then renames it into place.
///
/// The temp name keeps the `.png` extension because plotters picks the encoder from it.
pub(crate) fn save_atomic<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
{
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    ensure_font()?;
    check_size(size)?;
    let ext_ok = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !ext_ok {
        return Err(PlotError::InvalidArgument(format!(
            "output path {} must end in .png",
            path.display()
        )));
    }
    let file_name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| PlotError::InvalidArgument(format!("bad output path {}", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(PlotError::Io {
            path: dir,
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "directory does not exist"),
        });
    }
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.{}-{}.tmp.png",
        file_name.trim_end_matches(".png"),
        std::process::id(),
        n
    ));
    let result = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(render_err)?;
        draw(&root)?;
        root.present().map_err(render_err)?;
        Ok(())
    })();
    // The backend is dropped here (it may flush again on drop); only then rename or clean up.
    match result {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|source| {
            let _ = std::fs::remove_file(&tmp);
            PlotError::Io {
                path: path.to_path_buf(),
                source,
            }
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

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
    let push_piece = |line: &mut String, lines: &mut Vec<String>, piece: &str| {
        let piece = piece.trim();
        if piece.is_empty() {
            return;
        }
        let joined = if line.is_empty() {
            piece.to_string()
        } else {
            format!("{line} {piece}")
        };
        if line.is_empty() || width(&joined) <= max_w {
            *line = joined;
        } else {
            lines.push(std::mem::take(line));
            *line = piece.to_string();
        }
    };
    for clause in &clauses {
        let joined = if line.is_empty() {
            clause.trim().to_string()
        } else {
            format!("{line} {}", clause.trim())
        };
        if width(&joined) <= max_w {
            line = joined;
            continue;
        }
        if width(clause.trim()) <= max_w {
            if !line.is_empty() {
                lines.push(std::mem::take(&mut line));
            }
            line = clause.trim().to_string();
            continue;
        }
        // The clause alone is too wide: pack it word by word.
        for word in clause.split_whitespace() {
            push_piece(&mut line, &mut lines, word);
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// A font size of `base` pixels scaled to an image of `size` (as every figure scales its text).
pub(crate) fn scaled_px(size: (u32, u32), base: f64) -> u32 {
    let big = (size.0.min(size.1) as f64 / 600.0).clamp(0.6, 2.0);
    (base * big).round() as u32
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
pub(crate) struct Title {
    pub lines: Vec<String>,
    pub font_px: u32,
    pub line_h: u32,
    pub height: u32,
}

/// Lays a title out for an area `area_w` pixels wide: wrapped to the width less a margin on
/// each side, so no line is clipped at either end.
pub(crate) fn layout_title(title: &str, area_w: u32, font_px: u32) -> Title {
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

/// Draws a laid-out title centred at the top of `area` and returns the area below it.
pub(crate) fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &Title,
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    let (w, _) = area.dim_in_pixel();
    let style = TextStyle::from((FONT, t.font_px as f64).into_font()).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ),
    );
    let pad = (t.font_px / 3).max(2) as i32;
    for (k, line) in t.lines.iter().enumerate() {
        area.draw_text(
            line,
            &style,
            ((w / 2) as i32, pad + (k as u32 * t.line_h) as i32),
        )
        .map_err(render_err)?;
    }
    Ok(area.split_vertically(t.height).1)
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
    pub fn is_set(&self) -> bool {
        self.lo <= self.hi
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
