//! Fig. 1c/d: the motile colony with fingers: its tension and boundary roughness.

use super::pipeline::*;
use super::*;
use crate::data::{Est, Run};
use crate::error::Result;
use crate::figure::{Eval, Group, Scale};
use crate::verdict::Target;

/// Boundary roughness of a frame: the outermost radius from the centre of mass in each of
/// M angular sectors (32, fewer for small colonies: at least 6 particles a sector), r(θ); returns (std r / mean r, amplitude of the largest angular
/// Fourier mode m ≥ 2 relative to the mean). A circle gives (≈ 0, ≈ 0), fingers raise both.
pub fn roughness(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let m_sec = (x.len() / 6).clamp(8, 32);
    if x.len() < 3 * m_sec {
        return None;
    }
    roughness_m(x, y, m_sec)
}

fn roughness_m(x: &[f64], y: &[f64], m_sec: usize) -> Option<(f64, f64)> {
    #[allow(non_snake_case)]
    let M = m_sec;
    let n = x.len() as f64;
    let (cx, cy) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let mut r = vec![0.0f64; M];
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - cx, b - cy);
        let th = dy.atan2(dx) + std::f64::consts::PI;
        let k = ((th / (2.0 * std::f64::consts::PI) * M as f64) as usize).min(M - 1);
        r[k] = r[k].max((dx * dx + dy * dy).sqrt());
    }
    if r.contains(&0.0) {
        return None;
    }
    let mean = r.iter().sum::<f64>() / M as f64;
    let sd = (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / M as f64).sqrt();
    let mode = (2..=M / 2)
        .map(|m| {
            let (mut c, mut s) = (0.0, 0.0);
            for (k, v) in r.iter().enumerate() {
                let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / M as f64;
                c += v * (m as f64 * th).cos();
                s += v * (m as f64 * th).sin();
            }
            2.0 * (c * c + s * s).sqrt() / M as f64
        })
        .fold(0.0, f64::max);
    Some((sd / mean, mode / mean))
}

/// Mean ± standard error of the roughness over the last half of the frames.
fn late_roughness(run: &Run) -> Result<Option<Est>> {
    let frames = run.frames()?;
    let half = frames.len() / 2;
    let v: Vec<f64> = frames[half..]
        .iter()
        .filter_map(|f| roughness(&f.1, &f.2).map(|r| r.0))
        .collect();
    if v.len() < 2 {
        return Ok(v.first().map(|&x| (x, f64::NAN)));
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
    Ok(Some((m, sd / (v.len() as f64).sqrt())))
}

pub(super) fn groups(s: Scale) -> Vec<Group> {
    // The non-motile colony of Fig. 1a (a shared run) is the reference for the roughness.
    let p = [(15.0, 2.0, 42.1), (16.4, 2.0, 0.0)];
    vec![colony_group("colonies", s, pts(&p))]
}

pub(super) fn evaluate(e: &mut Eval) -> Result<()> {
    let motile = e.run("colonies", &pname(15.0, 2.0, 42.1))?;
    let still = e.run("colonies", &pname(16.4, 2.0, 0.0))?;
    colony_figures(
        e,
        &motile,
        "fig1cd",
        "Fig. 1c/d, ε* = 2, G* = 15, v0* = 42.1",
    )?;
    let ph = motile.phases()?;
    e.claim_est(
        "motile_tension",
        "pressure of the centre of the motile colony [ε/σ²]",
        crate::data::est_at(&ph, &["bulk_pressure"]),
        Target::Below(0.0),
    );
    let rm = late_roughness(&motile)?;
    let rs = late_roughness(&still)?;
    e.note(format!(
        "boundary roughness std(r)/mean(r) of the edge radius r(θ) over up to 32 angular sectors, second half of the frames: motile {}, non-motile {}",
        pm(rm, ""),
        pm(rs, ""),
    ));
    e.claim_est(
        "fingering",
        "boundary roughness, motile − non-motile colony",
        rm.zip(rs).map(|(a, b)| diff(a, b)),
        Target::Above(0.0),
    );
    // The roughness of every frame of both colonies, as a table.
    let mut rows = Vec::new();
    for (k, run) in [&motile, &still].into_iter().enumerate() {
        for f in run.frames()? {
            if let Some((r, m)) = roughness(&f.1, &f.2) {
                rows.push(vec![k as f64, f.0, f.1.len() as f64 / 2.0, r, m]);
            }
        }
    }
    e.table(
        "fig1cd_roughness.csv",
        "run(0=motile;1=non-motile),t_ka,cells,std_r_over_mean_r,largest_mode_m>=2_over_mean_r",
        &rows,
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disk_is_smooth_and_fingers_are_rough() {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        let (mut fx, mut fy) = (Vec::new(), Vec::new());
        for i in 0..40 {
            for j in 0..40 {
                let (a, b) = (i as f64 - 19.5, j as f64 - 19.5);
                let r = (a * a + b * b).sqrt();
                let th = b.atan2(a);
                if r < 15.0 {
                    x.push(a);
                    y.push(b);
                }
                // Six fingers: the edge radius swings between 9 and 19.
                if r < 14.0 + 5.0 * (6.0 * th).cos() {
                    fx.push(a);
                    fy.push(b);
                }
            }
        }
        let (smooth, _) = roughness(&x, &y).unwrap();
        let (rough, mode) = roughness(&fx, &fy).unwrap();
        assert!(smooth < 0.05, "{smooth}");
        assert!(rough > 0.15 && mode > 0.2, "{rough} {mode}");
        assert!(roughness(&x[..10], &y[..10]).is_none());
    }
}
