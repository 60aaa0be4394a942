//! `colony-paper`: the figures of Yao & Elgeti, "Free Growth under Tension", as parameter
//! points (sweep points of `colony-sweep`), measurements, plots and claims whose verdicts
//! the program computes ([`verdict::judge`]), plus the report over a directory of figures.
//!
//! - [`figure`]: scales, groups of runs, planning, evaluation and `FIG/figure.json`.
//! - [`figs`]: the figure definitions (points per scale, evaluation, claims).
//! - [`verdict`]: agrees / disagrees / inconclusive from value ± error.
//! - [`fit`]: the least-squares fits the claims use.
//! - [`map`]: the friction–motility phase map that locates the paper's points (`colony paper map`).
//! - [`data`]: reading the runs' outputs; [`report`]: `report.md`.
//! - [`session`]: one call over several figures: planned together, a run pool, core hours.
//!
//! The library prints nothing; `colony paper` reports.

pub mod data;
pub mod error;
pub mod figs;
pub mod figure;
pub mod fit;
pub mod late;
pub mod map;
pub mod report;
pub mod session;
pub mod verdict;

pub use error::{PaperError, Result};
pub use figure::{Figure, FigureRecord, Scale};
pub use verdict::{Target, Verdict, judge};

/// The figure with this id (`1ab`, `3`, ...; a leading `fig` is accepted).
pub fn find(id: &str) -> Result<Figure> {
    let id = id.strip_prefix("fig").unwrap_or(id);
    figs::all()
        .into_iter()
        .find(|f| f.id == id)
        .ok_or_else(|| PaperError::UnknownFigure(id.into()))
}
