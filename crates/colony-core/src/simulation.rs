//! The time-step loop: DPD-VV (MODEL.md section 4) with topology events between steps.

use crate::PAR_MIN;
use crate::config::{Params, PolarityRule};
use crate::error::{ColonyError, Result};
use crate::forces::{self, ForceBuffers, Kernel, Pass};
use crate::neighbor::NeighborList;
use crate::observe;
use crate::rng::{self, Purpose};
use crate::state::State;
use rayon::prelude::*;
use std::f64::consts::TAU;

pub struct Simulation {
    pub params: Params,
    pub state: State,
    pub nlist: NeighborList,
    pub buf: ForceBuffers,
    kernel: Kernel,
    /// Forces do not match the state (after loading, events or a frame write).
    forces_stale: bool,
    /// The neighbour list must be rebuilt from scratch before the next force pass.
    needs_build: bool,
    /// The step whose events have been applied.
    events_applied: Option<u64>,

    /// Virial tensor (pair + kinetic) of the last step, when requested or needed.
    pub virial: Option<observe::Virial>,
    /// Compute the virial during the next step.
    pub want_virial: bool,
    /// Wall time per phase of the step, for benchmarks.
    pub timers: Timers,
}

/// Seconds spent in each phase of the step.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timers {
    pub events: f64,
    pub neighbor: f64,
    pub forces_all: f64,
    pub forces_dissipative: f64,
    pub integrate: f64,
    pub other: f64,
}

impl Timers {
    pub fn total(&self) -> f64 {
        self.events
            + self.neighbor
            + self.forces_all
            + self.forces_dissipative
            + self.integrate
            + self.other
    }
}

/// Adds the time since `t` to `acc` and restarts `t`.
fn lap(t: &mut std::time::Instant, acc: &mut f64) {
    let now = std::time::Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

/// What happened in one step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepInfo {
    pub divisions: u32,
    pub apoptoses: u32,
}

impl Simulation {
    pub fn new(params: Params, state: State) -> Result<Self> {
        state.check_consistency()?;
        let kernel = Kernel::new(&params);
        Ok(Simulation {
            params,
            state,
            nlist: NeighborList::default(),
            buf: ForceBuffers::default(),
            kernel,
            forces_stale: true,
            needs_build: true,
            events_applied: None,
            virial: None,
            want_virial: false,
            timers: Timers::default(),
        })
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Chooses the pair kernel (a speed choice: every kernel gives the same bits).
    pub fn set_isa(&mut self, isa: crate::forces::Isa) {
        self.kernel.isa = isa;
    }

    /// Marks forces for recomputation from scratch before the next step. Done after every
    /// frame write so that a restart from that frame retraces the run bit for bit.
    pub fn invalidate_forces(&mut self) {
        self.forces_stale = true;
        self.needs_build = true;
    }

    /// Events of the last completed step are applied at the start of the next one, so a
    /// state returned by [`Self::step`] always has forces that match it.
    fn events_pending(&self) -> bool {
        self.state.step > 0 && self.events_applied != Some(self.state.step)
    }

    /// Applies the events of the last completed step and brings forces up to date: the
    /// first half of [`Self::step`], exposed so that tests can compare forces after events.
    pub fn apply_pending(&mut self) -> Result<StepInfo> {
        let mut info = StepInfo::default();
        let mut t = std::time::Instant::now();
        if self.events_pending() {
            info = self.apply_events()?;
            self.events_applied = Some(self.state.step);
        }
        lap(&mut t, &mut self.timers.events);
        if self.forces_stale {
            self.refresh(self.state.step)?;
        }
        Ok(info)
    }

    fn refresh(&mut self, key_step: u64) -> Result<()> {
        let mut t = std::time::Instant::now();
        // A list patched by events stays valid and only the forces the events touched are
        // redone; after loading or a frame write everything is rebuilt, so that a
        // restart from that frame retraces the run.
        let pass = if self.needs_build || self.nlist.ref_pos.len() != self.state.particles.len() {
            self.nlist
                .build(&mut self.state, self.params.r_pp, self.params.skin)?;
            self.needs_build = false;
            Pass::All
        } else if self.nlist.any_dirty() {
            Pass::Dirty
        } else {
            Pass::All
        };
        lap(&mut t, &mut self.timers.neighbor);
        forces::compute(
            &mut self.state,
            &mut self.nlist,
            &mut self.buf,
            &self.kernel,
            key_step,
            pass,
        );
        self.nlist.clear_dirty();
        lap(&mut t, &mut self.timers.forces_all);
        self.forces_stale = false;
        Ok(())
    }

    /// Brings forces up to date without stepping, e.g. to measure stresses of a loaded
    /// frame: they equal the forces the run had at that step (same positions, same keys).
    pub fn prepare(&mut self) -> Result<()> {
        if self.forces_stale {
            self.refresh(self.state.step)?;
        }
        Ok(())
    }

    pub fn step(&mut self) -> Result<StepInfo> {
        // 7 (of the previous step): division and apoptosis.
        let info = self.apply_pending()?;
        let mut t = std::time::Instant::now();
        let s = self.state.step + 1;
        let p = &self.params;
        let h = 0.5 * p.dt / p.mass;
        let dt = p.dt;
        // 1, 2: half kick with the last forces, drift.
        let parts = &mut self.state.particles;
        let max_step2 = parts
            .vel
            .par_iter_mut()
            .zip(parts.pos.par_iter_mut())
            .zip(parts.f_cr.par_iter().zip(parts.f_d.par_iter()))
            .with_min_len(PAR_MIN)
            .map(|((v, r), (fc, fd))| {
                v[0] += h * (fc[0] + fd[0]);
                v[1] += h * (fc[1] + fd[1]);
                let d = [dt * v[0], dt * v[1]];
                r[0] += d[0];
                r[1] += d[1];
                let d2 = d[0] * d[0] + d[1] * d[1];
                if d2.is_finite() { d2 } else { f64::INFINITY }
            })
            .reduce(|| 0.0, f64::max);
        if max_step2 > p.skin * p.skin {
            return Err(ColonyError::BlowUp {
                step: s,
                reason: if max_step2.is_finite() {
                    format!(
                        "a particle moved {:.3}σ in one step, more than the skin {}σ (forces too large for Δt = {})",
                        max_step2.sqrt(),
                        p.skin,
                        p.dt
                    )
                } else {
                    "a position or velocity became NaN or infinite".into()
                },
            });
        }
        let half_skin = 0.5 * p.skin;
        // Rebuild when a particle may have crossed the skin, or when patches by events
        // have scrambled the storage order enough to cost cache misses.
        let rebuild = self.nlist.max_disp2(&self.state.particles.pos) > half_skin * half_skin
            || self.nlist.patched * 20 > self.state.particles.len();
        lap(&mut t, &mut self.timers.integrate);
        if rebuild {
            self.nlist.build(&mut self.state, p.r_pp, p.skin)?;
            lap(&mut t, &mut self.timers.neighbor);
        }
        // 6, done before 3: rotational diffusion of the polarity. The same update; placed
        // here the motility force of this step uses the θ the state holds afterwards, so
        // saved forces and polarities always agree.
        self.diffuse_polarity(s);
        // 3: all forces at the new positions, noise keyed by this step.
        forces::compute(
            &mut self.state,
            &mut self.nlist,
            &mut self.buf,
            &self.kernel,
            s,
            Pass::All,
        );
        lap(&mut t, &mut self.timers.forces_all);
        // 4: second half kick.
        let parts = &mut self.state.particles;
        parts
            .vel
            .par_iter_mut()
            .zip(parts.f_cr.par_iter().zip(parts.f_d.par_iter()))
            .with_min_len(PAR_MIN)
            .for_each(|(v, (fc, fd))| {
                v[0] += h * (fc[0] + fd[0]);
                v[1] += h * (fc[1] + fd[1]);
            });
        lap(&mut t, &mut self.timers.integrate);
        // 5: dissipative forces with the new velocities.
        forces::compute(
            &mut self.state,
            &mut self.nlist,
            &mut self.buf,
            &self.kernel,
            s,
            Pass::Dissipative,
        );
        lap(&mut t, &mut self.timers.forces_dissipative);
        self.state.step = s;
        if self.want_virial || self.params.barostat.is_some() {
            self.virial = Some(observe::virial(self));
        }
        if let Some(b) = self.params.barostat.clone() {
            self.barostat(&b)?;
        }
        lap(&mut t, &mut self.timers.other);
        Ok(info)
    }

    fn diffuse_polarity(&mut self, s: u64) {
        let p = &self.params;
        if p.v0 == 0.0 || p.d_r == 0.0 {
            return;
        }
        let amp = (2.0 * p.d_r * p.dt).sqrt();
        let seed = p.seed;
        let ids = &self.state.cells.id;
        self.state
            .cells
            .theta
            .par_iter_mut()
            .zip(ids.par_iter())
            .with_min_len(PAR_MIN)
            .for_each(|(th, &id)| {
                let mut r = rng::stream(seed, s, Purpose::Polarity, id);
                *th += amp * rng::normal(&mut r);
            });
    }

    /// Berendsen: lengths scale by μ = [1 − β_T (Δt/t_P)(P0 − P)]^(1/2).
    fn barostat(&mut self, b: &crate::config::BarostatConfig) -> Result<()> {
        let Some(area) = self.state.sim_box.area() else {
            return Err(ColonyError::Config(
                "the barostat needs a periodic box".into(),
            ));
        };
        let vir = self
            .virial
            .as_ref()
            .map(|v| v.pressure(area))
            .unwrap_or(0.0);
        let mu2 = 1.0 - b.beta_t * (self.params.dt / b.t_p) * (b.p0 - vir);
        if mu2.is_nan() || mu2 <= 0.0 || !mu2.is_finite() {
            return Err(ColonyError::BlowUp {
                step: self.state.step,
                reason: format!("barostat scale factor squared {mu2} is not positive (P = {vir})"),
            });
        }
        let mu = mu2.sqrt();
        for l in self.state.sim_box.l.iter_mut().flatten() {
            *l *= mu;
        }
        self.state
            .particles
            .pos
            .par_iter_mut()
            .with_min_len(PAR_MIN)
            .for_each(|r| {
                r[0] *= mu;
                r[1] *= mu;
            });
        Ok(())
    }

    /// Division and apoptosis, decided for every cell from (seed, step, cell id).
    fn apply_events(&mut self) -> Result<StepInfo> {
        let p = &self.params;
        let s = self.state.step;
        let seed = p.seed;
        let p_apo = if p.apoptosis {
            1.0 - (-p.k_a * p.dt).exp()
        } else {
            0.0
        };
        let rc2 = p.r_c * p.r_c;
        let division = p.division;
        let st = &self.state;
        let bx = st.sim_box;
        let decisions: Vec<u8> = (0..st.cells.len())
            .into_par_iter()
            .with_min_len(PAR_MIN)
            .map(|c| {
                if p_apo > 0.0 {
                    let mut r = rng::stream(seed, s, Purpose::Apoptosis, st.cells.id[c]);
                    if rng::uniform(&mut r) < p_apo {
                        return 1;
                    }
                }
                if division {
                    let (a, b) = (st.cells.a[c] as usize, st.cells.b[c] as usize);
                    let pa = st.particles.pos[a];
                    let pb = st.particles.pos[b];
                    let d = bx.min_image([pa[0] - pb[0], pa[1] - pb[1]]);
                    if d[0] * d[0] + d[1] * d[1] >= rc2 {
                        return 2;
                    }
                }
                0
            })
            .collect();
        let mut dying = Vec::new();
        let mut dividing = Vec::new();
        for (c, &d) in decisions.iter().enumerate() {
            match d {
                1 => dying.push(c),
                2 => dividing.push(c),
                _ => {}
            }
        }
        let info = StepInfo {
            divisions: dividing.len() as u32,
            apoptoses: dying.len() as u32,
        };
        if dividing.is_empty() && dying.is_empty() {
            return Ok(info);
        }
        // Fixed order by cell id: new ids do not depend on storage order.
        dividing.sort_unstable_by_key(|&c| self.state.cells.id[c]);
        let r_d = self.params.r_d;
        let redraw = self.params.polarity == PolarityRule::Redraw;
        let mut clones = Vec::with_capacity(2 * dividing.len());
        let mut cross = Vec::with_capacity(4 * dividing.len());
        for c in dividing {
            let (a, b) = (self.state.cells.a[c], self.state.cells.b[c]);
            let n = self.state.particles.len() as u32;
            clones.extend([(a, n), (b, n + 1)]);
            cross.extend([[a, b], [a, n + 1], [n, b], [n, n + 1]]);
            let mut r = rng::stream(seed, s, Purpose::Division, self.state.cells.id[c]);
            let phi_a = TAU * rng::uniform(&mut r);
            let phi_b = TAU * rng::uniform(&mut r);
            let th = self.state.cells.theta[c];
            let theta = if redraw {
                [TAU * rng::uniform(&mut r), TAU * rng::uniform(&mut r)]
            } else {
                [th, th]
            };
            self.state.divide(
                c,
                [r_d * phi_a.cos(), r_d * phi_a.sin()],
                [r_d * phi_b.cos(), r_d * phi_b.sin()],
                theta,
            )?;
        }
        // A built list follows the events and only touched forces are redone; one that
        // is due for a rebuild anyway (or was never built) is left alone.
        let patch = !self.needs_build
            && self.nlist.ref_pos.len() == self.state.particles.len() - clones.len();
        if patch {
            self.nlist.add_clones(&clones, &cross);
        }
        if !dying.is_empty() {
            let new_index = self.state.remove_cells(dying);
            if patch {
                self.nlist.remap(&new_index);
            }
        }
        if !patch {
            self.needs_build = true;
        }
        self.forces_stale = true;
        Ok(info)
    }
}
