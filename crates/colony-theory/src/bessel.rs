//! Exponentially scaled modified Bessel functions e^{−z}I0(z), e^{−z}I1(z) for z ≥ 0.
//!
//! Needed for the closed-form radial solution. Power series (all terms positive, so no
//! cancellation) below z = 25, the Hankel asymptotic expansion above; both reach ~1e-15.

const SWITCH: f64 = 25.0;

fn series(nu: u32, z: f64) -> f64 {
    // I_ν(z) = (z/2)^ν Σ_k (z²/4)^k / (k! (k+ν)!)
    let q = 0.25 * z * z;
    let mut term = (0.5 * z).powi(nu as i32);
    for k in 1..=nu {
        term /= k as f64;
    }
    let mut sum = term;
    let mut k = 0u32;
    loop {
        k += 1;
        term *= q / (k as f64 * (k + nu) as f64);
        sum += term;
        if term < 1e-17 * sum || k > 500 {
            break;
        }
    }
    sum * (-z).exp()
}

fn asymptotic(nu: u32, z: f64) -> f64 {
    // e^{−z} I_ν(z) ≈ (2πz)^{−1/2} Σ_k (−1)^k a_k(ν)/z^k, a_k = Π_{j≤k}(4ν² − (2j−1)²)/(k! 8^k)
    let mu = 4.0 * (nu * nu) as f64;
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 1..200 {
        let j = (2 * k - 1) as f64;
        let next = -term * (mu - j * j) / (k as f64 * 8.0 * z);
        if next.abs() >= term.abs() {
            break; // the series starts to diverge: stop at the smallest term
        }
        term = next;
        sum += term;
        if term.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    sum / (2.0 * std::f64::consts::PI * z).sqrt()
}

/// e^{−z}·I0(z) for z ≥ 0 (|z| used otherwise; I0 is even).
pub fn i0e(z: f64) -> f64 {
    let z = z.abs();
    if z < SWITCH {
        series(0, z)
    } else {
        asymptotic(0, z)
    }
}

/// e^{−|z|}·I1(z) (I1 is odd).
pub fn i1e(z: f64) -> f64 {
    let a = z.abs();
    let v = if a < SWITCH {
        series(1, a)
    } else {
        asymptotic(1, a)
    };
    if z < 0.0 { -v } else { v }
}

/// Series only (for cross-checking the asymptotic branch in tests).
#[cfg(test)]
pub(crate) fn series_scaled(nu: u32, z: f64) -> f64 {
    series(nu, z)
}

/// Asymptotic only (for cross-checking the series branch in tests).
#[cfg(test)]
pub(crate) fn asymptotic_scaled(nu: u32, z: f64) -> f64 {
    asymptotic(nu, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn known_values() {
        // Reference values (Abramowitz & Stegun Table 9.8 / mpmath).
        let cases = [
            (1.0f64, 1.266_065_877_752_008_4, 0.565_159_103_992_485_1),
            (10.0, 2_815.716_628_466_254, 2_670.988_303_701_255),
            (0.1, 1.002_501_562_934_095_6, 0.050_062_526_047_092_69),
        ];
        for (z, i0, i1) in cases {
            let e = (-z).exp();
            assert!(rel(i0e(z), i0 * e) < 1e-14, "I0({z})");
            assert!(rel(i1e(z), i1 * e) < 1e-14, "I1({z})");
        }
        assert_eq!(i0e(0.0), 1.0);
        assert_eq!(i1e(0.0), 0.0);
    }

    #[test]
    fn branches_agree_where_both_are_valid() {
        for &z in &[25.0, 30.0, 40.0, 60.0] {
            for nu in 0..2 {
                let (s, a) = (series_scaled(nu, z), asymptotic_scaled(nu, z));
                assert!(rel(s, a) < 1e-13, "nu={nu} z={z}: {s} vs {a}");
            }
        }
    }
}
