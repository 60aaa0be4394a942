//! The outer edge and the holes of a 2D colony (MODEL.md section 8), from an alpha shape of
//! the particles of the largest cluster: the Delaunay triangles whose three edges are all
//! shorter than a link length are tissue; the rest, joined across their long edges, are
//! gaps. The gap joined to the outside of the convex hull is the outer face; every other
//! gap is a hole, counted when its area reaches `hole_min_area`.
//!
//! The triangulation is `delaunator` (Rust port of mapbox/delaunator): robust predicates,
//! a single small dependency, and its half-edge arrays give the triangle adjacency this
//! face walk needs directly; `spade` would do as well but brings a full mesh API unused here.

use crate::error::{MeasureError, Result};
use crate::sample::Sample;
use crate::shape::Clusters;
use delaunator::{EMPTY, Point, next_halfedge};
use std::collections::HashMap;

/// A directed contour edge between two particles (indices into the sample).
pub type Link = [u32; 2];

/// One gap of the alpha shape that is not the outer face.
#[derive(Clone, Debug, PartialEq)]
pub struct Hole {
    /// Area enclosed by the contour (through the particle centres), σ².
    pub area: f64,
    /// Contour edges, walked with the hole on the left; a dangling bond appears both ways.
    pub links: Vec<Link>,
}

/// The outer edge and the holes of the largest cluster of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ColonyEdge {
    /// Per particle: on the outer contour.
    pub outer_particle: Vec<bool>,
    /// Per cell: a particle on the outer contour.
    pub outer_cell: Vec<bool>,
    /// Per cell: a particle on the contour of a counted hole.
    pub hole_cell: Vec<bool>,
    /// Outer-edge cells N_b.
    pub cells: usize,
    /// Mean distance of the outer-edge cells from the largest cluster's centre of mass.
    pub r0: Option<f64>,
    /// Relative rms deviation of the outer-edge cells' distances from r0.
    pub roughness: Option<f64>,
    /// Length of the outer contour, σ (a dangling bond counts twice).
    pub length: f64,
    /// Outer contour edges, walked with the outside on the left.
    pub outer_links: Vec<Link>,
    /// Holes of at least `hole_min_area`, largest first.
    pub holes: Vec<Hole>,
    /// Gaps inside below `hole_min_area`, left out of `holes`.
    pub small_gaps: usize,
}

impl ColonyEdge {
    pub fn hole_area(&self) -> f64 {
        self.holes.iter().fold(0.0, |a, h| a + h.area)
    }
    pub fn hole_cells(&self) -> usize {
        self.hole_cell.iter().filter(|&&h| h).count()
    }
}

/// The triangulation of the cluster's particles and which triangles are tissue.
struct Shape {
    /// Particle index (into the sample) of each triangulated point.
    id: Vec<u32>,
    pts: Vec<Point>,
    tri: delaunator::Triangulation,
    /// Per half-edge: shorter than the link.
    short: Vec<bool>,
    /// Per triangle: all three edges short.
    tissue: Vec<bool>,
}

impl Shape {
    fn new(id: Vec<u32>, pos: &[[f64; 2]], link: f64) -> Self {
        let pts: Vec<Point> = id
            .iter()
            .map(|&i| Point {
                x: pos[i as usize][0],
                y: pos[i as usize][1],
            })
            .collect();
        let tri = delaunator::triangulate(&pts);
        let short: Vec<bool> = (0..tri.triangles.len())
            .map(|e| {
                let (a, b) = (
                    &pts[tri.triangles[e]],
                    &pts[tri.triangles[next_halfedge(e)]],
                );
                (a.x - b.x).hypot(a.y - b.y) < link
            })
            .collect();
        let tissue = short.chunks(3).map(|c| c.iter().all(|&s| s)).collect();
        Shape {
            id,
            pts,
            tri,
            short,
            tissue,
        }
    }

    fn n_triangles(&self) -> usize {
        self.tissue.len()
    }

    fn area(&self, t: usize) -> f64 {
        let v = &self.tri.triangles[3 * t..3 * t + 3];
        let (a, b, c) = (&self.pts[v[0]], &self.pts[v[1]], &self.pts[v[2]]);
        0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y)).abs()
    }

    fn link(&self, e: usize) -> Link {
        let t = &self.tri.triangles;
        [self.id[t[e]], self.id[t[next_halfedge(e)]]]
    }

    /// Gap label of every triangle (tissue: `None`); label 0 is the outer face.
    /// Gap triangles are joined across long edges, and to the outside across long hull edges.
    fn gaps(&self) -> (Vec<Option<usize>>, usize) {
        let nt = self.n_triangles();
        let outside = nt;
        let mut parent: Vec<usize> = (0..=nt).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for e in 0..3 * nt {
            if self.short[e] {
                continue;
            }
            let twin = self.tri.halfedges[e];
            let other = if twin == EMPTY { outside } else { twin / 3 };
            let (a, b) = (find(&mut parent, e / 3), find(&mut parent, other));
            parent[a.max(b)] = a.min(b);
        }
        let mut label: HashMap<usize, usize> = HashMap::new();
        label.insert(find(&mut parent, outside), 0);
        let labels = (0..nt)
            .map(|t| {
                (!self.tissue[t]).then(|| {
                    let r = find(&mut parent, t);
                    let n = label.len();
                    *label.entry(r).or_insert(n)
                })
            })
            .collect();
        (labels, label.len())
    }
}

/// The outer edge and holes of the largest cluster (`cl` from [`crate::shape::clusters`]):
/// triangles with all edges shorter than `link` are tissue; holes below `hole_min_area`
/// (σ²) are not counted. Open 2D colonies only: contours across a periodic axis wrap.
pub fn colony_edge(s: &Sample, cl: &Clusters, link: f64, hole_min_area: f64) -> Result<ColonyEdge> {
    if s.sim_box.l.iter().any(|l| l.is_some()) {
        return Err(MeasureError::Input(
            "the outer edge and holes are measured for open 2D colonies only: contours across \
             a periodic axis (strip, bulk) wrap, which the alpha shape does not follow"
                .into(),
        ));
    }
    let id: Vec<u32> = (0..s.pos.len() as u32)
        .filter(|&i| cl.cell_label.get(s.cell_of[i as usize] as usize) == Some(&0))
        .collect();
    let shape = Shape::new(id, &s.pos, link);
    let (label, n_gaps) = shape.gaps();
    let mut area = vec![0.0; n_gaps];
    let mut links: Vec<Vec<Link>> = vec![Vec::new(); n_gaps];
    let mut on: Vec<Vec<u32>> = vec![Vec::new(); n_gaps];
    for (t, g) in label.iter().enumerate() {
        let Some(g) = *g else { continue };
        area[g] += shape.area(t);
        for e in 3 * t..3 * t + 3 {
            on[g].push(shape.id[shape.tri.triangles[e]]);
            if shape.short[e] {
                links[g].push(shape.link(e));
            }
        }
    }
    // Hull vertices touch the outside; a short hull edge bounds it (seen from outside).
    on[0].extend(shape.tri.hull.iter().map(|&v| shape.id[v]));
    for e in 0..shape.tri.halfedges.len() {
        if shape.tri.halfedges[e] == EMPTY && shape.short[e] {
            let [a, b] = shape.link(e);
            links[0].push([b, a]);
        }
    }
    let n = s.pos.len();
    let mark =
        |ids: &[u32], flags: &mut Vec<bool>| ids.iter().for_each(|&i| flags[i as usize] = true);
    let mut outer_particle = vec![false; n];
    mark(&on[0], &mut outer_particle);
    let mut hole_particle = vec![false; n];
    let mut holes = Vec::new();
    let mut small_gaps = 0;
    for g in 1..n_gaps {
        if area[g] >= hole_min_area {
            mark(&on[g], &mut hole_particle);
            holes.push(Hole {
                area: area[g],
                links: std::mem::take(&mut links[g]),
            });
        } else {
            small_gaps += 1;
        }
    }
    holes.sort_by(|a, b| b.area.total_cmp(&a.area));
    let per_cell = |p: &[bool]| -> Vec<bool> {
        (0..s.n_cells())
            .map(|c| p[s.cell_a[c] as usize] || p[s.cell_b[c] as usize])
            .collect()
    };
    let outer_cell = per_cell(&outer_particle);
    let com = centre_of(&s.pos, &shape.id);
    let (r0, roughness) = radius_and_roughness(s, &outer_cell, com);
    let outer_links = std::mem::take(&mut links[0]);
    Ok(ColonyEdge {
        cells: outer_cell.iter().filter(|&&b| b).count(),
        length: outer_links.iter().map(|l| dist(s, *l)).sum(),
        outer_particle,
        hole_cell: per_cell(&hole_particle),
        outer_cell,
        r0,
        roughness,
        outer_links,
        holes,
        small_gaps,
    })
}

fn dist(s: &Sample, [a, b]: Link) -> f64 {
    let (p, q) = (s.pos[a as usize], s.pos[b as usize]);
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Centre of mass of the particles `ids` (the largest cluster): a scattered colony's r0 and
/// roughness are those of its main piece; a whole colony's centre is the radial profiles'.
fn centre_of(pos: &[[f64; 2]], ids: &[u32]) -> [f64; 2] {
    let n = ids.len().max(1) as f64;
    let s = ids.iter().fold([0.0, 0.0], |a, &i| {
        [a[0] + pos[i as usize][0], a[1] + pos[i as usize][1]]
    });
    [s[0] / n, s[1] / n]
}

/// r0 and the relative rms deviation of r(θ) from it, over the marked cells, about `com`.
pub fn radius_and_roughness(
    s: &Sample,
    marked: &[bool],
    com: [f64; 2],
) -> (Option<f64>, Option<f64>) {
    let r: Vec<f64> = s
        .cell_centres()
        .iter()
        .zip(marked)
        .filter(|(_, m)| **m)
        .map(|(c, _)| (c[0] - com[0]).hypot(c[1] - com[1]))
        .collect();
    if r.is_empty() {
        return (None, None);
    }
    let mean = r.iter().sum::<f64>() / r.len() as f64;
    let rms = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
    (Some(mean), (mean > 0.0).then(|| rms / mean))
}

/// Contour edges chained into polylines for drawing: each step takes an unused edge out of
/// the current end, so a loop that touches itself at a particle is still drawn whole.
pub fn polylines(links: &[Link], pos: &[[f64; 2]]) -> Vec<Vec<(f64, f64)>> {
    let mut out_of: HashMap<u32, Vec<usize>> = HashMap::new();
    for (k, l) in links.iter().enumerate() {
        out_of.entry(l[0]).or_default().push(k);
    }
    let mut used = vec![false; links.len()];
    let at = |i: u32| (pos[i as usize][0], pos[i as usize][1]);
    let mut lines = Vec::new();
    for start in 0..links.len() {
        if used[start] {
            continue;
        }
        let mut line = vec![at(links[start][0])];
        let mut k = start;
        loop {
            used[k] = true;
            let end = links[k][1];
            line.push(at(end));
            let next = out_of
                .get(&end)
                .and_then(|v| v.iter().copied().find(|&j| !used[j]));
            match next {
                Some(j) => k = j,
                None => break,
            }
        }
        lines.push(line);
    }
    lines
}
