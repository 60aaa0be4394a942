//! The outer edge and holes (alpha shape) on synthetic lattice colonies.

mod common;

use colony_core::geometry::SimBox;
use colony_measure::edge::{ColonyEdge, colony_edge, polylines};
use colony_measure::sample::Sample;
use colony_measure::shape::{boundary_cells, clusters};
use common::*;
use std::f64::consts::PI;

const A: f64 = 1.05;
const LINK: f64 = 1.8;

/// Cells of a triangular lattice (spacing A) over the sites `keep` accepts, paired along
/// each row between neighbouring sites only (never across a gap).
fn lattice(half: f64, keep: impl Fn([f64; 2]) -> bool) -> Vec<([f64; 2], [f64; 2])> {
    let n = (half / A).ceil() as usize + 2;
    let rows = triangular(
        A,
        2 * n + 1,
        2 * n + 1,
        [-(n as f64) * A, -(n as f64) * A * 3f64.sqrt() / 2.0],
    );
    let mut cells = Vec::new();
    for row in rows {
        let mut pending: Option<[f64; 2]> = None;
        for p in row.into_iter().filter(|p| keep(*p)) {
            match pending {
                Some(q) if p[0] - q[0] < 1.5 * A => {
                    cells.push((q, p));
                    pending = None;
                }
                _ => pending = Some(p),
            }
        }
    }
    cells
}

fn r(p: [f64; 2]) -> f64 {
    p[0].hypot(p[1])
}

fn edge_of(cells: &[([f64; 2], [f64; 2])]) -> (Sample, ColonyEdge) {
    let s = Sample::from_state(&state_of(SimBox::open(), cells), None);
    let e = colony_edge(&s, &clusters(&s, LINK), LINK, LINK * LINK).unwrap();
    (s, e)
}

fn outer_particles(e: &ColonyEdge) -> usize {
    e.outer_particle.iter().filter(|&&b| b).count()
}

#[test]
fn a_disk_with_a_punched_hole_has_its_perimeter_and_one_hole() {
    let (big, small) = (12.0, 4.0);
    let cells = lattice(big, |p| r(p) <= big && r(p) >= small);
    let (s, e) = edge_of(&cells);
    // The outer contour runs through the outermost sites: about 2πR/a of them, up to a
    // fifth more where the lattice circle is a staircase (sites a·√3/2 apart along x).
    let per = 2.0 * PI * big / A;
    let np = outer_particles(&e) as f64;
    assert!(
        np >= per && np < 1.25 * per,
        "{np} outer sites, 2πR/a = {per:.1}"
    );
    // Its length too: 2πR and up to 30% more along the staircase (1.22 here).
    let ratio = e.length / (2.0 * PI * big);
    assert!((1.0..1.3).contains(&ratio), "outer length {}", e.length);
    // Cells pair sites along rows: one or two sites of a cell on the edge.
    assert!(
        e.cells as f64 > 0.5 * per && (e.cells as f64) < per,
        "{} outer cells",
        e.cells
    );
    // r0 within a spacing inside R; a lattice disk is smooth.
    let r0 = e.r0.unwrap();
    assert!(r0 > big - 1.5 * A && r0 < big, "r0 = {r0}");
    assert!(e.roughness.unwrap() < 0.05, "roughness {:?}", e.roughness);
    // One hole: the contour through the innermost sites, at r ≥ 4 within a spacing.
    assert_eq!(
        e.holes.len(),
        1,
        "holes {:?}",
        e.holes.iter().map(|h| h.area).collect::<Vec<_>>()
    );
    let rh = (e.hole_area() / PI).sqrt();
    assert!(
        rh > small && rh < small + A,
        "hole radius {rh}, area {}",
        e.hole_area()
    );
    // Hole cells ring the hole, outer cells the rim (a row's unpaired end site is left
    // out of the lattice, so the rim has notches a spacing deep).
    for (c, &p) in s.cell_centres().iter().enumerate() {
        if e.hole_cell[c] {
            assert!(r(p) < small + 3.0 * A, "hole cell at {p:?}");
        }
        if e.outer_cell[c] {
            assert!(r(p) > big - 3.0 * A, "outer cell at {p:?}");
        }
    }
    // The angular-gap rule counts both rims: the outer edge is a part of it.
    let all = boundary_cells(&s, LINK, 90.0)
        .iter()
        .filter(|&&b| b)
        .count();
    assert!(
        all >= e.cells + e.hole_cells() - 2,
        "{all} vs {} + {}",
        e.cells,
        e.hole_cells()
    );
    // Each contour is drawn as closed polylines.
    for l in polylines(&e.outer_links, &s.pos)
        .iter()
        .chain(&polylines(&e.holes[0].links, &s.pos))
    {
        assert_eq!(l.first(), l.last(), "an open contour");
    }
}

#[test]
fn a_full_lattice_disk_has_no_hole_and_a_vacancy_is_not_one() {
    let (_, e) = edge_of(&lattice(10.0, |p| r(p) <= 10.0));
    assert!(e.holes.is_empty() && e.small_gaps == 0);
    assert_eq!(e.hole_cells(), 0);
    // One missing site at a = 1.05 leaves a gap (√3·a > 1.8) of about 2.9 σ² < link².
    let (_, e) = edge_of(&lattice(10.0, |p| {
        r(p) <= 10.0 && r([p[0] - A, p[1]]) > 0.1
    }));
    assert!(e.holes.is_empty(), "{:?}", e.holes);
    assert_eq!(e.small_gaps, 1);
}

#[test]
fn a_ring_is_one_outer_loop_and_one_big_hole() {
    let (big, small) = (10.0, 7.0);
    let (s, e) = edge_of(&lattice(big, |p| r(p) <= big && r(p) >= small));
    assert_eq!(e.holes.len(), 1);
    let h = &e.holes[0];
    // Its contour runs through the innermost sites, r ≥ 7 within a spacing.
    let rh = (h.area / PI).sqrt();
    assert!(
        rh > small && rh < small + A,
        "hole area {} vs π r² = {:.1}",
        h.area,
        PI * small * small
    );
    assert_eq!(polylines(&e.outer_links, &s.pos).len(), 1);
    assert_eq!(polylines(&h.links, &s.pos).len(), 1);
    // The hole's contour is as long as its circumference, within the staircase.
    let len: f64 = h
        .links
        .iter()
        .map(|l| {
            let (p, q) = (s.pos[l[0] as usize], s.pos[l[1] as usize]);
            (p[0] - q[0]).hypot(p[1] - q[1])
        })
        .sum();
    let ratio = len / (2.0 * PI * rh);
    assert!((1.0..1.3).contains(&ratio), "hole contour {len}");
}

#[test]
fn a_finger_lengthens_the_outer_edge_without_a_hole() {
    let disk = |p: [f64; 2]| r(p) <= 8.0;
    let finger = |p: [f64; 2]| p[0] > 0.0 && p[0] <= 16.0 && p[1].abs() <= 1.5;
    let (_, d) = edge_of(&lattice(16.0, disk));
    let (_, f) = edge_of(&lattice(16.0, |p| disk(p) || finger(p)));
    assert!(f.holes.is_empty(), "{:?}", f.holes);
    // The finger reaches 8σ beyond the disk: its sides add at least that to the contour.
    assert!(f.length > d.length + 8.0, "{} vs {}", f.length, d.length);
    let (pf, pd) = (outer_particles(&f), outer_particles(&d));
    assert!(pf > pd + 10, "{pf} vs {pd} outer particles");
    assert!(
        f.cells > d.cells + 4,
        "{} vs {} outer cells",
        f.cells,
        d.cells
    );
    assert!(f.roughness.unwrap() > 2.0 * d.roughness.unwrap());
}

#[test]
fn only_the_largest_cluster_has_an_edge() {
    let mut cells = lattice(8.0, |p| r(p) <= 8.0);
    let n = cells.len();
    // A detached blob far away: not part of the colony's edge.
    cells.extend(lattice(30.0, |p| r([p[0] - 25.0, p[1]]) <= 3.0));
    let (s, e) = edge_of(&cells);
    assert!(e.outer_cell[n..].iter().all(|&b| !b));
    assert!(e.outer_particle[2 * n..].iter().all(|&b| !b));
    let (_, alone) = edge_of(&cells[..n]);
    assert_eq!(e.cells, alone.cells);
    assert!(e.holes.is_empty());
    assert_eq!(s.n_cells(), cells.len());
}

#[test]
fn tiny_colonies_are_all_edge() {
    for k in 1..=2 {
        let cells: Vec<_> = (0..k)
            .map(|i| ([i as f64 * 2.0, 0.0], [i as f64 * 2.0 + 1.0, 0.0]))
            .collect();
        let (_, e) = edge_of(&cells);
        assert_eq!(e.cells, k);
        assert!(e.holes.is_empty());
    }
    let (_, e) = edge_of(&[]);
    assert_eq!(e.cells, 0);
    assert_eq!(e.r0, None);
}

#[test]
fn strips_are_refused() {
    let ly = 10.0 * A * 3f64.sqrt() / 2.0;
    let rows = triangular(A, 6, 10, [-3.0, -0.5 * ly + 0.1]);
    let s = Sample::from_state(&state_of(SimBox::strip(ly), &pair_rows(&rows)), None);
    let err = colony_edge(&s, &clusters(&s, LINK), LINK, 3.0).unwrap_err();
    assert!(err.to_string().contains("open 2D colonies only"), "{err}");
}

#[test]
fn outer_edge_cells_of_lattice_disks_grow_as_the_square_root_of_n() {
    let (mut ln_n, mut ln_b) = (Vec::new(), Vec::new());
    for radius in [6.0, 9.0, 13.0, 18.0, 25.0] {
        let cells = lattice(radius, |p| r(p) <= radius);
        let (_, e) = edge_of(&cells);
        ln_n.push((cells.len() as f64).ln());
        ln_b.push((e.cells as f64).ln());
    }
    let (beta, _) = colony_stats::linear_fit(&ln_n, &ln_b).unwrap();
    assert!((beta - 0.5).abs() < 0.05, "β = {beta}");
}
