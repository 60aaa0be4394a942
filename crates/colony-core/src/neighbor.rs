//! Neighbour search: a sorted cell list (works for any extent, so it follows an open
//! colony as it grows) feeding a half Verlet list with a skin. Each build also sorts the
//! particle storage by cell, which keeps neighbours close in memory.

use crate::error::{ColonyError, Result};
use crate::state::State;
use rayon::prelude::*;
use std::ops::Range;

#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    /// Pairs (i, j) with i < j in storage order, grouped by i.
    pub pairs: Vec<[u32; 2]>,
    own_start: Vec<u32>,
    trans_start: Vec<u32>,
    trans_idx: Vec<u32>,
    /// Positions at the last build, for the skin criterion.
    pub ref_pos: Vec<[f64; 2]>,
    /// List radius R_PP + skin.
    pub r_list: f64,
    pub builds: u64,
}

type Key = (i64, i64);

impl NeighborList {
    /// Pairs whose first particle is i.
    #[inline]
    pub fn own_range(&self, i: usize) -> Range<usize> {
        self.own_start[i] as usize..self.own_start[i + 1] as usize
    }

    /// Indices of pairs whose second particle is i.
    #[inline]
    pub fn trans(&self, i: usize) -> &[u32] {
        &self.trans_idx[self.trans_start[i] as usize..self.trans_start[i + 1] as usize]
    }

    /// Largest displacement since the last build, squared.
    pub fn max_disp2(&self, pos: &[[f64; 2]]) -> f64 {
        if self.ref_pos.len() != pos.len() {
            return f64::INFINITY;
        }
        pos.par_iter()
            .zip(self.ref_pos.par_iter())
            .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
            .reduce(|| 0.0, f64::max)
    }

    /// Wraps positions, sorts storage by cell and rebuilds the list.
    pub fn build(&mut self, state: &mut State, r_cut: f64, skin: f64) -> Result<()> {
        let r_list = r_cut + skin;
        self.r_list = r_list;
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
        let key_of = |p: &[f64; 2]| -> Key {
            let c = |k: usize| {
                let (o, s, nc) = geo[k];
                let v = ((p[k] - o) / s).floor() as i64;
                match nc {
                    Some(nc) => v.clamp(0, nc - 1),
                    None => v,
                }
            };
            (c(1), c(0))
        };
        let keys: Vec<Key> = state.particles.pos.par_iter().map(key_of).collect();
        let mut perm: Vec<u32> = (0..n as u32).collect();
        perm.par_sort_by_key(|&i| keys[i as usize]);
        state.permute_particles(&perm);
        let keys: Vec<Key> = perm.iter().map(|&i| keys[i as usize]).collect();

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
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = runs
            .par_iter()
            .map(|&((cy, cx), s, e)| {
                let mut cand: Vec<(u32, u32)> = Vec::with_capacity(9);
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        if let Some(r) = find((wrapk(cy + dy, 1), wrapk(cx + dx, 0))) {
                            cand.push(r);
                        }
                    }
                }
                let mut js = Vec::new();
                let mut counts = Vec::with_capacity((e - s) as usize);
                for i in s..e {
                    let iu = i as usize;
                    let c = cell_of[iu] as usize;
                    let partner = if cells.a[c] == i { cells.b[c] } else { cells.a[c] };
                    let before = js.len();
                    for &(cs, ce) in &cand {
                        for j in cs.max(i + 1)..ce {
                            if j == partner {
                                continue;
                            }
                            let d = bx.min_image([
                                pos[iu][0] - pos[j as usize][0],
                                pos[iu][1] - pos[j as usize][1],
                            ]);
                            if d[0] * d[0] + d[1] * d[1] < r2 {
                                js.push(j);
                            }
                        }
                    }
                    counts.push((js.len() - before) as u32);
                }
                (js, counts)
            })
            .collect();

        self.pairs.clear();
        self.own_start.clear();
        self.own_start.push(0);
        let mut i = 0u32;
        for (js, counts) in &chunks {
            let mut off = 0usize;
            for &c in counts {
                for &j in &js[off..off + c as usize] {
                    self.pairs.push([i, j]);
                }
                off += c as usize;
                self.own_start.push(self.pairs.len() as u32);
                i += 1;
            }
        }
        debug_assert_eq!(i as usize, n);
        // Transposed index by counting sort, pairs in increasing order.
        self.trans_start.clear();
        self.trans_start.resize(n + 1, 0);
        for p in &self.pairs {
            self.trans_start[p[1] as usize + 1] += 1;
        }
        for k in 0..n {
            self.trans_start[k + 1] += self.trans_start[k];
        }
        self.trans_idx.clear();
        self.trans_idx.resize(self.pairs.len(), 0);
        let mut fill: Vec<u32> = self.trans_start[..n].to_vec();
        for (k, p) in self.pairs.iter().enumerate() {
            let j = p[1] as usize;
            self.trans_idx[fill[j] as usize] = k as u32;
            fill[j] += 1;
        }
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&state.particles.pos);
        self.builds += 1;
        Ok(())
    }
}
