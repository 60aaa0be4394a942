//! Theory-vs-measurement figures (data in, PNG out), drawn with `colony-plot` in the paper's
//! style: measured pressure solid with an error band, theory dashed, velocity dotted, and the
//! predicted and measured expansion speeds in the legend.

use std::path::Path;

use colony_plot::{LinePlot, LineStyle, RenderReport, Series, palette, save_grid_png};

use crate::error::{Result, TheoryError};
use crate::table::ProfileTable;

/// A measured profile in the front frame (x − x0 ≤ 0 inside).
#[derive(Debug, Clone, Copy)]
pub struct MeasuredProfile<'a> {
    /// Positions x − x0.
    pub x_minus_x0: &'a [f64],
    /// Measured P_x (virial).
    pub p_x: &'a [f64],
    /// Standard error of P_x (drawn as a band), if known.
    pub p_x_err: Option<&'a [f64]>,
    /// Measured outward velocity, if available.
    pub v: Option<&'a [f64]>,
    /// Standard error of the velocity (drawn as a band), if known.
    pub v_err: Option<&'a [f64]>,
}

/// One parameter set: its theory table, optional measurement, and the two speeds.
#[derive(Debug, Clone, Copy)]
pub struct ComparisonCurve<'a> {
    /// Legend prefix, e.g. "G* = 17.8".
    pub label: &'a str,
    /// Theory profile (e.g. from [`crate::profile_table`]).
    pub theory: &'a ProfileTable,
    /// Measured profile, if any.
    pub measured: Option<MeasuredProfile<'a>>,
    /// Predicted expansion speed.
    pub speed_theory: f64,
    /// Measured expansion speed and its error.
    pub speed_measured: Option<(f64, f64)>,
}

/// A two-panel figure: pressure (top) and velocity (bottom) against x − x0.
#[derive(Debug, Clone)]
pub struct ComparisonFigure<'a> {
    title: String,
    x_label: String,
    p_label: String,
    v_label: String,
    panel: (u32, u32),
    speed_name: String,
    curves: Vec<ComparisonCurve<'a>>,
}

impl<'a> ComparisonFigure<'a> {
    /// A figure with simulation-unit axis labels and 900×500 px panels.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "x − x0 [σ]".to_string(),
            p_label: "P_x [ε/σ²]".to_string(),
            v_label: "v [σ/τ]".to_string(),
            panel: (900, 500),
            speed_name: "dx0/dt".to_string(),
            curves: Vec::new(),
        }
    }

    /// Overrides the axis labels (e.g. for reduced units).
    pub fn labels(
        mut self,
        x: impl Into<String>,
        p: impl Into<String>,
        v: impl Into<String>,
    ) -> Self {
        self.x_label = x.into();
        self.p_label = p.into();
        self.v_label = v.into();
        self
    }

    /// Name of the expansion speed in the legend (default dx0/dt; dr0/dt for a disk).
    pub fn speed_name(mut self, s: impl Into<String>) -> Self {
        self.speed_name = s.into();
        self
    }

    /// Panel size in pixels (the PNG is one panel wide, two high).
    pub fn panel_size(mut self, w: u32, h: u32) -> Self {
        self.panel = (w, h);
        self
    }

    /// Adds a parameter set.
    pub fn curve(mut self, c: ComparisonCurve<'a>) -> Self {
        self.curves.push(c);
        self
    }

    /// Renders and writes the PNG atomically.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<RenderReport> {
        if self.curves.is_empty() {
            return Err(TheoryError::Plot(colony_plot::PlotError::Empty(
                "comparison figure has no curves".to_string(),
            )));
        }
        let mut title = self.title.clone();
        if let [c] = self.curves.as_slice() {
            title.push_str(&format!(
                " — {} theory {}",
                self.speed_name,
                sig(c.speed_theory)
            ));
            if let Some((v, e)) = c.speed_measured {
                title.push_str(&format!(", measured {} ± {}", sig(v), sig(e)));
            }
        }
        let mut top = LinePlot::new(title)
            .x_label(&self.x_label)
            .y_label(&self.p_label)
            .legend(colony_plot::Legend::Best)
            .hline(0.0, None);
        let mut bottom = LinePlot::new("velocity")
            .x_label(&self.x_label)
            .y_label(&self.v_label)
            .legend(colony_plot::Legend::Best)
            .hline(0.0, None)
            .vline(0.0, None);
        for (i, c) in self.curves.iter().enumerate() {
            let col = palette(i);
            let t = c.theory;
            if let Some(m) = c.measured {
                let speed = c
                    .speed_measured
                    .map(|(v, e)| format!(" ({} = {} ± {})", self.speed_name, sig(v), sig(e)))
                    .unwrap_or_default();
                let mut s =
                    Series::new(format!("{} measured{speed}", c.label), m.x_minus_x0, m.p_x)
                        .color(col);
                if let Some(e) = m.p_x_err {
                    s = s.band(e);
                }
                top = top.series(s);
                if let Some(v) = m.v {
                    let mut s = Series::new(format!("{} measured", c.label), m.x_minus_x0, v)
                        .color(col)
                        .style(LineStyle::Dotted);
                    if let Some(e) = m.v_err {
                        s = s.band(e);
                    }
                    bottom = bottom.series(s);
                }
            }
            top = top.series(
                Series::new(
                    format!(
                        "{} theory ({} = {})",
                        c.label,
                        self.speed_name,
                        sig(c.speed_theory)
                    ),
                    t.x_minus_x0.as_slice(),
                    t.p_x.as_slice(),
                )
                .color(col)
                .style(LineStyle::Dashed),
            );
            bottom = bottom.series(
                Series::new(
                    format!("{} theory", c.label),
                    t.x_minus_x0.as_slice(),
                    t.v.as_slice(),
                )
                .color(col)
                .style(LineStyle::Dashed),
            );
        }
        Ok(save_grid_png(path, &[top, bottom], 1, self.panel)?)
    }
}

/// Three significant digits, scientific outside [1e-3, 1e4).
fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if (1e-3..1e4).contains(&a) {
        let d = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.2e}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn sig_digits() {
        assert_eq!(super::sig(0.12345), "0.123");
        assert_eq!(super::sig(123.45), "123");
        assert_eq!(super::sig(-0.0012345), "-0.00123");
        assert_eq!(super::sig(1.5e-5), "1.50e-5");
    }
}
