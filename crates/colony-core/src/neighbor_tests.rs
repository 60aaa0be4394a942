//! The neighbour list holds every pair within R_PP + skin exactly once, in any geometry.

use super::NeighborList;
use crate::geometry::SimBox;
use crate::state::{NO_PARENT, NewCell, State};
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
        st.add_cell(NewCell {
            pos_a: bx.wrap(c),
            pos_b: bx.wrap([c[0] + d[0], c[1] + d[1]]),
            vel_a: [0.0; 2],
            vel_b: [0.0; 2],
            theta: 0.0,
            parent: NO_PARENT,
            generation: 0,
        })
        .unwrap();
    }
    st
}

fn check_complete(bx: SimBox, extent: [f64; 2]) {
    let mut st = random_state(bx, 700, extent, 5);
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
