//! Where the paper's points sit in the model: the phase of a strip over the substrate
//! friction γ_b* and the motility v0*, for the paper's two families (ε* = 2, G* = 16.4;
//! ε* = 1, G* = 8.6 and 11.4). The paper gives no γ_b: this map is what locates it.
//!
//! A screening map, not a figure of the paper: short strips (their phase rule is relaxed to
//! the run's length and recorded in the notes), each bounded by `run.max_cells`.

use crate::data::{Est, est_at};
use crate::error::Result;
use crate::figs::pipeline::phase_plot;
use crate::figs::{StripSize, strip_group_sized, strip_size};
use crate::figure::{Eval, Group, Pt, Scale};
use colony_plot::{Curve, Rgb};

/// (ε*, G*) of each panel.
pub const FAMILIES: [(f64, f64); 3] = [(2.0, 16.4), (1.0, 8.6), (1.0, 11.4)];

/// The largest force one ELJ pair holds, in ε/σ per ε*: the slope of the tail at its
/// inflection, 2.4 ε* (the reference line of the map).
pub const ELJ_MAX_FORCE: f64 = 2.4;

/// The paper's motile v0* at each ε* (marked on the panels), with what they are.
fn paper_v0(eps: f64) -> &'static [(f64, &'static str)] {
    if eps > 1.5 {
        &[(42.1, "Fig. 1c (G* = 15)"), (238.5, "Fig. 1e (G* = 17.8)")]
    } else {
        &[(20.0, "Fig. 2b/5 range"), (100.0, "Fig. 2b/5 range")]
    }
}

pub fn grid(s: Scale) -> (Vec<f64>, Vec<f64>) {
    match s {
        Scale::Test => (vec![0.01, 0.2236], vec![0.0, 60.0]),
        // Six frictions on a log grid 0.003–0.5 (a factor 2.78 apart), five motilities
        // from 0 past scattering (F^M = γ_b*·v0* reaches 270 ε/σ).
        _ => (
            vec![0.003, 0.0083, 0.023, 0.065, 0.18, 0.5],
            vec![0.0, 20.0, 60.0, 180.0, 540.0],
        ),
    }
}

fn size(s: Scale) -> StripSize {
    match s {
        // The figures' test strips: the pipeline, not a phase.
        Scale::Test => strip_size(s),
        Scale::Quick | Scale::Paper => StripSize::new(12.0, 24.0, 1.5, 0.5, 50000, 200),
        Scale::Full => StripSize::new(15.0, 40.0, 4.5, 1.5, 50000, 200),
    }
}

pub fn point_name(eps: f64, g: f64, gb: f64, v0: f64) -> String {
    format!("e{eps}-G{g}-gb{gb}-v{v0}")
}

pub fn groups(s: Scale) -> Vec<Group> {
    let (gbs, v0s) = grid(s);
    let mut pts = Vec::new();
    for &(eps, g) in &FAMILIES {
        for &gb in &gbs {
            for &v0 in &v0s {
                let mut p = Pt::gev(point_name(eps, g, gb, v0), g, eps, v0);
                p.set.push(("model.gamma_b".into(), toml::Value::Float(gb)));
                pts.push(p);
            }
        }
    }
    let z = size(s);
    let mut g = strip_group_sized("strips", size(s), pts);
    // The phase of a short strip: decided from the whole run (documented in the notes);
    // the test scale checks the pipeline and decides nothing, as every figure's.
    if s != Scale::Test {
        g.base
            .push_str(&format!("min_phase_duration = {}\n", z.dur));
    }
    vec![g]
}

/// One strip's outcome.
struct Cell {
    eps: f64,
    g: f64,
    gb: f64,
    v0: f64,
    /// 0 = I … 3 = IV, 4 = uncertain, 5 = runaway (max_cells before the window), 6 = no result.
    phase: usize,
    speed: Option<Est>,
    bulk_p: Option<Est>,
    cluster: Option<f64>,
    status: String,
}

const LABELS: [&str; 7] = [
    "I finite",
    "II growing under tension",
    "III growing under pressure",
    "IV scattered",
    "uncertain",
    "runaway: max_cells before the window (III or IV)",
    "no result",
];

fn read(e: &Eval, p: &Pt) -> Cell {
    let get = |k: &str| p.get(k).unwrap_or(f64::NAN);
    let mut c = Cell {
        eps: get("model.epsilon"),
        g: get("model.G"),
        gb: get("model.gamma_b"),
        v0: get("model.v0"),
        phase: 6,
        speed: None,
        bulk_p: None,
        cluster: None,
        status: "not run".into(),
    };
    let Ok(run) = e.run("strips", &p.name) else {
        return c;
    };
    c.status = run
        .summary
        .get("status")
        .and_then(|s| s.as_str())
        .unwrap_or("?")
        .to_string();
    let Ok(ph) = run.phases() else {
        // It tripled its cells before the measurement window opened.
        if c.status == "max_cells" {
            c.phase = 5;
        }
        return c;
    };
    c.speed = est_at(&ph, &["speed", "value"]);
    c.bulk_p = est_at(&ph, &["bulk_pressure"]);
    c.cluster = ph
        .pointer("/clusters/largest_fraction_mean")
        .and_then(|v| v.as_f64());
    c.phase = crate::data::phase_index(&ph).unwrap_or(6);
    c
}

/// Where v0* = 0 is drawn on the log axis: one grid step below the smallest motility.
fn y_of(v0: f64, v0s: &[f64]) -> f64 {
    let lo = v0s
        .iter()
        .copied()
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    if v0 > 0.0 {
        v0.log10()
    } else {
        lo.log10() - 0.5
    }
}

pub fn evaluate(e: &mut Eval) -> Result<()> {
    let (gbs, v0s) = grid(e.rec.scale);
    let points = e.group("strips")?.points.clone();
    let cells: Vec<Cell> = points.iter().map(|p| read(e, p)).collect();
    let (x0, x1) = (gbs[0].log10() - 0.3, gbs[gbs.len() - 1].log10() + 0.3);
    let ylo = y_of(0.0, &v0s) - 0.3;
    let yhi = v0s.iter().copied().fold(1.0, f64::max).log10();
    for &(eps, g) in &FAMILIES {
        let mut cats: Vec<(Vec<f64>, Vec<f64>)> = vec![(Vec::new(), Vec::new()); LABELS.len()];
        for c in cells.iter().filter(|c| c.eps == eps && c.g == g) {
            cats[c.phase].0.push(c.gb.log10());
            cats[c.phase].1.push(y_of(c.v0, &v0s));
        }
        let mut plot = phase_plot(
            format!(
                "Phase map of strips at ε* = {eps}, G* = {g}: where the paper's v0* can sit \
                 (v0* = 0 drawn on the bottom row)"
            ),
            ("log10 γ_b*  (substrate friction, reduced)", "log10 v0*"),
            // Room above the grid for the legend.
            ((x0, x1), (ylo, yhi + 3.3)),
            cats,
            &LABELS,
        );
        // F^M = γ_b*·v0* (ε/σ per particle) equal to what one ELJ pair holds.
        let fmax = ELJ_MAX_FORCE * eps;
        let line: Vec<(f64, f64)> = (0..=40)
            .map(|i| x0 + (x1 - x0) * i as f64 / 40.0)
            .map(|x| (x, fmax.log10() - x))
            .filter(|&(_, y)| y >= ylo && y <= yhi + 0.2)
            .collect();
        plot = plot.curve(Curve {
            label: format!("F^M = γ_b*·v0* = {fmax:.1} ε/σ (one ELJ pair's hold)"),
            color: Rgb(0, 0, 0),
            dashed: true,
            lines: vec![line],
        });
        for (k, &(v0, what)) in paper_v0(eps).iter().enumerate() {
            plot = plot.curve(Curve {
                label: format!("paper: v0* = {v0}, {what}"),
                color: [Rgb(255, 127, 14), Rgb(140, 86, 75)][k % 2],
                dashed: true,
                lines: vec![vec![(x0, v0.log10()), (x1, v0.log10())]],
            });
        }
        let eps_tag = if eps > 1.5 { "2" } else { "1" };
        plot.save_png(e.plot_path(&format!("map_eps{eps_tag}_G{g}.png")))?;
    }
    let rows: Vec<Vec<f64>> = cells
        .iter()
        .map(|c| {
            let (s, se) = c.speed.unwrap_or((f64::NAN, f64::NAN));
            let (p, pe) = c.bulk_p.unwrap_or((f64::NAN, f64::NAN));
            vec![
                c.eps,
                c.g,
                c.gb,
                c.v0,
                c.gb * c.v0,
                c.phase as f64,
                s,
                se,
                p,
                pe,
                c.cluster.unwrap_or(f64::NAN),
                f64::from(u8::from(c.status == "max_cells")),
            ]
        })
        .collect();
    e.table(
        "map.csv",
        "epsilon,G,gamma_b,v0,F_M,phase_index(0=I..3=IV;4=uncertain;5=runaway;6=no result),speed,speed_err,bulk_P,bulk_P_err,largest_cluster_fraction,stopped_at_max_cells",
        &rows,
    )?;
    let z = size(e.rec.scale);
    e.note(format!(
        "Strips {w}σ wide and {ly}σ long (periodic), {dur} t·k_a each, profiles and fits over \
         t·k_a = {w0}–{dur}; stopped at 3× their initial cells (max_cells). The phase rule's \
         minimum duration is lowered to the run length ({dur} t·k_a): a screening map, whose \
         phases near a boundary are less sure than those of the 4.5 t·k_a strips of Fig. 2b.",
        w = z.width,
        ly = z.ly,
        dur = z.dur,
        w0 = z.win0,
    ));
    if e.rec.scale == Scale::Test {
        e.note("At the test scale the phase rule is not relaxed: every phase is uncertain.");
    }
    e.note(
        "γ_b* = γ_b k_a σ²/ε; F^M = γ_b·v0 per particle (model.motility_force = \"particle\"), \
         in ε/σ equal to γ_b*·v0*; D_R = 3k_BT/(γ_b σ²) (the Einstein relation), so the \
         persistence v0/D_R = F^M σ²/(3k_BT) grows with γ_b at fixed v0.",
    );
    for &(eps, g) in &FAMILIES {
        e.note(summary(&cells, eps, g));
    }
    Ok(())
}

/// One sentence per family: the friction range of each phase at each motility.
fn summary(cells: &[Cell], eps: f64, g: f64) -> String {
    let mut by_v0: Vec<f64> = cells
        .iter()
        .filter(|c| c.eps == eps && c.g == g)
        .map(|c| c.v0)
        .collect();
    by_v0.sort_by(f64::total_cmp);
    by_v0.dedup();
    let short = ["I", "II", "III", "IV", "?", "runaway", "–"];
    let rows: Vec<String> = by_v0
        .iter()
        .map(|&v0| {
            let mut cs: Vec<&Cell> = cells
                .iter()
                .filter(|c| c.eps == eps && c.g == g && c.v0 == v0)
                .collect();
            cs.sort_by(|a, b| a.gb.total_cmp(&b.gb));
            let seq: Vec<String> = cs
                .iter()
                .map(|c| format!("{}:{}", c.gb, short[c.phase]))
                .collect();
            format!("v0* = {v0}: {}", seq.join(" "))
        })
        .collect();
    format!(
        "ε* = {eps}, G* = {g}, phase by γ_b* at each v0*: {}.",
        rows.join("; ")
    )
}
