//! The simulation box: each axis periodic with a length, or open (unbounded).

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimBox {
    /// Length per axis; `None` for an open axis.
    pub l: [Option<f64>; 2],
}

impl SimBox {
    pub fn bulk(lx: f64, ly: f64) -> Self {
        SimBox {
            l: [Some(lx), Some(ly)],
        }
    }
    pub fn strip(ly: f64) -> Self {
        SimBox {
            l: [None, Some(ly)],
        }
    }
    pub fn open() -> Self {
        SimBox { l: [None, None] }
    }

    /// Minimum image of a separation. Positions are wrapped at every neighbour-list
    /// build and move less than the skin between builds, so one shift suffices (and
    /// avoids the slow libm `round` of baseline x86-64).
    #[inline]
    pub fn min_image(&self, mut d: [f64; 2]) -> [f64; 2] {
        for (k, dk) in d.iter_mut().enumerate() {
            if let Some(l) = self.l[k] {
                let h = 0.5 * l;
                if *dk > h {
                    *dk -= l;
                    if *dk > h {
                        *dk -= l * (*dk / l).round();
                    }
                } else if *dk < -h {
                    *dk += l;
                    if *dk < -h {
                        *dk -= l * (*dk / l).round();
                    }
                }
            }
        }
        d
    }

    /// Maps a position into [−L/2, L/2) along periodic axes.
    #[inline]
    pub fn wrap(&self, mut r: [f64; 2]) -> [f64; 2] {
        for (k, rk) in r.iter_mut().enumerate() {
            if let Some(l) = self.l[k] {
                *rk -= l * (*rk / l + 0.5).floor();
            }
        }
        r
    }

    /// Area of a fully periodic box.
    pub fn area(&self) -> Option<f64> {
        match self.l {
            [Some(a), Some(b)] => Some(a * b),
            _ => None,
        }
    }

    pub fn periodic(&self, axis: usize) -> bool {
        self.l[axis].is_some()
    }
}
