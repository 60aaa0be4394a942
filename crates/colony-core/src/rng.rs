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
