//! A cell list for fixed-radius neighbour queries on samples, open or periodic per axis.
//! The engine's neighbour list skips partners of the same cell and is tied to its force
//! cutoff; the boundary, cluster and snapshot measurements need other radii and all
//! particles, so they get their own.

use colony_core::geometry::SimBox;
use std::collections::HashMap;

pub struct Grid<'a> {
    pos: &'a [[f64; 2]],
    bx: SimBox,
    radius: f64,
    /// Per axis: origin, cell size, number of cells along a periodic axis.
    geo: [(f64, f64, Option<i64>); 2],
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl<'a> Grid<'a> {
    pub fn new(pos: &'a [[f64; 2]], bx: SimBox, radius: f64) -> Self {
        let mut geo = [(0.0, radius, None); 2];
        for (k, g) in geo.iter_mut().enumerate() {
            if let Some(l) = bx.l[k] {
                // Fewer than 3 cells would visit a cell twice; one cell is then exact.
                let nc = ((l / radius).floor() as i64).max(1);
                let nc = if nc < 3 { 1 } else { nc };
                *g = (-0.5 * l, l / nc as f64, Some(nc));
            }
        }
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        let mut g = Grid {
            pos,
            bx,
            radius,
            geo,
            cells: HashMap::new(),
        };
        for (i, p) in pos.iter().enumerate() {
            cells.entry(g.key(p)).or_default().push(i as u32);
        }
        g.cells = cells;
        g
    }

    fn key(&self, p: &[f64; 2]) -> (i64, i64) {
        let c = |k: usize| {
            let (o, s, nc) = self.geo[k];
            let v = ((p[k] - o) / s).floor() as i64;
            match nc {
                Some(nc) => v.rem_euclid(nc),
                None => v,
            }
        };
        (c(0), c(1))
    }

    fn offsets(&self, k: usize, v: i64) -> Vec<i64> {
        match self.geo[k].2 {
            Some(1) => vec![0],
            Some(nc) => vec![(v - 1).rem_euclid(nc), v, (v + 1).rem_euclid(nc)],
            None => vec![v - 1, v, v + 1],
        }
    }

    /// Calls `f(j, d)` for every particle j ≠ i within the radius of particle i, with d
    /// the minimum-image separation r_j − r_i.
    pub fn for_neighbors(&self, i: usize, mut f: impl FnMut(usize, [f64; 2])) {
        let p = self.pos[i];
        let (kx, ky) = self.key(&p);
        let r2 = self.radius * self.radius;
        for cx in self.offsets(0, kx) {
            for cy in self.offsets(1, ky) {
                let Some(list) = self.cells.get(&(cx, cy)) else {
                    continue;
                };
                for &j in list {
                    let j = j as usize;
                    if j == i {
                        continue;
                    }
                    let q = self.pos[j];
                    let d = self.bx.min_image([q[0] - p[0], q[1] - p[1]]);
                    if d[0] * d[0] + d[1] * d[1] < r2 {
                        f(j, d);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_same_pairs_as_brute_force() {
        let bx = SimBox::strip(7.0);
        let mut pos = Vec::new();
        let mut s = 12345u64;
        let mut u = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..300 {
            pos.push(bx.wrap([20.0 * u() - 10.0, 7.0 * u() - 3.5]));
        }
        let g = Grid::new(&pos, bx, 1.8);
        for i in 0..pos.len() {
            let mut a = Vec::new();
            g.for_neighbors(i, |j, _| a.push(j));
            a.sort();
            let b: Vec<usize> = (0..pos.len())
                .filter(|&j| {
                    let d = bx.min_image([pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]]);
                    j != i && d[0] * d[0] + d[1] * d[1] < 1.8 * 1.8
                })
                .collect();
            assert_eq!(a, b);
        }
    }
}
