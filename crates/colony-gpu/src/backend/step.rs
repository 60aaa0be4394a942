//! Recording and submitting the step's kernels: the neighbour search, the force
//! passes, the events and the status read after each submission.

use super::GpuBackend;
use super::transfer::words;
use crate::buffers;
use crate::context::Rec;
use colony_core::events::StepInfo;
use colony_core::{ColonyError, Result};
use std::time::Instant;

const WG: u32 = 64;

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

impl GpuBackend {
    /// Writes the uniform for key `key` and the current sizes.
    pub(super) fn write_uniform(&mut self, key: u64, geo: Option<([u32; 4], [f32; 6])>) {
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

    pub(super) fn dispatch(&self, rec: &mut Rec, kernel: &str, items: u32) {
        if items == 0 {
            return;
        }
        let pass = rec.pass();
        pass.set_pipeline(self.pipeline(kernel));
        pass.set_bind_group(0, &self.bufs().groups[self.cur], &[]);
        pass.dispatch_workgroups(items.div_ceil(WG), 1, 1);
    }

    /// A build kernel, dispatched with the workgroup count `decide` wrote at `args`
    /// (zero when the list is not rebuilt).
    pub(super) fn dispatch_if(&self, rec: &mut Rec, kernel: &str, args: u64) {
        let b = self.bufs();
        let pass = rec.pass();
        pass.set_pipeline(self.pipeline(kernel));
        pass.set_bind_group(0, &b.groups[self.cur], &[]);
        pass.dispatch_workgroups_indirect(&b.dind, args);
    }

    pub(super) fn encoder(&self) -> Rec {
        Rec::new(&self.ctx)
    }

    pub(super) fn submit(&self, rec: Rec) {
        self.ctx.queue.submit([rec.finish()]);
    }

    /// Makes room for `n` particles and the bins of the current geometry.
    pub(super) fn reserve(&mut self, n: u32, bins: u32) -> Result<()> {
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
    pub(super) fn record_build(&mut self, enc: &mut Rec, nbins: u32) {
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

    /// Resets the status words the next submission fills. The list's length carries
    /// over: a step without a rebuild keeps its list.
    fn reset_status(&self) {
        let init: [u32; buffers::STATUS_WORDS] =
            [0, u32::MAX, u32::MAX, 0, 0, 0, 0, self.nl_len, 0, 0];
        let b = self.bufs();
        self.ctx
            .queue
            .write_buffer(&b.status, 0, bytemuck::cast_slice(&init));
    }

    pub(super) fn read_status(&mut self) -> Result<[u32; buffers::STATUS_WORDS]> {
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
    pub(super) fn fates_of_step(&mut self) -> Result<(u32, u32)> {
        if let Some((s, die, div)) = self.fates
            && s == self.step
        {
            return Ok((die, div));
        }
        self.write_uniform(self.step, None);
        self.reset_status();
        let mut enc = self.encoder();
        self.dispatch(&mut enc, "fate", self.n_cells);
        self.submit(enc);
        let s = self.read_status()?;
        let r = (s[buffers::S_DIE], s[buffers::S_DIV]);
        self.fates = Some((self.step, r.0, r.1));
        Ok(r)
    }

    /// Applies the pending events of the completed step on the device.
    pub(super) fn events(&mut self) -> Result<StepInfo> {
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
    pub(super) fn record_refresh(&mut self, enc: &mut Rec, nbins: u32) {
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
    pub(super) fn refresh(&mut self) -> Result<()> {
        if self.forces_current && !self.needs_build {
            return Ok(());
        }
        let (nbins, gi, gf) = self.geometry(self.n());
        self.reserve(self.n(), nbins)?;
        self.u.force_build = u32::from(self.needs_build);
        self.write_uniform(self.step, Some((gi, gf)));
        self.reset_status();
        let mut enc = self.encoder();
        self.record_refresh(&mut enc, nbins);
        self.submit(enc);
        self.read_status()?;
        Ok(())
    }

    /// One step on the device, the host state untouched, with one wait for the device
    /// (at the end: event counts, displacement, bounding box). The bins are sized from
    /// the bounding box of the step before (particles beyond it share the edge bins,
    /// which keeps the search complete), and the rebuild is decided on the device.
    pub(super) fn step_device(&mut self) -> Result<StepInfo> {
        let mut t = Instant::now();
        let info = self.events()?;
        lap(&mut t, &mut self.timers.events);
        let (nbins, gi, gf) = self.geometry(self.n());
        self.reserve(self.n(), nbins)?;
        self.reset_status();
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
}
