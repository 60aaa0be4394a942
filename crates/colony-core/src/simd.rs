//! Loads that the compiler must not turn into lane gathers. In a loop over a block of
//! pairs, LLVM vectorises per-lane loads from scattered addresses into gather
//! instructions, which are slow on the x86-64 cores we measured (Zen 5: ten gathers per
//! eight pairs took 40% of the AVX-512 pair pass). A 128-bit load per lane is faster,
//! and a vector-typed load keeps the loop vectoriser off that loop.

/// a − b, as one 128-bit load and subtraction each on x86-64.
#[inline(always)]
pub(crate) fn diff2(a: &[f64; 2], b: &[f64; 2]) -> [f64; 2] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_loadu_pd, _mm_storeu_pd, _mm_sub_pd};
        let mut d = [0.0; 2];
        // SAFETY: SSE2 is part of x86-64; both pointers are to two f64.
        unsafe {
            _mm_storeu_pd(
                d.as_mut_ptr(),
                _mm_sub_pd(_mm_loadu_pd(a.as_ptr()), _mm_loadu_pd(b.as_ptr())),
            )
        };
        d
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [a[0] - b[0], a[1] - b[1]]
    }
}
