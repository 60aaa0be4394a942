//! `report.md` over a directory of evaluated figures: each figure's plots, its claims and
//! the parameters and cost of each run, then one table of every claim.

use crate::error::{PaperError, Result};
use crate::figure::{FIGURE_JSON, FigureRecord, Scale, dir_scale};
use crate::verdict::Verdict;
use std::fmt::Write;
use std::path::{Path, PathBuf};

pub const REPORT: &str = "report.md";

fn fmt_est(v: Option<f64>, e: Option<f64>) -> String {
    match (v, e) {
        (Some(v), Some(e)) if e > 0.0 => format!("{v:.4} ± {e:.4}"),
        (Some(v), _) => format!("{v:.4}"),
        _ => "—".into(),
    }
}

/// Reads every `FIG/figure.json` under `dir`, in the order of [`crate::figs::all`].
pub fn records(dir: &Path) -> Result<Vec<FigureRecord>> {
    let mut out = Vec::new();
    for f in crate::figs::all() {
        let p = dir.join(f.id).join(FIGURE_JSON);
        if p.exists() {
            let s = std::fs::read_to_string(&p).map_err(|e| PaperError::io(&p, e))?;
            out.push(serde_json::from_str(&s).map_err(|e| PaperError::parse(&p, e))?);
        }
    }
    Ok(out)
}

/// A figure of this directory's scale that is not in the report although it was started
/// here: its id and why (runs not done, or runs done but never evaluated, or a damaged
/// figure.json).
#[derive(Clone, Debug, PartialEq)]
pub struct Unfinished {
    pub id: String,
    pub why: String,
}

/// Figures started in `dir` (their run directories are planned) without a readable
/// `FIG/figure.json`, and figures whose figure.json is damaged.
pub fn unfinished(dir: &Path, scale: Scale) -> Vec<Unfinished> {
    let mut out = Vec::new();
    for f in crate::figs::all() {
        if !(f.implemented() && f.has_scale(scale)) {
            continue;
        }
        let p = dir.join(f.id).join(FIGURE_JSON);
        if p.exists() {
            if let Err(e) = std::fs::read_to_string(&p)
                .map_err(|e| e.to_string())
                .and_then(|s| serde_json::from_str::<FigureRecord>(&s).map_err(|e| e.to_string()))
            {
                out.push(Unfinished {
                    id: f.id.into(),
                    why: format!("{}/{FIGURE_JSON} is damaged ({e})", f.id),
                });
            }
            continue;
        }
        let groups = f.groups(scale);
        let planned = groups.iter().any(|g| {
            dir.join(crate::figure::RUNS_DIR)
                .join(crate::figure::run_dir_name(g))
                .join(colony_sweep::plan::PLAN_FILE)
                .exists()
        });
        if !planned {
            continue;
        }
        let total: usize = groups.iter().map(|g| g.points.len()).sum();
        let why = match crate::figure::needed(&f, scale, dir) {
            Ok(left) if left.is_empty() => format!(
                "its {total} run(s) are done but it was not evaluated (interrupted): `colony paper {} --scale {} --out {}` evaluates it",
                f.id,
                scale.name(),
                dir.display()
            ),
            Ok(left) => {
                let names: Vec<String> = left
                    .iter()
                    .take(3)
                    .map(|n| format!("{} ({})", n.label, n.state))
                    .collect();
                format!(
                    "interrupted: {} of {total} run(s) not done, e.g. {}",
                    left.len(),
                    names.join(", ")
                )
            }
            Err(e) => format!("interrupted: its runs cannot be read ({e})"),
        };
        out.push(Unfinished {
            id: f.id.into(),
            why,
        });
    }
    out
}

/// The figure.json files that parse (the damaged ones are in [`unfinished`]).
fn records_readable(dir: &Path) -> Vec<FigureRecord> {
    crate::figs::all()
        .iter()
        .filter_map(|f| {
            let s = std::fs::read_to_string(dir.join(f.id).join(FIGURE_JSON)).ok()?;
            serde_json::from_str(&s).ok()
        })
        .collect()
}

/// Writes DIR/report.md; returns its path and the count of claims per verdict.
pub fn write(dir: &Path) -> Result<(PathBuf, [usize; 3])> {
    let scale = dir_scale(dir)?;
    let left = unfinished(dir, scale);
    // A damaged figure.json is listed as such rather than stopping the report.
    let recs: Vec<FigureRecord> = records_readable(dir);
    if recs.is_empty() {
        let started: Vec<String> = left
            .iter()
            .map(|u| format!("{}: {}", u.id, u.why))
            .collect();
        return Err(PaperError::dir(
            dir,
            if started.is_empty() {
                "no evaluated figure (FIG/figure.json): run `colony paper FIG --out DIR` first"
                    .to_string()
            } else {
                format!("no evaluated figure; {}", started.join("; "))
            },
        ));
    }
    let mut s = String::new();
    let mut counts = [0usize; 3];
    let _ = writeln!(
        s,
        "# Free Growth under Tension, reproduced at scale `{}`\n",
        scale.name()
    );
    let caveat = match scale {
        Scale::Test => {
            "at scale `test` the runs are far too short and small for any claim to be expected to hold"
        }
        Scale::Quick => {
            "at scale `quick` the strips, colonies and bulk boxes are smaller and the runs shorter than the paper's"
        }
        Scale::Paper => {
            "at scale `paper` the colonies have the paper's sizes, but the strips and bulk boxes are the quick ones"
        }
        Scale::Full => "it says what the model with these parameters gives",
    };
    let _ = writeln!(
        s,
        "Made by `colony paper`; every verdict below is computed by the program from the \
         measured value and its error (agreement within 2 errors, or a sign 2 errors from zero; \
         inconclusive when the error is too large to decide). A disagreement is a result: \
         {caveat}.\n"
    );
    // Figures share runs: count each once.
    let mut seen = std::collections::HashSet::new();
    let (mut wall, mut ps) = (0.0, 0.0);
    for r in &recs {
        for x in &r.runs {
            if seen.insert((x.group.clone(), x.point.clone())) {
                wall += x.wall_s;
                ps += x.particle_steps;
            }
        }
    }
    let _ = writeln!(
        s,
        "{} figure(s), {} distinct runs (figures share identical runs), {wall:.0} s of run time \
         summed over runs (one core each), {ps:.3e} particle-steps.\n",
        recs.len(),
        seen.len()
    );
    let _ = writeln!(
        s,
        "## Claims\n\n| figure | claim | measured | value | target | verdict | why |\n|---|---|---|---|---|---|---|"
    );
    for r in &recs {
        for c in &r.claims {
            counts[match c.verdict {
                Verdict::Agrees => 0,
                Verdict::Disagrees => 1,
                Verdict::Inconclusive => 2,
            }] += 1;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | **{}** | {} |",
                r.id,
                c.claim,
                c.quantity,
                fmt_est(c.measured.value, c.measured.error),
                c.target,
                c.verdict.label(),
                c.reason
            );
        }
    }
    let _ = writeln!(
        s,
        "\n{} agree, {} disagree, {} inconclusive.\n",
        counts[0], counts[1], counts[2]
    );
    for r in &recs {
        let _ = writeln!(s, "## {}\n\n{}\n", r.title, r.paper);
        for p in &r.plots {
            let _ = writeln!(s, "![{p}]({}/{p})\n", r.id);
        }
        if !r.tables.is_empty() {
            let t: Vec<String> = r
                .tables
                .iter()
                .map(|t| format!("[{t}]({}/{t})", r.id))
                .collect();
            let _ = writeln!(s, "Tables: {}\n", t.join(", "));
        }
        for n in &r.notes {
            let _ = writeln!(s, "- {n}");
        }
        let _ = writeln!(
            s,
            "\n| group | run | parameters | status | cells | t·k_a | wall s | particle-steps |\n|---|---|---|---|---|---|---|---|"
        );
        for x in &r.runs {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:.1} | {:.3e} |",
                x.group,
                x.point,
                x.params,
                x.status,
                x.cells.map_or("—".into(), |c| c.to_string()),
                x.t_ka.map_or("—".into(), |t| format!("{t:.2}")),
                x.wall_s,
                x.particle_steps
            );
        }
        let _ = writeln!(s);
    }
    if !left.is_empty() {
        let _ = writeln!(s, "## Started here but not in this report\n");
        for u in &left {
            let _ = writeln!(s, "- **{}**: {}", u.id, u.why);
        }
        let _ = writeln!(s);
    }
    let missing: Vec<&str> = crate::figs::all()
        .iter()
        .filter(|f| !recs.iter().any(|r| r.id == f.id) && !left.iter().any(|u| u.id == f.id))
        .map(|f| f.id)
        .collect();
    if !missing.is_empty() {
        let _ = writeln!(
            s,
            "## Not in this report\n\n{} (not run here, or not yet implemented: `colony paper list`).",
            missing.join(", ")
        );
    }
    let path = dir.join(REPORT);
    colony_sweep::point::write_atomic(&path, s.as_bytes())?;
    Ok((path, counts))
}
