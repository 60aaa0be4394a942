//! The measurements of a state that another backend (a device) copied back, evaluated
//! once on the CPU: the neighbour list, force pass and term functions of the CPU
//! backend, so the results equal a CPU backend's at that state, reported in the copied
//! state's particle order.

use super::cpu;
use crate::config::Params;
use crate::error::ColonyError;
use crate::forces::{self, ForceBuffers, Isa, Kernel, PairPotential, PairTerm, ParticleTerm, Pass};
use crate::neighbor::NeighborList;
use crate::state::State;
use std::collections::HashMap;
use std::sync::Arc;

/// One CPU evaluation of a state: keep it while the state stays as it was and ask it
/// for every measurement, instead of building a backend per measurement.
#[derive(Debug)]
pub struct HostTerms {
    kernel: Kernel,
    nlist: NeighborList,
    buf: ForceBuffers,
    /// The state as the neighbour-list build sorted it.
    sorted: State,
    /// Index in the evaluated state of each particle of `sorted`.
    source: Vec<u32>,
    /// Why the neighbour list could not be built (the pair terms then lack the
    /// adhesion pairs and the virial is NaN, as a CPU backend's would be unusable).
    error: Option<ColonyError>,
}

impl HostTerms {
    /// Evaluates `st` as a fresh CPU backend for `p` would after `prepare`.
    pub fn new(st: &State, p: &Params) -> HostTerms {
        Self::with_pair_potentials(st, p, &[])
    }

    /// [`HostTerms::new`] with the pair potentials the backend runs added to the model.
    pub fn with_pair_potentials(
        st: &State,
        p: &Params,
        pair: &[Arc<dyn PairPotential>],
    ) -> HostTerms {
        let mut sorted = st.clone();
        let mut nlist = NeighborList::default();
        let mut buf = ForceBuffers::default();
        let mut kernel = Kernel::new(p, Isa::detect());
        kernel.pair_added = pair.to_vec();
        let error = nlist.build(&mut sorted, p.r_pp, p.skin).err();
        if error.is_none() {
            let key = sorted.step;
            forces::compute(&mut sorted, &mut nlist, &mut buf, &kernel, key, Pass::All);
            nlist.clear_dirty();
        }
        let at: HashMap<u64, u32> = st
            .particles
            .id
            .iter()
            .enumerate()
            .map(|(i, &id)| (id, i as u32))
            .collect();
        let source = sorted.particles.id.iter().map(|id| at[id]).collect();
        HostTerms {
            kernel,
            nlist,
            buf,
            sorted,
            source,
            error,
        }
    }

    /// Why the evaluation is incomplete, if it is.
    pub fn error(&self) -> Option<&ColonyError> {
        self.error.as_ref()
    }

    /// Whether `st` is (by step and particle ids in storage order) the state evaluated.
    pub fn matches(&self, st: &State) -> bool {
        st.step == self.sorted.step
            && st.particles.len() == self.source.len()
            && self
                .source
                .iter()
                .zip(&self.sorted.particles.id)
                .all(|(&i, id)| st.particles.id[i as usize] == *id)
    }

    /// Values per particle of `sorted`, put in the evaluated state's order.
    fn unsort<T: Clone>(&self, v: Vec<T>) -> Vec<T> {
        let mut out = v.clone();
        for (k, x) in v.into_iter().enumerate() {
            out[self.source[k] as usize] = x;
        }
        out
    }

    /// [`super::Backend::per_particle_virial`].
    pub fn per_particle_virial(&self) -> Vec<[f64; 4]> {
        if self.error.is_some() {
            return vec![[f64::NAN; 4]; self.source.len()];
        }
        self.unsort(cpu::per_particle_virial(
            &self.sorted,
            &self.nlist,
            &self.buf,
            &self.kernel,
        ))
    }

    /// [`super::Backend::pair_terms`].
    pub fn pair_terms(&self) -> Vec<PairTerm> {
        let mut t = forces::terms::pair_terms(&self.sorted, &self.nlist, &self.kernel);
        for x in &mut t {
            x.i = self.source[x.i as usize];
            x.j = self.source[x.j as usize];
        }
        t
    }

    /// [`super::Backend::particle_terms`].
    pub fn particle_terms(&self) -> Vec<ParticleTerm> {
        self.unsort(forces::terms::particle_terms(&self.sorted, &self.kernel))
    }

    /// [`super::Backend::potential_energy`].
    pub fn potential_energy(&self) -> f64 {
        forces::terms::potential_energy(&self.sorted, &self.nlist, &self.kernel)
    }
}

#[cfg(test)]
mod tests {
    use super::HostTerms;
    use crate::{Config, Simulation, State};
    use std::collections::HashMap;

    /// Asserts that the evaluation of `st` equals a CPU backend's at `st` (which sorts
    /// it), put back in `st`'s order.
    fn assert_as_cpu_backend(cfg: &Config, st: &State) {
        let mut sim = Simulation::from_config(cfg).unwrap();
        sim.edit_state(|s| *s = st.clone()).unwrap();
        sim.prepare().unwrap();
        let at: HashMap<u64, u32> = st.particles.id.iter().copied().zip(0..).collect();
        let m: Vec<u32> = sim.state().particles.id.iter().map(|id| at[id]).collect();
        let mut pairs = sim.pair_terms();
        for t in &mut pairs {
            (t.i, t.j) = (m[t.i as usize], m[t.j as usize]);
        }
        let (cpu_parts, cpu_virial) = (sim.particle_terms(), sim.per_particle_virial());
        let (mut parts, mut virial) = (cpu_parts.clone(), cpu_virial.clone());
        for (k, &i) in m.iter().enumerate() {
            parts[i as usize] = cpu_parts[k];
            virial[i as usize] = cpu_virial[k];
        }
        let h = HostTerms::new(st, sim.params());
        assert!(h.error().is_none());
        assert_eq!(h.pair_terms(), pairs);
        assert_eq!(h.particle_terms(), parts);
        assert_eq!(h.per_particle_virial(), virial);
        assert_eq!(
            h.potential_energy().to_bits(),
            sim.potential_energy().to_bits()
        );
    }

    #[test]
    fn a_reordered_state_gets_the_cpu_backends_measurements_to_the_bit() {
        for toml in [
            "[init]\nkind = \"disk\"\nradius = 3.0\n[model]\nv0 = 1.0\n",
            "[geometry]\nkind = \"bulk\"\nLx = 14.0\nLy = 12.0\n[init]\nkind = \"fill\"\n",
        ] {
            let cfg = Config::from_toml_str(toml).unwrap();
            let mut sim = Simulation::from_config(&cfg).unwrap();
            sim.advance(40).unwrap();
            // Storage reversed, as a device might hand it back.
            let mut st = sim.state().clone();
            let n = st.particles.len() as u32;
            st.permute_particles(&(0..n).rev().collect::<Vec<u32>>());
            let h = HostTerms::new(&st, sim.params());
            assert!(h.matches(&st));
            assert!(
                !h.matches(sim.state()),
                "another storage order is another state"
            );
            assert!(
                h.pair_terms().len() > st.cells.len(),
                "adhesion pairs exist"
            );
            assert_as_cpu_backend(&cfg, &st);
        }
    }
}
