//! Counter-based random numbers (MODEL.md section 6), from `hoomd-rand`: every number is
//! a pure function of (seed, step, purpose, ids), so results never depend on threads,
//! memory layout or restarts.

use hoomd_rand::Counter;
use rand::RngExt;
use rand_distr::StandardNormal;

/// The purpose of a random number, used as the counter's substep.
#[derive(Clone, Copy, Debug)]
#[repr(u32)]
pub enum Purpose {
    PairNoise = 1,
    CellNoise = 2,
    SubstrateNoise = 3,
    Polarity = 4,
    Apoptosis = 5,
    Division = 6,
    Init = 7,
}

#[inline]
fn lo32(id: u64) -> u32 {
    // Ids are checked to fit 32 bits when they are allocated (State::alloc_*).
    id as u32
}

/// One N(0,1) for the pair (i, j), the same whichever side asks.
#[inline]
pub fn pair_normal(seed: u32, step: u64, id_i: u64, id_j: u64) -> f64 {
    pair_normal_purpose(seed, step, Purpose::PairNoise, id_i, id_j)
}

#[inline]
pub fn pair_normal_purpose(seed: u32, step: u64, purpose: Purpose, id_i: u64, id_j: u64) -> f64 {
    let (lo, hi) = if id_i < id_j {
        (id_i, id_j)
    } else {
        (id_j, id_i)
    };
    let mut r = Counter::new(step, purpose as u32, seed)
        .indices(lo32(hi), lo32(lo))
        .make_rng();
    r.sample(StandardNormal)
}

/// The generator `hoomd_rand::Counter::make_rng` returns (SFC64), given its state: the
/// pair kernel seeds many of them at once with [`PairStreams`], then samples each
/// with `rand_distr` exactly as [`pair_normal_purpose`] does. `tests::streams_match_counter`
/// guards that the numbers are the same.
#[derive(Clone, Copy, Debug)]
pub struct Sfc64 {
    s: [u64; 3],
    counter: u64,
}

impl Sfc64 {
    #[inline(always)]
    fn step(&mut self) -> u64 {
        let s = &mut self.s;
        let out = s[0].wrapping_add(s[1]).wrapping_add(self.counter);
        s[0] = s[1] ^ (s[1] >> 11);
        s[1] = s[2].wrapping_add(s[2] << 3);
        s[2] = s[2].rotate_left(24).wrapping_add(out);
        self.counter = self.counter.wrapping_add(1);
        out
    }

    /// One N(0,1), as `rand_distr::StandardNormal` draws it from this stream.
    #[inline(always)]
    pub fn normal(mut self) -> f64 {
        self.sample(StandardNormal)
    }
}

impl rand::TryRng for Sfc64 {
    type Error = std::convert::Infallible;
    #[inline(always)]
    fn try_next_u64(&mut self) -> std::result::Result<u64, Self::Error> {
        Ok(self.step())
    }
    #[inline(always)]
    fn try_next_u32(&mut self) -> std::result::Result<u32, Self::Error> {
        Ok(self.step() as u32)
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> std::result::Result<(), Self::Error> {
        rand::rand_core::utils::fill_bytes_via_next_word(dst, || Ok(self.step()))
    }
}

/// The streams of N pairs (ids `a[l]`, `b[l]`, in either order) at one step:
/// SFC64 seeded as `Counter::new(step, purpose, seed).indices(hi, lo)` does, with its
/// twelve warm-up rounds run lane-parallel (the loop vectorises).
#[derive(Clone, Copy, Debug)]
pub struct PairStreams<const N: usize> {
    s: [[u64; N]; 3],
}

impl<const N: usize> PairStreams<N> {
    #[inline(always)]
    pub fn new(seed: u32, step: u64, purpose: Purpose, a: &[u64; N], b: &[u64; N]) -> Self {
        let k1 = u64::from(purpose as u32) << 32 | u64::from(seed);
        let mut s0 = [step; N];
        let mut s1 = [k1; N];
        let mut s2 = [0u64; N];
        for l in 0..N {
            let (lo, hi) = (a[l].min(b[l]), a[l].max(b[l]));
            s2[l] = u64::from(lo32(hi)) << 32 | u64::from(lo32(lo));
        }
        for k in 0..12u64 {
            for l in 0..N {
                let out = s0[l].wrapping_add(s1[l]).wrapping_add(k);
                s0[l] = s1[l] ^ (s1[l] >> 11);
                s1[l] = s2[l].wrapping_add(s2[l] << 3);
                s2[l] = s2[l].rotate_left(24).wrapping_add(out);
            }
        }
        PairStreams { s: [s0, s1, s2] }
    }

    /// The generator of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Sfc64 {
        Sfc64 {
            s: [self.s[0][l], self.s[1][l], self.s[2][l]],
            counter: 12,
        }
    }
}

/// Two N(0,1) for the substrate noise of one particle.
#[inline]
pub fn particle_normal2(seed: u32, step: u64, id: u64) -> [f64; 2] {
    let mut r = Counter::new(step, Purpose::SubstrateNoise as u32, seed)
        .index(id)
        .make_rng();
    [r.sample(StandardNormal), r.sample(StandardNormal)]
}

/// A generator for one object (cell or particle) and purpose at a step.
#[inline]
pub fn stream(seed: u32, step: u64, purpose: Purpose, id: u64) -> impl rand::Rng {
    Counter::new(step, purpose as u32, seed)
        .index(id)
        .make_rng()
}

/// Uniform in [0, 1).
#[inline]
pub fn uniform<R: rand::Rng>(r: &mut R) -> f64 {
    r.random::<f64>()
}

#[inline]
pub fn normal<R: rand::Rng>(r: &mut R) -> f64 {
    r.sample(StandardNormal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_match_counter() {
        // Ids as the state allocates them (< 2^32), both orders, a range of steps.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for round in 0..200 {
            let seed = next() as u32;
            let step = if round % 2 == 0 {
                next() % 1_000_000
            } else {
                next()
            };
            let a: [u64; 8] = std::array::from_fn(|_| next() >> 32);
            let b: [u64; 8] = std::array::from_fn(|_| next() >> 32);
            for purpose in [Purpose::PairNoise, Purpose::CellNoise] {
                let streams = PairStreams::new(seed, step, purpose, &a, &b);
                for l in 0..8 {
                    let (lo, hi) = (a[l].min(b[l]), a[l].max(b[l]));
                    let mut want = Counter::new(step, purpose as u32, seed)
                        .indices(hi as u32, lo as u32)
                        .make_rng();
                    let mut got = streams.lane(l);
                    for _ in 0..4 {
                        assert_eq!(got.next_u64(), want.next_u64());
                    }
                    let xi = streams.lane(l).normal();
                    assert_eq!(
                        xi.to_bits(),
                        pair_normal_purpose(seed, step, purpose, a[l], b[l]).to_bits()
                    );
                }
            }
        }
    }
}
