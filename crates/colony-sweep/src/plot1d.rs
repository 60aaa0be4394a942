//! `colony sweep plot` over one axis: results columns against a swept parameter, with error
//! bars, one panel per column (`DIR/sweep-<axis>.png` by default).
//!
//! A column is named in full (`phases.speed.value`), without its `.value` (`phases.speed`),
//! or by its last segment when that is unique (`speed`, `P_H`). Its error is the sibling
//! `.error` column (`phases.speed.error`), else `<column>_err` / `<column>_error`.
//!
//! Seed replicas at one x are averaged; the error bar is the larger of their standard error
//! (from the scatter, when there are two or more) and their measurement errors propagated to
//! the mean, so two replicas that happen to agree do not claim a precision the measurement
//! lacks. Other varying axes give one curve each, unless pinned with `--where`.

use crate::collect::{self, Table};
use crate::error::{Result, SweepError};
use crate::plan::Plan;
use colony_plot::{Legend, LinePlot, LineStyle, Series, palette, save_grid_png};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Most curves in one panel (the palette's distinct colours).
const MAX_CURVES: usize = 10;

#[derive(Clone, Debug, Default)]
pub struct Plot1dOptions {
    /// The axis on x; default the only varying axis (seeds are replicas, never an axis).
    pub x: Option<String>,
    /// Results columns, one panel each; default `final_N`.
    pub columns: Vec<String>,
    /// `PATH=VALUE`: keep only points with this value of another axis.
    pub fixed: Vec<(String, String)>,
    pub log_x: bool,
    pub log_y: bool,
    /// Output PNG; default `DIR/sweep-<axis label>.png`.
    pub out: Option<PathBuf>,
}

/// One panel as drawn: the column, its error column and the curves' points.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub column: String,
    pub error_column: Option<String>,
    pub curves: Vec<Curve>,
}

/// One curve: a label (the other axes' values, empty when none vary) and its points sorted
/// by x, each with the mean, the error bar and the number of replicas averaged.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub err: Vec<f64>,
    pub replicas: Vec<usize>,
}

#[derive(Clone, Debug)]
pub struct Plot1dReport {
    pub path: PathBuf,
    pub x: String,
    pub panels: Vec<Panel>,
    /// Points skipped per column because they have no value (not run, failed, no analysis).
    pub missing: Vec<(String, usize)>,
    pub notes: Vec<String>,
}

/// The axes of the sweep that vary, seeds left out: by their values in the points, so a
/// sweep of listed points (a calibration's, a figure's) counts too.
pub fn varying_axes(plan: &Plan) -> Vec<String> {
    plan.axes
        .iter()
        .filter(|a| a.path != "run.seed")
        .filter(|a| {
            let mut seen: Vec<&toml::Value> = Vec::new();
            for p in &plan.points {
                if let Some(v) = p.params.iter().find(|q| q.path == a.path).map(|q| &q.value)
                    && !seen.contains(&v)
                {
                    seen.push(v);
                }
            }
            seen.len() > 1
        })
        .map(|a| a.path.clone())
        .collect()
}

/// `a.b.value.value` -> `a.b`: the quantity a column holds (estimates nest `.value`).
fn quantity(c: &str) -> &str {
    let mut c = c;
    while let Some(s) = c.strip_suffix(".value") {
        c = s;
    }
    c
}

/// Resolves a user's column name against the table: exact, `NAME.value` (nested as
/// estimates are: `phases.speed` is `phases.speed.value.value`), or a unique column whose
/// quantity's last segment is NAME.
pub fn resolve_column(t: &Table, name: &str) -> Result<String> {
    let mut c = name.to_string();
    while t.column(&format!("{c}.value")).is_some() {
        c.push_str(".value");
    }
    if t.column(&c).is_some() {
        return Ok(c);
    }
    let hits: Vec<&String> = t
        .columns
        .iter()
        .filter(|c| {
            let q = quantity(c);
            q.rsplit('.').next() == Some(name) && q.contains('.')
        })
        .collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => {
            let numeric = numeric_columns(t);
            let shown: Vec<&str> = numeric.iter().take(40).map(String::as_str).collect();
            Err(SweepError::Usage(format!(
                "--column `{name}`: no such results column; numeric columns: {}{}",
                if numeric.is_empty() {
                    "none (run `colony sweep run` first)".to_string()
                } else {
                    shown.join(", ")
                },
                if numeric.len() > shown.len() {
                    format!(
                        ", ... ({} more in results.csv)",
                        numeric.len() - shown.len()
                    )
                } else {
                    String::new()
                }
            )))
        }
        many => Err(SweepError::Usage(format!(
            "--column `{name}` matches several columns ({}): give one in full",
            many.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The error column of `col`, if the table has one.
pub fn error_column(t: &Table, col: &str) -> Option<String> {
    let base = col.strip_suffix(".value").unwrap_or(col);
    [
        format!("{base}.error"),
        format!("{base}_err"),
        format!("{base}_error"),
    ]
    .into_iter()
    .find(|c| c != col && t.column(c).is_some())
}

/// Columns with at least one numeric value, errors and bookkeeping left out.
fn numeric_columns(t: &Table) -> Vec<String> {
    const BOOKKEEPING: [&str; 4] = ["index", "attempts", "wall_time_s", "cpu_s"];
    t.columns
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            !BOOKKEEPING.contains(&c.as_str())
                && ![".error", "_err", "_error", ".blocks", ".points", ".rows"]
                    .iter()
                    .any(|e| c.ends_with(e))
                && ![".options.", ".units.", ".in_run.", ".files."]
                    .iter()
                    .any(|m| c.contains(m))
        })
        .filter(|(k, _)| {
            t.rows
                .iter()
                .any(|r| r.get(*k).is_some_and(|v| v.parse::<f64>().is_ok()))
        })
        .map(|(_, c)| quantity(c).to_string())
        .collect()
}

fn matches(have: &str, want: &str) -> bool {
    have == want || matches!((have.parse::<f64>(), want.parse::<f64>()), (Ok(a), Ok(b)) if a == b)
}

/// Mean and error bar of replicas (value, error): see the module doc.
pub fn combine(vals: &[(f64, Option<f64>)]) -> (f64, f64) {
    let n = vals.len() as f64;
    let mean = vals.iter().map(|v| v.0).sum::<f64>() / n;
    let sem = if vals.len() > 1 {
        let var = vals.iter().map(|v| (v.0 - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (var / n).sqrt()
    } else {
        0.0
    };
    let prop = vals
        .iter()
        .filter_map(|v| v.1)
        .filter(|e| e.is_finite())
        .map(|e| e * e)
        .sum::<f64>()
        .sqrt()
        / n;
    (mean, sem.max(prop))
}

/// Per curve: x (by its bits) -> (x, the replicas' (value, error)).
type Replicas = BTreeMap<u64, (f64, Vec<(f64, Option<f64>)>)>;

pub fn plot_1d(dir: &Path, opts: &Plot1dOptions) -> Result<Plot1dReport> {
    let plan = Plan::load(dir)?;
    let table = collect::collect(dir)?;
    let axes: Vec<&str> = plan.axes.iter().map(|a| a.path.as_str()).collect();
    let varying = varying_axes(&plan);
    for (path, _) in &opts.fixed {
        if !axes.contains(&path.as_str()) {
            return Err(SweepError::Usage(format!(
                "--where `{path}`: not an axis of this sweep ({})",
                axes.join(", ")
            )));
        }
    }
    let pinned = |a: &str| opts.fixed.iter().any(|(p, _)| p == a);
    let x = match &opts.x {
        Some(g) if axes.contains(&g.as_str()) => g.clone(),
        Some(g) => {
            return Err(SweepError::Usage(format!(
                "--x `{g}` is not an axis of this sweep; its axes are {}",
                axes.join(", ")
            )));
        }
        None => match varying.as_slice() {
            [one] => one.clone(),
            [] => {
                return Err(SweepError::Usage(
                    "no axis of this sweep varies (other than seeds): nothing to plot against"
                        .into(),
                ));
            }
            many => {
                return Err(SweepError::Usage(format!(
                    "this sweep varies [{}]: give --x (the others become one curve per value, or pin them with --where)",
                    many.join(", ")
                )));
            }
        },
    };
    let keep: Vec<usize> = (0..table.rows.len())
        .filter(|&r| {
            opts.fixed
                .iter()
                .all(|(p, want)| matches(table.get(r, p).unwrap_or(""), want))
        })
        .collect();
    if keep.is_empty() {
        return Err(SweepError::Usage(
            "no point matches the --where filters".into(),
        ));
    }
    // Other axes that still vary among the kept points: one curve per combination.
    let others: Vec<String> = varying
        .iter()
        .filter(|a| **a != x && !pinned(a))
        .filter(|a| {
            let vals: std::collections::BTreeSet<&str> =
                keep.iter().filter_map(|&r| table.get(r, a)).collect();
            vals.len() > 1
        })
        .cloned()
        .collect();
    let curve_key = |r: usize| -> String {
        others
            .iter()
            .map(|a| format!("{a}={}", table.get(r, a).unwrap_or("")))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // Curves in the order of the plan (the spec's order of values).
    let mut keys: Vec<String> = Vec::new();
    for &r in &keep {
        let k = curve_key(r);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    if keys.len() > MAX_CURVES {
        return Err(SweepError::Usage(format!(
            "{} curves (one per value of {}): at most {MAX_CURVES}; pin an axis with --where PATH=VALUE",
            keys.len(),
            others.join(", ")
        )));
    }
    for &r in &keep {
        if table.get(r, &x).is_some() && table.get_f64(r, &x).is_none() {
            return Err(SweepError::Usage(format!(
                "axis `{x}` is not numeric (value `{}`): it cannot be an x axis",
                table.get(r, &x).unwrap_or("")
            )));
        }
    }

    let names: Vec<String> = if opts.columns.is_empty() {
        vec!["final_N".to_string()]
    } else {
        opts.columns.clone()
    };
    let mut panels = Vec::new();
    let mut missing = Vec::new();
    for name in &names {
        let col = resolve_column(&table, name)?;
        let ecol = error_column(&table, &col);
        let mut skipped = 0;
        let mut groups: BTreeMap<usize, Replicas> = BTreeMap::new();
        for &r in &keep {
            let (Some(xv), Some(yv)) = (
                table.get_f64(r, &x),
                table.get_f64(r, &col).filter(|v| v.is_finite()),
            ) else {
                skipped += 1;
                continue;
            };
            let e = ecol.as_ref().and_then(|c| table.get_f64(r, c));
            let k = keys.iter().position(|k| *k == curve_key(r)).unwrap_or(0);
            groups
                .entry(k)
                .or_default()
                .entry(xv.to_bits())
                .or_insert((xv, Vec::new()))
                .1
                .push((yv, e));
        }
        if groups.is_empty() {
            return Err(SweepError::Usage(format!(
                "column `{col}` has no numeric value at any point{}",
                if table
                    .column("state")
                    .is_some_and(|c| { keep.iter().all(|&r| table.rows[r][c] != "done") })
                {
                    " (no point is done yet: `colony sweep run` first)"
                } else {
                    ""
                }
            )));
        }
        let mut curves = Vec::new();
        for (k, pts) in groups {
            let mut v: Vec<(f64, f64, f64, usize)> = pts
                .into_values()
                .map(|(xv, reps)| {
                    let (m, e) = combine(&reps);
                    (xv, m, e, reps.len())
                })
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            curves.push(Curve {
                label: keys[k].clone(),
                x: v.iter().map(|p| p.0).collect(),
                y: v.iter().map(|p| p.1).collect(),
                err: v.iter().map(|p| p.2).collect(),
                replicas: v.iter().map(|p| p.3).collect(),
            });
        }
        if skipped > 0 {
            missing.push((col.clone(), skipped));
        }
        panels.push(Panel {
            column: col,
            error_column: ecol,
            curves,
        });
    }

    let mut notes = Vec::new();
    for (c, n) in &missing {
        notes.push(format!(
            "{n} of {} points have no value of `{c}` (not done, failed, or no such result)",
            keep.len()
        ));
    }
    for p in &panels {
        if p.error_column.is_none() && p.curves.iter().all(|c| c.replicas.iter().all(|&n| n < 2)) {
            notes.push(format!(
                "`{}` has no error column and no replicas: no error bars",
                p.column
            ));
        }
    }

    let mut title_where = String::new();
    if !opts.fixed.is_empty() {
        let w: Vec<String> = opts.fixed.iter().map(|(p, v)| format!("{p}={v}")).collect();
        title_where = format!(" at {}", w.join(", "));
    }
    let plots: Vec<LinePlot> = panels
        .iter()
        .map(|p| {
            let mut fig = LinePlot::new(format!(
                "{}: {} against {x}{title_where}",
                plan.name, p.column
            ))
            .x_label(x.clone())
            .y_label(quantity(&p.column).to_string())
            .log_x(opts.log_x)
            .log_y(opts.log_y)
            .legend(if others.is_empty() {
                Legend::Hidden
            } else {
                Legend::Best
            });
            for (k, c) in p.curves.iter().enumerate() {
                let col = palette(k);
                // A thin line through the means guides the eye; the points carry the label.
                if c.x.len() > 1 {
                    fig = fig.series(
                        Series::new("", c.x.clone(), c.y.clone())
                            .color(col)
                            .width(1),
                    );
                }
                fig = fig.series(
                    Series::new(c.label.clone(), c.x.clone(), c.y.clone())
                        .style(LineStyle::Points)
                        .error_bars(c.err.clone())
                        .color(col)
                        .width(5),
                );
            }
            fig
        })
        .collect();
    let label = plan
        .axes
        .iter()
        .find(|a| a.path == x)
        .map_or(x.as_str(), |a| a.label.as_str())
        .replace(
            |c: char| !c.is_ascii_alphanumeric() && c != '_' && c != '-',
            "_",
        );
    let path = opts
        .out
        .clone()
        .unwrap_or_else(|| dir.join(format!("sweep-{label}.png")));
    let r = save_grid_png(&path, &plots, 1, (1000, 620))
        .map_err(|e| SweepError::Plot(e.to_string()))?;
    if r.skipped_points > 0 {
        notes.push(format!(
            "{} point(s) not drawn: not positive on a log axis",
            r.skipped_points
        ));
    }
    Ok(Plot1dReport {
        path,
        x,
        panels,
        missing,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table::from_csv(
            "index,final_N,phases.speed.value,phases.speed.error,bulk.P_H,bulk.P_H_err,a.x,b.x\n0,10,0.5,0.1,1,0.2,1,2\n",
        )
    }

    #[test]
    fn columns_resolve_by_full_name_value_or_last_segment() {
        let t = table();
        assert_eq!(resolve_column(&t, "final_N").unwrap(), "final_N");
        assert_eq!(
            resolve_column(&t, "phases.speed").unwrap(),
            "phases.speed.value"
        );
        assert_eq!(resolve_column(&t, "speed").unwrap(), "phases.speed.value");
        assert_eq!(resolve_column(&t, "P_H").unwrap(), "bulk.P_H");
        let e = resolve_column(&t, "x").unwrap_err().to_string();
        assert!(e.contains("a.x") && e.contains("b.x"), "{e}");
        let e = resolve_column(&t, "nope").unwrap_err().to_string();
        assert!(e.contains("final_N") && e.contains("phases.speed"), "{e}");
        assert!(!e.contains("speed.error") && !e.contains("index"), "{e}");
        assert_eq!(
            error_column(&t, "phases.speed.value").as_deref(),
            Some("phases.speed.error")
        );
        assert_eq!(
            error_column(&t, "bulk.P_H").as_deref(),
            Some("bulk.P_H_err")
        );
        assert_eq!(error_column(&t, "final_N"), None);
    }

    #[test]
    fn replicas_take_the_larger_of_scatter_and_measurement_error() {
        // One point: its own error.
        assert_eq!(combine(&[(2.0, Some(0.3))]), (2.0, 0.3));
        // Two equal replicas with errors 0.3: propagated 0.3·√2/2, scatter 0.
        let (m, e) = combine(&[(2.0, Some(0.3)), (2.0, Some(0.3))]);
        assert_eq!(m, 2.0);
        assert!((e - 0.3 * 2f64.sqrt() / 2.0).abs() < 1e-12);
        // Scattered replicas without errors: the standard error of the mean.
        let (m, e) = combine(&[(1.0, None), (3.0, None)]);
        assert_eq!(m, 2.0);
        assert!((e - 1.0).abs() < 1e-12);
    }
}
