//! `colony sweep plot`: the phase diagram over two axes. Points are coloured by phase (the
//! majority over seed replicas); the P_H = 0 line is drawn where points carry a bulk P_H and
//! the predicted boundary P_H = P_H^C where they also carry P_H^C (both by linear
//! interpolation on the grid of the two axes).

use crate::collect::{self, Phase, Table};
use crate::error::{Result, SweepError};
use crate::plan::Plan;
use crate::spec::value_text;
use colony_plot::{Legend, LinePlot, LineStyle, Rgb, Series};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const DEFAULT_PNG: &str = "phase-diagram.png";

#[derive(Clone, Debug, Default)]
pub struct PlotOptions {
    /// Axis paths; default the first two axes that vary (seeds are replicas, never an axis).
    pub x: Option<String>,
    pub y: Option<String>,
    /// `PATH=VALUE`: keep only points with this value of another varying axis.
    pub fixed: Vec<(String, String)>,
    pub out: Option<PathBuf>,
}

#[derive(Clone, Debug)]
pub struct PlotReport {
    pub path: PathBuf,
    pub x: String,
    pub y: String,
    /// Sweep points drawn (replicas included) and distinct (x, y) positions.
    pub points: usize,
    pub positions: usize,
    /// Positions per phase label.
    pub counts: Vec<(String, usize)>,
    pub provisional: usize,
    pub ph_line: bool,
    pub boundary_line: bool,
    pub notes: Vec<String>,
}

fn phase_color(p: Option<Phase>) -> Rgb {
    match p {
        Some(Phase::I) => Rgb(31, 119, 180),
        Some(Phase::II) => Rgb(44, 160, 44),
        Some(Phase::III) => Rgb(214, 39, 40),
        Some(Phase::IV) => Rgb(255, 127, 14),
        None => Rgb(160, 160, 160),
    }
}

/// The column holding a quantity, by the last segment of its name (case-insensitive),
/// preferring the sources in `prefer` order.
fn find_column(t: &Table, names: &[&str], prefer: &[&str]) -> Option<String> {
    let mut hits: Vec<&String> = t
        .columns
        .iter()
        .filter(|c| {
            // `bulk.P_H` or `bulk.P_H.value`.
            let c = c.strip_suffix(".value").unwrap_or(c);
            let last = c.rsplit('.').next().unwrap_or(c).to_ascii_lowercase();
            names.contains(&last.as_str()) && c.contains('.') && !c.starts_with("summary.")
        })
        .collect();
    hits.sort_by_key(|c| {
        prefer
            .iter()
            .position(|p| c.starts_with(p))
            .unwrap_or(prefer.len())
    });
    hits.first().map(|s| s.to_string())
}

/// Per phase: x, y, positions with provisional phases, positions with uncertain ones.
type Cat = (Vec<f64>, Vec<f64>, usize, usize);

struct Pos {
    x: f64,
    y: f64,
    phases: Vec<Option<Phase>>,
    provisional: usize,
    uncertain: usize,
    p_h: Vec<f64>,
    p_h_c: Vec<f64>,
}

pub fn plot(dir: &Path, opts: &PlotOptions) -> Result<PlotReport> {
    let plan = Plan::load(dir)?;
    let table = collect::collect(dir)?;
    let axes: Vec<&str> = plan.axes.iter().map(|a| a.path.as_str()).collect();
    let varying: Vec<&str> = plan
        .axes
        .iter()
        .filter(|a| a.values.len() > 1 && a.path != "run.seed")
        .map(|a| a.path.as_str())
        .collect();
    let pick = |given: &Option<String>, skip: Option<&str>| -> Result<String> {
        match given {
            Some(g) => {
                if !axes.contains(&g.as_str()) {
                    return Err(SweepError::Usage(format!("`{g}` is not an axis of this sweep; its axes are {}", axes.join(", "))));
                }
                Ok(g.clone())
            }
            None => varying
                .iter()
                .find(|a| Some(**a) != skip)
                .map(|a| a.to_string())
                .ok_or_else(|| SweepError::Usage(format!(
                    "need two varying axes for a phase diagram; this sweep varies [{}]: give --x and --y",
                    varying.join(", ")
                ))),
        }
    };
    let x = pick(&opts.x, opts.y.as_deref())?;
    let y = pick(&opts.y, Some(x.as_str()))?;
    if x == y {
        return Err(SweepError::Usage(format!("--x and --y are both `{x}`")));
    }
    for (path, _) in &opts.fixed {
        if !axes.contains(&path.as_str()) {
            return Err(SweepError::Usage(format!(
                "--where `{path}`: not an axis of this sweep ({})",
                axes.join(", ")
            )));
        }
    }

    // Rows kept by --where; other varying axes must be pinned.
    let keep: Vec<usize> = (0..table.rows.len())
        .filter(|&r| {
            opts.fixed.iter().all(|(path, want)| {
                let have = table.get(r, path).unwrap_or("");
                have == want || matches!((have.parse::<f64>(), want.parse::<f64>()), (Ok(a), Ok(b)) if a == b)
            })
        })
        .collect();
    if keep.is_empty() {
        return Err(SweepError::Usage(
            "no point matches the --where filters".into(),
        ));
    }
    for a in &plan.axes {
        if a.path == x || a.path == y || a.path == "run.seed" {
            continue;
        }
        let vals: std::collections::BTreeSet<&str> =
            keep.iter().filter_map(|&r| table.get(r, &a.path)).collect();
        if vals.len() > 1 {
            return Err(SweepError::Usage(format!(
                "axis `{}` varies ({}): pick one value with --where {}={}",
                a.path,
                vals.iter().cloned().collect::<Vec<_>>().join(", "),
                a.path,
                value_text(&a.values[0])
            )));
        }
    }

    let ph_col = find_column(
        &table,
        &["p_h", "ph", "p_homeostatic"],
        &["bulk", "theory", "phases"],
    );
    let phc_col = find_column(
        &table,
        &["p_h_c", "p_hc", "ph_c", "p_h^c"],
        &["theory", "phases", "bulk"],
    );
    let mut pos: Vec<Pos> = Vec::new();
    for &r in &keep {
        let (Some(xv), Some(yv)) = (table.get_f64(r, &x), table.get_f64(r, &y)) else {
            return Err(SweepError::Usage(format!(
                "axes `{x}` and `{y}` must be numeric to plot"
            )));
        };
        let phase = table.get(r, "phase").and_then(Phase::parse);
        let prov = table
            .get(r, "phase_source")
            .is_some_and(|s| s.starts_with("provisional"));
        let i = match pos.iter().position(|p| p.x == xv && p.y == yv) {
            Some(i) => i,
            None => {
                pos.push(Pos {
                    x: xv,
                    y: yv,
                    phases: Vec::new(),
                    provisional: 0,
                    uncertain: 0,
                    p_h: Vec::new(),
                    p_h_c: Vec::new(),
                });
                pos.len() - 1
            }
        };
        let p = &mut pos[i];
        p.phases.push(phase);
        p.provisional += prov as usize;
        p.uncertain += (table.get(r, "phase_uncertain") == Some("true")) as usize;
        if let Some(v) = ph_col
            .as_ref()
            .and_then(|c| table.get_f64(r, c))
            .filter(|v| v.is_finite())
        {
            p.p_h.push(v);
        }
        if let Some(v) = phc_col
            .as_ref()
            .and_then(|c| table.get_f64(r, c))
            .filter(|v| v.is_finite())
        {
            p.p_h_c.push(v);
        }
    }

    // Majority phase per position; a tie between phases goes to the lower phase.
    let mut cats: BTreeMap<Option<Phase>, Cat> = BTreeMap::new();
    let mut mixed = 0;
    for p in &pos {
        let mut votes: BTreeMap<Option<Phase>, usize> = BTreeMap::new();
        for ph in &p.phases {
            *votes.entry(*ph).or_default() += 1;
        }
        let known: Vec<(&Option<Phase>, &usize)> =
            votes.iter().filter(|(k, _)| k.is_some()).collect();
        let best = known
            .iter()
            .max_by_key(|(k, n)| (**n, std::cmp::Reverse(**k)))
            .map(|(k, _)| **k)
            .unwrap_or(None);
        if known.len() > 1 {
            mixed += 1;
        }
        let e = cats.entry(best).or_default();
        e.0.push(p.x);
        e.1.push(p.y);
        e.2 += (p.provisional > 0) as usize;
        e.3 += (p.uncertain > 0) as usize;
    }
    let provisional: usize = pos.iter().filter(|p| p.provisional > 0).count();

    let xs: Vec<f64> = pos.iter().map(|p| p.x).collect();
    let ys: Vec<f64> = pos.iter().map(|p| p.y).collect();
    let (xr, mut yr) = (padded(&xs), padded(&ys));
    // Head room for the legend, which goes to a corner the points leave free.
    yr.1 += 0.3 * (yr.1 - yr.0);
    let mut title = format!("{}: phases over ({x}, {y})", plan.name);
    if !opts.fixed.is_empty() {
        let w: Vec<String> = opts.fixed.iter().map(|(p, v)| format!("{p}={v}")).collect();
        title.push_str(&format!(" at {}", w.join(", ")));
    }
    if provisional > 0 {
        title.push_str(" (phases provisional: no colony analyze yet)");
    }
    let mut fig = LinePlot::new(title)
        .x_label(x.clone())
        .y_label(y.clone())
        .x_range(xr.0, xr.1)
        .y_range(yr.0, yr.1)
        .legend(Legend::Best)
        .size(1000, 760);
    let mut counts = Vec::new();
    for (ph, (cx, cy, nprov, nunc)) in &cats {
        let mut label = ph.map_or("no phase (failed / undetermined)".to_string(), |p| {
            p.description().to_string()
        });
        if *nunc > 0 {
            label.push_str(&format!(" [uncertain {nunc}/{}]", cx.len()));
        }
        if *nprov > 0 {
            label.push_str(&format!(" [provisional {nprov}/{}]", cx.len()));
        }
        counts.push((ph.map_or("none", |p| p.code()).to_string(), cx.len()));
        fig = fig.series(
            Series::new(label, cx.clone(), cy.clone())
                .color(phase_color(*ph))
                .style(LineStyle::Points)
                .width(6),
        );
    }

    let mut notes = Vec::new();
    if provisional > 0 {
        notes.push(format!(
            "{provisional} of {} positions have provisional phases (no `colony analyze` result): I from extinction or a stalled N(t), II/III from the sign of the colony's mean virial pressure, IV not detected",
            pos.len()
        ));
    }
    if mixed > 0 {
        notes.push(format!(
            "{mixed} positions have replicas in different phases; the majority is shown"
        ));
    }
    let grid = Grid::new(&pos);
    let ph_zero = if ph_col.is_some() {
        let line = grid.zero_line(&pos, |p| mean(&p.p_h), "P_H = 0 (bulk)");
        if line.is_none() {
            notes.push("P_H does not change sign on the grid: no P_H = 0 line".into());
        }
        line
    } else {
        notes.push("no bulk P_H in the results (run `colony bulk` through the spec's analysis): no P_H = 0 line".into());
        None
    };
    let boundary = if ph_col.is_some() && phc_col.is_some() {
        let label = "predicted boundary P_H = P_H^C";
        grid.zero_line(&pos, |p| mean(&p.p_h) - mean(&p.p_h_c), label)
    } else {
        notes.push("no P_H^C in the results: no predicted phase boundary".into());
        None
    };
    let (ph_line, boundary_line) = (ph_zero.is_some(), boundary.is_some());
    if let Some(line) = ph_zero {
        fig = fig.series(line.color(Rgb(0, 0, 0)).style(LineStyle::Dashed).width(2));
    }
    if let Some(line) = boundary {
        let purple = Rgb(148, 103, 189);
        fig = fig.series(line.color(purple).style(LineStyle::Dotted).width(3));
    }
    let path = opts.out.clone().unwrap_or_else(|| dir.join(DEFAULT_PNG));
    fig.save_png(&path)
        .map_err(|e| SweepError::Plot(e.to_string()))?;
    Ok(PlotReport {
        path,
        x,
        y,
        points: keep.len(),
        positions: pos.len(),
        counts,
        provisional,
        ph_line,
        boundary_line,
        notes,
    })
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn padded(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.08 * span
    } else {
        (lo.abs() * 0.1).max(1.0)
    };
    (lo - pad, hi + pad)
}

/// All segments in one series, separated by NaN (a gap breaks a line).
fn segments(label: &str, segs: &[[(f64, f64); 2]]) -> Series {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for s in segs {
        x.extend([s[0].0, s[1].0, f64::NAN]);
        y.extend([s[0].1, s[1].1, f64::NAN]);
    }
    Series::new(label, x, y)
}

/// The rectilinear grid spanned by the distinct x and y values.
pub(crate) struct Grid {
    xs: Vec<f64>,
    ys: Vec<f64>,
    at: BTreeMap<(usize, usize), usize>,
}

impl Grid {
    fn new(pos: &[Pos]) -> Grid {
        let uniq = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let xs = uniq(pos.iter().map(|p| p.x).collect());
        let ys = uniq(pos.iter().map(|p| p.y).collect());
        let mut at = BTreeMap::new();
        for (k, p) in pos.iter().enumerate() {
            let i = xs.iter().position(|&v| v == p.x).unwrap_or(0);
            let j = ys.iter().position(|&v| v == p.y).unwrap_or(0);
            at.insert((i, j), k);
        }
        Grid { xs, ys, at }
    }

    /// The zero line of `f` as one series, or None where `f` does not change sign.
    fn zero_line(&self, pos: &[Pos], f: impl Fn(&Pos) -> f64, label: &str) -> Option<Series> {
        let segs = self.contour(pos, f);
        (!segs.is_empty()).then(|| segments(label, &segs))
    }

    /// Zero line of f by marching squares: the crossings on each grid cell's edges, paired.
    fn contour(&self, pos: &[Pos], f: impl Fn(&Pos) -> f64) -> Vec<[(f64, f64); 2]> {
        let val = |i: usize, j: usize| self.at.get(&(i, j)).map_or(f64::NAN, |&k| f(&pos[k]));
        let vals: BTreeMap<(usize, usize), f64> =
            self.at.keys().map(|&(i, j)| ((i, j), val(i, j))).collect();
        contour_grid(&self.xs, &self.ys, &|i, j| {
            vals.get(&(i, j)).copied().unwrap_or(f64::NAN)
        })
    }
}

/// Marching squares on values `v(i, j)` at `(xs[i], ys[j])`; cells with a missing corner are
/// skipped. Zero counts as positive, so a line never runs through a node twice.
pub fn contour_grid(
    xs: &[f64],
    ys: &[f64],
    v: &dyn Fn(usize, usize) -> f64,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    if xs.len() < 2 || ys.len() < 2 {
        return out;
    }
    for i in 0..xs.len() - 1 {
        for j in 0..ys.len() - 1 {
            let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let f: Vec<f64> = c.iter().map(|&(a, b)| v(a, b)).collect();
            if f.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let pt = |k: usize| (xs[c[k].0], ys[c[k].1]);
            let mut cross = Vec::new();
            for k in 0..4 {
                let (a, b) = (k, (k + 1) % 4);
                if (f[a] < 0.0) != (f[b] < 0.0) {
                    let t = f[a] / (f[a] - f[b]);
                    let (pa, pb) = (pt(a), pt(b));
                    cross.push((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)));
                }
            }
            match cross.len() {
                2 => out.push([cross[0], cross[1]]),
                4 => {
                    // Saddle: the cell centre's sign decides which crossings pair up.
                    let centre = f.iter().sum::<f64>() / 4.0;
                    if (centre < 0.0) == (f[0] < 0.0) {
                        out.push([cross[0], cross[3]]);
                        out.push([cross[1], cross[2]]);
                    } else {
                        out.push([cross[0], cross[1]]);
                        out.push([cross[2], cross[3]]);
                    }
                }
                _ => {}
            }
        }
    }
    out
}
