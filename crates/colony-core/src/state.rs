//! Particles and cells in unordered storage with stable ids: insertion appends,
//! removal swaps with the last element, so both are O(1).

use crate::error::{ColonyError, Result};
use crate::geometry::SimBox;
use serde::{Deserialize, Serialize};

/// Marks a cell without a parent.
pub const NO_PARENT: u64 = u64::MAX;

/// `v` reordered: new index k holds old index `perm[k]`.
fn ap<T: Copy>(v: &mut Vec<T>, perm: &[u32]) {
    *v = perm.iter().map(|&p| v[p as usize]).collect();
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    pub id: Vec<u64>,
    pub pos: Vec<[f64; 2]>,
    pub vel: Vec<[f64; 2]>,
    /// Conservative + random force (F^C + F^R).
    pub f_cr: Vec<[f64; 2]>,
    /// Dissipative force F^D.
    pub f_d: Vec<[f64; 2]>,
    /// Index of the particle's cell in [`Cells`].
    pub cell: Vec<u32>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    fn push(&mut self, id: u64, pos: [f64; 2], vel: [f64; 2], cell: u32) -> u32 {
        self.id.push(id);
        self.pos.push(pos);
        self.vel.push(vel);
        self.f_cr.push([0.0; 2]);
        self.f_d.push([0.0; 2]);
        self.cell.push(cell);
        (self.id.len() - 1) as u32
    }
    fn swap_remove(&mut self, i: usize) {
        self.id.swap_remove(i);
        self.pos.swap_remove(i);
        self.vel.swap_remove(i);
        self.f_cr.swap_remove(i);
        self.f_d.swap_remove(i);
        self.cell.swap_remove(i);
    }
    /// Reorders storage: new index k holds old index `perm[k]`.
    pub fn permute(&mut self, perm: &[u32]) {
        ap(&mut self.id, perm);
        ap(&mut self.pos, perm);
        ap(&mut self.vel, perm);
        ap(&mut self.f_cr, perm);
        ap(&mut self.f_d, perm);
        ap(&mut self.cell, perm);
    }
}

/// A cell of two particles `a` and `b`; `a` always has the smaller particle id.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Cells {
    pub id: Vec<u64>,
    pub a: Vec<u32>,
    pub b: Vec<u32>,
    /// Polarity angle θ.
    pub theta: Vec<f64>,
    pub birth_step: Vec<u64>,
    pub parent: Vec<u64>,
    pub generation: Vec<u32>,
}

impl Cells {
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    fn swap_remove(&mut self, c: usize) {
        self.id.swap_remove(c);
        self.a.swap_remove(c);
        self.b.swap_remove(c);
        self.theta.swap_remove(c);
        self.birth_step.swap_remove(c);
        self.parent.swap_remove(c);
        self.generation.swap_remove(c);
    }
    /// Reorders storage: new index k holds old index `perm[k]` (particles still name the
    /// old indices: [`State::permute_cells`] fixes them).
    fn permute(&mut self, perm: &[u32]) {
        ap(&mut self.id, perm);
        ap(&mut self.a, perm);
        ap(&mut self.b, perm);
        ap(&mut self.theta, perm);
        ap(&mut self.birth_step, perm);
        ap(&mut self.parent, perm);
        ap(&mut self.generation, perm);
    }
}

/// Everything that evolves; together with [`crate::config::Params`] it fully defines a run.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub sim_box: SimBox,
    pub particles: Particles,
    pub cells: Cells,
    /// Completed steps.
    pub step: u64,
    pub next_particle_id: u64,
    pub next_cell_id: u64,
    pub n_divisions: u64,
    pub n_apoptoses: u64,
}

/// What a new cell is made of.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct NewCell {
    pub pos_a: [f64; 2],
    pub pos_b: [f64; 2],
    pub vel_a: [f64; 2],
    pub vel_b: [f64; 2],
    pub theta: f64,
    pub parent: u64,
    pub generation: u32,
}

impl NewCell {
    /// A founding cell at rest (no parent, generation 0, polarity 0) with its particles at
    /// `pos_a` and `pos_b`: how tests and lattices lay out a tissue.
    pub fn at_rest(pos_a: [f64; 2], pos_b: [f64; 2]) -> Self {
        NewCell {
            pos_a,
            pos_b,
            vel_a: [0.0; 2],
            vel_b: [0.0; 2],
            theta: 0.0,
            parent: NO_PARENT,
            generation: 0,
        }
    }
}

impl State {
    pub fn new(sim_box: SimBox) -> Self {
        State {
            sim_box,
            particles: Particles::default(),
            cells: Cells::default(),
            step: 0,
            next_particle_id: 0,
            next_cell_id: 0,
            n_divisions: 0,
            n_apoptoses: 0,
        }
    }

    fn alloc_particle_id(&mut self) -> Result<u64> {
        let id = self.next_particle_id;
        if id > u64::from(u32::MAX) {
            return Err(ColonyError::Config(
                "particle ids exhausted 32 bits (the random-number keys use 32-bit ids)".into(),
            ));
        }
        self.next_particle_id += 1;
        Ok(id)
    }

    /// Appends a cell with fresh ids; returns its index.
    ///
    /// ```
    /// use colony_core::geometry::SimBox;
    /// use colony_core::state::{NO_PARENT, NewCell, State};
    /// let mut st = State::new(SimBox::open());
    /// let c = st
    ///     .add_cell(NewCell {
    ///         pos_a: [0.0, 0.0],
    ///         pos_b: [1.0, 0.0],
    ///         vel_a: [0.0; 2],
    ///         vel_b: [0.0; 2],
    ///         theta: 0.0,
    ///         parent: NO_PARENT,
    ///         generation: 0,
    ///     })
    ///     .unwrap();
    /// assert_eq!((c, st.particles.len()), (0, 2));
    /// ```
    pub fn add_cell(&mut self, nc: NewCell) -> Result<usize> {
        let ia = self.alloc_particle_id()?;
        let ib = self.alloc_particle_id()?;
        let cid = self.next_cell_id;
        self.next_cell_id += 1;
        let c = self.cells.len() as u32;
        let a = self.particles.push(ia, nc.pos_a, nc.vel_a, c);
        let b = self.particles.push(ib, nc.pos_b, nc.vel_b, c);
        self.push_cell(cid, a, b, nc.theta, nc.parent, nc.generation);
        Ok(c as usize)
    }

    fn push_cell(&mut self, cid: u64, a: u32, b: u32, theta: f64, parent: u64, generation: u32) {
        let cs = &mut self.cells;
        cs.id.push(cid);
        cs.a.push(a);
        cs.b.push(b);
        cs.theta.push(theta);
        cs.birth_step.push(self.step);
        cs.parent.push(parent);
        cs.generation.push(generation);
    }

    /// Divides cell `c`: daughters (a, a′) and (b, b′), a′ = a + offset_a, b′ = b + offset_b.
    /// The mother's slot is reused by the first daughter.
    pub fn divide(
        &mut self,
        c: usize,
        offset_a: [f64; 2],
        offset_b: [f64; 2],
        theta: [f64; 2],
    ) -> Result<()> {
        let (a, b) = (self.cells.a[c], self.cells.b[c]);
        let mother = self.cells.id[c];
        let generation = self.cells.generation[c] + 1;
        let ia2 = self.alloc_particle_id()?;
        let ib2 = self.alloc_particle_id()?;
        let (d1, d2) = (self.next_cell_id, self.next_cell_id + 1);
        self.next_cell_id += 2;
        let p = &mut self.particles;
        let (pa, pb) = (p.pos[a as usize], p.pos[b as usize]);
        let (va, vb) = (p.vel[a as usize], p.vel[b as usize]);
        let c2 = self.cells.len() as u32;
        let a2 = p.push(
            ia2,
            [pa[0] + offset_a[0], pa[1] + offset_a[1]],
            va,
            c as u32,
        );
        let b2 = p.push(ib2, [pb[0] + offset_b[0], pb[1] + offset_b[1]], vb, c2);
        p.cell[b as usize] = c2;
        let cs = &mut self.cells;
        cs.id[c] = d1;
        cs.b[c] = a2;
        cs.theta[c] = theta[0];
        cs.birth_step[c] = self.step;
        cs.parent[c] = mother;
        cs.generation[c] = generation;
        self.push_cell(d2, b, b2, theta[1], mother, generation);
        self.n_divisions += 1;
        Ok(())
    }

    /// Removes the cells at the given indices and their particles; returns the new index
    /// of every particle (`u32::MAX` for removed ones).
    pub fn remove_cells(&mut self, mut idx: Vec<usize>) -> Vec<u32> {
        idx.sort_unstable();
        idx.dedup();
        let mut dead: Vec<usize> = idx
            .iter()
            .flat_map(|&c| [self.cells.a[c] as usize, self.cells.b[c] as usize])
            .collect();
        dead.sort_unstable_by(|x, y| y.cmp(x));
        let mut slot_of: Vec<u32> = (0..self.particles.len() as u32).collect();
        for i in dead {
            let last = self.particles.len() - 1;
            self.particles.swap_remove(i);
            slot_of.swap_remove(i);
            if i != last {
                let c = self.particles.cell[i] as usize;
                if self.cells.a[c] as usize == last {
                    self.cells.a[c] = i as u32;
                } else {
                    self.cells.b[c] = i as u32;
                }
            }
        }
        for &c in idx.iter().rev() {
            let last = self.cells.len() - 1;
            self.cells.swap_remove(c);
            if c != last {
                let (a, b) = (self.cells.a[c] as usize, self.cells.b[c] as usize);
                self.particles.cell[a] = c as u32;
                self.particles.cell[b] = c as u32;
            }
            self.n_apoptoses += 1;
        }
        let mut new_index = vec![u32::MAX; self.particles.len() + 2 * idx.len()];
        for (k, &old) in slot_of.iter().enumerate() {
            new_index[old as usize] = k as u32;
        }
        new_index
    }

    /// Reorders particles (new k = old `perm[k]`) and fixes the cells' references.
    pub fn permute_particles(&mut self, perm: &[u32]) {
        self.particles.permute(perm);
        let mut inv = vec![0u32; perm.len()];
        for (k, &old) in perm.iter().enumerate() {
            inv[old as usize] = k as u32;
        }
        for x in self.cells.a.iter_mut().chain(self.cells.b.iter_mut()) {
            *x = inv[*x as usize];
        }
    }

    /// Reorders cells by the storage index of their first particle, so that loops over
    /// cells walk the particle arrays in order, as loops over particles do. Storage order
    /// only: no particle moves and no sum over a particle's forces changes.
    pub fn sort_cells_by_particles(&mut self) {
        let (cs, cell) = (&self.cells, &self.particles.cell);
        let perm: Vec<u32> = (0..cell.len())
            .filter(|&i| {
                let c = cell[i] as usize;
                i as u32 == cs.a[c].min(cs.b[c])
            })
            .map(|i| cell[i])
            .collect();
        self.permute_cells(&perm);
    }

    /// Reorders cells (new k = old `perm[k]`) and fixes the particles' references.
    pub fn permute_cells(&mut self, perm: &[u32]) {
        self.cells.permute(perm);
        let cs = &self.cells;
        for (c, (&a, &b)) in cs.a.iter().zip(&cs.b).enumerate() {
            self.particles.cell[a as usize] = c as u32;
            self.particles.cell[b as usize] = c as u32;
        }
    }

    pub fn n_cells(&self) -> usize {
        self.cells.len()
    }

    /// Checks that every cross reference holds (used by tests and after loading).
    pub fn check_consistency(&self) -> Result<()> {
        let bad = |m: String| Err(ColonyError::Config(format!("inconsistent state: {m}")));
        let p = &self.particles;
        // The force passes index every array by particle or cell: equal lengths first.
        let n = p.id.len();
        if [
            p.pos.len(),
            p.vel.len(),
            p.f_cr.len(),
            p.f_d.len(),
            p.cell.len(),
        ]
        .iter()
        .any(|&l| l != n)
        {
            return bad(format!("particle arrays of unequal lengths (ids: {n})"));
        }
        let cs = &self.cells;
        let nc = cs.id.len();
        if [
            cs.a.len(),
            cs.b.len(),
            cs.theta.len(),
            cs.birth_step.len(),
            cs.parent.len(),
            cs.generation.len(),
        ]
        .iter()
        .any(|&l| l != nc)
        {
            return bad(format!("cell arrays of unequal lengths (ids: {nc})"));
        }
        if let Some(i) = p.cell.iter().position(|&c| c as usize >= nc) {
            return bad(format!(
                "particle {} names cell index {} of {nc}",
                p.id[i], p.cell[i]
            ));
        }
        for c in 0..self.cells.len() {
            let (a, b) = (self.cells.a[c] as usize, self.cells.b[c] as usize);
            if a >= p.len() || b >= p.len() || p.cell[a] as usize != c || p.cell[b] as usize != c {
                return bad(format!(
                    "cell {} does not own its particles",
                    self.cells.id[c]
                ));
            }
            if p.id[a] >= p.id[b] {
                return bad(format!(
                    "cell {}: a must have the smaller id",
                    self.cells.id[c]
                ));
            }
        }
        if p.len() != 2 * self.cells.len() {
            return bad(format!(
                "{} particles for {} cells",
                p.len(),
                self.cells.len()
            ));
        }
        Ok(())
    }

    /// Checks a loaded state as strictly as a config: finite values, a usable box,
    /// unique ids and id counters above every id in use (new ids must be fresh).
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.cells.is_empty() {
            return Err("holds no cell".into());
        }
        for (k, l) in self.sim_box.l.iter().enumerate() {
            if let Some(l) = l
                && !(l.is_finite() && *l > 0.0)
            {
                return Err(format!(
                    "box length {l} along {} is not a positive number",
                    ["x", "y"][k]
                ));
            }
        }
        let p = &self.particles;
        for i in 0..p.len() {
            if !p.pos[i]
                .iter()
                .chain(p.vel[i].iter())
                .all(|x| x.is_finite())
            {
                return Err(format!(
                    "particle {} has a non-finite position or velocity ({:?}, {:?})",
                    p.id[i], p.pos[i], p.vel[i]
                ));
            }
        }
        if let Some(c) = self.cells.theta.iter().position(|t| !t.is_finite()) {
            return Err(format!(
                "cell {} has a non-finite polarity",
                self.cells.id[c]
            ));
        }
        let mut seen = std::collections::HashSet::with_capacity(p.len());
        if let Some(d) = p.id.iter().find(|&&i| !seen.insert(i)) {
            return Err(format!("particle id {d} appears twice"));
        }
        let mut seen = std::collections::HashSet::with_capacity(self.cells.len());
        if let Some(d) = self.cells.id.iter().find(|&&i| !seen.insert(i)) {
            return Err(format!("cell id {d} appears twice"));
        }
        let max_p = p.id.iter().copied().max().unwrap_or(0);
        if self.next_particle_id <= max_p {
            return Err(format!(
                "id counter next_particle_id = {} must exceed the largest particle id {max_p}",
                self.next_particle_id
            ));
        }
        let max_c = self.cells.id.iter().copied().max().unwrap_or(0);
        if self.next_cell_id <= max_c {
            return Err(format!(
                "id counter next_cell_id = {} must exceed the largest cell id {max_c}",
                self.next_cell_id
            ));
        }
        self.check_consistency().map_err(|e| e.to_string())
    }
}
