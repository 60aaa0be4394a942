//! The pair pass of DPD-VV step 3 (all forces) over a whole stripe, in blocks of listed
//! pairs: gather, then geometry, ELJ, dissipative factors, the seeding of the pair
//! streams and the ziggurat's fast path lane-parallel (loops the compiler vectorises),
//! then the Newton's-third-law scatter in list order.
//!
//! Every lane calls the same pair-law functions (`super::dpd`) as `Kernel::pair`, so the
//! forces are bit-identical to the scalar kernel whatever instruction set runs them
//! (tested); on x86-64 the AVX-512 or AVX2 build is chosen at run time.

use super::{Kernel, PairView, Shared, dpd};
use crate::rng::{self, Purpose, Streams};
use crate::simd::diff2;

/// Which pair kernel runs the full pair pass. Results do not depend on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// The per-pair kernel (`Kernel::pair`), one pair at a time (the reference).
    Reference,
    /// The batched kernel, baseline instructions of the target (SSE2 on x86-64).
    Baseline,
    Avx2,
    Avx512,
}

impl Isa {
    /// The fastest kernel this CPU runs. Decided once per process.
    pub fn detect() -> Self {
        static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            // Without vector registers wider than SSE2 the batched kernel is slower
            // than the per-pair one (measured on x86-64).
            match Self::available().last() {
                Some(&isa) if isa != Isa::Baseline => isa,
                _ => Isa::Reference,
            }
        })
    }

    /// The kernel of this name (`reference`, `baseline`, `avx2`, `avx512`), if this CPU
    /// runs it.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::available().into_iter().find(|i| i.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Reference => "reference",
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Every kernel this CPU runs, the reference first, then by width.
    pub fn available() -> Vec<Isa> {
        #[allow(unused_mut)]
        let mut v = vec![Isa::Reference, Isa::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                v.push(Isa::Avx2);
            }
            if std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
            {
                v.push(Isa::Avx512);
            }
        }
        v
    }
}

/// Where a stripe's pair forces go: the per-particle sums (F^C + F^R, F^D) and the
/// stripe's pair cache.
pub(super) struct StripeOut<'a> {
    pub f: Shared<[f64; 4]>,
    pub pair_e: &'a mut [[f64; 2]],
}

/// Defines `$name(isa, args…)`, which runs `$imp(args…)` compiled for `isa`.
macro_rules! dispatch {
    ($(#[$m:meta])* $vis:vis unsafe fn $name:ident => $imp:ident($($a:ident: $t:ty),*) $(-> $r:ty)?) => {
        $(#[$m])*
        $vis unsafe fn $name(isa: Isa, $($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
            unsafe fn avx512($($a: $t),*) $(-> $r)? {
                unsafe { $imp($($a),*) }
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            unsafe fn avx2($($a: $t),*) $(-> $r)? {
                unsafe { $imp($($a),*) }
            }
            // SAFETY: `Isa::available` only offers builds this CPU runs; the rest is
            // the caller's contract.
            match isa {
                #[cfg(target_arch = "x86_64")]
                Isa::Avx512 => unsafe { avx512($($a),*) },
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => unsafe { avx2($($a),*) },
                _ => unsafe { $imp($($a),*) },
            }
        }
    };
}

dispatch! {
    /// Adds the ELJ, random and dissipative forces of all `pairs` of one stripe; with
    /// `kept`, also each pair's F^C + F^R there (one entry per pair).
    ///
    /// # Safety
    /// No other thread may touch the particles of these pairs meanwhile (the striped
    /// loop's guarantee), and every index must be in bounds of the view and of `out`.
    pub(super) unsafe fn stripe_all => stripe_either(
        k: &Kernel, v: &PairView, pairs: &[[u32; 2]], key_step: u64, out: StripeOut,
        kept: Option<&mut [[f64; 2]]>
    )
}

/// Both builds of the kernel, chosen once per stripe: the loop itself never asks.
#[inline(always)]
unsafe fn stripe_either(
    k: &Kernel,
    v: &PairView,
    pairs: &[[u32; 2]],
    key_step: u64,
    out: StripeOut,
    kept: Option<&mut [[f64; 2]]>,
) {
    // Blocks of B_WIDE pairs where the vectors are 512 bits wide, B elsewhere.
    let wide = k.isa == Isa::Avx512;
    match kept {
        Some(cr) => {
            assert_eq!(cr.len(), pairs.len());
            if wide {
                unsafe { stripe_impl::<true, B_WIDE>(k, v, pairs, key_step, out, cr) }
            } else {
                unsafe { stripe_impl::<true, B>(k, v, pairs, key_step, out, cr) }
            }
        }
        None if wide => unsafe {
            stripe_impl::<false, B_WIDE>(k, v, pairs, key_step, out, &mut [])
        },
        None => unsafe { stripe_impl::<false, B>(k, v, pairs, key_step, out, &mut []) },
    }
}

dispatch! {
    /// [`Streams::new`] for a block, compiled for `isa`.
    ///
    /// # Safety
    /// None beyond `isa` being available.
    pub(super) unsafe fn streams => streams_impl(
        seed: u32, step: u64, purpose: Purpose, index: &[u64; B]
    ) -> Streams<B>
}

#[inline(always)]
unsafe fn streams_impl(seed: u32, step: u64, purpose: Purpose, index: &[u64; B]) -> Streams<B> {
    Streams::new(seed, step, purpose, index)
}

/// Half length and length of an axis; infinite for an open axis, which never shifts.
fn axis(v: &PairView, a: usize) -> (f64, f64) {
    v.bx.l[a].map_or((f64::INFINITY, f64::INFINITY), |l| (0.5 * l, l))
}

/// The first shift of [`crate::geometry::SimBox::min_image`].
#[inline(always)]
fn shift(d: f64, h: f64, l: f64) -> f64 {
    if d > h {
        d - l
    } else if d < -h {
        d + l
    } else {
        d
    }
}

/// Pairs per block. Each phase of a block runs over all of it, so the vector loads of
/// one phase never wait on the scalar stores of the previous one (store forwarding).
/// 32 took about 15% less CPU time than 64 at 2 000 to 200 000 particles on AVX2 (a
/// block's arrays then stay in L1); 16 took twice as long, 128 longer than 64.
pub(super) const B: usize = 32;

/// Pairs per block of the AVX-512 pair pass: 64 ran 1.04x (20 000 particles) and 1.07x
/// (200 000) as fast as 32 on Zen 5; the slow-lane mask holds at most 64.
const B_WIDE: usize = 64;

/// The full pair pass of a stripe; with `KEEP`, each pair's F^C + F^R also goes to `kept`.
#[inline(always)]
unsafe fn stripe_impl<const KEEP: bool, const N: usize>(
    k: &Kernel,
    v: &PairView,
    pairs: &[[u32; 2]],
    key_step: u64,
    out: StripeOut,
    kept: &mut [[f64; 2]],
) {
    let (hx, lx) = axis(v, 0);
    let (hy, ly) = axis(v, 1);
    let (pos, vel, ids) = (v.pos, v.vel, v.ids);
    // Force sums of the current row particle i, added when the row ends (as the
    // scalar loop does per group).
    let mut cur = usize::MAX;
    // (F^C + F^R, F^D) of the row so far.
    let mut fi = [0.0; 4];
    let flush = |i: usize, fi: [f64; 4]| {
        if i != usize::MAX {
            // SAFETY: the caller's contract; i is a particle of this stripe.
            let f = unsafe { out.f.at(i) };
            for a in 0..4 {
                f[a] += fi[a];
            }
        }
    };
    let mut dx = [0.0; N];
    let mut dy = [0.0; N];
    let mut dvx = [0.0; N];
    let mut dvy = [0.0; N];
    let mut index = [0u64; N];
    // The gathered differences, a pair's (x, y) together.
    let mut dp = [[0.0; 2]; N];
    let mut dv = [[0.0; 2]; N];
    let mut r2 = [0.0; N];
    let mut ex = [0.0; N];
    let mut ey = [0.0; N];
    let mut w = [0.0; N];
    let mut fdm = [0.0; N];
    let mut fel = [0.0; N];
    let mut xi = [0.0; N];
    for (b, (block, pe)) in pairs.chunks(N).zip(out.pair_e.chunks_mut(N)).enumerate() {
        let m = block.len();
        assert!(m <= N && pe.len() == m);
        for (l, p) in block.iter().enumerate() {
            let (i, j) = (p[0] as usize, p[1] as usize);
            // SAFETY: the caller's contract (indices in bounds). Unchecked: the
            // bounds checks were an eighth of the instructions of a step.
            unsafe {
                *dp.get_unchecked_mut(l) = diff2(pos.get_unchecked(i), pos.get_unchecked(j));
                *dv.get_unchecked_mut(l) = diff2(vel.get_unchecked(i), vel.get_unchecked(j));
                *index.get_unchecked_mut(l) =
                    rng::pair_index(*ids.get_unchecked(i), *ids.get_unchecked(j));
            }
        }
        for l in 0..N {
            (dx[l], dy[l], dvx[l], dvy[l]) = (dp[l][0], dp[l][1], dv[l][0], dv[l][1]);
        }
        // Padding lanes sit at r = R_PP: finite, and outside the cutoff.
        for l in m..N {
            (dx[l], dy[l], dvx[l], dvy[l]) = (k.r_pp, 0.0, 0.0, 0.0);
        }
        let mut far = false;
        for l in 0..N {
            dx[l] = shift(dx[l], hx, lx);
            dy[l] = shift(dy[l], hy, ly);
            far |= dx[l].abs() > hx || dy[l].abs() > hy;
        }
        if far {
            // More than one box length apart (a state not wrapped since it was
            // built): take the full minimum image.
            for (l, p) in block.iter().enumerate() {
                let (i, j) = (p[0] as usize, p[1] as usize);
                let d =
                    v.bx.min_image([pos[i][0] - pos[j][0], pos[i][1] - pos[j][1]]);
                dx[l] = d[0];
                dy[l] = d[1];
            }
        }
        for l in 0..N {
            r2[l] = dx[l] * dx[l] + dy[l] * dy[l];
            let g = dpd::geometry(k, [dx[l], dy[l]], r2[l]);
            let m = dpd::magnitudes(k, &g, [dvx[l], dvy[l]]);
            ex[l] = g.e[0];
            ey[l] = g.e[1];
            w[l] = g.w;
            fdm[l] = m.dissipative;
            fel[l] = m.elj;
        }
        if !k.pair_added.is_empty() {
            // r as `dpd::geometry` takes it, so the sum equals `Kernel::pair`'s.
            for l in 0..N {
                fel[l] = k.conservative(fel[l], r2[l].sqrt());
            }
        }
        let streams = Streams::new(k.seed, key_step, Purpose::PairNoise, &index);
        streams.normals(m, &mut xi);
        for l in 0..m {
            // SAFETY: l < m = block.len() = pe.len() ≤ N, the lane arrays' length
            // (asserted above); unchecked, as the gather.
            let (p, r2l) = unsafe { (block.get_unchecked(l), *r2.get_unchecked(l)) };
            let slot = unsafe { pe.get_unchecked_mut(l) };
            let (i, j) = (p[0] as usize, p[1] as usize);
            if i != cur {
                flush(cur, fi);
                cur = i;
                fi = [0.0; 4];
            }
            if r2l >= k.rpp2 {
                *slot = [0.0; 2];
                if KEEP {
                    kept[b * N + l] = [0.0; 2];
                }
                continue;
            }
            // SAFETY: as above.
            let (fel, w, xi, e, fdm) = unsafe {
                (
                    *fel.get_unchecked(l),
                    *w.get_unchecked(l),
                    *xi.get_unchecked(l),
                    [*ex.get_unchecked(l), *ey.get_unchecked(l)],
                    *fdm.get_unchecked(l),
                )
            };
            let f = dpd::conservative_random(fel, dpd::random(k, w, xi));
            let fc = [f * e[0], f * e[1]];
            let fd = [fdm * e[0], fdm * e[1]];
            *slot = dpd::q(k, w, e);
            if KEEP {
                kept[b * N + l] = fc;
            }
            let both = [fc[0], fc[1], fd[0], fd[1]];
            // SAFETY: the caller's contract.
            let fj = unsafe { out.f.at(j) };
            for a in 0..4 {
                fi[a] += both[a];
                fj[a] -= both[a];
            }
        }
    }
    flush(cur, fi);
}

/// F^D of DPD-VV step 5 over one stripe, −(q·v_ij) q from the cached q of each pair,
/// summed in list order as the per-group loop does (the force on i added when its row
/// ends), so the bits are those of that loop.
///
/// # Safety
/// As [`stripe_all`]; `pe` is the stripe's pair cache, one entry per pair.
pub(super) unsafe fn stripe_dissipative(
    vel: &[[f64; 2]],
    pairs: &[[u32; 2]],
    pe: &[[f64; 2]],
    f_d: Shared<[f64; 2]>,
) {
    let mut cur = usize::MAX;
    let mut di = [0.0; 2];
    let flush = |i: usize, di: [f64; 2]| {
        if i != usize::MAX {
            // SAFETY: the caller's contract; i is a particle of this stripe.
            let d = unsafe { f_d.at(i) };
            d[0] += di[0];
            d[1] += di[1];
        }
    };
    for (p, &q) in pairs.iter().zip(pe) {
        let (i, j) = (p[0] as usize, p[1] as usize);
        if i != cur {
            flush(cur, di);
            cur = i;
            di = [0.0; 2];
        }
        // SAFETY: the caller's contract (indices in bounds, no other thread on them).
        let (vi, vj, dj) = unsafe { (vel.get_unchecked(i), vel.get_unchecked(j), f_d.at(j)) };
        let fd = dpd::dissipative_from_q(q, [vi[0] - vj[0], vi[1] - vj[1]]);
        di[0] += fd[0];
        di[1] += fd[1];
        dj[0] -= fd[0];
        dj[1] -= fd[1];
    }
    flush(cur, di);
}
