//! A measured snapshot: the particle and cell data of one step plus, when profiles need
//! it, the per-particle pair virial W_i = ½ Σ_j r_ij ⊗ F_ij. Everything downstream works
//! on [`Sample`], so it runs the same on a live simulation and on a saved frame, and tests
//! can build samples by hand.

use colony_core::geometry::SimBox;
use colony_core::{Simulation, State};

#[derive(Clone, Debug)]
pub struct Sample {
    pub step: u64,
    pub sim_box: SimBox,
    /// Positions, wrapped into the box along periodic axes.
    pub pos: Vec<[f64; 2]>,
    pub vel: Vec<[f64; 2]>,
    /// Stable particle ids.
    pub particle_id: Vec<u64>,
    /// Cell index of each particle.
    pub cell_of: Vec<u32>,
    /// Per-particle pair virial [xx, xy, yx, yy]; `None` for samples that only feed the
    /// time series.
    pub virial: Option<Vec<[f64; 4]>>,
    /// All pair forces, when the bond assignment of the stress needs them.
    pub pairs: Option<Vec<PairTerm>>,
    pub cell_id: Vec<u64>,
    pub cell_a: Vec<u32>,
    pub cell_b: Vec<u32>,
    pub theta: Vec<f64>,
    pub birth_step: Vec<u64>,
    pub parent: Vec<u64>,
    pub n_divisions: u64,
    pub n_apoptoses: u64,
}

/// What a sample carries besides positions and velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Needs {
    /// The per-particle pair virial W_i.
    pub virial: bool,
    /// The pair terms (r_ij, F_ij) themselves, for the bond (Irving–Kirkwood) assignment.
    pub pairs: bool,
    /// Keep the zero-mean pair random forces (MODEL.md); `false` drops them.
    pub noise: bool,
}

impl Needs {
    pub const NONE: Needs = Needs {
        virial: false,
        pairs: false,
        noise: true,
    };
}

/// One pair force: r = r_i − r_j (minimum image) and F = the force on i from j.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairTerm {
    pub i: u32,
    pub j: u32,
    pub r: [f64; 2],
    pub f: [f64; 2],
}

impl Sample {
    /// Copies the data of a state; `virial` must belong to the same state.
    pub fn from_state(st: &State, virial: Option<Vec<[f64; 4]>>) -> Self {
        let bx = st.sim_box;
        Sample {
            step: st.step,
            sim_box: bx,
            pos: st.particles.pos.iter().map(|&r| bx.wrap(r)).collect(),
            vel: st.particles.vel.clone(),
            particle_id: st.particles.id.clone(),
            cell_of: st.particles.cell.clone(),
            virial,
            pairs: None,
            cell_id: st.cells.id.clone(),
            cell_a: st.cells.a.clone(),
            cell_b: st.cells.b.clone(),
            theta: st.cells.theta.clone(),
            birth_step: st.cells.birth_step.clone(),
            parent: st.cells.parent.clone(),
            n_divisions: st.n_divisions,
            n_apoptoses: st.n_apoptoses,
        }
    }

    /// Samples a simulation whose forces match its state (inside an observer, or after
    /// `prepare()` on a loaded frame).
    pub fn from_sim(sim: &Simulation, needs: Needs) -> Self {
        let mut s = Self::from_state(sim.state(), None);
        if needs.virial || needs.pairs {
            let terms = pair_terms(sim, needs.noise);
            if needs.virial {
                s.virial = Some(virial_of(&terms, s.pos.len()));
            }
            if needs.pairs {
                s.pairs = Some(terms);
            }
        }
        s
    }

    pub fn n_particles(&self) -> usize {
        self.pos.len()
    }

    pub fn n_cells(&self) -> usize {
        self.cell_id.len()
    }

    /// Centre of each cell: the midpoint of its two particles (minimum image), wrapped.
    pub fn cell_centres(&self) -> Vec<[f64; 2]> {
        let bx = &self.sim_box;
        (0..self.n_cells())
            .map(|c| {
                let (a, b) = (
                    self.pos[self.cell_a[c] as usize],
                    self.pos[self.cell_b[c] as usize],
                );
                let d = bx.min_image([a[0] - b[0], a[1] - b[1]]);
                bx.wrap([b[0] + 0.5 * d[0], b[1] + 0.5 * d[1]])
            })
            .collect()
    }

    /// Centre of mass of the particles (open axes only; 0 along periodic ones).
    pub fn com(&self) -> [f64; 2] {
        let mut c = mean(&self.pos);
        for (k, ck) in c.iter_mut().enumerate() {
            if self.sim_box.periodic(k) {
                *ck = 0.0;
            }
        }
        c
    }

    /// Mean particle velocity.
    pub fn mean_velocity(&self) -> [f64; 2] {
        mean(&self.vel)
    }
}

/// Mean of 2D vectors (0 for none).
fn mean(v: &[[f64; 2]]) -> [f64; 2] {
    let n = v.len().max(1) as f64;
    let s = v.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

/// Every pair force of the current step, from the engine's term visitor: between cells
/// (ELJ, pair dissipative and random) and within cells (growth, dissipative, random).
/// With `noise = false` the zero-mean random parts are left out. The tests check that
/// these terms reproduce the engine's per-particle virial.
pub fn pair_terms(sim: &Simulation, noise: bool) -> Vec<PairTerm> {
    let noise = noise || sim.params().kbt == 0.0;
    sim.pair_terms()
        .into_iter()
        .map(|t| PairTerm {
            i: t.i,
            j: t.j,
            r: t.r,
            f: t.force(noise),
        })
        .collect()
}

/// W_i = ½ Σ_j r_ij ⊗ F_ij from pair terms, as [xx, xy, yx, yy].
pub fn virial_of(terms: &[PairTerm], n: usize) -> Vec<[f64; 4]> {
    let mut w = vec![[0.0; 4]; n];
    for t in terms {
        let h = [0.5 * t.r[0], 0.5 * t.r[1]];
        let o = [h[0] * t.f[0], h[0] * t.f[1], h[1] * t.f[0], h[1] * t.f[1]];
        for k in [t.i as usize, t.j as usize] {
            for m in 0..4 {
                w[k][m] += o[m];
            }
        }
    }
    w
}
