//! Initial conditions: one cell, a disk or band of cells, a filled periodic box, or a
//! frame of an earlier trajectory. Lattice fills place the two particles of a cell on
//! neighbouring sites of a triangular lattice, so no two particles start in the
//! repulsive core.

use crate::config::{Config, InitKind, Params};
use crate::error::{ColonyError, Result};
use crate::geometry::SimBox;
use crate::rng::{self, Purpose};
use crate::state::{NO_PARENT, NewCell, State};
use std::f64::consts::TAU;

/// Builds the initial state of a run.
///
/// ```
/// let cfg = colony_core::Config::from_toml_str("[geometry]\nkind = \"strip\"\n[init]\nkind = \"band\"\n").unwrap();
/// let st = colony_core::init::initial_state(&cfg, &cfg.params().unwrap()).unwrap();
/// assert_eq!(st.particles.len(), 2 * st.cells.len());
/// st.validate().unwrap();
/// ```
pub fn initial_state(cfg: &Config, p: &Params) -> Result<State> {
    let bx = cfg.geometry.sim_box();
    let i = &cfg.init;
    let mut st = State::new(bx);
    let sites: Vec<[[f64; 2]; 2]> = match i.kind {
        InitKind::Single => vec![[[-0.5, 0.0], [0.5, 0.0]]],
        InitKind::Disk => lattice(i.density, None, None, i.radius + 2.0, |c| {
            c[0] * c[0] + c[1] * c[1] <= i.radius * i.radius
        }),
        InitKind::Band => {
            let ly = bx.l[1]
                .ok_or_else(|| ColonyError::Config("band needs a periodic y axis".into()))?;
            lattice(i.density, None, Some(ly), 0.5 * i.width + 2.0, |c| {
                c[0].abs() <= 0.5 * i.width
            })
        }
        InitKind::Fill => {
            let (Some(lx), Some(ly)) = (bx.l[0], bx.l[1]) else {
                return Err(ColonyError::Config("fill needs a periodic box".into()));
            };
            lattice(i.density, Some(lx), Some(ly), 0.0, |_| true)
        }
        InitKind::Frame => {
            let file = i.file.as_deref().unwrap_or_default();
            let t = crate::gsd_io::Trajectory::open(std::path::Path::new(file))?;
            if let Some(d) = t.damage() {
                log::warn!(
                    "{file} is damaged ({}); init.frame counts over its {} complete frame(s)",
                    d.reason,
                    d.complete_frames
                );
            }
            let mut st = t.read_foreign(i.frame)?;
            check_frame(cfg, p, &t, &mut st, &bx)?;
            if !t.is_colony() {
                // Another program's file carries no polarity: draw one per cell.
                for (k, th) in st.cells.theta.iter_mut().enumerate() {
                    let mut r = rng::stream(p.seed, 0, Purpose::Init, k as u64);
                    *th = TAU * rng::uniform(&mut r);
                }
                log::info!(
                    "{file}: a {} file from another program; {} cells formed from {} particles",
                    t.schema(),
                    st.cells.len(),
                    st.particles.len()
                );
            }
            st.step = 0;
            st.n_divisions = 0;
            st.n_apoptoses = 0;
            st.cells.birth_step.iter_mut().for_each(|b| *b = 0);
            return Ok(st);
        }
    };
    if sites.is_empty() {
        return Err(ColonyError::Config(
            "the initial condition holds no cell: enlarge init.radius / init.width or init.density"
                .into(),
        ));
    }
    let vs = (p.kbt / p.mass).sqrt();
    for (k, s) in sites.iter().enumerate() {
        let mut r = rng::stream(p.seed, 0, Purpose::Init, k as u64);
        let mut jit = |x: [f64; 2]| {
            [
                x[0] + i.jitter * (2.0 * rng::uniform(&mut r) - 1.0),
                x[1] + i.jitter * (2.0 * rng::uniform(&mut r) - 1.0),
            ]
        };
        let (pa, pb) = (jit(s[0]), jit(s[1]));
        let mut mv = || [vs * rng::normal(&mut r), vs * rng::normal(&mut r)];
        let (va, vb) = (mv(), mv());
        let theta = TAU * rng::uniform(&mut r);
        st.add_cell(NewCell {
            pos_a: bx.wrap(pa),
            pos_b: bx.wrap(pb),
            vel_a: va,
            vel_b: vb,
            theta,
            parent: NO_PARENT,
            generation: 0,
        })?;
    }
    Ok(st)
}

/// Triangular lattice of particle sites at 2·density particles/σ², sites paired along x
/// into cells. A periodic axis gets a whole, even number of rows or columns.
fn lattice(
    density: f64,
    lx: Option<f64>,
    ly: Option<f64>,
    half: f64,
    keep: impl Fn([f64; 2]) -> bool,
) -> Vec<[[f64; 2]; 2]> {
    let rho_p = 2.0 * density;
    let a = (2.0 / (3f64.sqrt() * rho_p)).sqrt();
    let b = a * 3f64.sqrt() / 2.0;
    let fit = |l: f64, s: f64| {
        let n = ((l / s / 2.0).round() as i64).max(1) * 2;
        (n, l / n as f64)
    };
    let (nx, ax) = match lx {
        Some(l) => fit(l, a),
        None => (2 * (half / a).ceil() as i64, a),
    };
    let (ny, by) = match ly {
        Some(l) => fit(l, b),
        None => (2 * (half / b).ceil() as i64, b),
    };
    let x0 = lx.map_or(-(nx as f64) * ax / 2.0, |l| -l / 2.0);
    let y0 = ly.map_or(-(ny as f64) * by / 2.0, |l| -l / 2.0);
    let mut out = Vec::new();
    for j in 0..ny {
        let shift = if j % 2 == 1 { 0.5 * ax } else { 0.0 };
        let y = y0 + (j as f64 + 0.5) * by;
        for k in 0..nx / 2 {
            let xa = x0 + (2 * k) as f64 * ax + shift + 0.25 * ax;
            let pa = [xa, y];
            let pb = [xa + ax, y];
            let c = [0.5 * (pa[0] + pb[0]), y];
            if keep(c) {
                out.push([pa, pb]);
            }
        }
    }
    out
}

/// Checks a frame taken by init.kind = "frame" against the config, and gives it the box
/// the run will use: refused when 3D, non-finite, with a box that differs from the
/// geometry's (unless init.keep_frame_box, or a [barostat], which changes it anyway),
/// with particles outside it, or with cells whose two particles are not neighbours.
fn check_frame(
    cfg: &Config,
    p: &Params,
    t: &crate::gsd_io::Trajectory,
    st: &mut State,
    bx: &SimBox,
) -> Result<()> {
    let file = cfg.init.file.as_deref().unwrap_or_default();
    let f = t.index(cfg.init.frame)?;
    let bad = |m: String| ColonyError::Config(format!("init.file {file}, frame {f}: {m}"));
    // The frame's own box along each axis (None: open or not given).
    let mut fbox = st.sim_box.l;
    if !t.is_colony() {
        // HOOMD leaves out chunks equal to frame 0's.
        let at = |name: &str| if t.has(f, name) { f } else { 0 };
        let pos = t.arrays::<f32, 3>(at("particles/position"), "particles/position")?;
        if let Some((k, z)) = pos.iter().enumerate().find(|(_, r)| r[2].abs() > 1e-6) {
            return Err(bad(format!(
                "particle {k} has z = {}: a 3D frame (colony is 2D, and flattening it would put particles on top of each other)",
                z[2]
            )));
        }
        if t.has(at("configuration/box"), "configuration/box") {
            let b = t.scalars::<f32>(at("configuration/box"), "configuration/box")?;
            for k in 0..2 {
                let l = b.get(k).map_or(f64::NAN, |&x| f64::from(x));
                if !(l.is_finite() && l > 0.0) {
                    return Err(bad(format!(
                        "its box length L{} = {l} is not a positive finite number",
                        ["x", "y"][k]
                    )));
                }
                fbox[k] = Some(l);
            }
        }
    }
    let keep = cfg.init.keep_frame_box || cfg.barostat.is_some();
    let mut l = bx.l;
    for k in 0..2 {
        let (Some(want), name) = (bx.l[k], ["geometry.Lx", "geometry.Ly"][k]) else {
            continue;
        };
        match fbox[k] {
            Some(have) if keep => l[k] = Some(have),
            Some(have) if (have - want).abs() <= 1e-6 * want => {}
            Some(have) => {
                return Err(bad(format!(
                    "its box length along {} is {have}, but {name} = {want}: set {name} = {have}, or init.keep_frame_box = true to take the frame's box",
                    ["x", "y"][k]
                )));
            }
            None => {
                return Err(bad(format!(
                    "its box is open along {}, but the geometry makes that axis periodic ({name} = {want})",
                    ["x", "y"][k]
                )));
            }
        }
    }
    st.sim_box = SimBox { l };
    let pos = &st.particles.pos;
    for (i, r) in pos.iter().enumerate() {
        for k in 0..2 {
            let beyond = match l[k] {
                // Frames are written between neighbour builds: up to a skin outside.
                Some(len) => r[k].abs() > 0.5 * len + p.skin,
                None => r[k].abs() > crate::neighbor::MAX_OPEN_COORD,
            };
            if beyond {
                return Err(bad(format!(
                    "particle {} is at ({:e}, {:e}), outside {}",
                    st.particles.id[i],
                    r[0],
                    r[1],
                    match l[k] {
                        Some(len) => format!("the box (|{}| <= {})", ["x", "y"][k], 0.5 * len),
                        None => format!(
                            "the {:e}σ an open axis allows",
                            crate::neighbor::MAX_OPEN_COORD
                        ),
                    }
                )));
            }
        }
    }
    let sb = st.sim_box;
    for c in 0..st.cells.len() {
        let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
        let d = sb.min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if r > p.r_pp {
            return Err(bad(format!(
                "cannot form cells: particles {a} and {b} ({}) are {r:.3}σ apart, farther than the interaction range R_PP = {}σ (a cell's two particles are within r_c = {}σ of each other)",
                if t.is_colony() {
                    "one cell"
                } else {
                    "paired by particles/body, or as consecutive particles when there is none"
                },
                p.r_pp,
                p.r_c
            )));
        }
    }
    Ok(())
}
