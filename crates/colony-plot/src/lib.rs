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
//! - [`movie`]: scatter frames as an MP4 (through ffmpeg) or an animated GIF.
//!
//! All three share one frame (module `frame`: title, margins, axes with linear or log
//! ticks, axis labels, the data ↔ pixel map) and one legend (module `legend`: placement off
//! the data, drawing), so each builder only draws its own marks.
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

mod categorical;
pub mod contour;
mod frame;
mod legend;
mod line;
pub mod movie;
mod scatter;

pub use categorical::{CategoricalPlot, Category, Curve, Marker};
pub use frame::{text_width, wrap_title};
pub use legend::{Legend, LegendBox};
pub use line::{Layout, LinePlot, LineStyle, RefLine, Series, save_grid_png};
pub use scatter::{ColorMap, ScatterPlot};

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
    /// From a 0xRRGGBB code, as colour tables are published.
    pub(crate) const fn hex(v: u32) -> Rgb {
        Rgb((v >> 16) as u8, (v >> 8) as u8, v as u8)
    }

    pub(crate) fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// A qualitative palette (matplotlib "tab10"): distinct colours for series and categories.
pub const PALETTE: [Rgb; 10] = [
    Rgb::hex(0x1f77b4),
    Rgb::hex(0xff7f0e),
    Rgb::hex(0x2ca02c),
    Rgb::hex(0xd62728),
    Rgb::hex(0x9467bd),
    Rgb::hex(0x8c564b),
    Rgb::hex(0xe377c2),
    Rgb::hex(0x7f7f7f),
    Rgb::hex(0xbcbd22),
    Rgb::hex(0x17becf),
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
