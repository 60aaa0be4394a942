//! What a movie frame shows: each particle's position and the value it is coloured by
//! (cell age, local pressure or polarity), and the colour range fixed for the whole movie
//! so that frames compare.

use crate::analysis::{local_pressure, outward};
use crate::sample::{Needs, Sample};
use crate::{Geometry, MeasureOptions, Result};
use colony_core::{Params, Simulation, State};

/// The value particles are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorBy {
    /// Time since the cell's birth.
    Age,
    /// Local pressure in a disk of `[measure].snapshot_radius`.
    Pressure,
    /// p·n, the polarity along the outward direction.
    Polarity,
}

impl ColorBy {
    /// The quantity in words ("cell age").
    pub fn what(self) -> &'static str {
        match self {
            ColorBy::Age => "cell age",
            ColorBy::Pressure => "local pressure",
            ColorBy::Polarity => "polarity",
        }
    }
}

/// One frame's data: time, cell count, particle positions and colour values.
#[derive(Clone, Debug, PartialEq)]
pub struct MovieFrame {
    /// Time in the output unit (`time_scale` per simulation time unit).
    pub t: f64,
    /// The same time in t·k_a (for a time in the unit of a physical 1/k_a).
    pub t_ka: f64,
    pub cells: usize,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// One value per particle (empty when there is none to colour by).
    pub c: Vec<f64>,
}

/// The frame of `st`, times (age, the frame's time) in units of `time_scale` per
/// simulation time.
pub fn movie_frame(
    st: State,
    by: ColorBy,
    params: &Params,
    opts: &MeasureOptions,
    time_scale: f64,
) -> Result<MovieFrame> {
    let time_of = |step: u64| step as f64 * params.dt * time_scale;
    let geometry = Geometry::of(&st.sim_box)?;
    let cells = st.cells.len();
    let t = time_of(st.step);
    let t_ka = st.step as f64 * params.dt * params.k_a;
    let s = if by == ColorBy::Pressure && !st.particles.is_empty() {
        let mut sim = Simulation::new(params.clone(), st)?;
        sim.prepare()?;
        // Without the zero-mean pair noise: the same mean pressure, half the flicker.
        Sample::from_sim(
            &sim,
            Needs {
                virial: true,
                pairs: false,
                noise: false,
            },
        )
    } else {
        Sample::from_state(&st, None)
    };
    let c: Vec<f64> = match by {
        ColorBy::Age => s
            .cell_of
            .iter()
            .map(|&k| time_of(s.step.saturating_sub(s.birth_step[k as usize])))
            .collect(),
        ColorBy::Pressure => match &s.virial {
            Some(v) => local_pressure(&s, v, opts.snapshot_radius, params.mass),
            None => Vec::new(),
        },
        ColorBy::Polarity => {
            let com = s.com();
            let centre = crate::shape::strip_fronts(&s, opts.front_row).map_or(0.0, |f| f.centre());
            s.pos
                .iter()
                .zip(&s.cell_of)
                .map(|(p, &k)| {
                    let th = s.theta[k as usize];
                    let e = outward(geometry, *p, com, centre);
                    th.cos() * e[0] + th.sin() * e[1]
                })
                .collect()
        }
    };
    let (x, y) = s.pos.iter().map(|p| (p[0], p[1])).unzip();
    Ok(MovieFrame {
        t,
        t_ka,
        cells,
        x,
        y,
        c,
    })
}

/// The colour range of the whole movie: ages from 0 to the oldest; pressure symmetric
/// about 0 at the median over the frames of each frame's 98th percentile of |P| (neither a
/// few noisy particles nor a transient, such as a packed start, washes it out); polarity
/// −1..1.
pub fn color_range(by: ColorBy, frames: &[MovieFrame]) -> (f64, f64) {
    match by {
        ColorBy::Age => {
            let hi = frames
                .iter()
                .flat_map(|f| f.c.iter().copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max);
            (0.0, if hi > 0.0 { hi } else { 1.0 })
        }
        ColorBy::Pressure => {
            let mut per: Vec<f64> = frames
                .iter()
                .filter_map(|f| {
                    let mut a: Vec<f64> =
                        f.c.iter()
                            .map(|v| v.abs())
                            .filter(|v| v.is_finite())
                            .collect();
                    a.sort_by(f64::total_cmp);
                    a.get((a.len() as f64 * 0.98) as usize).copied()
                })
                .collect();
            per.sort_by(f64::total_cmp);
            let m = per.get(per.len() / 2).copied().unwrap_or(1.0).max(1e-12);
            (-m, m)
        }
        ColorBy::Polarity => (-1.0, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(c: Vec<f64>) -> MovieFrame {
        MovieFrame {
            t: 0.0,
            t_ka: 0.0,
            cells: 1,
            x: vec![0.0; c.len()],
            y: vec![0.0; c.len()],
            c,
        }
    }

    #[test]
    fn ranges_are_fixed_for_the_movie() {
        let frames = [frame(vec![0.0, 2.0]), frame(vec![5.0, f64::NAN])];
        assert_eq!(color_range(ColorBy::Age, &frames), (0.0, 5.0));
        assert_eq!(color_range(ColorBy::Age, &[frame(vec![])]), (0.0, 1.0));
        assert_eq!(color_range(ColorBy::Polarity, &frames), (-1.0, 1.0));
        // 100 values 1..=100 (98th percentile 99) in two frames, one spike frame: the
        // median of the three percentiles.
        let ramp: Vec<f64> = (1..=100).map(f64::from).collect();
        let neg: Vec<f64> = ramp.iter().map(|v| -v).collect();
        let spike = vec![1e6; 100];
        let r = color_range(ColorBy::Pressure, &[frame(ramp), frame(spike), frame(neg)]);
        assert_eq!(r, (-99.0, 99.0));
        assert_eq!(color_range(ColorBy::Pressure, &[]), (-1.0, 1.0));
    }

    #[test]
    fn ages_count_from_birth_in_the_output_unit() {
        let cfg = colony_core::Config::default();
        let params = cfg.params().unwrap();
        let mut st = colony_core::init::initial_state(&cfg, &params).unwrap();
        st.step = 1000;
        let f = movie_frame(st.clone(), ColorBy::Age, &params, &Default::default(), 2.0).unwrap();
        assert_eq!(f.t, 1000.0 * params.dt * 2.0);
        assert_eq!(f.t_ka, 1000.0 * params.dt * params.k_a);
        assert_eq!(f.cells, st.cells.len());
        assert_eq!(f.x.len(), st.particles.len());
        let born: Vec<f64> = st
            .particles
            .cell
            .iter()
            .map(|&k| {
                let b = st.cells.birth_step[k as usize];
                (1000 - b.min(1000)) as f64 * params.dt * 2.0
            })
            .collect();
        assert_eq!(f.c, born);
        let p = movie_frame(st, ColorBy::Polarity, &params, &Default::default(), 1.0).unwrap();
        assert!(p.c.iter().all(|v| v.abs() <= 1.0 + 1e-12), "{:?}", p.c);
    }
}
