//! Categorical maps: points coloured by category with a legend (phase diagrams, cluster
//! maps), with curves (contours) drawn over them. The frame (title, axes, legend) comes from
//! [`crate::frame`] and [`crate::legend`]; this module draws the dots and curves.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::frame::{
    Axes, Bounds, Bounds2, Chart, Frame, Map, SCATTER_AXES, Scale, Title, draw_dots, frame_methods,
    setters, window,
};
use crate::legend::{self, Entry, Glyph, Legend, Obstacles, Shape};
use crate::line::LineStyle;
use crate::scatter::check_radius;
use crate::{PlotError, RenderReport, Rgb, palette, render_err, save_atomic};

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
/// across figures. [`Legend::Best`] puts the legend in the first corner that no point and
/// no curve crosses (upper right when every corner holds some).
#[derive(Debug, Clone)]
pub struct CategoricalPlot {
    frame: Frame,
    cats: Vec<Category>,
    marker: Marker,
    equal_aspect: bool,
    legend: Legend,
    view: Option<Bounds2>,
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

impl Curve {
    /// The polylines that can be drawn (two points or more).
    fn drawn(&self) -> impl Iterator<Item = &Vec<(f64, f64)>> {
        self.lines.iter().filter(|l| l.len() >= 2)
    }
}

/// Curves are drawn 3 px wide (in the legend too).
const CURVE_PX: u32 = 3;

impl CategoricalPlot {
    /// Adds a curve drawn over the points (it does not widen the axes).
    pub fn curve(mut self, c: Curve) -> Self {
        self.curves.push(c);
        self
    }

    /// An empty plot; 900×700 px, 6 px markers, free aspect by default.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            frame: Frame::new(title.into(), (900, 700)),
            cats: Vec::new(),
            marker: Marker::Pixels(6),
            equal_aspect: false,
            legend: Legend::UpperRight,
            view: None,
            curves: Vec::new(),
        }
    }

    frame_methods!(
        frame,
        labels,
        view: "Fixed view window instead of the data extent."
    );

    /// Adds a category with the next palette colour.
    pub fn category(
        self,
        label: impl Into<String>,
        x: impl Into<Vec<f64>>,
        y: impl Into<Vec<f64>>,
    ) -> Self {
        self.category_with(Category {
            label: label.into(),
            color: None,
            x: x.into(),
            y: y.into(),
        })
    }

    /// Adds a fully specified category (own colour).
    pub fn category_with(mut self, c: Category) -> Self {
        self.cats.push(c);
        self
    }

    setters! {
        /// Marker size.
        marker(m: Marker) => marker = m;
        /// Equal data units per pixel on both axes (for spatial maps).
        equal_aspect(on: bool) => equal_aspect = on;
        /// Legend placement.
        legend(l: Legend) => legend = l;
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport, PlotError> {
        let p = self.prepare()?;
        save_atomic(path.as_ref(), self.frame.size, |root| self.draw(root, &p))?;
        Ok(self.frame.report(p.skipped))
    }

    /// Checks the inputs and works out the drawable points of each category and the window.
    fn prepare(&self) -> Result<PreparedCats, PlotError> {
        let title = &self.frame.title;
        if self.cats.is_empty() {
            return Err(PlotError::Empty(format!(
                "categorical plot '{title}' has no categories"
            )));
        }
        let pad_r = match self.marker {
            Marker::DataRadius(r) => {
                check_radius(r)?;
                r
            }
            Marker::Pixels(_) => 0.0,
        };
        let (mut xb, mut yb) = (Bounds::new(), Bounds::new());
        let mut skipped = 0;
        let mut total = 0;
        let mut cats: Vec<Vec<(f64, f64)>> = Vec::with_capacity(self.cats.len());
        for c in &self.cats {
            if c.x.len() != c.y.len() {
                return Err(PlotError::LengthMismatch {
                    what: format!("category '{}' of '{title}'", c.label),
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
                xb.add_disk(x, pad_r);
                yb.add_disk(y, pad_r);
            }
            cats.push(pts);
        }
        if total == 0 {
            return Err(PlotError::Empty(format!(
                "categorical plot '{title}' has no points"
            )));
        }
        if !xb.is_set() {
            return Err(PlotError::NoFiniteData {
                what: format!("categorical plot '{title}'"),
                skipped,
            });
        }
        Ok(PreparedCats {
            cats,
            skipped,
            bounds: window(self.view, xb, yb)?,
        })
    }

    fn color_at(&self, i: usize) -> RGBColor {
        self.cats[i]
            .color
            .unwrap_or_else(|| palette(i))
            .to_plotters()
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        p: &PreparedCats,
    ) -> Result<(), PlotError> {
        let scale = Scale::of(root);
        let body = Title::draw_on(&self.frame.title, root)?;
        let mut axes = Axes::linear(&self.frame, SCATTER_AXES, Scale::of(&body), p.bounds);
        if self.equal_aspect {
            axes.equalize(&body)?;
        }
        let px = axes.pixels(&body)?;
        let r_px = match self.marker {
            Marker::Pixels(r) => r.max(1) as i32,
            Marker::DataRadius(r) => axes.radius_px(&px, r),
        };
        let mut chart = axes.draw(&body)?;
        let colored = p.cats.iter().enumerate();
        let dots = colored.flat_map(|(i, pts)| pts.iter().map(move |&q| (q, self.color_at(i))));
        draw_dots(&mut chart, dots, r_px)?;
        self.draw_curves(&mut chart, scale)?;
        let request = legend::Request {
            wanted: self.legend,
            entries: self.entries(),
            headroom: false,
            scale,
        };
        if let Some(lg) = request.place(&mut axes, &px, |m| self.obstacles(p, r_px, m)) {
            lg.draw(root)?;
        }
        Ok(())
    }

    /// The curves over the dots, dashed at the figure's scale.
    fn draw_curves<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        scale: Scale,
    ) -> Result<(), PlotError> {
        let fs = |b: f64| scale.px(b);
        for c in &self.curves {
            let style = c.color.to_plotters().stroke_width(CURVE_PX);
            for line in c.drawn() {
                let pts = line.clone();
                if c.dashed {
                    chart.draw_series(DashedLineSeries::new(pts, fs(9.0), fs(6.0), style))
                } else {
                    chart.draw_series(LineSeries::new(pts, style))
                }
                .map_err(render_err)?;
            }
        }
        Ok(())
    }

    /// Every category (even an empty one), then every curve that is drawn.
    fn entries(&self) -> Vec<Entry> {
        let cats = self.cats.iter().enumerate().map(|(i, c)| Entry {
            label: c.label.clone(),
            glyph: Glyph::Dot(5),
            color: c.color.unwrap_or_else(|| palette(i)),
            width: 1,
        });
        let curves = self
            .curves
            .iter()
            .filter(|c| c.drawn().next().is_some())
            .map(|c| Entry {
                label: c.label.clone(),
                glyph: Glyph::Line(if c.dashed {
                    LineStyle::Dashed
                } else {
                    LineStyle::Solid
                }),
                color: c.color,
                width: CURVE_PX,
            });
        cats.chain(curves).collect()
    }

    /// The dots and the curves in pixels: a legend keeps off both.
    fn obstacles(&self, p: &PreparedCats, r_px: i32, m: &Map) -> Obstacles {
        let mut data: Vec<Shape> = p
            .cats
            .iter()
            .flatten()
            .map(|&(x, y)| Shape::Dot(m.to_px(x, y), r_px as f64))
            .collect();
        for line in self.curves.iter().flat_map(Curve::drawn) {
            let pts: Vec<(f64, f64)> = line.iter().map(|&(x, y)| m.to_px(x, y)).collect();
            data.extend(pts.windows(2).map(|w| Shape::Seg(w[0], w[1])));
        }
        (data, Vec::new())
    }
}

/// What [`CategoricalPlot::prepare`] worked out for drawing.
struct PreparedCats {
    cats: Vec<Vec<(f64, f64)>>,
    skipped: usize,
    bounds: Bounds2,
}
