//! Division and apoptosis (MODEL.md §5), decided for every cell from (seed, step, cell
//! id) after each step and applied at the start of the next. Backends apply the same
//! decisions; what a backend must follow of them (new particles, removed ones) comes
//! back as a `Topology` change.

use crate::PAR_MIN;
use crate::config::{Params, PolarityRule};
use crate::derived::Derived;
use crate::error::Result;
use crate::rng::{self, Purpose};
use crate::state::State;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// What happened in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepInfo {
    pub divisions: u32,
    pub apoptoses: u32,
}

/// How storage changed, for a neighbour list that follows instead of rebuilding.
#[derive(Debug, Default)]
pub(crate) struct Topology {
    /// Particles before the events.
    pub n_before: usize,
    /// (original, clone) per new particle, clones appended in order.
    pub clones: Vec<(u32, u32)>,
    /// Pairs between the old partners of a dividing cell and their clones.
    pub cross: Vec<[u32; 2]>,
    /// After removals: new index of each particle (`u32::MAX`: removed).
    pub new_index: Option<Vec<u32>>,
}

#[derive(Clone, Copy)]
enum Fate {
    Live,
    Die,
    Divide,
}

fn d2(v: [f64; 2]) -> f64 {
    v[0] * v[0] + v[1] * v[1]
}

/// Apoptosis with probability 1 − exp(−k_a Δt) per step, drawn from `apo`, the cell's
/// stream; division once a cell's length reaches r_c.
fn fate(p: &Params, st: &State, d: &Derived, c: usize, apo: Option<rng::Sfc64>) -> Fate {
    if let Some(mut r) = apo
        && rng::uniform(&mut r) < d.p_apo
    {
        return Fate::Die;
    }
    if p.division {
        let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
        let (pa, pb) = (st.particles.pos[a], st.particles.pos[b]);
        if d2(st.sim_box.min_image([pa[0] - pb[0], pa[1] - pb[1]])) >= d.rc2 {
            return Fate::Divide;
        }
    }
    Fate::Live
}

/// The daughters of cell `c`: offsets r_d (cos φ, sin φ) of the clones of a and b, and
/// the polarities of the two daughters (inherited, or redrawn uniformly).
pub(crate) fn daughters(p: &Params, st: &State, c: usize) -> ([f64; 2], [f64; 2], [f64; 2]) {
    let mut r = rng::stream(p.seed, st.step, Purpose::Division, st.cells.id[c]);
    let phi_a = TAU * rng::uniform(&mut r);
    let phi_b = TAU * rng::uniform(&mut r);
    let th = st.cells.theta[c];
    let theta = if p.polarity == PolarityRule::Redraw {
        [TAU * rng::uniform(&mut r), TAU * rng::uniform(&mut r)]
    } else {
        [th, th]
    };
    let r_d = p.r_d;
    (
        [r_d * phi_a.cos(), r_d * phi_a.sin()],
        [r_d * phi_b.cos(), r_d * phi_b.sin()],
        theta,
    )
}

/// Decides and applies the events of the step the state has completed.
pub(crate) fn apply(p: &Params, st: &mut State) -> Result<(StepInfo, Topology)> {
    let d = p.derived();
    // The apoptosis streams a block of cells at a time, seeded lane-parallel: the
    // same generators as `rng::stream(seed, step, Apoptosis, id)`, at a fraction of the
    // cost of seeding each alone.
    const B: usize = crate::forces::STREAM_BLOCK;
    let mut fates = vec![Fate::Live; st.cells.len()];
    fates
        .par_chunks_mut(B)
        .with_min_len(PAR_MIN / B)
        .enumerate()
        .for_each(|(b, fs)| {
            let c0 = b * B;
            let streams = (d.p_apo > 0.0).then(|| {
                let mut index = [0u64; B];
                index[..fs.len()].copy_from_slice(&st.cells.id[c0..c0 + fs.len()]);
                crate::forces::streams(p.seed, st.step, Purpose::Apoptosis, &index)
            });
            for (l, f) in fs.iter_mut().enumerate() {
                *f = fate(p, st, &d, c0 + l, streams.as_ref().map(|s| s.lane(l)));
            }
        });
    let mut dying = Vec::new();
    let mut dividing = Vec::new();
    for (c, f) in fates.iter().enumerate() {
        match f {
            Fate::Die => dying.push(c),
            Fate::Divide => dividing.push(c),
            Fate::Live => {}
        }
    }
    let info = StepInfo {
        divisions: dividing.len() as u32,
        apoptoses: dying.len() as u32,
    };
    let mut topo = Topology {
        n_before: st.particles.len(),
        ..Topology::default()
    };
    if dividing.is_empty() && dying.is_empty() {
        return Ok((info, topo));
    }
    // Fixed order by cell id: new ids do not depend on storage order.
    dividing.sort_unstable_by_key(|&c| st.cells.id[c]);
    topo.clones.reserve(2 * dividing.len());
    topo.cross.reserve(4 * dividing.len());
    for c in dividing {
        let (a, b) = (st.cells.a[c], st.cells.b[c]);
        let n = st.particles.len() as u32;
        topo.clones.extend([(a, n), (b, n + 1)]);
        topo.cross.extend([[a, b], [a, n + 1], [n, b], [n, n + 1]]);
        let (off_a, off_b, theta) = daughters(p, st, c);
        st.divide(c, off_a, off_b, theta)?;
    }
    if !dying.is_empty() {
        topo.new_index = Some(st.remove_cells(dying));
    }
    Ok((info, topo))
}
