//! [`GpuBackend`]: the DPD-VV step of colony-core on the device. The host sends the
//! state once, then each step is a few submissions with one small read back (the
//! largest displacement, the bounding box and the event counts); the state comes back
//! only when the simulation is looked at.

use crate::buffers::{self, Buffers, DevCell, Uniform};
use crate::context::{Ctx, Rec};
use colony_core::backend::{Backend, BackendStats, CpuBackend, Timers};
use colony_core::config::{Params, PolarityRule};
use colony_core::events::StepInfo;
use colony_core::forces::{PairTerm, ParticleForce, ParticleTerm};
use colony_core::geometry::SimBox;
use colony_core::observe::{self, Virial};
use colony_core::state::State;
use colony_core::{ColonyError, Result};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

const WG: u32 = 64;

/// The whole step on a Vulkan device, in single precision: positions, velocities,
/// forces, polarity angles and the per-particle virial are f32 on the device (the
/// host state holds them as f64 copies); ids, counters and random-number keys are
/// exact 32-bit integers. Random numbers are Philox4x32-10 keyed by (seed, step,
/// purpose, stable ids), Gaussians by Box–Muller: the CPU's model, not its bits.
pub struct GpuBackend {
    ctx: Arc<Ctx>,
    p: Params,
    u: Uniform,
    bufs: Option<Buffers>,
    cur: usize,
    /// The device holds the host's state (false after an edit or a new state).
    uploaded: bool,
    forces_current: bool,
    needs_build: bool,
    /// The step whose fates (division, apoptosis) the device holds, and their counts.
    fates: Option<(u64, u32, u32)>,
    events_applied: Option<u64>,
    /// Host copies of what the device tracks.
    step: u64,
    n_cells: u32,
    next_pid: u64,
    next_cid: u64,
    n_divisions: u64,
    n_apoptoses: u64,
    sim_box: SimBox,
    /// Bounding box of the positions at the last drift: min x, min y, max x, max y.
    bbox: [f32; 4],
    extra: usize,
    /// Neighbour-list length and rebuilds, as the last status read said.
    nl_len: u32,
    builds_seen: u64,
    timers: Timers,
}

impl std::fmt::Debug for GpuBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "GpuBackend({:?})", self.ctx)
    }
}

fn lap(t: &mut Instant, acc: &mut f64) {
    let now = Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

fn unord(b: u32) -> f32 {
    f32::from_bits(if b & 0x8000_0000 != 0 {
        b & 0x7fff_ffff
    } else {
        !b
    })
}

fn words(b: &[u8]) -> &[u32] {
    bytemuck::cast_slice(b)
}

impl GpuBackend {
    pub fn new(p: &Params) -> Result<GpuBackend> {
        let ctx = Ctx::get()?;
        let mut g = GpuBackend {
            ctx,
            p: p.clone(),
            u: Uniform::default(),
            bufs: None,
            cur: 0,
            uploaded: false,
            forces_current: false,
            needs_build: true,
            fates: None,
            events_applied: None,
            step: 0,
            n_cells: 0,
            next_pid: 0,
            next_cid: 0,
            n_divisions: 0,
            n_apoptoses: 0,
            sim_box: SimBox::open(),
            bbox: [0.0; 4],
            extra: 0,
            nl_len: 0,
            builds_seen: 0,
            timers: Timers::default(),
        };
        g.set_constants(p);
        Ok(g)
    }

    /// The device's name and driver, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), Vulkan".
    pub fn device_name(&self) -> String {
        let i = &self.ctx.info;
        format!(
            "{} ({:?}, driver {} {})",
            i.name, i.backend, i.driver, i.driver_info
        )
    }

    fn set_constants(&mut self, p: &Params) {
        // Every derived constant comes from colony-core (the CPU kernels read the same).
        let d = p.derived();
        let u = &mut self.u;
        u.seed = p.seed;
        u.eps = p.epsilon as f32;
        u.sigma_bar = p.sigma_bar as f32;
        u.rpp2 = d.rpp2 as f32;
        u.inv_rpp = d.inv_rpp as f32;
        // Rounded like rpp2, so R_ELJ = R_PP cuts nothing inside the pair cutoff.
        u.relj2 = d.relj2 as f32;
        u.rlist2 = d.rlist2 as f32;
        u.skin2 = d.skin2 as f32;
        u.gamma_t = p.gamma_t as f32;
        u.gamma_c = p.gamma_c as f32;
        u.gamma_b = p.gamma_b as f32;
        u.amp_t = d.amp_t as f32;
        u.amp_c = d.amp_c as f32;
        u.amp_b = d.amp_b as f32;
        u.g = d.g as f32;
        u.f_mot = d.f_mot as f32;
        u.h = d.h as f32;
        u.dt = p.dt as f32;
        u.amp_theta = d.amp_theta as f32;
        u.p_apo = d.p_apo as f32;
        u.division = u32::from(p.division);
        u.redraw = u32::from(p.polarity == PolarityRule::Redraw);
        u.rc2 = d.rc2 as f32;
        u.r_d = p.r_d as f32;
        u.mu = 1.0;
    }

    fn bufs(&self) -> &Buffers {
        self.bufs
            .as_ref()
            .expect("device buffers exist once the state is uploaded")
    }

    fn n(&self) -> u32 {
        2 * self.n_cells
    }

    /// Sends the host state; the device then owns it until the next download.
    fn upload(&mut self, st: &State) -> Result<()> {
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
    fn download(&self, st: &mut State) -> Result<()> {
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
        p.pos = (0..n)
            .map(|i| [f64::from(pv[4 * i]), f64::from(pv[4 * i + 1])])
            .collect();
        p.vel = (0..n)
            .map(|i| [f64::from(pv[4 * i + 2]), f64::from(pv[4 * i + 3])])
            .collect();
        p.f_cr = (0..n)
            .map(|i| [f64::from(f[4 * i]), f64::from(f[4 * i + 1])])
            .collect();
        p.f_d = (0..n)
            .map(|i| [f64::from(f[4 * i + 2]), f64::from(f[4 * i + 3])])
            .collect();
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
    fn geometry(&self, n: u32) -> (u32, [u32; 4], [f32; 6]) {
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

    /// Writes the uniform for key `key` and the current sizes.
    fn write_uniform(&mut self, key: u64, geo: Option<([u32; 4], [f32; 6])>) {
        let u = &mut self.u;
        u.n = 2 * self.n_cells;
        u.nc = self.n_cells;
        u.key_lo = key as u32;
        u.key_hi = (key >> 32) as u32;
        if let Some((gi, gf)) = geo {
            (u.per_x, u.per_y, u.nbx, u.nby) = (gi[0], gi[1], gi[2], gi[3]);
            (u.lx, u.ly, u.ox, u.oy, u.inv_bx, u.inv_by) =
                (gf[0], gf[1], gf[2], gf[3], gf[4], gf[5]);
        }
        let b = self.bufs.as_ref().expect("buffers");
        u.cap = b.nl_cap;
        self.ctx
            .queue
            .write_buffer(&b.uniform, 0, bytemuck::bytes_of(&self.u));
    }

    fn dispatch(&self, rec: &mut Rec, kernel: &str, items: u32) {
        if items == 0 {
            return;
        }
        let pass = rec.pass();
        pass.set_pipeline(self.ctx.kernel(kernel));
        pass.set_bind_group(0, &self.bufs().groups[self.cur], &[]);
        pass.dispatch_workgroups(items.div_ceil(WG), 1, 1);
    }

    /// A build kernel, dispatched with the workgroup count `decide` wrote at `args`
    /// (zero when the list is not rebuilt).
    fn dispatch_if(&self, rec: &mut Rec, kernel: &str, args: u64) {
        let b = self.bufs();
        let pass = rec.pass();
        pass.set_pipeline(self.ctx.kernel(kernel));
        pass.set_bind_group(0, &b.groups[self.cur], &[]);
        pass.dispatch_workgroups_indirect(&b.dind, args);
    }

    fn encoder(&self) -> Rec {
        Rec::new(&self.ctx)
    }

    fn submit(&self, rec: Rec) {
        self.ctx.queue.submit([rec.finish()]);
    }

    /// Makes room for `n` particles and the bins of the current geometry.
    fn reserve(&mut self, n: u32, bins: u32) -> Result<()> {
        if n >= buffers::SCAN_MAX || bins >= buffers::SCAN_MAX {
            return Err(ColonyError::Config(format!(
                "the GPU backend holds fewer than {} particles and bins ({n} particles, {bins} bins asked for)",
                buffers::SCAN_MAX
            )));
        }
        let b = self.bufs();
        if b.n_cap < n || b.bins_cap < bins {
            let nb = b.grown(&self.ctx, self.cur, n, bins);
            self.bufs = Some(nb);
        }
        Ok(())
    }

    /// Records the neighbour search: cells sorted in space (a counting sort by bin, then
    /// by cell id within a bin), particles binned, the compact full list. Its kernels run
    /// (indirect dispatch) only when `decide`, recorded before, chose to rebuild.
    fn record_build(&mut self, enc: &mut Rec, nbins: u32) {
        let n = self.n();
        let b = self.bufs.as_ref().expect("buffers");
        // Size classes of `decide`'s indirect arguments.
        const CELLS: u64 = 0;
        const PARTICLES: u64 = 12;
        const BINS: u64 = 24;
        const PARTICLES_1: u64 = 36;
        const BINS_1: u64 = 48;
        const SCAN_BINS: u64 = 60;
        const SCAN_NL: u64 = 96;
        enc.enc()
            .copy_buffer_to_buffer(&b.dargs, 0, &b.dind, 0, 4 * buffers::DARGS);
        // Counting sort into bins, then each bin's members by a stable key.
        let bin = |enc: &mut Rec, what: &str, class: u64| {
            self.dispatch_if(enc, "clear_bins", BINS_1);
            self.dispatch_if(enc, &format!("bin_{what}"), class);
            self.dispatch_if(enc, "start_bins", BINS_1);
            b.scan_bins
                .record_indirect(&self.ctx, enc, nbins + 1, &b.dind, SCAN_BINS);
            self.dispatch_if(enc, &format!("scatter_{what}"), class);
            self.dispatch_if(enc, &format!("sort_{what}"), BINS);
        };
        bin(enc, "cells", CELLS);
        // The cells into that order, so particles are ordered in space too.
        self.dispatch_if(enc, "gather", CELLS);
        self.dispatch_if(enc, "copy_back", CELLS);
        bin(enc, "particles", PARTICLES);
        self.dispatch_if(enc, "count_nlist", PARTICLES_1);
        b.scan_nl
            .record_indirect(&self.ctx, enc, n + 1, &b.dind, SCAN_NL);
        self.dispatch_if(enc, "fill_nlist", PARTICLES_1);
        // The list's length, checked against its capacity at the next read.
        self.dispatch(enc, "list_length", 1);
        self.needs_build = false;
    }

    fn status_init(&self) -> [u32; buffers::STATUS_WORDS] {
        // The list's length carries over: a step without a rebuild keeps its list.
        [0, u32::MAX, u32::MAX, 0, 0, 0, 0, self.nl_len, 0, 0]
    }

    fn read_status(&mut self) -> Result<[u32; buffers::STATUS_WORDS]> {
        let b = self.bufs();
        let r = self
            .ctx
            .read(&[(&b.status, 4 * buffers::STATUS_WORDS as u64)])?;
        let mut s = [0u32; buffers::STATUS_WORDS];
        s.copy_from_slice(words(&r[0]));
        let cap = b.nl_cap;
        self.nl_len = s[buffers::S_NTOT];
        self.builds_seen += u64::from(s[buffers::S_BUILDS]);
        if s[buffers::S_NTOT] > cap {
            return Err(ColonyError::BlowUp {
                step: self.step,
                reason: format!(
                    "the neighbour list needs {} entries, more than the {} the GPU backend holds ({} per particle): particles have piled up",
                    s[buffers::S_NTOT],
                    cap,
                    buffers::NL_PER_PARTICLE
                ),
            });
        }
        Ok(s)
    }

    /// Decides the fates of the completed step (if not yet known) and reads the counts.
    fn fates_of_step(&mut self) -> Result<(u32, u32)> {
        if let Some((s, die, div)) = self.fates
            && s == self.step
        {
            return Ok((die, div));
        }
        self.write_uniform(self.step, None);
        let b = self.bufs();
        self.ctx
            .queue
            .write_buffer(&b.status, 0, bytemuck::cast_slice(&self.status_init()));
        let mut enc = self.encoder();
        self.dispatch(&mut enc, "fate", self.n_cells);
        self.submit(enc);
        let s = self.read_status()?;
        let r = (s[buffers::S_DIE], s[buffers::S_DIV]);
        self.fates = Some((self.step, r.0, r.1));
        Ok(r)
    }

    /// Applies the pending events of the completed step on the device.
    fn events(&mut self) -> Result<StepInfo> {
        let mut info = StepInfo::default();
        if self.step == 0 || self.events_applied == Some(self.step) {
            return Ok(info);
        }
        let (die, div) = self.fates_of_step()?;
        self.events_applied = Some(self.step);
        if die == 0 && div == 0 {
            return Ok(info);
        }
        let nc_old = self.n_cells;
        let nkeep = nc_old - die;
        let nc_new = nkeep + div;
        if self.next_pid + 2 * u64::from(div) > u64::from(u32::MAX)
            || self.next_cid + 2 * u64::from(div) > u64::from(u32::MAX)
        {
            return Err(ColonyError::Config(
                "the GPU backend keys its random numbers by 32-bit ids, and the colony has used them up".into(),
            ));
        }
        let (nbins, _, _) = self.geometry(2 * nc_new);
        self.reserve(2 * nc_new, nbins)?;
        self.u.nkeep = nkeep;
        self.u.next_pid = self.next_pid as u32;
        self.u.next_cid = self.next_cid as u32;
        self.u.birth_lo = self.step as u32;
        self.u.birth_hi = (self.step >> 32) as u32;
        self.write_uniform(self.step, None);
        let b = self.bufs();
        let mut enc = self.encoder();
        b.scan_keep.record(&self.ctx, &mut enc, nc_old);
        b.scan_div.record(&self.ctx, &mut enc, nc_old);
        self.dispatch(&mut enc, "apply_events", nc_old);
        self.submit(enc);
        self.cur = 1 - self.cur;
        self.n_cells = nc_new;
        self.next_pid += 2 * u64::from(div);
        self.next_cid += 2 * u64::from(div);
        self.n_divisions += u64::from(div);
        self.n_apoptoses += u64::from(die);
        self.needs_build = true;
        self.forces_current = false;
        info.divisions = div;
        info.apoptoses = die;
        Ok(info)
    }

    /// Records a rebuild (if due) and all forces at the current positions, keyed by `key`.
    /// The uniform must have been written with `force_build` = `self.needs_build`.
    fn record_refresh(&mut self, enc: &mut Rec, nbins: u32) {
        if self.needs_build {
            self.dispatch(enc, "decide", 1);
            self.record_build(enc, nbins);
        }
        let n = self.n();
        self.dispatch(enc, "forces_all", n);
        self.dispatch(enc, "forces_diss", n);
        self.forces_current = true;
    }

    /// Brings forces up to date with the device state (key: the completed step).
    fn refresh(&mut self) -> Result<()> {
        if self.forces_current && !self.needs_build {
            return Ok(());
        }
        let (nbins, gi, gf) = self.geometry(self.n());
        self.reserve(self.n(), nbins)?;
        self.u.force_build = u32::from(self.needs_build);
        self.write_uniform(self.step, Some((gi, gf)));
        {
            let b = self.bufs();
            self.ctx
                .queue
                .write_buffer(&b.status, 0, bytemuck::cast_slice(&self.status_init()));
        }
        let mut enc = self.encoder();
        self.record_refresh(&mut enc, nbins);
        self.submit(enc);
        self.read_status()?;
        Ok(())
    }

    fn ensure_uploaded(&mut self, st: &State) -> Result<()> {
        if !self.uploaded {
            self.upload(st)?;
        }
        Ok(())
    }

    /// One step on the device, the host state untouched, with one wait for the device
    /// (at the end: event counts, displacement, bounding box). The bins are sized from
    /// the bounding box of the step before (particles beyond it share the edge bins,
    /// which keeps the search complete), and the rebuild is decided on the device.
    fn step_device(&mut self) -> Result<StepInfo> {
        let mut t = Instant::now();
        let info = self.events()?;
        lap(&mut t, &mut self.timers.events);
        let (nbins, gi, gf) = self.geometry(self.n());
        self.reserve(self.n(), nbins)?;
        {
            let b = self.bufs();
            self.ctx
                .queue
                .write_buffer(&b.status, 0, bytemuck::cast_slice(&self.status_init()));
        }
        // After events or a new state: the list and all forces (key: the completed step).
        if !self.forces_current {
            self.u.force_build = u32::from(self.needs_build);
            self.write_uniform(self.step, Some((gi, gf)));
            let mut enc = self.encoder();
            self.record_refresh(&mut enc, nbins);
            self.submit(enc);
        }
        // Steps 1–6 keyed by the new step, then the fates of the new step. After a
        // barostat rescaling the host asks for the rebuild.
        let next = self.step + 1;
        self.u.force_build = u32::from(self.needs_build);
        self.write_uniform(next, Some((gi, gf)));
        let mut enc = self.encoder();
        let (n, nc) = (self.n(), self.n_cells);
        self.dispatch(&mut enc, "kick_drift", n);
        self.dispatch(&mut enc, "decide", 1);
        self.record_build(&mut enc, nbins);
        if self.u.amp_theta > 0.0 {
            self.dispatch(&mut enc, "polarity", nc);
        }
        self.dispatch(&mut enc, "forces_all", n);
        self.dispatch(&mut enc, "kick", n);
        self.dispatch(&mut enc, "forces_diss", n);
        self.dispatch(&mut enc, "fate", nc);
        self.submit(enc);
        let s = self.read_status()?;
        // The device runs the step as one submission: no per-phase times.
        lap(&mut t, &mut self.timers.other);
        self.step = next;
        self.forces_current = true;
        self.fates = Some((next, s[buffers::S_DIE], s[buffers::S_DIV]));
        self.bbox = [
            unord(s[buffers::S_MINX]),
            unord(s[buffers::S_MINX + 1]),
            unord(s[buffers::S_MINX + 2]),
            unord(s[buffers::S_MINX + 3]),
        ];
        let disp2 = f32::from_bits(s[buffers::S_DISP]);
        let skin = self.p.skin as f32;
        if !disp2.is_finite() {
            return Err(ColonyError::BlowUp {
                step: next,
                reason: "a position or velocity became NaN or infinite".into(),
            });
        }
        if disp2 > skin * skin {
            // Rebuilt at half the skin, so more than a whole skin since the build means
            // one step moved a particle over half a skin.
            return Err(ColonyError::BlowUp {
                step: next,
                reason: format!(
                    "a particle moved {:.3}σ since the last neighbour-list build, more than the skin {}σ (forces too large for Δt = {})",
                    disp2.sqrt(),
                    self.p.skin,
                    self.p.dt
                ),
            });
        }
        Ok(info)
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
    fn device_virial(&self) -> Vec<[f64; 4]> {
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

    /// The CPU backend's force split, at this state, as a measurement helper.
    fn on_cpu<R>(&self, st: &State, f: impl FnOnce(&CpuBackend, &State) -> R) -> R {
        let mut s = st.clone();
        let mut cpu = CpuBackend::new(&self.p);
        if let Err(e) = cpu.prepare(&mut s, &self.p) {
            log::error!("{e}");
        }
        f(&cpu, &s)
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

/// Index in `st` of each particle of `s` (the same particles in another order).
fn index_map(st: &State, s: &State) -> Vec<u32> {
    let at: HashMap<u64, u32> = st
        .particles
        .id
        .iter()
        .enumerate()
        .map(|(i, &id)| (id, i as u32))
        .collect();
    s.particles.id.iter().map(|id| at[id]).collect()
}

impl Backend for GpuBackend {
    fn device(&self) -> Option<colony_core::backend::Device> {
        Some(self.ctx.adapter())
    }
    fn name(&self) -> &'static str {
        "gpu"
    }

    fn set_params(&mut self, p: &Params) {
        self.p = p.clone();
        self.set_constants(p);
        self.invalidate();
    }

    fn invalidate(&mut self) {
        self.uploaded = false;
    }

    fn prepare(&mut self, st: &mut State, _p: &Params) -> Result<()> {
        self.ensure_uploaded(st)?;
        if !self.forces_current || self.needs_build {
            self.refresh()?;
            self.download(st)?;
        }
        Ok(())
    }

    fn apply_pending(&mut self, st: &mut State, _p: &Params) -> Result<StepInfo> {
        self.ensure_uploaded(st)?;
        let info = self.events()?;
        self.refresh()?;
        self.download(st)?;
        Ok(info)
    }

    fn step(&mut self, st: &mut State, p: &Params) -> Result<StepInfo> {
        self.step_n(st, p, 1)
    }

    fn step_n(&mut self, st: &mut State, _p: &Params, n: u64) -> Result<StepInfo> {
        self.ensure_uploaded(st)?;
        let mut sum = StepInfo::default();
        for _ in 0..n {
            match self.step_device() {
                Ok(i) => {
                    sum.divisions += i.divisions;
                    sum.apoptoses += i.apoptoses;
                }
                Err(e) => {
                    // The host keeps the last state it saw; the device's is suspect.
                    self.uploaded = false;
                    return Err(e);
                }
            }
        }
        let t = Instant::now();
        self.download(st)?;
        self.timers.other += t.elapsed().as_secs_f64();
        Ok(sum)
    }

    fn prefers_chunks(&self) -> bool {
        true
    }

    fn rescale(&mut self, st: &mut State, mu: f64) {
        if !self.uploaded {
            colony_core::barostat::rescale(st, mu);
            return;
        }
        self.u.mu = mu as f32;
        self.write_uniform(self.step, None);
        let mut enc = self.encoder();
        self.dispatch(&mut enc, "rescale", self.n());
        self.submit(enc);
        self.u.mu = 1.0;
        for l in self.sim_box.l.iter_mut().flatten() {
            *l *= mu;
        }
        // The host copy as the device computes it (f32 products).
        st.sim_box = self.sim_box;
        let m = mu as f32;
        for r in &mut st.particles.pos {
            *r = [f64::from(r[0] as f32 * m), f64::from(r[1] as f32 * m)];
        }
        // The bins follow the box.
        self.needs_build = true;
    }

    fn virial(&self, st: &State, p: &Params) -> Virial {
        observe::total_virial(st, p.mass, &self.per_particle_virial(st))
    }

    fn per_particle_virial(&self, st: &State) -> Vec<[f64; 4]> {
        if self.uploaded && self.forces_current && st.particles.len() == self.n() as usize {
            self.device_virial()
        } else {
            self.on_cpu(st, |c, s| {
                let w = c.per_particle_virial(s);
                let m = index_map(st, s);
                let mut out = vec![[0.0; 4]; w.len()];
                for (k, x) in w.into_iter().enumerate() {
                    out[m[k] as usize] = x;
                }
                out
            })
        }
    }

    fn pair_terms(&self, st: &State) -> Vec<PairTerm> {
        self.on_cpu(st, |c, s| {
            let m = index_map(st, s);
            let mut t = c.pair_terms(s);
            for x in &mut t {
                x.i = m[x.i as usize];
                x.j = m[x.j as usize];
            }
            t
        })
    }

    fn particle_terms(&self, st: &State) -> Vec<ParticleTerm> {
        self.on_cpu(st, |c, s| {
            let m = index_map(st, s);
            let t = c.particle_terms(s);
            let mut out = t.clone();
            for (k, x) in t.into_iter().enumerate() {
                out[m[k] as usize] = x;
            }
            out
        })
    }

    fn potential_energy(&self, st: &State) -> f64 {
        self.on_cpu(st, |c, s| c.potential_energy(s))
    }

    fn add_particle_force(&mut self, _f: Arc<dyn ParticleForce>) {
        self.extra += 1;
        self.invalidate();
    }

    fn stats(&self) -> BackendStats {
        BackendStats {
            neighbor_builds: self.builds_seen,
            timers: self.timers,
        }
    }

    fn reset_timers(&mut self) {
        self.timers = Timers::default();
    }
}
