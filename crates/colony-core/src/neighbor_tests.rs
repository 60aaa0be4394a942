//! The neighbour list holds every pair within R_PP + skin exactly once, in any geometry.

use super::NeighborList;
use crate::geometry::SimBox;
use crate::state::{NewCell, State};
use std::collections::HashSet;

fn random_state(bx: SimBox, n_cells: usize, extent: [f64; 2], seed: u64) -> State {
    let mut st = State::new(bx);
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut u = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n_cells {
        let c = [(u() - 0.5) * extent[0], (u() - 0.5) * extent[1]];
        let d = [(u() - 0.5) * 1.2, (u() - 0.5) * 1.2];
        st.add_cell(NewCell::at_rest(
            bx.wrap(c),
            bx.wrap([c[0] + d[0], c[1] + d[1]]),
        ))
        .unwrap();
    }
    st
}

fn check_complete(bx: SimBox, extent: [f64; 2]) {
    check_state(random_state(bx, 700, extent, 5));
}

/// Every pair listed once, and stripes of one parity share no particle.
fn check_state(mut st: State) -> NeighborList {
    let bx = st.sim_box;
    let mut nl = NeighborList::default();
    nl.build(&mut st, 2.8, 0.3).unwrap();
    let mut listed = HashSet::new();
    for p in nl.stripes.iter().flatten() {
        let key = (p[0].min(p[1]), p[0].max(p[1]));
        assert!(listed.insert(key), "pair {key:?} listed twice");
    }
    let pos = &st.particles.pos;
    let n = pos.len();
    let rl2 = 3.1f64 * 3.1;
    let mut want = 0;
    for i in 0..n {
        for j in i + 1..n {
            if st.particles.cell[i] == st.particles.cell[j] {
                assert!(
                    !listed.contains(&(i as u32, j as u32)),
                    "cell partners listed"
                );
                continue;
            }
            let d = bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
            if d[0] * d[0] + d[1] * d[1] < rl2 {
                want += 1;
                assert!(
                    listed.contains(&(i as u32, j as u32)),
                    "pair ({i},{j}) at {:?} missing",
                    d
                );
            }
        }
    }
    assert_eq!(want, listed.len());
    st.check_consistency().unwrap();
    if nl.independent() {
        for parity in 0..2 {
            let mut seen = std::collections::HashMap::new();
            for (s, stripe) in nl.stripes.iter().enumerate().skip(parity).step_by(2) {
                for &p in stripe.iter().flatten() {
                    let other = *seen.entry(p).or_insert(s);
                    assert_eq!(other, s, "particle {p} in stripes {other} and {s}");
                }
            }
        }
    }
    nl
}

#[test]
fn far_particles_cost_no_stripes() {
    // Three clusters far apart along x and y: empty rows in between get no stripe, gaps
    // of odd and even row counts alike.
    let mut st = random_state(SimBox::open(), 400, [30.0, 30.0], 9);
    for (k, shift) in [[1e6, 0.0], [0.0, -1e6 + 3.7], [0.0, 31.0 * 3.1]]
        .into_iter()
        .enumerate()
    {
        let far = random_state(SimBox::open(), 100, [20.0, 20.0], 11 + k as u64);
        for c in 0..far.cells.len() {
            let (a, b) = (far.cells.a[c] as usize, far.cells.b[c] as usize);
            let at = |i: usize| {
                [
                    far.particles.pos[i][0] + shift[0],
                    far.particles.pos[i][1] + shift[1],
                ]
            };
            st.add_cell(NewCell::at_rest(at(a), at(b))).unwrap();
        }
    }
    let nl = check_state(st);
    // About 10 + 3·7 occupied rows of 3.1σ (and one or two per gap), not 1e6/3.1.
    assert!(nl.stripes.len() < 100, "{} stripes", nl.stripes.len());
    assert!(nl.independent());
}

#[test]
fn positions_beyond_the_limit_are_refused() {
    let mut st = random_state(SimBox::strip(15.0), 50, [20.0, 15.0], 3);
    st.particles.pos[7][0] = 1e9;
    let e = NeighborList::default()
        .build(&mut st, 2.8, 0.3)
        .unwrap_err()
        .to_string();
    let named = format!("particle {} ", st.particles.id[7]);
    assert!(
        e.contains(&named) && e.contains("(1e9,") && e.contains("1e8σ"),
        "{e}"
    );
    // Along the periodic axis a large coordinate is only wrapped.
    let mut st = random_state(SimBox::strip(15.0), 50, [20.0, 15.0], 3);
    st.particles.pos[7][1] = 1e9;
    NeighborList::default().build(&mut st, 2.8, 0.3).unwrap();
}

#[test]
fn list_is_complete_bulk() {
    check_complete(SimBox::bulk(40.0, 25.0), [40.0, 25.0]);
    // Odd and minimal cell counts along both axes.
    check_complete(SimBox::bulk(22.0, 9.5), [22.0, 9.5]);
}

#[test]
fn list_is_complete_strip_and_colony() {
    check_complete(SimBox::strip(15.0), [60.0, 15.0]);
    check_complete(SimBox::open(), [45.0, 38.0]);
}

/// A build leaves the cells in the order of their first particles (cells added at
/// random places are not), each cell with the same particles and fields as before.
#[test]
fn a_build_puts_the_cells_in_the_order_of_their_particles() {
    let mut st = random_state(SimBox::bulk(40.0, 25.0), 300, [40.0, 25.0], 9);
    for (c, th) in st.cells.theta.iter_mut().enumerate() {
        *th = c as f64 * 0.01;
    }
    let members = |st: &State| {
        let mut m: Vec<(u64, u64, u64, u64)> = (0..st.cells.len())
            .map(|c| {
                let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
                let p = &st.particles.id;
                (st.cells.id[c], p[a], p[b], st.cells.theta[c].to_bits())
            })
            .collect();
        m.sort_unstable();
        m
    };
    let first = |st: &State| -> Vec<u32> {
        (0..st.cells.len())
            .map(|c| st.cells.a[c].min(st.cells.b[c]))
            .collect()
    };
    let before = members(&st);
    let order_before = st.cells.id.clone();
    NeighborList::default().build(&mut st, 2.8, 0.3).unwrap();
    st.check_consistency().unwrap();
    assert_eq!(members(&st), before);
    assert!(first(&st).is_sorted());
    // Cells added at random places come out in another order: the test sees the sort.
    assert_ne!(st.cells.id, order_before);
}
