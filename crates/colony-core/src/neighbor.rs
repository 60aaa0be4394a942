//! Neighbour search: a sorted cell list (only occupied cells are stored, found by binary
//! search, so it follows an open colony as it grows) feeding a half Verlet list with a
//! skin. Each build also sorts the particle storage by grid cell, which keeps neighbours
//! close in memory, and the cells by their particles, so that the loops over cells read
//! the particle arrays in order too (a colony grown by division has its cells in birth
//! order, scattered over the particle arrays). Memory and time do not grow with the
//! extent: along an open axis only occupied rows get a stripe (a particle far from the
//! others costs one stripe, not one per row in between), and positions beyond
//! [`MAX_OPEN_COORD`] are refused.
//!
//! Pairs are grouped into stripes (rows of cells along the longer axis). A pair of
//! stripe s only touches particles of rows s and s+1, so all even stripes can add their
//! pair forces in parallel, then all odd ones: Newton's third law without locks, and a
//! per-particle summation order that does not depend on the number of threads.

use crate::error::{ColonyError, Result};
use crate::state::State;
use rayon::prelude::*;

#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    /// Pairs (i, j) of each stripe; a pair of stripe s joins particles of rows s, s+1.
    pub stripes: Vec<Vec<[u32; 2]>>,
    /// Stripe row of each particle at the last build (clones inherit their original's).
    row: Vec<u32>,
    /// Whether the last row wraps onto row 0 (periodic stripe axis).
    wraps: bool,
    /// Stripes of equal parity touch disjoint particles (false only for tiny boxes).
    independent: bool,
    /// Positions at the last build, for the skin criterion.
    pub ref_pos: Vec<[f64; 2]>,
    /// List radius R_PP + skin.
    pub r_list: f64,
    pub builds: u64,
    /// Particles added or removed by patches since the last build; storage order decays.
    pub patched: usize,
    /// Per listed pair q = √γ_t·w·e from the last force pass (zero beyond the cutoff),
    /// aligned with `stripes`: positions do not change between steps 3 and 5 of DPD-VV,
    /// and F^D = −(q·v_ij) q needs only these two numbers.
    pub pair_e: Vec<Vec<[f64; 2]>>,
    /// Particles whose forces changed by events since the last force pass.
    pub dirty: Vec<bool>,
}

type Key = (i64, i64);

/// Largest |coordinate| along an open axis, in σ: beyond it an f64 position resolves
/// less than about 1e-8σ, far below what one step moves, and no colony gets near it.
pub const MAX_OPEN_COORD: f64 = 1e8;

/// Refuses finite positions beyond [`MAX_OPEN_COORD`] along open axes, naming the
/// particle (non-finite ones are the integrator's blow-up check's).
pub(crate) fn check_extent(state: &State) -> Result<()> {
    let bx = state.sim_box;
    let far = |r: &[f64; 2]| (0..2).any(|k| bx.l[k].is_none() && r[k].abs() > MAX_OPEN_COORD);
    let Some(i) = state.particles.pos.par_iter().position_first(far) else {
        return Ok(());
    };
    let r = state.particles.pos[i];
    Err(ColonyError::Geometry(format!(
        "particle {} (cell {}) is at ({:e}, {:e}): farther than {MAX_OPEN_COORD:e}σ from the origin along an open axis, where positions lose the resolution of a step",
        state.particles.id[i],
        state
            .cells
            .id
            .get(state.particles.cell[i] as usize)
            .copied()
            .unwrap_or(u64::MAX),
        r[0],
        r[1]
    )))
}

/// Below this many listed pairs the stripes run on the calling thread: a small colony's
/// step is shorter than the cost of waking the other threads. The order (one parity,
/// then the other) is the parallel one, so the sums are the same bits.
const PAR_MIN_PAIRS: usize = 16_384;

/// Particles per block of the light per-particle loops on a team.
pub(crate) const LIGHT_BLOCK: usize = 1024;

/// Calls `f(stripe)` for every stripe that `mask` keeps: stripes of one parity in
/// parallel, then the other (all in order when they are not `independent`); on the
/// threads of `team` when there is one (an odd stripe as soon as its even neighbours are
/// done, [`crate::team::Team::stripes`], whatever the size), else on rayon's.
pub(crate) fn for_each_stripe_in<F: Fn(usize) + Sync>(
    team: Option<&crate::team::Team>,
    stripes: &[Vec<[u32; 2]>],
    independent: bool,
    mask: Option<&[bool]>,
    f: F,
) {
    let n_stripes = stripes.len();
    let run = |s: usize| {
        if mask.is_none_or(|m| m[s]) {
            f(s);
        }
    };
    if let Some(team) = team.filter(|_| independent) {
        // One job: the even stripes, and each odd one once its neighbours are done.
        team.stripes(n_stripes, &run);
        return;
    }
    if independent {
        let small = stripes.iter().map(Vec::len).sum::<usize>() < PAR_MIN_PAIRS;
        for parity in 0..2 {
            if small {
                (parity..n_stripes).step_by(2).for_each(run);
            } else {
                (parity..n_stripes).into_par_iter().step_by(2).for_each(run);
            }
        }
    } else {
        (0..n_stripes).for_each(run);
    }
}

/// [`NeighborList::for_each_group`] on borrowed stripes, so that other fields of the
/// list (its pair cache) can be written meanwhile; on the threads of `team` when there
/// is one.
pub(crate) fn for_each_group_in<F: Fn(usize, &[[u32; 2]], usize, usize) + Sync>(
    team: Option<&crate::team::Team>,
    stripes: &[Vec<[u32; 2]>],
    independent: bool,
    mask: Option<&[bool]>,
    f: F,
) {
    for_each_stripe_in(team, stripes, independent, mask, |s| {
        let mut off = 0;
        for g in stripes[s].chunk_by(|a, b| a[0] == b[0]) {
            f(g[0][0] as usize, g, s, off);
            off += g.len();
        }
    });
}

impl NeighborList {
    /// Calls `f(i, js, stripe, offset)` for every particle i with its listed partners js
    /// (`js` = `stripes[stripe][offset..offset + js.len()]`): stripes of one parity in
    /// parallel, then the other. Within a call only particle i and the js may be
    /// written; calls running at the same time never share a particle.
    pub fn for_each_group<F: Fn(usize, &[[u32; 2]], usize, usize) + Sync>(&self, f: F) {
        for_each_group_in(None, &self.stripes, self.independent, None, f);
    }

    pub fn independent(&self) -> bool {
        self.independent
    }

    /// The stripe of a pair joining rows ra and rb (adjacent, or last and first).
    /// Marks the stripes that can hold pairs of the given particles: those of their row
    /// and of the row below.
    pub(crate) fn stripes_of(&self, particles: impl Iterator<Item = u32>) -> Vec<bool> {
        let ns = self.stripes.len();
        let mut a = vec![false; ns];
        for p in particles {
            let r = self.row[p as usize] as usize;
            if r < ns {
                a[r] = true;
            }
            if r > 0 {
                a[r - 1] = true;
            } else if self.wraps && ns > 0 {
                a[ns - 1] = true;
            }
        }
        a
    }

    fn stripe_of(&self, ra: u32, rb: u32) -> usize {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        if hi > lo + 1 && self.wraps {
            hi as usize
        } else {
            lo as usize
        }
    }

    /// Follows cell divisions without a rebuild: each `clones[k] = (original, clone)`
    /// (clones are the newest particles, in order) takes over its original's pairs, and
    /// `cross` are the pairs between the two old partners and their clones.
    pub fn add_clones(&mut self, clones: &[(u32, u32)], cross: &[[u32; 2]]) {
        let n_old = self.row.len();
        self.patched += clones.len();
        let mut clone_of = vec![u32::MAX; n_old];
        self.dirty.resize(n_old, false);
        for &(o, c) in clones {
            debug_assert_eq!(c as usize, self.row.len());
            clone_of[o as usize] = c;
            self.row.push(self.row[o as usize]);
            self.ref_pos.push(self.ref_pos[o as usize]);
            self.dirty[o as usize] = true;
            self.dirty.push(true);
        }
        // The partners of a clone gain a pair: their forces change too.
        // Only the two stripes around an original's row can hold its pairs.
        let affected = self.stripes_of(clones.iter().map(|&(o, _)| o));
        let touched: Vec<Vec<u32>> = self
            .stripes
            .par_iter_mut()
            .zip(affected.par_iter())
            .filter(|(_, a)| **a)
            .map(|(st, _)| {
                let mut touched = Vec::new();
                let n = st.len();
                for k in 0..n {
                    let [p, q] = st[k];
                    let (cp, cq) = (clone_of[p as usize], clone_of[q as usize]);
                    if cp != u32::MAX {
                        st.push([cp, q]);
                        touched.push(q);
                    }
                    if cq != u32::MAX {
                        st.push([p, cq]);
                        touched.push(p);
                    }
                    if cp != u32::MAX && cq != u32::MAX {
                        st.push([cp, cq]);
                    }
                }
                touched
            })
            .collect();
        for i in touched.into_iter().flatten() {
            self.dirty[i as usize] = true;
        }
        for &[p, q] in cross {
            let s = self.stripe_of(self.row[p as usize], self.row[q as usize]);
            self.stripes[s].push([p, q]);
        }
        self.align_pair_e();
    }

    /// Keeps `pair_e` one entry per listed pair (new pairs get theirs in the next pass).
    fn align_pair_e(&mut self) {
        self.pair_e.resize_with(self.stripes.len(), Vec::new);
        self.pair_e
            .par_iter_mut()
            .zip(&self.stripes)
            .for_each(|(e, st)| e.resize(st.len(), [0.0; 2]));
    }

    /// Follows particle removal without a rebuild: `new_index[old]` is the new index of
    /// each particle, or `u32::MAX` if it was removed.
    pub fn remap(&mut self, new_index: &[u32]) {
        let dead = u32::MAX;
        self.align_pair_e();
        // Drop pairs with a removed particle (their survivors' forces change), renumber
        // the rest; pair_e follows in lockstep.
        // Pairs change only in the stripes of particles that were removed or moved.
        let affected = self.stripes_of(
            new_index
                .iter()
                .enumerate()
                .filter(|(old, k)| **k as usize != *old)
                .map(|(old, _)| old as u32),
        );
        let lost: Vec<Vec<u32>> = self
            .stripes
            .par_iter_mut()
            .zip(self.pair_e.par_iter_mut())
            .zip(affected.par_iter())
            .filter(|(_, a)| **a)
            .map(|((st, pe), _)| {
                let mut lost = Vec::new();
                let mut w = 0;
                for k in 0..st.len() {
                    let (a, b) = (new_index[st[k][0] as usize], new_index[st[k][1] as usize]);
                    if a != dead && b != dead {
                        st[w] = [a, b];
                        pe[w] = pe[k];
                        w += 1;
                    } else if a != dead {
                        lost.push(a);
                    } else if b != dead {
                        lost.push(b);
                    }
                }
                st.truncate(w);
                pe.truncate(w);
                lost
            })
            .collect();
        let n_new = new_index.iter().filter(|&&x| x != dead).count();
        self.patched += new_index.len() - n_new;
        let mut row = vec![0; n_new];
        let mut refp = vec![[0.0; 2]; n_new];
        let mut dirty = vec![false; n_new];
        self.dirty.resize(new_index.len(), false);
        for (old, &k) in new_index.iter().enumerate() {
            if k != dead {
                row[k as usize] = self.row[old];
                refp[k as usize] = self.ref_pos[old];
                dirty[k as usize] = self.dirty[old];
            }
        }
        for i in lost.into_iter().flatten() {
            dirty[i as usize] = true;
        }
        self.row = row;
        self.ref_pos = refp;
        self.dirty = dirty;
    }

    /// Whether events left particles whose forces must be recomputed.
    pub fn any_dirty(&self) -> bool {
        self.dirty.iter().any(|&d| d)
    }

    pub fn clear_dirty(&mut self) {
        self.dirty.iter_mut().for_each(|d| *d = false);
    }

    /// Largest displacement since the last build, squared.
    pub(crate) fn max_disp2(&self, team: Option<&crate::team::Team>, pos: &[[f64; 2]]) -> f64 {
        if self.ref_pos.len() != pos.len() {
            return f64::INFINITY;
        }
        let rp = &self.ref_pos;
        crate::team::max_over_blocks(
            team,
            pos.len(),
            LIGHT_BLOCK,
            crate::PAR_MIN_LIGHT,
            |s, n| {
                (s..s + n)
                    .map(|i| (pos[i][0] - rp[i][0]).powi(2) + (pos[i][1] - rp[i][1]).powi(2))
                    .fold(0.0, f64::max)
            },
        )
    }

    /// Wraps positions, sorts the particles by grid cell and the cells by their first
    /// particle, and rebuilds the list.
    pub fn build(&mut self, state: &mut State, r_cut: f64, skin: f64) -> Result<()> {
        let r_list = r_cut + skin;
        self.r_list = r_list;
        check_extent(state)?;
        let bx = state.sim_box;
        for p in state.particles.pos.iter_mut() {
            *p = bx.wrap(*p);
        }
        let n = state.particles.len();
        // Cell geometry per axis: (origin, size, count or None for open).
        let mut geo = [(0.0, r_list, None::<i64>); 2];
        for (k, g) in geo.iter_mut().enumerate() {
            match bx.l[k] {
                Some(l) => {
                    let nc = (l / r_list).floor() as i64;
                    if nc < 3 {
                        return Err(ColonyError::Geometry(format!(
                            "box length {l} along {} is too small for the cutoff: needs at least 3·(R_PP + skin) = {:.3}",
                            ["x", "y"][k],
                            3.0 * r_list
                        )));
                    }
                    *g = (-0.5 * l, l / nc as f64, Some(nc));
                }
                None => {
                    let lo = state
                        .particles
                        .pos
                        .iter()
                        .map(|p| p[k])
                        .fold(f64::INFINITY, f64::min);
                    *g = (if lo.is_finite() { lo } else { 0.0 }, r_list, None);
                }
            }
        }
        // Stripes run along the axis with more cells; a periodic one needs an even count.
        // (In f64: an open extent can exceed i64.)
        let count = |k: usize| -> f64 {
            match geo[k].2 {
                Some(nc) => nc as f64,
                None => {
                    let hi = state
                        .particles
                        .pos
                        .iter()
                        .map(|p| p[k])
                        .fold(f64::NEG_INFINITY, f64::max);
                    ((hi - geo[k].0) / geo[k].1).floor() + 1.0
                }
            }
        };
        let major = if count(0) > count(1) { 0 } else { 1 };
        let minor = 1 - major;
        if let Some(nc) = geo[major].2
            && nc % 2 == 1
            && nc > 3
        {
            let l = bx.l[major].unwrap_or(0.0);
            geo[major] = (-0.5 * l, l / (nc - 1) as f64, Some(nc - 1));
        }
        self.independent = geo[major].2.is_none_or(|nc| nc % 2 == 0);
        let key_of = |p: &[f64; 2]| -> Key {
            let c = |k: usize| {
                let (o, s, nc) = geo[k];
                let v = ((p[k] - o) / s).floor() as i64;
                match nc {
                    Some(nc) => v.clamp(0, nc - 1),
                    None => v,
                }
            };
            (c(major), c(minor))
        };
        let keys: Vec<Key> = state.particles.pos.par_iter().map(key_of).collect();
        let mut perm: Vec<u32> = (0..n as u32).collect();
        perm.par_sort_by_key(|&i| keys[i as usize]);
        state.permute_particles(&perm);
        state.sort_cells_by_particles();
        let keys: Vec<Key> = perm.par_iter().map(|&i| keys[i as usize]).collect();

        // Occupied cells as runs of equal keys.
        let mut runs: Vec<(Key, u32, u32)> = Vec::new();
        let mut s = 0usize;
        while s < n {
            let mut e = s + 1;
            while e < n && keys[e] == keys[s] {
                e += 1;
            }
            runs.push((keys[s], s as u32, e as u32));
            s = e;
        }
        let wrapk = |v: i64, k: usize| match geo[k].2 {
            Some(nc) => v.rem_euclid(nc),
            None => v,
        };
        let find = |key: Key| -> Option<(u32, u32)> {
            runs.binary_search_by(|r| r.0.cmp(&key))
                .ok()
                .map(|ix| (runs[ix].1, runs[ix].2))
        };
        let pos = &state.particles.pos;
        let cells = &state.cells;
        let cell_of = &state.particles.cell;
        let r2 = r_list * r_list;
        // Stripe of each occupied row. Along a periodic axis, the row itself. Along an
        // open one, occupied rows are numbered in order, a gap of empty rows counting as
        // one or two so that each stripe keeps its row's parity: adjacent rows stay
        // adjacent, stripes of one parity still share no particle, and the order of the
        // sums (one parity, then the other) is that of a list with every row.
        let mut occupied: Vec<(i64, u32)> = Vec::new();
        let (n_rows, span) = match geo[major].2 {
            Some(nc) => (nc as usize, nc),
            None => {
                for r in &runs {
                    let y = r.0.0;
                    match occupied.last() {
                        Some(&(py, _)) if py == y => {}
                        Some(&(py, pc)) => {
                            let gap = if (y - py) % 2 == 1 { 1 } else { 2 };
                            occupied.push((y, pc + gap));
                        }
                        None => occupied.push((y, 0)),
                    }
                }
                let span = match (runs.first(), runs.last()) {
                    (Some(a), Some(b)) => b.0.0.saturating_sub(a.0.0).saturating_add(1),
                    _ => 1,
                };
                (occupied.last().map_or(0, |r| r.1 as usize + 1).max(1), span)
            }
        };
        let row_of = |y: i64| -> u32 {
            match geo[major].2 {
                Some(_) => y as u32,
                None => occupied[occupied.partition_point(|r| r.0 < y)].1,
            }
        };
        // The runs of each stripe's row: rows grow along the run order.
        let run_row: Vec<u32> = runs.iter().map(|r| row_of(r.0.0)).collect();
        let row_runs = |s: usize| {
            run_row.partition_point(|&r| (r as usize) < s)
                ..run_row.partition_point(|&r| r as usize <= s)
        };
        let last = n_rows - 1;
        // Each stripe is filled by one task, from its own row's runs, in place (its
        // buffer is kept from build to build): pairs in run order, then partner order.
        // A pair across the periodic wrap belongs to the last stripe; those found from
        // other rows are put in front of that stripe's own pairs afterwards, which is
        // the order a single pass over the runs would give.
        self.stripes.resize_with(n_rows, Vec::new);
        self.stripes.truncate(n_rows);
        let wrapped: Vec<Vec<[u32; 2]>> = self
            .stripes
            .par_iter_mut()
            .enumerate()
            .map(|(row, st)| {
                st.clear();
                let mut wrapped = Vec::new();
                for &((cy, cx), s, e) in &runs[row_runs(row)] {
                    let mut cand = [(0u32, 0u32, false); 9];
                    let mut nc = 0;
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let ny = wrapk(cy + dy, major);
                            if let Some(r) = find((ny, wrapk(cx + dx, minor))) {
                                // A periodic wrap from the first row to the last.
                                cand[nc] = (r.0, r.1, ny < cy - 1 || ny > cy + 1);
                                nc += 1;
                            }
                        }
                    }
                    for i in s..e {
                        let iu = i as usize;
                        let c = cell_of[iu] as usize;
                        let partner = if cells.a[c] == i {
                            cells.b[c]
                        } else {
                            cells.a[c]
                        };
                        for &(cs, ce, wrap) in &cand[..nc] {
                            let out = if wrap && row != last {
                                &mut wrapped
                            } else {
                                &mut *st
                            };
                            for j in cs.max(i + 1)..ce {
                                if j == partner {
                                    continue;
                                }
                                let d = bx.min_image([
                                    pos[iu][0] - pos[j as usize][0],
                                    pos[iu][1] - pos[j as usize][1],
                                ]);
                                if d[0] * d[0] + d[1] * d[1] < r2 {
                                    out.push([i, j]);
                                }
                            }
                        }
                    }
                }
                wrapped
            })
            .collect();
        let wrapped: Vec<[u32; 2]> = wrapped.into_iter().flatten().collect();
        if !wrapped.is_empty() {
            let own = std::mem::replace(&mut self.stripes[last], wrapped);
            self.stripes[last].extend(own);
        }
        self.row.clear();
        self.row.resize(n, 0);
        for (&(_, s, e), &r) in runs.iter().zip(&run_row) {
            self.row[s as usize..e as usize].fill(r);
        }
        self.pair_e.iter_mut().for_each(Vec::clear);
        self.align_pair_e();
        self.dirty.clear();
        self.dirty.resize(n, false);
        self.wraps = geo[major].2.is_some();
        // (Counted over every row, empty ones too, as before rows were compacted.)
        if span < 4 {
            self.independent = false;
        }
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&state.particles.pos);
        self.builds += 1;
        self.patched = 0;
        Ok(())
    }
}

#[cfg(test)]
#[path = "neighbor_tests.rs"]
mod tests;
