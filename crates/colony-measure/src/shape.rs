//! The shape of a colony: strip fronts, boundary cells by the angular-gap rule, the colony
//! radius, and clusters by a linking distance (MODEL.md section 8).

use crate::grid::Grid;
use crate::sample::Sample;
use serde::Serialize;

/// Strip fronts: per row of height `row` in y the outermost particle on each side,
/// averaged over the rows that hold particles. `None` without particles or periodic y.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Fronts {
    pub left: f64,
    pub right: f64,
    /// Rows that held a particle.
    pub rows: usize,
}

impl Fronts {
    pub fn centre(&self) -> f64 {
        0.5 * (self.left + self.right)
    }
    pub fn half_width(&self) -> f64 {
        0.5 * (self.right - self.left)
    }
}

pub fn strip_fronts(s: &Sample, row: f64) -> Option<Fronts> {
    let ly = s.sim_box.l[1]?;
    if s.pos.is_empty() {
        return None;
    }
    let n_rows = ((ly / row).round() as usize).max(1);
    let h = ly / n_rows as f64;
    let mut lo = vec![f64::INFINITY; n_rows];
    let mut hi = vec![f64::NEG_INFINITY; n_rows];
    for p in &s.pos {
        let k = (((p[1] + 0.5 * ly) / h).floor() as i64).clamp(0, n_rows as i64 - 1) as usize;
        lo[k] = lo[k].min(p[0]);
        hi[k] = hi[k].max(p[0]);
    }
    let mut rows = 0;
    let (mut sl, mut sr) = (0.0, 0.0);
    for k in 0..n_rows {
        if hi[k] >= lo[k] {
            rows += 1;
            sl += lo[k];
            sr += hi[k];
        }
    }
    Some(Fronts {
        left: sl / rows as f64,
        right: sr / rows as f64,
        rows,
    })
}

/// Boundary particles: one whose neighbours within `radius` leave an empty angular sector
/// wider than `angle_deg` (a particle with fewer than two neighbours always does).
pub fn boundary_particles(s: &Sample, radius: f64, angle_deg: f64) -> Vec<bool> {
    use rayon::prelude::*;
    let grid = Grid::new(&s.pos, s.sim_box, radius);
    let gap_max = angle_deg.to_radians();
    (0..s.pos.len())
        .into_par_iter()
        .map_init(Vec::new, |angles: &mut Vec<f64>, i| {
            angles.clear();
            grid.for_neighbors(i, |_, d| angles.push(d[1].atan2(d[0])));
            largest_gap(angles) > gap_max
        })
        .collect()
}

/// Largest empty angular sector (radians) between directions; 2π for fewer than two.
fn largest_gap(angles: &mut [f64]) -> f64 {
    if angles.len() < 2 {
        return std::f64::consts::TAU;
    }
    angles.sort_unstable_by(f64::total_cmp);
    let mut g = angles[0] + std::f64::consts::TAU - angles[angles.len() - 1];
    for w in angles.windows(2) {
        g = g.max(w[1] - w[0]);
    }
    g
}

/// Boundary cells: a cell is on the boundary when one of its particles is.
pub fn boundary_cells(s: &Sample, radius: f64, angle_deg: f64) -> Vec<bool> {
    let bp = boundary_particles(s, radius, angle_deg);
    (0..s.n_cells())
        .map(|c| bp[s.cell_a[c] as usize] || bp[s.cell_b[c] as usize])
        .collect()
}

/// Mean distance of the marked cells from the centre of mass of all particles. The
/// analysis' r0 is that of the outer edge ([`crate::edge::ColonyEdge::r0`]), not of the
/// angular-gap cells, which include the rims of holes.
pub fn colony_radius(s: &Sample, boundary: &[bool]) -> Option<f64> {
    let com = s.com();
    let centres = s.cell_centres();
    let (mut sum, mut n) = (0.0, 0usize);
    for (c, &b) in centres.iter().zip(boundary) {
        if b {
            sum += ((c[0] - com[0]).powi(2) + (c[1] - com[1]).powi(2)).sqrt();
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Clusters of particles linked when closer than `link`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Clusters {
    pub n_clusters: usize,
    /// Cells in the largest cluster.
    pub largest_cells: usize,
    /// Fraction of all cells in the largest cluster.
    pub largest_fraction: f64,
    /// Cluster label of each cell (labels 0.. by decreasing size).
    #[serde(skip)]
    pub cell_label: Vec<u32>,
}

pub fn clusters(s: &Sample, link: f64) -> Clusters {
    let n = s.pos.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            let g = p[p[i as usize] as usize];
            p[i as usize] = g;
            i = g;
        }
        i
    }
    fn union(p: &mut [u32], a: usize, b: usize) {
        let (ra, rb) = (find(p, a as u32), find(p, b as u32));
        if ra != rb {
            p[ra.max(rb) as usize] = ra.min(rb);
        }
    }
    let grid = Grid::new(&s.pos, s.sim_box, link);
    for i in 0..n {
        grid.for_neighbors(i, |j, _| {
            if j > i {
                union(&mut parent, i, j);
            }
        });
    }
    // The two particles of a cell belong together whatever their distance.
    for c in 0..s.n_cells() {
        union(&mut parent, s.cell_a[c] as usize, s.cell_b[c] as usize);
    }
    let nc = s.n_cells();
    let mut size = std::collections::HashMap::<u32, usize>::new();
    let roots: Vec<u32> = (0..nc).map(|c| find(&mut parent, s.cell_a[c])).collect();
    for &r in &roots {
        *size.entry(r).or_default() += 1;
    }
    let mut order: Vec<(u32, usize)> = size.into_iter().collect();
    order.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let label: std::collections::HashMap<u32, u32> = order
        .iter()
        .enumerate()
        .map(|(k, &(r, _))| (r, k as u32))
        .collect();
    let largest = order.first().map_or(0, |o| o.1);
    Clusters {
        n_clusters: order.len(),
        largest_cells: largest,
        largest_fraction: if nc > 0 {
            largest as f64 / nc as f64
        } else {
            0.0
        },
        cell_label: roots.iter().map(|r| label[r]).collect(),
    }
}
