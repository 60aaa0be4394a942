//! The CPU backend: a sorted cell list with a Verlet skin, striped pair loops on rayon
//! (results independent of the thread count), patched lists after events.

use super::{Backend, BackendStats, Timers};
use crate::config::Params;
use crate::error::Result;
use crate::events::{self, StepInfo, Topology};
use crate::forces::{
    self, ForceBuffers, Isa, Kernel, PairPotential, PairTerm, ParticleForce, ParticleTerm, Pass,
};
use crate::integrator;
use crate::neighbor::NeighborList;
use crate::observe::{self, Virial};
use crate::state::State;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

#[derive(Debug)]
pub struct CpuBackend {
    nlist: NeighborList,
    buf: ForceBuffers,
    kernel: Kernel,
    /// Forces do not match the state (after loading, events or a frame write).
    forces_stale: bool,
    /// The neighbour list must be rebuilt from scratch before the next force pass.
    needs_build: bool,
    /// The step whose events have been applied.
    events_applied: Option<u64>,
    timers: Timers,
}

/// Adds the time since `t` to `acc` and restarts `t`.
fn lap(t: &mut Instant, acc: &mut f64) {
    let now = Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

impl CpuBackend {
    pub fn new(p: &Params) -> Self {
        CpuBackend {
            nlist: NeighborList::default(),
            buf: ForceBuffers::default(),
            kernel: Kernel::new(p, Isa::detect()),
            forces_stale: true,
            needs_build: true,
            events_applied: None,
            timers: Timers::default(),
        }
    }

    /// Events of the last completed step are applied at the start of the next one, so a
    /// state returned by a step always has forces that match it.
    fn events_pending(&self, st: &State) -> bool {
        st.step > 0 && self.events_applied != Some(st.step)
    }

    fn refresh(&mut self, st: &mut State, p: &Params) -> Result<()> {
        let mut t = Instant::now();
        // A list patched by events stays valid and only the forces the events touched are
        // redone; after loading or a frame write everything is rebuilt, so that a
        // restart from that frame retraces the run.
        let pass = if self.needs_build || self.nlist.ref_pos.len() != st.particles.len() {
            self.nlist.build(st, p.r_pp, p.skin)?;
            self.needs_build = false;
            Pass::All
        } else if self.nlist.any_dirty() {
            Pass::Dirty
        } else {
            Pass::All
        };
        lap(&mut t, &mut self.timers.neighbor);
        let key = st.step;
        forces::compute(st, &mut self.nlist, &mut self.buf, &self.kernel, key, pass);
        self.nlist.clear_dirty();
        lap(&mut t, &mut self.timers.forces_all);
        self.forces_stale = false;
        Ok(())
    }

    /// Follows the storage changes of events: a built list is patched and only touched
    /// forces are redone; one that is due for a rebuild anyway (or never built) is left.
    fn follow(&mut self, topo: Topology) {
        let patch = !self.needs_build && self.nlist.ref_pos.len() == topo.n_before;
        if patch {
            self.nlist.add_clones(&topo.clones, &topo.cross);
            if let Some(new_index) = &topo.new_index {
                self.nlist.remap(new_index);
            }
        } else {
            self.needs_build = true;
        }
        self.forces_stale = true;
    }

    /// Whether a particle may have crossed the skin, or patches by events have scrambled
    /// the storage order enough to cost cache misses.
    fn rebuild_due(&mut self, st: &State, p: &Params) -> bool {
        let half_skin = 0.5 * p.skin;
        self.nlist
            .max_disp2(self.buf.team.get(st.particles.len()), &st.particles.pos)
            > half_skin * half_skin
            || self.nlist.patched * 20 > st.particles.len()
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> &'static str {
        "cpu"
    }

    fn set_params(&mut self, p: &Params) {
        let extra = std::mem::take(&mut self.kernel.extra);
        let pair_added = std::mem::take(&mut self.kernel.pair_added);
        self.kernel = Kernel {
            extra,
            pair_added,
            ..Kernel::new(p, self.kernel.isa)
        };
        self.invalidate();
    }

    fn invalidate(&mut self) {
        self.forces_stale = true;
        self.needs_build = true;
        self.buf.pair_cr_fresh = false;
    }

    fn keep_pair_forces(&mut self, keep: bool) {
        self.buf.keep_pair_cr = keep;
    }

    fn prepare(&mut self, st: &mut State, p: &Params) -> Result<()> {
        if self.forces_stale {
            self.refresh(st, p)?;
        }
        Ok(())
    }

    fn apply_pending(&mut self, st: &mut State, p: &Params) -> Result<StepInfo> {
        let mut info = StepInfo::default();
        let mut t = Instant::now();
        if self.events_pending(st) {
            let (i, topo) = events::apply(p, st)?;
            info = i;
            if i.divisions > 0 || i.apoptoses > 0 {
                self.follow(topo);
            }
            self.events_applied = Some(st.step);
        }
        lap(&mut t, &mut self.timers.events);
        if self.forces_stale {
            self.refresh(st, p)?;
        }
        Ok(info)
    }

    fn step(&mut self, st: &mut State, p: &Params) -> Result<StepInfo> {
        // 7 (of the previous step): division and apoptosis.
        let info = self.apply_pending(st, p)?;
        let mut t = Instant::now();
        let s = st.step + 1;
        let n = st.particles.len();
        // 1, 2: half kick with the last forces, drift.
        let max_step2 = integrator::kick_drift(p, &mut st.particles, self.buf.team.get(n));
        integrator::check_displacement(p, s, max_step2)?;
        let rebuild = self.rebuild_due(st, p);
        lap(&mut t, &mut self.timers.integrate);
        if rebuild {
            self.nlist.build(st, p.r_pp, p.skin)?;
            lap(&mut t, &mut self.timers.neighbor);
        }
        // 6, done before 3: rotational diffusion of the polarity. The same update; placed
        // here the motility force of this step uses the θ the state holds afterwards, so
        // saved forces and polarities always agree.
        forces::motility::diffuse_polarity(
            p,
            &mut st.cells.theta,
            &st.cells.id,
            s,
            self.buf.team.get(n),
        );
        // 3: all forces at the new positions, noise keyed by this step.
        forces::compute(
            st,
            &mut self.nlist,
            &mut self.buf,
            &self.kernel,
            s,
            Pass::All,
        );
        lap(&mut t, &mut self.timers.forces_all);
        // 4: second half kick.
        integrator::kick(p, &mut st.particles, self.buf.team.get(n));
        lap(&mut t, &mut self.timers.integrate);
        // 5: dissipative forces with the new velocities.
        forces::compute(
            st,
            &mut self.nlist,
            &mut self.buf,
            &self.kernel,
            s,
            Pass::Dissipative,
        );
        lap(&mut t, &mut self.timers.forces_dissipative);
        st.step = s;
        Ok(info)
    }

    fn rescale(&mut self, st: &mut State, mu: f64) {
        crate::barostat::rescale(st, mu);
        self.buf.pair_cr_fresh = false;
    }

    fn virial(&self, st: &State, p: &Params) -> Virial {
        observe::total_virial(st, p.mass, &self.per_particle_virial(st))
    }

    fn per_particle_virial(&self, st: &State) -> Vec<[f64; 4]> {
        per_particle_virial(st, &self.nlist, &self.buf, &self.kernel)
    }

    fn pair_terms(&self, st: &State) -> Vec<PairTerm> {
        forces::terms::pair_terms(st, &self.nlist, &self.kernel)
    }

    fn particle_terms(&self, st: &State) -> Vec<ParticleTerm> {
        forces::terms::particle_terms(st, &self.kernel)
    }

    fn potential_energy(&self, st: &State) -> f64 {
        forces::terms::potential_energy(st, &self.nlist, &self.kernel)
    }

    fn add_particle_force(&mut self, f: Arc<dyn ParticleForce>) {
        self.kernel.extra.push(f);
        self.forces_stale = true;
        self.needs_build = true;
    }

    fn add_pair_potential(&mut self, f: Arc<dyn PairPotential>) {
        self.kernel.pair_added.push(f);
        self.forces_stale = true;
        self.needs_build = true;
    }

    fn stats(&self) -> BackendStats {
        BackendStats {
            neighbor_builds: self.nlist.builds,
            timers: self.timers,
        }
    }

    fn reset_timers(&mut self) {
        self.timers = Timers::default();
    }

    fn set_isa(&mut self, isa: Isa) -> bool {
        self.kernel.isa = isa;
        true
    }

    fn isa(&self) -> Option<Isa> {
        Some(self.kernel.isa)
    }
}

/// W_i = ½ Σ_j r_ij ⊗ F_ij over all pair forces (ELJ, growth, pair dissipative and
/// random) as the last step applied them: F^C and F^R at the positions, keyed by the
/// state's step, F^D with its velocities.
pub(super) fn per_particle_virial(
    st: &State,
    nl: &NeighborList,
    buf: &ForceBuffers,
    k: &Kernel,
) -> Vec<[f64; 4]> {
    let view = forces::PairView::of(st);
    let cells = &st.cells;
    let cell_of = &st.particles.cell;
    let pos = view.pos;
    let mut w: Vec<[f64; 4]> = (0..st.particles.len())
        .into_par_iter()
        .map(|i| {
            let c = cell_of[i] as usize;
            let (a, b) = (cells.a[c] as usize, cells.b[c] as usize);
            let r = st
                .sim_box
                .min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
            let f = [
                buf.cell_cr[c][0] + buf.cell_d[c][0],
                buf.cell_cr[c][1] + buf.cell_d[c][1],
            ];
            observe::outer([0.5 * r[0], 0.5 * r[1]], f)
        })
        .collect();
    let sw = forces::Shared::new(&mut w);
    let step = st.step;
    // F^C + F^R as the step kept them, when it did; else drawn again (the same numbers).
    let kept = buf.pair_cr_fresh.then_some(&buf.pair_cr);
    nl.for_each_group(|i, js, stripe, off| {
        for (o, p) in js.iter().enumerate() {
            let j = p[1] as usize;
            let rf = match kept {
                Some(cr) => k.pair_total_kept(&view, i, j, cr[stripe][off + o]),
                None => k
                    .pair(&view, i, j, step)
                    .map(|pf| (pf.r, [pf.cr[0] + pf.d[0], pf.cr[1] + pf.d[1]])),
            };
            if let Some((r, f)) = rf {
                let h = observe::outer([0.5 * r[0], 0.5 * r[1]], f);
                // SAFETY: for_each_group never runs two groups sharing a particle at once.
                unsafe {
                    let wi = sw.at(i);
                    *wi = observe::add4(*wi, h);
                    let wj = sw.at(j);
                    *wj = observe::add4(*wj, h);
                }
            }
        }
    });
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    /// The kept F^C + F^R are used only while they are those of the state.
    #[test]
    fn kept_pair_forces_are_fresh_only_after_a_step_that_kept_them() {
        let cfg = Config::from_toml_str(
            "[geometry]\nkind = \"bulk\"\nLx = 12.0\nLy = 12.0\n[init]\nkind = \"fill\"\n",
        )
        .unwrap();
        let p = cfg.params().unwrap();
        let mut st = crate::init::initial_state(&cfg, &p).unwrap();
        let mut be = CpuBackend::new(&p);
        be.step(&mut st, &p).unwrap();
        assert!(!be.buf.pair_cr_fresh, "not kept unless asked for");
        be.keep_pair_forces(true);
        be.step(&mut st, &p).unwrap();
        assert!(be.buf.pair_cr_fresh);
        let listed: usize = be.nlist.stripes.iter().map(Vec::len).sum();
        let kept: usize = be.buf.pair_cr.iter().map(Vec::len).sum();
        assert!(listed > 0 && kept == listed);
        be.rescale(&mut st, 1.001);
        assert!(!be.buf.pair_cr_fresh, "stale once the positions move");
        be.step(&mut st, &p).unwrap();
        be.invalidate();
        assert!(!be.buf.pair_cr_fresh, "stale after an edit");
        be.keep_pair_forces(false);
        be.step(&mut st, &p).unwrap();
        assert!(!be.buf.pair_cr_fresh);
    }
}
