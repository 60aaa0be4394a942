//! The legend every plot kind draws: a box of entries placed in a corner of the plotting
//! area that the data leave free, found from the marks' outlines in pixels.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::frame::{Axes, Map, Pixels, Rect, Scale, text_width};
use crate::line::LineStyle;
use crate::{FONT, PlotError, Rgb, render_err};

/// Where the legend goes (or none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// The first corner the data leave free (upper right, upper left, lower right, lower
    /// left); when none is free and the y range of a line plot is not fixed, headroom is
    /// added above the data so the legend never covers it.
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

/// Where the legend of a [`LinePlot`](crate::LinePlot) is drawn.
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

/// The sample drawn before a legend label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Glyph {
    /// A short line in the series' style (a marker for [`LineStyle::Points`]).
    Line(LineStyle),
    /// A filled dot of this radius in pixels.
    Dot(i32),
}

/// One legend row.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    pub label: String,
    pub glyph: Glyph,
    pub color: Rgb,
    pub width: u32,
}

/// Something drawn, in backend pixels: a line segment, a marker, a filled polygon (band).
pub(crate) enum Shape {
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

/// A legend placed in backend pixels, ready to draw.
pub(crate) struct LegendPlan {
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

/// The marks of a plot as outlines in pixels: the data, and the reference lines (which a
/// legend may cover when no corner is free of both).
pub(crate) type Obstacles = (Vec<Shape>, Vec<Shape>);

/// What to place: the wanted corner, the rows, whether the y axis may grow for headroom
/// (only where its range is free) and the text scale.
pub(crate) struct Request {
    pub wanted: Legend,
    pub entries: Vec<Entry>,
    pub headroom: bool,
    pub scale: Scale,
}

impl Request {
    /// Places the legend on the plotting area `px` of `axes`; with [`Legend::Best`] it goes
    /// into the first corner (upper right, upper left, lower right, lower left) that no data
    /// and no reference line crosses, else one no data crosses; when every corner holds data
    /// and headroom is allowed, the y axis grows above the data for the legend. `None` when
    /// hidden or without entries.
    pub fn place(
        self,
        axes: &mut Axes<'_>,
        px: &Pixels,
        obstacles: impl Fn(&Map) -> Obstacles,
    ) -> Option<LegendPlan> {
        let Request {
            wanted,
            entries,
            headroom,
            scale: s,
        } = self;
        if entries.is_empty() || wanted == Legend::Hidden {
            return None;
        }
        let font_px = s.px(15.0).max(6) as u32;
        let text_w = entries
            .iter()
            .map(|e| text_width(&e.label, font_px).unwrap_or(0))
            .max()
            .unwrap_or(0) as i32;
        let (pad, glyph, gap, inset) = (s.px(8.0), s.px(24.0), s.px(8.0), s.px(8.0));
        let row_h = (font_px as f64 * 1.45).round() as i32;
        let bw = pad + glyph + gap + text_w + pad;
        let bh = 2 * pad + row_h * entries.len() as i32;
        let (pxr, pyr) = px;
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
        let corners: Vec<Legend> = match wanted {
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
            let m = axes.map(px);
            let (data, refs) = obstacles(&m);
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
            if attempt == 0 && wanted == Legend::Best && headroom && q < 0.6 {
                let (y0, y1) = axes.y;
                axes.y = if axes.log_y {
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
        Some(LegendPlan {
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
        })
    }
}

impl LegendPlan {
    /// Where it went, for [`LinePlot::layout`](crate::LinePlot::layout).
    pub fn public(&self) -> LegendBox {
        LegendBox {
            corner: self.corner,
            x: self.data_box.0,
            y: self.data_box.1,
            covers_data: self.covers_data,
        }
    }

    /// Draws the box onto `area` (the rectangle is in backend pixels).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let (bx, by) = area.get_base_pixel();
        let r = &self.rect;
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
        let text = TextStyle::from((FONT, self.font_px as f64).into_font())
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (k, e) in self.entries.iter().enumerate() {
            let y = y0 + self.pad + k as i32 * self.row_h + self.row_h / 2;
            let style = e.color.to_plotters().stroke_width(e.width);
            area.draw(&glyph::<DB>(e.glyph, style, x0 + self.pad, y, self.glyph))
                .map_err(render_err)?;
            area.draw_text(&e.label, &text, (x0 + self.pad + self.glyph + self.gap, y))
                .map_err(render_err)?;
        }
        Ok(())
    }
}

/// The little sample drawn in the legend, matching the marks' style.
fn glyph<DB: DrawingBackend>(
    g: Glyph,
    style: ShapeStyle,
    x: i32,
    y: i32,
    len: i32,
) -> DynElement<'static, DB, (i32, i32)> {
    let ends = vec![(x, y), (x + len, y)];
    match g {
        Glyph::Line(LineStyle::Solid) => PathElement::new(ends, style).into_dyn(),
        Glyph::Line(LineStyle::Dashed) => DashedPathElement::new(ends, 6, 4, style).into_dyn(),
        Glyph::Line(LineStyle::Dotted) => DashedPathElement::new(ends, 2, 3, style).into_dyn(),
        Glyph::Line(LineStyle::Points) => {
            Circle::new((x + len / 2, y), 3, style.filled()).into_dyn()
        }
        Glyph::Dot(r) => Circle::new((x + len / 2, y), r, style.filled()).into_dyn(),
    }
}
