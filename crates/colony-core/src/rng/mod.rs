//! Counter-based random numbers (MODEL.md section 6), from `hoomd-rand`: every number is
//! a pure function of (seed, step, purpose, ids), so results never depend on threads,
//! memory layout or restarts. Gaussians come from our own ziggurat ([`normal_from`]):
//! its fast path inlines into the batched pair kernel, and its tables are written out,
//! so every build draws the same numbers.

use hoomd_rand::Counter;
use rand::RngExt;

mod tables;

/// Uniform in [−1, 1) from the top 52 bits of a word, through the exponent bits
/// (integer operations and one subtraction: vectorises without AVX-512's u64→f64).
#[inline(always)]
fn symmetric_unit(bits: u64) -> f64 {
    f64::from_bits(0x4000_0000_0000_0000 | (bits >> 12)) - 3.0
}

/// The ziggurat's first try with one word: (layer, abscissa, accepted).
#[inline(always)]
fn ziggurat_try(bits: u64) -> (usize, f64, bool) {
    let i = (bits & 0xff) as usize;
    let x = symmetric_unit(bits) * tables::X[i];
    (i, x, x.abs() < tables::X[i + 1])
}

/// One N(0,1) from a stream of 64-bit words: the 256-layer ziggurat of Marsaglia and
/// Tsang (2000). The layer comes from the low 8 bits and the abscissa from the top 52,
/// so the two are independent; about 98.8% of draws take one word and no branch
/// beyond the layer test.
#[inline(always)]
pub fn normal_from(mut next: impl FnMut() -> u64) -> f64 {
    let (i, x, ok) = ziggurat_try(next());
    if ok {
        return x;
    }
    normal_slow(i, x, &mut next)
}

/// The base layer's tail and the wedges of the ziggurat, then fresh draws.
#[cold]
#[inline(never)]
fn normal_slow(mut i: usize, mut x: f64, next: &mut dyn FnMut() -> u64) -> f64 {
    use tables::{F, X};
    // Uniform in (0, 1], for logarithms.
    let open = |b: u64| ((b >> 11) + 1) as f64 / (1u64 << 53) as f64;
    loop {
        if i == 0 {
            // Beyond R = X[1] (Marsaglia 1964): x = R + a with a ~ exp(−R a) and the
            // acceptance exp(−a²/2).
            loop {
                let a = -open(next()).ln() / X[1];
                let b = -open(next()).ln();
                if 2.0 * b > a * a {
                    return if x < 0.0 { -(X[1] + a) } else { X[1] + a };
                }
            }
        }
        // Wedge of layer i: under the curve with probability (f(x) − F[i]) / (F[i+1] − F[i]).
        let y = F[i] + (F[i + 1] - F[i]) * ((next() >> 11) as f64 / (1u64 << 53) as f64);
        if y < (-0.5 * x * x).exp() {
            return x;
        }
        let ok;
        (i, x, ok) = ziggurat_try(next());
        if ok {
            return x;
        }
    }
}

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
    normal(&mut r)
}

/// The generator `hoomd_rand::Counter::make_rng` returns (SFC64), given its state: the
/// pair kernel seeds many of them at once with [`Streams`], then samples each exactly as
/// [`pair_normal_purpose`] does. `tests::streams_match_counter` guards that the numbers
/// are the same.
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

    /// One N(0,1) from this stream, as [`normal`] draws it.
    #[inline(always)]
    pub fn normal(mut self) -> f64 {
        normal_from(|| self.step())
    }

    /// Two N(0,1) from this stream, as [`particle_normal2`] draws them.
    #[inline(always)]
    pub fn normal2(mut self) -> [f64; 2] {
        let a = normal_from(|| self.step());
        [a, normal_from(|| self.step())]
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

/// The counter index of the pair (a, b), in either order: `Counter::indices(hi, lo)`.
#[inline(always)]
pub fn pair_index(a: u64, b: u64) -> u64 {
    // Ids fit 32 bits, so ordering the low halves orders the ids (and u32 min/max
    // vectorise on AVX2).
    let (a, b) = (lo32(a), lo32(b));
    u64::from(a.max(b)) << 32 | u64::from(a.min(b))
}

/// N streams at one step, `index[l]` the counter index of lane l (a particle or cell id,
/// or a [`pair_index`]): SFC64 seeded as `Counter::new(step, purpose, seed).index(..)`
/// does, with its twelve warm-up rounds run lane-parallel (the loop vectorises).
#[derive(Clone, Copy, Debug)]
pub struct Streams<const N: usize> {
    s: [[u64; N]; 3],
}

impl<const N: usize> Streams<N> {
    #[inline(always)]
    pub fn new(seed: u32, step: u64, purpose: Purpose, index: &[u64; N]) -> Self {
        let k1 = u64::from(purpose as u32) << 32 | u64::from(seed);
        let mut s0 = [step; N];
        let mut s1 = [k1; N];
        let mut s2 = *index;
        for k in 0..12u64 {
            for l in 0..N {
                let out = s0[l].wrapping_add(s1[l]).wrapping_add(k);
                s0[l] = s1[l] ^ (s1[l] >> 11);
                s1[l] = s2[l].wrapping_add(s2[l] << 3);
                s2[l] = s2[l].rotate_left(24).wrapping_add(out);
            }
        }
        Streams { s: [s0, s1, s2] }
    }

    /// One N(0,1) for each of the first `m` lanes, each drawn as [`Sfc64::normal`]
    /// would: the first word and the ziggurat's fast path lane-parallel (table
    /// gathers), the rare rest (about 1.2% of lanes) one lane at a time.
    #[inline(always)]
    pub fn normals(&self, m: usize, out: &mut [f64; N]) {
        const { assert!(N <= 64) };
        let mut layer = [0usize; N];
        // Bit l set: lane l needs the slow path. A mask, so the rare slow lanes are
        // found without testing every lane.
        let mut slow = 0u64;
        for l in 0..N {
            // The first output of a seeded stream (counter 12).
            let bits = self.s[0][l].wrapping_add(self.s[1][l]).wrapping_add(12);
            let (i, x, ok) = ziggurat_try(bits);
            layer[l] = i;
            slow |= u64::from(!ok) << l;
            out[l] = x;
        }
        if m < 64 {
            slow &= (1u64 << m) - 1;
        }
        while slow != 0 {
            let l = slow.trailing_zeros() as usize;
            slow &= slow - 1;
            let mut g = self.lane(l);
            g.step();
            out[l] = normal_slow(layer[l], out[l], &mut || g.step());
        }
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
    let a = normal(&mut r);
    [a, normal(&mut r)]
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

/// N(0,1) from any generator, by [`normal_from`].
#[inline]
pub fn normal<R: rand::Rng>(r: &mut R) -> f64 {
    normal_from(|| r.next_u64())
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
                let index: [u64; 8] = std::array::from_fn(|l| pair_index(a[l], b[l]));
                let streams = Streams::new(seed, step, purpose, &index);
                let mut xs = [0.0; 8];
                streams.normals(8, &mut xs);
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
                    assert_eq!(xi.to_bits(), xs[l].to_bits());
                    assert_eq!(
                        xi.to_bits(),
                        pair_normal_purpose(seed, step, purpose, a[l], b[l]).to_bits()
                    );
                }
            }
            let ids: [u64; 8] = std::array::from_fn(|_| next() >> 32);
            let streams = Streams::new(seed, step, Purpose::SubstrateNoise, &ids);
            for (l, &id) in ids.iter().enumerate() {
                let got = streams.lane(l).normal2();
                let want = particle_normal2(seed, step, id);
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
            }
        }
    }
}

#[cfg(test)]
mod normal_tests {
    use super::*;

    /// The tables are the Marsaglia–Tsang recursion from R and V: every layer has the
    /// area V, and F is f(X).
    #[test]
    fn tables_follow_the_recursion() {
        use tables::{F, X};
        let (r, v) = (3.654_152_885_361_009, 0.004_928_673_233_99);
        let f = |x: f64| (-0.5 * x * x).exp();
        assert_eq!(X[1], r);
        assert!((X[0] - v / f(r)).abs() < 1e-14);
        for i in 1..256 {
            let area = X[i] * (F[i + 1] - F[i]);
            // The top layer absorbs the rounding of the recursion (f(0) = 1 exactly).
            let tol = if i == 255 { 1e-8 } else { 1e-11 };
            assert!((area - v).abs() < tol * v, "layer {i}: area {area}");
            assert!(X[i + 1] < X[i]);
        }
        assert_eq!(X[256], 0.0);
        for i in 0..257 {
            assert!(
                (F[i] - f(X[i])).abs() <= 2.0 * f64::EPSILON * F[i],
                "F[{i}]"
            );
        }
        // The top layer closes at the mode: f(0) = 1.
        assert!((F[256] - 1.0).abs() < 1e-15 && (v / X[255] + F[255] - 1.0).abs() < 1e-9);
    }

    /// Standard normal cumulative distribution (Abramowitz–Stegun 26.2.17 is too coarse;
    /// use erfc via its continued fraction-free series on |x| ≤ 8).
    fn phi(x: f64) -> f64 {
        // Integrate the density with Simpson's rule from 0: accurate to ~1e-12 here.
        let n = 4000;
        let h = x.abs() / n as f64;
        let f = |t: f64| (-0.5 * t * t).exp();
        let mut s = f(0.0) + f(x.abs());
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
        }
        let half = s * h / 3.0 / (2.0 * std::f64::consts::PI).sqrt();
        if x >= 0.0 { 0.5 + half } else { 0.5 - half }
    }

    /// Moments, the distribution function (Kolmogorov–Smirnov) and the tails of 4·10⁶
    /// draws, from the same keyed streams the simulation uses.
    #[test]
    fn draws_are_standard_normal() {
        let n = 4_000_000usize;
        let mut xs: Vec<f64> = (0..n as u64)
            .map(|k| pair_normal(12345, k / 1000, k % 1000, 1000 + k % 997))
            .collect();
        let nf = n as f64;
        let mean = xs.iter().sum::<f64>() / nf;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / nf;
        let m4 = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf;
        // Standard errors: 1/√n, √(2/n), √(96/n) for the 4th moment.
        assert!(mean.abs() < 5.0 / nf.sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(),
            "variance {var}"
        );
        assert!(
            (m4 - 3.0).abs() < 5.0 * (96.0 / nf).sqrt(),
            "4th moment {m4}"
        );
        // Tails, including those beyond R that only the slow path draws.
        for t in [1.0, 2.0, 3.0, 3.654_152_885_361_009, 4.0, 4.5] {
            let p = 2.0 * (1.0 - phi(t));
            let count = xs.iter().filter(|x| x.abs() > t).count() as f64;
            let sd = (nf * p * (1.0 - p)).sqrt();
            assert!(
                (count - nf * p).abs() < 5.0 * sd + 1.0,
                "P(|x| > {t}): {count} vs {}",
                nf * p
            );
        }
        xs.sort_by(f64::total_cmp);
        let mut d: f64 = 0.0;
        for (k, &x) in xs.iter().enumerate().step_by(97) {
            let c = phi(x);
            d = d
                .max((c - k as f64 / nf).abs())
                .max((c - (k + 1) as f64 / nf).abs());
        }
        // 1.95/√n is the 0.1% critical value of the KS statistic.
        assert!(d < 1.95 / nf.sqrt(), "KS distance {d}");
    }
}
