//! Scatter plots: colony snapshots coloured by a scalar, with a colour bar. The frame
//! (title, axes) comes from [`crate::frame`]; this module draws the dots and the bar.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::frame::{
    Axes, Bounds, Bounds2, Frame, SCATTER_AXES, Scale, Title, draw_dots, fmt_tick, frame_methods,
    padded_range, setters, window,
};
use crate::{FONT, PlotError, RenderReport, Rgb, check_size, ensure_font, render_err, save_atomic};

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

/// Sampled from matplotlib's viridis (0xRRGGBB).
const VIRIDIS: [u32; 9] = [
    0x440154, 0x472c7a, 0x3b528b, 0x2c728e, 0x21918c, 0x28ae80, 0x5ec962, 0xaddc30, 0xfde725,
];

/// Ends and centre of a blue–white–red map (0xRRGGBB).
const DIVERGING: [u32; 3] = [0x3b4cc0, 0xeeeeee, 0xb40426];

impl ColorMap {
    /// Colour at `t` in [0, 1] (clamped; NaN maps to the low end).
    pub fn at(self, t: f64) -> Rgb {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let table: &[u32] = match self {
            ColorMap::Viridis => &VIRIDIS,
            ColorMap::Diverging => &DIVERGING,
        };
        let n = table.len() - 1;
        let pos = t * n as f64;
        let i = (pos.floor() as usize).min(n - 1);
        let f = pos - i as f64;
        let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
        let (a, b) = (Rgb::hex(table[i]), Rgb::hex(table[i + 1]));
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
    frame: Frame,
    x: Vec<f64>,
    y: Vec<f64>,
    c: Vec<f64>,
    radius: f64,
    cmap: ColorMap,
    value_label: String,
    value_range: Option<(f64, f64)>,
    view: Option<Bounds2>,
}

impl ScatterPlot {
    /// An empty snapshot; 900×800 px, viridis, radius 0.5 by default.
    pub fn new(title: impl Into<String>) -> Self {
        let mut frame = Frame::new(title.into(), (900, 800));
        frame.x_label = "x [σ]".to_string();
        frame.y_label = "y [σ]".to_string();
        Self {
            frame,
            x: Vec::new(),
            y: Vec::new(),
            c: Vec::new(),
            radius: 0.5,
            cmap: ColorMap::Viridis,
            value_label: String::new(),
            value_range: None,
            view: None,
        }
    }

    frame_methods!(
        frame,
        labels,
        view: "Fixed view window instead of the data extent (the aspect is still made equal)."
    );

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

    setters! {
        /// Marker radius in data units.
        radius(r: f64) => radius = r;
        /// Colour map.
        color_map(m: ColorMap) => cmap = m;
        /// Colour-bar label (quantity and unit, e.g. "P [ε/σ²]").
        value_label(s: impl Into<String>) => value_label = s.into();
        /// Fixed colour range (for comparable frames); the diverging map widens it to ±max|·|.
        value_range(lo: f64, hi: f64) => value_range = Some((lo, hi));
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport, PlotError> {
        let p = self.prepare(false)?;
        save_atomic(path.as_ref(), self.frame.size, |root| self.draw(root, &p))?;
        Ok(self.frame.report(p.skipped))
    }

    /// Renders into memory: `width × height × 3` bytes of RGB, row by row (movie frames).
    ///
    /// Unlike [`ScatterPlot::save_png`], a plot without points is drawn (axes and colour
    /// bar only) when both the view and the colour range are fixed: a movie's frame after
    /// the colony died out.
    pub fn render_rgb(&self) -> Result<(Vec<u8>, RenderReport), PlotError> {
        ensure_font()?;
        let size = self.frame.size;
        check_size(size)?;
        let p = self.prepare(self.view.is_some() && self.value_range.is_some())?;
        let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            root.fill(&WHITE).map_err(render_err)?;
            self.draw(&root, &p)?;
            root.present().map_err(render_err)?;
        }
        Ok((buf, self.frame.report(p.skipped)))
    }

    /// Checks the inputs and works out the drawable points, the colour span and the view.
    fn prepare(&self, allow_empty: bool) -> Result<PreparedScatter, PlotError> {
        let title = &self.frame.title;
        if self.x.is_empty() && !allow_empty {
            return Err(PlotError::Empty(format!(
                "scatter plot '{title}' has no points"
            )));
        }
        if self.x.len() != self.y.len() || self.x.len() != self.c.len() {
            return Err(PlotError::LengthMismatch {
                what: format!("scatter plot '{title}'"),
                detail: format!(
                    "x has {}, y has {}, values have {}",
                    self.x.len(),
                    self.y.len(),
                    self.c.len()
                ),
            });
        }
        check_radius(self.radius)?;
        let pts: Vec<(f64, f64, f64)> = (0..self.x.len())
            .map(|i| (self.x[i], self.y[i], self.c[i]))
            .filter(|(x, y, c)| x.is_finite() && y.is_finite() && c.is_finite())
            .collect();
        let skipped = self.x.len() - pts.len();
        if pts.is_empty() && !(allow_empty && skipped == 0) {
            return Err(PlotError::NoFiniteData {
                what: format!("scatter plot '{title}'"),
                skipped,
            });
        }
        let (mut xb, mut yb, mut cb) = (Bounds::new(), Bounds::new(), Bounds::new());
        for &(x, y, c) in &pts {
            xb.add_disk(x, self.radius);
            yb.add_disk(y, self.radius);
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
        Ok(PreparedScatter {
            pts,
            skipped,
            clo,
            chi,
            bounds: window(self.view, xb, yb)?,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        p: &PreparedScatter,
    ) -> Result<(), PlotError> {
        let (clo, chi) = (p.clo, p.chi);
        let scale = Scale::of(root);
        let bar_w = (scale.px(115.0) as u32).min(root.dim_in_pixel().0 / 3);
        let area = Title::draw_on(&self.frame.title, root)?;
        let (main, bar) = area.split_horizontally(area.dim_in_pixel().0 - bar_w);
        let mut axes = Axes::linear(&self.frame, SCATTER_AXES, Scale::of(&main), p.bounds);
        axes.equalize(&main)?;
        let cmap = self.cmap;
        let r_px = axes.radius_px(&axes.pixels(&main)?, self.radius);
        let mut chart = axes.draw(&main)?;
        let color = |c: f64| cmap.at((c - clo) / (chi - clo)).to_plotters();
        draw_dots(
            &mut chart,
            p.pts.iter().map(|&(x, y, c)| ((x, y), color(c))),
            r_px,
        )?;
        draw_colorbar(&bar, scale, cmap, clo, chi, &self.value_label)
    }
}

/// A marker radius in data units must be finite and positive.
pub(crate) fn check_radius(r: f64) -> Result<(), PlotError> {
    if r.is_finite() && r > 0.0 {
        Ok(())
    } else {
        Err(PlotError::InvalidArgument(format!(
            "marker radius {r} must be finite and > 0"
        )))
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

/// Vertical colour bar with ticks; `scale` is the figure's, so text matches the plot.
fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: Scale,
    cmap: ColorMap,
    lo: f64,
    hi: f64,
    label: &str,
) -> Result<(), PlotError> {
    let fs = |b: f64| scale.px(b);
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
