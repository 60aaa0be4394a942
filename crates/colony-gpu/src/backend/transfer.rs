//! Moving the state between host and device: upload, download, the bins' geometry and
//! the device's read-backs (virial, self-check).

use super::GpuBackend;
use crate::buffers::{Buffers, DevCell};
use colony_core::state::State;
use colony_core::{ColonyError, Result};

pub(super) fn words(b: &[u8]) -> &[u32] {
    bytemuck::cast_slice(b)
}

/// Entries `k` and `k + 1` of each group of four (a device vec4 per particle), as f64.
fn pairs(v: &[f32], k: usize) -> Vec<[f64; 2]> {
    v.chunks_exact(4)
        .map(|c| [f64::from(c[k]), f64::from(c[k + 1])])
        .collect()
}

impl GpuBackend {
    /// Sends the host state; the device then owns it until the next download.
    pub(super) fn upload(&mut self, st: &State) -> Result<()> {
        let too_big = |what: &str| {
            ColonyError::Config(format!(
                "the GPU backend keys its random numbers by 32-bit ids: {what} exceeds 2^32"
            ))
        };
        if st.next_particle_id > u64::from(u32::MAX) {
            return Err(too_big("a particle id"));
        }
        if st.next_cell_id > u64::from(u32::MAX) {
            return Err(too_big("a cell id"));
        }
        if self.extra > 0 {
            return Err(ColonyError::Config(
                "the GPU backend does not run forces added with add_particle_force; use run.backend = \"cpu\"".into(),
            ));
        }
        self.compile_added()?;
        let nc = st.cells.len();
        let n = 2 * nc as u32;
        self.sim_box = st.sim_box;
        self.bbox = bbox_of(st);
        let bins = self.geometry(n).0;
        let need_new = self
            .bufs
            .as_ref()
            .is_none_or(|b| b.n_cap < n || b.bins_cap < bins);
        if need_new {
            self.bufs = Some(Buffers::new(&self.ctx, n.saturating_mul(3) / 2, bins * 2));
        }
        let (pos, vel, fcr, fd) = (
            &st.particles.pos,
            &st.particles.vel,
            &st.particles.f_cr,
            &st.particles.f_d,
        );
        let mut pv = Vec::with_capacity(4 * n as usize);
        let mut f = Vec::with_capacity(4 * n as usize);
        let mut pid = Vec::with_capacity(n as usize);
        let mut refp = Vec::with_capacity(2 * n as usize);
        let mut cells = Vec::with_capacity(nc);
        let c = &st.cells;
        for k in 0..nc {
            for i in [c.a[k] as usize, c.b[k] as usize] {
                pv.extend([
                    pos[i][0] as f32,
                    pos[i][1] as f32,
                    vel[i][0] as f32,
                    vel[i][1] as f32,
                ]);
                f.extend([
                    fcr[i][0] as f32,
                    fcr[i][1] as f32,
                    fd[i][0] as f32,
                    fd[i][1] as f32,
                ]);
                pid.push(st.particles.id[i] as u32);
                refp.extend([pos[i][0] as f32, pos[i][1] as f32]);
            }
            cells.push(DevCell {
                cid: c.id[k] as u32,
                generation: c.generation[k],
                birth_lo: c.birth_step[k] as u32,
                birth_hi: (c.birth_step[k] >> 32) as u32,
                parent_lo: c.parent[k] as u32,
                parent_hi: (c.parent[k] >> 32) as u32,
                theta: c.theta[k] as f32,
                pad: 0,
            });
        }
        self.cur = 0;
        let b = self.bufs();
        let q = &self.ctx.queue;
        let s = &b.sets[0];
        q.write_buffer(&s.pv, 0, bytemuck::cast_slice(&pv));
        q.write_buffer(&s.f, 0, bytemuck::cast_slice(&f));
        q.write_buffer(&s.pid, 0, bytemuck::cast_slice(&pid));
        q.write_buffer(&s.cell, 0, bytemuck::cast_slice(&cells));
        q.write_buffer(&b.ref_pos, 0, bytemuck::cast_slice(&refp));
        self.n_cells = nc as u32;
        self.step = st.step;
        self.next_pid = st.next_particle_id;
        self.next_cid = st.next_cell_id;
        self.n_divisions = st.n_divisions;
        self.n_apoptoses = st.n_apoptoses;
        self.uploaded = true;
        self.forces_current = false;
        self.needs_build = true;
        self.fates = None;
        Ok(())
    }

    /// Copies the device state into `st` (particles of cell c at 2c and 2c + 1).
    pub(super) fn download(&self, st: &mut State) -> Result<()> {
        let n = self.n() as u64;
        let nc = u64::from(self.n_cells);
        let b = self.bufs();
        let s = &b.sets[self.cur];
        let r = self.ctx.read(&[
            (&s.pv, 16 * n),
            (&s.f, 16 * n),
            (&s.pid, 4 * n),
            (&s.cell, 32 * nc),
        ])?;
        let pv: &[f32] = bytemuck::cast_slice(&r[0]);
        let f: &[f32] = bytemuck::cast_slice(&r[1]);
        let pid = words(&r[2]);
        let cells: &[DevCell] = bytemuck::cast_slice(&r[3]);
        let p = &mut st.particles;
        let n = n as usize;
        p.id = pid.iter().map(|&x| u64::from(x)).collect();
        p.pos = pairs(pv, 0);
        p.vel = pairs(pv, 2);
        p.f_cr = pairs(f, 0);
        p.f_d = pairs(f, 2);
        p.cell = (0..n as u32).map(|i| i / 2).collect();
        let c = &mut st.cells;
        c.id = cells.iter().map(|x| u64::from(x.cid)).collect();
        c.a = (0..nc as u32).map(|k| 2 * k).collect();
        c.b = (0..nc as u32).map(|k| 2 * k + 1).collect();
        c.theta = cells.iter().map(|x| f64::from(x.theta)).collect();
        c.birth_step = cells
            .iter()
            .map(|x| u64::from(x.birth_lo) | (u64::from(x.birth_hi) << 32))
            .collect();
        c.parent = cells
            .iter()
            .map(|x| u64::from(x.parent_lo) | (u64::from(x.parent_hi) << 32))
            .collect();
        c.generation = cells.iter().map(|x| x.generation).collect();
        st.step = self.step;
        st.next_particle_id = self.next_pid;
        st.next_cell_id = self.next_cid;
        st.n_divisions = self.n_divisions;
        st.n_apoptoses = self.n_apoptoses;
        st.sim_box = self.sim_box;
        Ok(())
    }

    /// Bins (count) and the uniform's bin fields for the current box and bounding box.
    pub(super) fn geometry(&self, n: u32) -> (u32, [u32; 4], [f32; 6]) {
        let rl = (self.p.r_pp + self.p.skin) as f32;
        let mut per = [0u32; 2];
        let mut nb = [1u32; 2];
        let mut o = [0f32; 2];
        let mut inv = [1f32; 2];
        let mut ext = [0f32; 2];
        let mut l = [0f32; 2];
        for k in 0..2 {
            match self.sim_box.l[k] {
                Some(len) => {
                    let len = len as f32;
                    per[k] = 1;
                    l[k] = len;
                    nb[k] = ((len / rl).floor() as u32).max(1);
                    o[k] = -0.5 * len;
                    inv[k] = nb[k] as f32 / len;
                }
                None => ext[k] = (self.bbox[k + 2] - self.bbox[k]).max(0.0),
            }
        }
        // Open axes: one bin of margin each side; wider bins if a scattered tissue
        // would need many more bins than particles.
        let mut w = rl;
        loop {
            for k in 0..2 {
                if per[k] == 0 {
                    nb[k] = (((ext[k] + 2.0 * w) / w).floor() as u32 + 1).clamp(1, 1 << 15);
                    o[k] = self.bbox[k] - w;
                    inv[k] = 1.0 / w;
                }
            }
            if u64::from(nb[0]) * u64::from(nb[1]) <= 4 * u64::from(n) + 4096 || per == [1, 1] {
                break;
            }
            w *= 1.5;
        }
        (
            nb[0] * nb[1],
            [per[0], per[1], nb[0], nb[1]],
            [l[0], l[1], o[0], o[1], inv[0], inv[1]],
        )
    }

    /// Runs the device's self-check kernel on `n` items: the Philox words of item i
    /// (4 per item) and sin, cos, ln and a bin wrap (4 floats per item).
    #[doc(hidden)]
    pub fn probe(&mut self, n: u32) -> Result<(Vec<u32>, Vec<f32>)> {
        if self.bufs.as_ref().is_none_or(|b| b.n_cap < n) {
            self.bufs = Some(Buffers::new(&self.ctx, n, 64));
            self.uploaded = false;
        }
        self.u.n = n;
        let b = self.bufs();
        self.ctx
            .queue
            .write_buffer(&b.uniform, 0, bytemuck::bytes_of(&self.u));
        let mut enc = self.encoder();
        self.dispatch(&mut enc, "probe", n);
        self.submit(enc);
        let b = self.bufs();
        let r = self
            .ctx
            .read(&[(&b.order, 16 * u64::from(n)), (&b.wv, 16 * u64::from(n))])?;
        Ok((words(&r[0]).to_vec(), bytemuck::cast_slice(&r[1]).to_vec()))
    }

    /// The per-particle virial of the last step, in the host state's order.
    pub(super) fn device_virial(&self) -> Vec<[f64; 4]> {
        let b = self.bufs();
        match self.ctx.read(&[(&b.wv, 16 * u64::from(self.n()))]) {
            Ok(r) => {
                let w: &[f32] = bytemuck::cast_slice(&r[0]);
                w.chunks_exact(4)
                    .map(|c| [c[0].into(), c[1].into(), c[2].into(), c[3].into()])
                    .collect()
            }
            Err(e) => {
                log::error!("{e}");
                vec![[f64::NAN; 4]; self.n() as usize]
            }
        }
    }
}

fn bbox_of(st: &State) -> [f32; 4] {
    let mut b = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
    for r in &st.particles.pos {
        b[0] = b[0].min(r[0] as f32);
        b[1] = b[1].min(r[1] as f32);
        b[2] = b[2].max(r[0] as f32);
        b[3] = b[3].max(r[1] as f32);
    }
    if st.particles.is_empty() {
        b = [0.0; 4];
    }
    b
}
