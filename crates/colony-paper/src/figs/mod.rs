//! The figures: parameter points at each scale, and how each is measured and judged.
//!
//! Every run sets only G*, ε*, v0* on the model preset its figure names: `fig1e` for
//! Fig. 1e (calibrated on that strip), `v0.3` for the others (calibrated on the non-motile
//! headline point and the Fig. 1c colony); the friction map runs on the default preset.
//! Strips start from a band at 0.45 cells/σ², below ρ_H ≈ 0.6 (a band at 0.6 starts at
//! P ≈ 100 ε/σ² with a hot tissue), and their profiles and fits leave out the start-up
//! transient: the first half of a test run, the first 1 (quick) or 2 (full) t·k_a.
//!
//! Each figure has its file (`fig3.rs`: its points at every scale and its evaluation);
//! [`all`] lists them with their claims; this module builds the groups of runs they share
//! (strips, colonies, bulk runs and their sizes), and `pipeline` the steps after the runs
//! (reading them, sweep → fit → plot → table, claims).

mod fig1ab;
mod fig1cd;
mod fig1e;
mod fig2a;
mod fig2b;
mod fig3;
mod fig4;
mod fig5;
mod fig6;
pub(crate) mod pipeline;
mod supp;

pub use fig1cd::roughness;

use crate::figure::{Figure, Group, Pt, Scale};
use colony_core::Preset;

const WHY_V03: &str = "calibrated on the non-motile headline point (phase II, T1) and on the Fig. 1c colony staying cohesive (T3); the paper states no friction or cutoff for this figure";
const WHY_FIG1E: &str = "calibrated on this figure's own numbers (T2: the strip's expansion speed and retrograde flow), which the paper reached \"with the right parameters\"; no set that meets T1 and T3 meets them";

/// Steps per t·k_a with the defaults (Δt = 1e-3 τ, k_a = 0.01/τ).
const STEPS_PER_TKA: f64 = 1e5;

/// The figures with a `paper` scale: the 2D colonies at the paper's sizes.
pub const PAPER_SCALE: &[&str] = &["1ab", "1cd", "2a", "6"];

/// The size of a strip: its height Ly, the band it starts from, its duration, the start of
/// its measurement window (t·k_a) and how often it writes a frame and measures (steps).
pub(crate) struct StripSize {
    pub ly: f64,
    pub width: f64,
    pub dur: f64,
    pub win0: f64,
    pub traj: u64,
    pub every: u64,
}

impl StripSize {
    pub(crate) const fn new(
        ly: f64,
        width: f64,
        dur: f64,
        win0: f64,
        traj: u64,
        every: u64,
    ) -> Self {
        StripSize {
            ly,
            width,
            dur,
            win0,
            traj,
            every,
        }
    }
}

pub(crate) fn strip_size(s: Scale) -> StripSize {
    // The strips of Fig. 6 keep their quick size at paper scale: it is the colonies that
    // were too small.
    match s {
        Scale::Test => StripSize::new(10.0, 6.0, 0.1, 0.05, 2000, 50),
        Scale::Quick | Scale::Paper => StripSize::new(15.0, 40.0, 3.0, 1.0, 20000, 200),
        Scale::Full => StripSize::new(30.0, 80.0, 10.0, 2.0, 50000, 200),
    }
}

/// A run config (TOML): `length` (duration or steps) and `max_cells` under `[run]`, the
/// model point every figure starts from (its points set G*, ε*, v0*), then `sections`.
/// Run directories are named by a hash of this text: it must not change for a given size.
fn base_config(length: String, max_cells: Option<f64>, sections: &[(&str, String)]) -> String {
    let mut s = format!("[run]\n{length}\nseed = 1\n");
    if let Some(m) = max_cells {
        s.push_str(&format!("max_cells = {m}\n"));
    }
    s.push_str("[model]\nG = 16.4\nepsilon = 2.0\nv0 = 0.0\n");
    for (name, body) in sections {
        s.push_str(&format!("[{name}]\n{body}\n"));
    }
    s
}

/// A group without analyses.
fn group(name: &str, base: String, points: Vec<Pt>, est_particle_steps: f64) -> Group {
    Group {
        name: name.into(),
        base,
        points,
        analysis: Vec::new(),
        est_particle_steps,
    }
}

fn strip_group(name: &str, s: Scale, points: Vec<Pt>) -> Group {
    strip_group_sized(name, strip_size(s), points)
}

pub(crate) fn strip_group_sized(name: &str, z: StripSize, points: Vec<Pt>) -> Group {
    let cells = z.ly * z.width * 0.6;
    let base = base_config(
        format!("duration = {}", z.dur),
        // A scattering motile strip would grow to thousands of cells: stop it (status
        // max_cells) at 3× the band, which bounds the cost of every strip.
        Some((cells * 3.0).round().max(500.0)),
        &[
            ("geometry", format!("kind = \"strip\"\nLy = {}", z.ly)),
            (
                "init",
                format!("kind = \"band\"\nwidth = {}\ndensity = 0.45", z.width),
            ),
            (
                "output",
                format!("trajectory_every = {}\ntimeseries_every = 200", z.traj),
            ),
            (
                "measure",
                format!(
                    "every = {}\nbin_width = 1.0\nwindow = [{}, {}]\nstress_assignment = \"bond\"",
                    z.every, z.win0, z.dur
                ),
            ),
        ],
    );
    // Strips grow; 1.5 × the initial cells on average.
    group(
        name,
        base,
        points,
        2.0 * 1.5 * cells * z.dur * STEPS_PER_TKA,
    )
}

/// The size of a colony: how it starts, its duration, measurement and fit windows (t·k_a),
/// how often it writes a frame (steps), its mean cells (for the cost estimate) and the
/// cells at which it stops.
struct ColonySize {
    init: &'static str,
    dur: f64,
    window: [f64; 2],
    fit: [f64; 2],
    traj: u64,
    mean_cells: f64,
    max_cells: f64,
}

fn colony_size(s: Scale) -> ColonySize {
    const SINGLE: &str = "kind = \"single\"";
    let (init, dur, window, fit, traj, mean_cells, max_cells) = match s {
        Scale::Test => (
            "kind = \"disk\"\nradius = 3.0\ndensity = 0.45",
            0.1,
            [0.05, 0.1],
            [0.05, 0.1],
            2000,
            15.0,
            500.0,
        ),
        // A scattering motile colony would grow without bound: stop it (status max_cells)
        // at about 4× the non-motile colony's final size.
        Scale::Quick => (
            SINGLE,
            16.0,
            [10.0, 16.0],
            [6.0, 16.0],
            200000,
            400.0,
            4000.0,
        ),
        // The paper's Fig. 1a (t·k_a = 25; Fig. 1c's snapshots stop at 23), with a frame per
        // t·k_a for the snapshots and the late window. It stops at what 3 hours on 2 cores
        // allow for the colonies that grow fastest (G* = 24, the motile one); the others
        // reach t·k_a = 25.
        Scale::Paper => (
            SINGLE,
            25.0,
            [18.0, 25.0],
            [10.0, 25.0],
            100000,
            1500.0,
            5000.0,
        ),
        Scale::Full => (
            SINGLE,
            25.0,
            [18.0, 25.0],
            [10.0, 25.0],
            250000,
            900.0,
            10000.0,
        ),
    };
    ColonySize {
        init,
        dur,
        window,
        fit,
        traj,
        mean_cells,
        max_cells,
    }
}

fn colony_group(name: &str, s: Scale, points: Vec<Pt>) -> Group {
    let z = colony_size(s);
    let base = base_config(
        format!("duration = {}", z.dur),
        Some(z.max_cells),
        &[
            ("geometry", "kind = \"colony\"".into()),
            ("init", z.init.into()),
            (
                "output",
                format!("trajectory_every = {}\ntimeseries_every = 1000", z.traj),
            ),
            (
                "measure",
                format!(
                    "every = {}\nbin_width = 1.0\nwindow = [{}, {}]\nfit_window = [{}, {}]",
                    if s == Scale::Test { 50 } else { 500 },
                    z.window[0],
                    z.window[1],
                    z.fit[0],
                    z.fit[1]
                ),
            ),
        ],
    );
    group(
        name,
        base,
        points,
        2.0 * z.mean_cells * z.dur * STEPS_PER_TKA,
    )
}

/// Bulk measurements as sweep points: a 100-step run in the bulk box, then `colony bulk`
/// on its directory (into run/bulk/).
fn bulk_group(name: &str, s: Scale, points: Vec<Pt>, p_h_only: bool) -> Group {
    let (l, flags, ps) = match s {
        Scale::Test => (
            // The smallest box the cutoff allows with room to shrink; a run cut short by
            // the box limit leaves a partial (still reported) measurement.
            10.0,
            "--relax-max 0.3 --measure 0.16 --baro-relax 0.05 --baro-measure 0.16 --offsets -0.3,0.3",
            1.5e7,
        ),
        Scale::Quick | Scale::Paper => (
            20.0,
            "--relax-max 3 --measure 1 --baro-relax 0.3 --baro-measure 1 --offsets -0.5,0,0.5,1",
            4.5e8,
        ),
        Scale::Full => (30.0, "--offsets -0.5,0,0.5,1,1.5", 1.2e9),
    };
    let base = base_config(
        "steps = 100".into(),
        None,
        &[
            ("geometry", format!("kind = \"bulk\"\nLx = {l}\nLy = {l}")),
            ("init", "kind = \"fill\"\ndensity = 0.45".into()),
            (
                "output",
                "trajectory_every = 100\ntimeseries_every = 100".into(),
            ),
        ],
    );
    let only = if p_h_only { " --p-h-only" } else { "" };
    let mut g = group(name, base, points, if p_h_only { ps / 3.0 } else { ps });
    g.analysis = vec![format!(
        "bulk --box {l} {flags}{only} --threads 1 --quiet --allow-partial"
    )];
    g
}

/// The strips of a figure and the bulk runs that give their P_H (and, unless `p_h_only`,
/// κ and λ).
fn strips_and_bulk(s: Scale, strips: Vec<Pt>, bulk: Vec<Pt>, p_h_only: bool) -> Vec<Group> {
    vec![
        strip_group("strips", s, strips),
        bulk_group("bulk", s, bulk, p_h_only),
    ]
}

fn pname(g: f64, eps: f64, v0: f64) -> String {
    format!("G{g}-eps{eps}-v{v0}")
}

fn pts(list: &[(f64, f64, f64)]) -> Vec<Pt> {
    list.iter()
        .map(|&(g, e, v)| Pt::gev(pname(g, e, v), g, e, v))
        .collect()
}

/// Points at (G*, ε*) over `v0s`.
fn along_v0(g: f64, eps: f64, v0s: &[f64]) -> Vec<Pt> {
    let p: Vec<_> = v0s.iter().map(|&v| (g, eps, v)).collect();
    pts(&p)
}

/// Points at (ε*, v0*) over `gs`.
fn along_g(gs: &[f64], eps: f64, v0: f64) -> Vec<Pt> {
    let p: Vec<_> = gs.iter().map(|&g| (g, eps, v0)).collect();
    pts(&p)
}

// ---------------------------------------------------------------- the list

/// Every figure of the paper, implemented or not.
pub fn all() -> Vec<Figure> {
    vec![
        Figure {
            id: "1ab",
            title: "Fig. 1a/b: non-motile colony under tension",
            paper: "A non-motile colony (ε* = 2, G* = 16.4) grows indefinitely, roughly circular, with a tensile centre built up from the boundary.",
            claims: &[
                (
                    "centre_tension",
                    "the centre of the colony is under tension (P < 0)",
                ),
                ("keeps_growing", "it keeps growing: dr0/dt > 0"),
                (
                    "radius_over_lambda",
                    "it is grown to several screening lengths λ",
                ),
            ],
            groups: Some(fig1ab::groups),
            evaluate: Some(fig1ab::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "1cd",
            title: "Fig. 1c/d: motile colony with fingers",
            paper: "A motile colony (ε* = 2, G* = 15, v0* = 42.1) grows with finger-like protrusions and large tension inside.",
            claims: &[
                (
                    "motile_tension",
                    "the motile colony is under tension inside (P < 0)",
                ),
                (
                    "fingering",
                    "its boundary is fingered: rougher than the non-motile colony's",
                ),
            ],
            groups: Some(fig1cd::groups),
            evaluate: Some(fig1cd::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "1e",
            title: "Fig. 1e: motile strip in physical units",
            paper: "A motile strip (ε* = 2, G* = 17.8, v0* = 238.5) with σ = 20 µm, 1/k_a = 120 h, ε = 2e-12 J: motility 40 µm/h, largest retrograde flow 1 µm/h, expansion 0.1 µm/h.",
            claims: &[
                (
                    "speed_0.1",
                    "expansion speed about 0.1 µm/h (the paper's number, within a factor 1.5)",
                ),
                ("retrograde_1", "largest retrograde flow about 1 µm/h"),
            ],
            groups: Some(fig1e::groups),
            evaluate: Some(fig1e::evaluate),
            preset: Some((Preset::Fig1e, WHY_FIG1E)),
        },
        Figure {
            id: "2a",
            title: "Fig. 2a: N(t) of several colonies",
            paper: "Colonies that grow to infinite size have N ∝ t² asymptotically, motile or not; weak ones stop at a finite size.",
            claims: &[
                ("N_t2", "N ∝ t² for colonies that keep growing (α = 2)"),
                (
                    "sqrtN_linear",
                    "their edge moves at a constant speed: √N grows linearly in t",
                ),
            ],
            groups: Some(fig2a::groups),
            evaluate: Some(fig2a::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "2b",
            title: "Fig. 2b: phase diagram over G* and v0* at ε* = 1",
            paper: "Phases I–IV over (G*, v0*) with the P_H = 0 contour and the critical line P_H = P_H^C; between them colonies grow under tension.",
            claims: &[
                (
                    "positive_grows",
                    "P_H > 0 ⇒ infinite growth under pressure (phase III) of a tissue that stays together",
                ),
                (
                    "phase_II_exists",
                    "some colonies with P_H < 0 grow to infinite size (phase II)",
                ),
            ],
            groups: Some(fig2b::groups),
            evaluate: Some(fig2b::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "3",
            title: "Fig. 3: non-motile strips against the piecewise theory",
            paper: "Pressure builds up from the front to P_H exponentially; the piecewise theory with independently measured bulk parameters and Δx* = 0.7 matches without fitting.",
            claims: &[
                (
                    "bulk_tension",
                    "P_x → P_H < 0 in the bulk of a non-motile strip at ε* = 2, G* = 16.4",
                ),
                ("bulk_is_P_H", "the strip's bulk pressure is the bulk P_H"),
                (
                    "theory_profile",
                    "the piecewise theory matches the measured P_x (χ²/bin < 2)",
                ),
            ],
            groups: Some(fig3::groups),
            evaluate: Some(fig3::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "4",
            title: "Fig. 4: motile strips",
            paper: "Polarization peaks at the edge; pressure follows the motile theory; the tension T is quadratic in v0 and linear in G.",
            claims: &[
                (
                    "motile_theory_profile",
                    "P_x follows the motile theory (χ²/bin < 2)",
                ),
                ("T_quadratic_v0", "T quadratic in v0"),
                ("T_linear_G", "T linear in G"),
            ],
            groups: Some(fig4::groups),
            evaluate: Some(fig4::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "5",
            title: "Fig. 5: expansion speed and the largest tension against motility",
            paper: "The expansion speed is quadratic in v0 at G* = 11.4 and 8.6; the largest tension −P_H^C at which colonies grow rises with v0.",
            claims: &[
                (
                    "speed_quadratic_v0",
                    "the expansion speed is quadratic in v0 (χ²/dof < 2)",
                ),
                (
                    "speed_rises_v0",
                    "the speed rises with v0 (positive quadratic term)",
                ),
                (
                    "critical_tension_rises",
                    "the largest tension −P_H^C at which colonies grow rises with v0",
                ),
            ],
            groups: Some(fig5::groups),
            evaluate: Some(fig5::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "6",
            title: "Fig. 6: 2D colonies against quasi-1d strips",
            paper: "The 2D expansion speed dr0/dt equals the strip's dx0/dt; N_b ∝ N^½.",
            claims: &[
                ("speeds_equal", "dr0/dt ≈ dx0/dt"),
                ("Nb_sqrtN", "N_b ∝ N^½"),
            ],
            groups: Some(fig6::groups),
            evaluate: Some(fig6::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "supp",
            title: "Supplementary: P_H against v0, speed against G",
            paper: "P_H is nearly quadratic in v0; the expansion speed is linear in G.",
            claims: &[
                (
                    "speed_linear_G",
                    "the expansion speed is linear in G (χ²/dof < 2)",
                ),
                (
                    "P_H_quadratic_v0",
                    "P_H is nearly quadratic in v0 (χ²/dof < 2)",
                ),
            ],
            groups: Some(supp::groups),
            evaluate: Some(supp::evaluate),
            preset: Some((Preset::V0_3, WHY_V03)),
        },
        Figure {
            id: "map",
            title: "Phase map over friction and motility: where the paper's points sit",
            paper: "The paper gives no substrate friction γ_b; its motile points (v0* = 42.1, 238.5 at ε* = 2; up to 100 at ε* = 1) hold together in its figures.",
            claims: &[],
            groups: Some(crate::map::groups),
            evaluate: Some(crate::map::evaluate),
            // The map sets γ_b* itself on the default preset (ELJ cut at R_PP).
            preset: None,
        },
    ]
}
