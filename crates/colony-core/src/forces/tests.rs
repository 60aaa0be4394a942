//! Pair forces are antisymmetric bit for bit.

use super::{Isa, Kernel, PairView};
use crate::config::Config;
use crate::geometry::SimBox;
use proptest::prelude::*;

proptest! {
    /// F_ij = −F_ji exactly, for ELJ, dissipative and random parts (the random number
    /// is keyed by the sorted ids), in open and periodic boxes.
    #[test]
    fn pair_forces_are_antisymmetric(
        x in -1.4f64..1.4, y in -1.4f64..1.4,
        vx in -1.0f64..1.0, vy in -1.0f64..1.0,
        ids in (0u64..1000, 1000u64..2000), step in 0u64..1_000_000,
        periodic in any::<bool>(),
    ) {
        let p = Config::default().params().unwrap();
        let k = Kernel::new(&p, Isa::Reference);
        let bx = if periodic { SimBox::bulk(10.0, 10.0) } else { SimBox::open() };
        // Particle 1 near the periodic edge so the minimum image is exercised.
        let pos = [[4.6, 4.7], [bx.wrap([4.6 + x, 4.7 + y])[0], bx.wrap([4.6 + x, 4.7 + y])[1]]];
        let vel = [[0.0, 0.0], [vx, vy]];
        let idv = [ids.0, ids.1];
        let v = PairView { pos: &pos, vel: &vel, ids: &idv, bx: &bx };
        let a = k.pair(&v, 0, 1, step);
        let b = k.pair(&v, 1, 0, step);
        prop_assert_eq!(a.is_some(), b.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            for c in 0..2 {
                prop_assert_eq!(a.cr[c], -b.cr[c]);
                prop_assert_eq!(a.d[c], -b.d[c]);
                prop_assert_eq!(a.r[c], -b.r[c]);
            }
        }
    }
}
