//! Drives one simulation block by block and watches it: the time series the measurement
//! is made from, and the ways a bulk run can fail (dies out, tears, box below the cutoff,
//! engine error). Whatever was measured before a failure stays in `blocks`.

use crate::error::{BulkError, Result};
use crate::options::BulkOptions;
use colony_core::{Simulation, State};
use serde::Serialize;
use std::time::Instant;

/// Averages over one block of steps.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Block {
    /// Step at the end of the block.
    pub step: u64,
    /// Reduced time t·k_a at the end of the block, counted from the start of this run.
    pub t_ka: f64,
    /// Mean virial pressure of the samples in the block (ε/σ²).
    pub pressure: f64,
    /// Variance of the single virial samples in the block about the block mean.
    pub pressure_var: f64,
    pub samples: u32,
    /// Time average of the cell number.
    pub cells_mean: f64,
    /// ∫N dt over the block (cells·τ).
    pub cell_time: f64,
    pub divisions: u64,
    pub apoptoses: u64,
    /// Time average of the box area (σ²).
    pub area_mean: f64,
    pub cells_end: usize,
    /// Fraction of empty void-detector squares at the end of the block.
    pub void_fraction: f64,
}

impl Block {
    pub fn density(&self) -> f64 {
        self.cells_mean / self.area_mean
    }
}

/// Work done by one run.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Cost {
    pub steps: u64,
    pub particle_steps: f64,
    pub wall_s: f64,
    pub threads: usize,
}

impl Cost {
    pub fn add(&mut self, o: &Cost) {
        self.steps += o.steps;
        self.particle_steps += o.particle_steps;
        self.wall_s += o.wall_s;
        self.threads = self.threads.max(o.threads);
    }
    pub fn rate(&self) -> f64 {
        self.particle_steps / self.wall_s.max(1e-9)
    }
}

/// Why a run ended before its planned length without an error.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum EarlyStop {
    /// The tissue grew past `max_growth` times its starting size.
    Grew { cells: usize, limit: usize },
    /// The barostat shrank the box to the smallest length the cutoff allows.
    Shrank { l: f64, l_min: f64 },
}

/// What a progress display gets, once per block.
#[derive(Clone, Debug)]
pub struct ProgressEvent<'a> {
    pub run: &'a str,
    pub t_ka: f64,
    pub cells: usize,
    pub pressure: f64,
    pub particle_steps_per_s: f64,
}

pub type ProgressFn<'a> = &'a (dyn Fn(&ProgressEvent) + Sync);

pub struct Runner<'a> {
    pub sim: Simulation,
    /// Name of the run in messages.
    pub name: String,
    pub p0: Option<f64>,
    pub blocks: Vec<Block>,
    pub cost: Cost,
    opts: BulkOptions,
    block_steps: u64,
    sample_every: u64,
    start_step: u64,
    cells_start: usize,
    density_start: f64,
    l_min: f64,
    progress: ProgressFn<'a>,
}

/// Fraction of the squares of side ≈ `cell` (σ) that hold no particle.
pub fn void_fraction(st: &State, cell: f64) -> f64 {
    let [Some(lx), Some(ly)] = st.sim_box.l else {
        return 0.0;
    };
    let nx = ((lx / cell).floor() as usize).max(1);
    let ny = ((ly / cell).floor() as usize).max(1);
    let mut occ = vec![false; nx * ny];
    for r in &st.particles.pos {
        let w = st.sim_box.wrap(*r);
        let i = (((w[0] / lx + 0.5) * nx as f64) as usize).min(nx - 1);
        let j = (((w[1] / ly + 0.5) * ny as f64) as usize).min(ny - 1);
        occ[j * nx + i] = true;
    }
    occ.iter().filter(|o| !**o).count() as f64 / occ.len() as f64
}

impl<'a> Runner<'a> {
    pub fn new(
        sim: Simulation,
        name: impl Into<String>,
        opts: &BulkOptions,
        block_steps: u64,
        l_min: f64,
        progress: ProgressFn<'a>,
    ) -> Self {
        let st = sim.state();
        let area = st.sim_box.area().unwrap_or(f64::NAN);
        let p0 = sim.params().barostat.as_ref().map(|b| b.p0);
        // The barostat computes the virial every step anyway: sample all of them.
        let sample_every = if p0.is_some() { 1 } else { opts.sample_every };
        Runner {
            name: name.into(),
            p0,
            blocks: Vec::new(),
            cost: Cost {
                threads: rayon::current_num_threads(),
                ..Cost::default()
            },
            opts: opts.clone(),
            block_steps,
            sample_every,
            start_step: st.step,
            cells_start: st.cells.len(),
            density_start: st.cells.len() as f64 / area,
            l_min,
            progress,
            sim,
        }
    }

    fn tear_hint(&self) -> &'static str {
        if self.p0.is_some() {
            "; the imposed tension is more than the tissue can hold"
        } else {
            "; P_H is below the tension the tissue can hold at this density, so the fixed box \
             tears: its P_H is not a bulk property (a barostat run at P0 > P_H would shrink it)"
        }
    }

    pub fn t_ka(&self) -> f64 {
        let p = self.sim.params();
        (self.sim.state().step - self.start_step) as f64 * p.dt * p.k_a
    }

    fn engine(&self, e: colony_core::ColonyError) -> BulkError {
        BulkError::Run {
            run: self.name.clone(),
            source: e,
        }
    }

    /// Runs `n` more blocks. `Ok(Some(_))`: stopped early, the blocks so far are valid.
    pub fn run_blocks(&mut self, n: usize) -> Result<Option<EarlyStop>> {
        let t0 = Instant::now();
        let res = self.run_blocks_inner(n);
        self.cost.wall_s += t0.elapsed().as_secs_f64();
        res
    }

    fn run_blocks_inner(&mut self, n: usize) -> Result<Option<EarlyStop>> {
        let dt = self.sim.params().dt;
        let max_cells = (self.opts.max_growth * self.cells_start as f64).ceil() as usize;
        let t_start = Instant::now();
        let ps_start = self.cost.particle_steps;
        for _ in 0..n {
            let st = self.sim.state();
            let (d0, a0) = (st.n_divisions, st.n_apoptoses);
            let mut b = Block {
                step: 0,
                t_ka: 0.0,
                pressure: 0.0,
                pressure_var: 0.0,
                samples: 0,
                cells_mean: 0.0,
                cell_time: 0.0,
                divisions: 0,
                apoptoses: 0,
                area_mean: 0.0,
                cells_end: 0,
                void_fraction: 0.0,
            };
            let mut early = None;
            let mut done = 0u64;
            // A device backend runs from one sample to the next in one call (without a
            // barostat: that needs every step's virial); the counts in between are
            // weighted by the state at the sample, the CPU's are exact per step.
            let chunked = self.sim.prefers_chunks() && self.sim.params().barostat.is_none();
            while done < self.block_steps {
                let s0 = self.sim.state().step;
                let k = if chunked {
                    let to_sample = self.sample_every - s0 % self.sample_every;
                    to_sample.min(self.block_steps - done)
                } else {
                    1
                };
                let sample = (s0 + k).is_multiple_of(self.sample_every);
                self.sim.set_want_virial(sample);
                // The virial of a step is taken before the barostat rescales the box.
                let area = self.sim.state().sim_box.area().unwrap_or(f64::NAN);
                self.cost.particle_steps += (self.sim.state().particles.len() as u64 * k) as f64;
                if k == 1 {
                    self.sim.step().map_err(|e| self.engine(e))?;
                } else {
                    self.sim.advance(k).map_err(|e| self.engine(e))?;
                }
                self.cost.steps += k;
                done += k;
                let st = self.sim.state();
                let cells = st.cells.len();
                b.cell_time += (cells as u64 * k) as f64 * dt;
                b.area_mean += k as f64 * st.sim_box.area().unwrap_or(f64::NAN);
                if sample && let Some(v) = self.sim.virial() {
                    let pv = v.pressure(area);
                    b.pressure += pv;
                    b.pressure_var += pv * pv;
                    b.samples += 1;
                }
                if cells < self.opts.min_cells {
                    return Err(BulkError::DiedOut {
                        run: self.name.clone(),
                        hint: if self.p0.is_some() {
                            "; the imposed pressure is far above P_H"
                        } else {
                            ""
                        },
                        cells,
                        min_cells: self.opts.min_cells,
                        t_ka: self.t_ka(),
                    });
                }
                // Stop a shrinking barostat run before the cell list refuses the box; what it
                // counted so far stays valid.
                let l = st
                    .sim_box
                    .l
                    .iter()
                    .flatten()
                    .fold(f64::INFINITY, |a, &b| a.min(b));
                if l < 1.01 * self.l_min {
                    if self.p0.is_none() {
                        return Err(BulkError::BoxTooSmall {
                            which: format!("the box of the {}", self.name),
                            l,
                            l_min: self.l_min,
                            hint: String::new(),
                        });
                    }
                    early = Some(EarlyStop::Shrank {
                        l,
                        l_min: self.l_min,
                    });
                    break;
                }
                if self.p0.is_some() && cells > max_cells {
                    early = Some(EarlyStop::Grew {
                        cells,
                        limit: max_cells,
                    });
                    break;
                }
            }
            let st = self.sim.state();
            let m = done as f64;
            b.step = st.step;
            b.t_ka = self.t_ka();
            b.cells_mean = b.cell_time / (m * dt);
            b.area_mean /= m;
            let ns = f64::from(b.samples.max(1));
            b.pressure /= ns;
            b.pressure_var = (b.pressure_var / ns - b.pressure * b.pressure).max(0.0);
            b.divisions = st.n_divisions - d0;
            b.apoptoses = st.n_apoptoses - a0;
            b.cells_end = st.cells.len();
            b.void_fraction = void_fraction(st, self.opts.void_cell);
            // A block cut short by an early stop is too short to average with the others.
            if early.is_none() {
                self.blocks.push(b);
            }
            let rate =
                (self.cost.particle_steps - ps_start) / t_start.elapsed().as_secs_f64().max(1e-9);
            (self.progress)(&ProgressEvent {
                run: &self.name,
                t_ka: b.t_ka,
                cells: b.cells_end,
                pressure: b.pressure,
                particle_steps_per_s: rate,
            });
            if b.void_fraction > self.opts.void_fraction {
                return Err(BulkError::Cavitated {
                    run: self.name.clone(),
                    hint: self.tear_hint(),
                    t_ka: b.t_ka,
                    what: format!(
                        "{:.0} % of the {:.1}σ squares are empty (limit bulk.void_fraction = {})",
                        100.0 * b.void_fraction,
                        self.opts.void_cell,
                        self.opts.void_fraction
                    ),
                });
            }
            if b.density() < self.opts.collapse * self.density_start {
                return Err(BulkError::Cavitated {
                    run: self.name.clone(),
                    hint: self.tear_hint(),
                    t_ka: b.t_ka,
                    what: format!(
                        "the density fell to {:.3} cells/σ², below bulk.collapse = {} of the starting {:.3}",
                        b.density(),
                        self.opts.collapse,
                        self.density_start
                    ),
                });
            }
            if early.is_some() {
                return Ok(early);
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use colony_core::geometry::SimBox;
    use colony_core::state::NewCell;

    #[test]
    fn void_detector_sees_a_hole() {
        let mut st = State::new(SimBox::bulk(20.0, 20.0));
        for i in 0..40 {
            for j in 0..20 {
                let (x, y) = (-10.0 + 0.5 * i as f64 + 0.25, -10.0 + j as f64 + 0.5);
                // Leave out a 10σ-wide stripe: a torn tissue.
                if x > 0.0 {
                    continue;
                }
                st.add_cell(NewCell::at_rest([x, y], [x, y + 0.3])).unwrap();
            }
        }
        let f = void_fraction(&st, 2.0);
        assert!((f - 0.5).abs() < 0.01, "{f}");
    }
}
