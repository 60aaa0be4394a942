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

/// Writes DIR/report.md; returns its path and the count of claims per verdict.
pub fn write(dir: &Path) -> Result<(PathBuf, [usize; 3])> {
    let scale = dir_scale(dir)?;
    let recs = records(dir)?;
    if recs.is_empty() {
        return Err(PaperError::dir(
            dir,
            "no evaluated figure (FIG/figure.json): run `colony paper FIG --out DIR` first",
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
                fmt_est(c.value, c.error),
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
    let missing: Vec<&str> = crate::figs::all()
        .iter()
        .filter(|f| !recs.iter().any(|r| r.id == f.id))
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
