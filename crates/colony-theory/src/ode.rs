//! Small numerical helpers: classical RK4 for fixed-size ODE systems, and overflow-free
//! hyperbolic ratios.
//!
//! RK4 drives the radial solver and, in the tests, the independent numerical solutions that
//! every closed form is checked against.

/// One classical Runge–Kutta step of size `h` for y' = f(t, y).
pub fn rk4_step<const N: usize, F>(f: &F, t: f64, y: &[f64; N], h: f64) -> [f64; N]
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let add = |a: &[f64; N], b: &[f64; N], s: f64| {
        let mut o = *a;
        for i in 0..N {
            o[i] += s * b[i];
        }
        o
    };
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &add(y, &k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &add(y, &k2, 0.5 * h));
    let k4 = f(t + h, &add(y, &k3, h));
    let mut o = *y;
    for i in 0..N {
        o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    o
}

/// Integrates from `t0` to `t1` in `steps` equal RK4 steps; returns every point, both ends
/// included (`steps + 1` entries).
pub fn rk4_path<const N: usize, F>(
    f: F,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    steps: usize,
) -> Vec<(f64, [f64; N])>
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let steps = steps.max(1);
    let h = (t1 - t0) / steps as f64;
    let mut out = Vec::with_capacity(steps + 1);
    let mut y = y0;
    out.push((t0, y));
    for i in 0..steps {
        let t = t0 + i as f64 * h;
        y = rk4_step(&f, t, &y, h);
        // Last point exactly at t1 (no round-off drift in the abscissa).
        let tn = if i + 1 == steps {
            t1
        } else {
            t0 + (i + 1) as f64 * h
        };
        out.push((tn, y));
    }
    out
}

/// Integrates from `t0` to `t1` in `steps` equal RK4 steps; returns y(t1).
pub fn rk4<const N: usize, F>(f: F, t0: f64, y0: [f64; N], t1: f64, steps: usize) -> [f64; N]
where
    F: Fn(f64, &[f64; N]) -> [f64; N],
{
    let steps = steps.max(1);
    let h = (t1 - t0) / steps as f64;
    let mut y = y0;
    for i in 0..steps {
        y = rk4_step(&f, t0 + i as f64 * h, &y, h);
    }
    y
}

/// cosh(a)/cosh(b) without overflow for large arguments.
pub(crate) fn cosh_ratio(a: f64, b: f64) -> f64 {
    let (a, b) = (a.abs(), b.abs());
    (a - b).exp() * (1.0 + (-2.0 * a).exp()) / (1.0 + (-2.0 * b).exp())
}

/// sinh(a)/cosh(b) without overflow for large arguments (accurate for small |a| too).
pub(crate) fn sinh_cosh_ratio(a: f64, b: f64) -> f64 {
    let (s, a) = (a.signum(), a.abs());
    let b = b.abs();
    s * (a - b).exp() * (-(-2.0 * a).exp_m1()) / (1.0 + (-2.0 * b).exp())
}

/// expm1(z)/z, = 1 at z = 0; the building block of the λm → λ limit.
pub(crate) fn expm1_over(z: f64) -> f64 {
    if z == 0.0 { 1.0 } else { z.exp_m1() / z }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_solves_harmonic_oscillator() {
        let y = rk4(|_, y: &[f64; 2]| [y[1], -y[0]], 0.0, [0.0, 1.0], 1.0, 1000);
        assert!((y[0] - 1f64.sin()).abs() < 1e-13);
        assert!((y[1] - 1f64.cos()).abs() < 1e-13);
    }

    #[test]
    fn ratios_match_naive_and_do_not_overflow() {
        for &(a, b) in &[(0.0f64, 1.0f64), (0.3, 2.0), (-1.5, 3.0), (4.0, 4.0)] {
            let c = a.cosh() / b.cosh();
            let s = a.sinh() / b.cosh();
            assert!((cosh_ratio(a, b) - c).abs() < 1e-14 * c.abs().max(1e-300));
            assert!((sinh_cosh_ratio(a, b) - s).abs() < 1e-14 * s.abs().max(1e-16));
        }
        assert!((cosh_ratio(1000.0, 1001.0) - (-1f64).exp()).abs() < 1e-15);
        assert!((sinh_cosh_ratio(1000.0, 1000.0) - 1.0).abs() < 1e-15);
        assert_eq!(expm1_over(0.0), 1.0);
        assert!((expm1_over(1e-10) - 1.0 - 5e-11).abs() < 1e-16);
    }
}
