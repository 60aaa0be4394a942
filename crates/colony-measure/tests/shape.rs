//! Boundary cells, clusters and strip fronts on synthetic configurations.

mod common;

use colony_core::geometry::SimBox;
use colony_measure::sample::Sample;
use colony_measure::shape::{
    boundary_cells, boundary_particles, clusters, colony_radius, strip_fronts,
};
use common::*;

/// A disk of cells: triangular lattice sites (spacing a) within radius R of `c`, paired
/// into cells along the rows.
fn disk(a: f64, radius: f64, c: [f64; 2]) -> Vec<([f64; 2], [f64; 2])> {
    let n = (2.0 * radius / a).ceil() as usize + 4;
    let rows = triangular(
        a,
        2 * n,
        2 * n,
        [c[0] - n as f64 * a, c[1] - n as f64 * a * 3f64.sqrt() / 2.0],
    );
    let mut cells = Vec::new();
    for row in rows {
        let inside: Vec<[f64; 2]> = row
            .into_iter()
            .filter(|p| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt() <= radius)
            .collect();
        for pair in inside.chunks(2) {
            if pair.len() == 2 {
                cells.push((pair[0], pair[1]));
            }
        }
    }
    cells
}

#[test]
fn boundary_rule_finds_the_rim_of_a_disk_and_only_the_rim() {
    let a = 1.05;
    let cells = disk(a, 9.0, [3.0, -2.0]);
    let s = Sample::from_state(&state_of(SimBox::open(), &cells), None);
    let bp = boundary_particles(&s, 1.8, 90.0);
    // The rim by another rule: a lattice site that lacks one of its six nearest neighbours.
    let n = s.pos.len();
    let rim: Vec<bool> = (0..n)
        .map(|i| {
            let nn = (0..n)
                .filter(|&j| {
                    let d = ((s.pos[i][0] - s.pos[j][0]).powi(2)
                        + (s.pos[i][1] - s.pos[j][1]).powi(2))
                    .sqrt();
                    j != i && d < 1.01 * a
                })
                .count();
            nn < 6
        })
        .collect();
    // A site missing a neighbour on a flat facet has a 120° gap and more; the 90° rule finds
    // every such site. Sites missing a neighbour only at a concave kink of the lattice disk
    // (gap exactly 120° too) are also rim. So the two rules agree exactly.
    let mismatches: Vec<usize> = (0..n).filter(|&i| bp[i] != rim[i]).collect();
    assert!(
        mismatches.is_empty(),
        "boundary and rim differ at {} particles: {mismatches:?}",
        mismatches.len()
    );
    let bc = boundary_cells(&s, 1.8, 90.0);
    let n_rim = bc.iter().filter(|&&b| b).count();
    assert!(
        n_rim > 10 && n_rim < cells.len() / 2,
        "{n_rim} rim cells of {}",
        cells.len()
    );
    // Interior cells (both particles well inside) are never boundary cells.
    let centres = s.cell_centres();
    for (c, &b) in bc.iter().enumerate() {
        let r = ((centres[c][0] - 3.0).powi(2) + (centres[c][1] + 2.0).powi(2)).sqrt();
        if r < 9.0 - 2.5 * a {
            assert!(!b, "cell at r = {r:.2} is inside but marked boundary");
        }
    }
    // r0 = mean distance of boundary cells from the centre of mass: the rim cells' centres
    // lie within about a lattice spacing inside the disk radius.
    let r0 = colony_radius(&s, &bc).unwrap();
    assert!(r0 > 9.0 - 1.5 * a && r0 < 9.0, "r0 = {r0}");
    // A wider threshold keeps only the sharper corners: a subset of the rim.
    let wide = boundary_particles(&s, 1.8, 150.0);
    assert!(wide.iter().zip(&bp).all(|(w, b)| !w || *b));
    assert!(wide.iter().filter(|&&w| w).count() < bp.iter().filter(|&&b| b).count());
}

#[test]
fn clusters_separate_two_blobs() {
    let mut cells = disk(1.05, 5.0, [0.0, 0.0]);
    let n1 = cells.len();
    cells.extend(disk(1.05, 3.0, [14.0, 0.0]));
    let n = cells.len();
    let s = Sample::from_state(&state_of(SimBox::open(), &cells), None);
    let cl = clusters(&s, 1.8);
    assert_eq!(cl.n_clusters, 2);
    assert_eq!(cl.largest_cells, n1);
    assert!((cl.largest_fraction - n1 as f64 / n as f64).abs() < 1e-12);
    assert!(cl.cell_label[..n1].iter().all(|&l| l == 0));
    assert!(cl.cell_label[n1..].iter().all(|&l| l == 1));
    // Touching blobs are one cluster; a linking distance across the gap joins them too.
    let gap = 14.0 - 5.0 - 3.0;
    assert_eq!(clusters(&s, gap + 1.0).n_clusters, 1);
    let mut near = disk(1.05, 5.0, [0.0, 0.0]);
    near.extend(disk(1.05, 3.0, [9.0, 0.0]));
    let s2 = Sample::from_state(&state_of(SimBox::open(), &near), None);
    assert_eq!(clusters(&s2, 1.8).n_clusters, 1);
}

#[test]
fn clusters_follow_the_periodic_axis() {
    // A band across a periodic y axis stays one cluster although it touches both edges.
    let ly = 10.0 * 1.05 * 3f64.sqrt() / 2.0;
    let rows = triangular(1.05, 6, 10, [-3.0, -0.5 * ly + 0.1]);
    let s = Sample::from_state(&state_of(SimBox::strip(ly), &pair_rows(&rows)), None);
    let cl = clusters(&s, 1.8);
    assert_eq!(cl.n_clusters, 1);
    // Periodic y: no particle of a full band is on the boundary along y, only at the x edges.
    let bp = boundary_particles(&s, 1.8, 90.0);
    for (i, p) in s.pos.iter().enumerate() {
        let edge = p[0] < -3.0 + 0.6 || p[0] > -3.0 + 5.5 * 1.05 - 0.6;
        if !edge {
            assert!(!bp[i], "particle at {p:?} is inside the band");
        }
    }
}

#[test]
fn fronts_of_a_synthetic_band_are_its_edges() {
    // Rows 1σ apart in a strip of L_y = 12; in each row particles from x = −5.3 to 7.1.
    let ly = 12.0;
    let mut cells = Vec::new();
    for j in 0..12 {
        let y = -6.0 + 0.5 + j as f64;
        let n = 12;
        let xs: Vec<f64> = (0..=n)
            .map(|k| -5.3 + k as f64 * (12.4 / n as f64))
            .collect();
        // 13 sites per row: pair 12 of them, and the last with a partner just inside.
        for k in (0..12).step_by(2) {
            cells.push(([xs[k], y], [xs[k + 1], y]));
        }
        cells.push(([xs[12], y], [xs[12] - 0.5, y + 0.2]));
    }
    let s = Sample::from_state(&state_of(SimBox::strip(ly), &cells), None);
    let f = strip_fronts(&s, 1.0).unwrap();
    assert!((f.left + 5.3).abs() < 1e-12, "left front {}", f.left);
    assert!((f.right - 7.1).abs() < 1e-12, "right front {}", f.right);
    assert_eq!(f.rows, 12);
    assert!((f.centre() - 0.9).abs() < 1e-12);
    // A ragged edge: the front is the mean over rows of the outermost particle.
    let mut ragged = cells.clone();
    ragged.push(([9.1, -5.5], [8.6, -5.5]));
    let s = Sample::from_state(&state_of(SimBox::strip(ly), &ragged), None);
    let f = strip_fronts(&s, 1.0).unwrap();
    assert!(
        (f.right - (7.1 + 2.0 / 12.0)).abs() < 1e-12,
        "ragged right front {}",
        f.right
    );
    assert!(
        strip_fronts(
            &Sample::from_state(&state_of(SimBox::open(), &cells), None),
            1.0
        )
        .is_none()
    );
}
