//! Device storage: two sets of particle and cell arrays (permutations and events write
//! the other set, then the sets swap), the neighbour search and scan buffers, and the
//! bind groups over them. Everything is allocated with room to grow and reallocated
//! (contents copied) when a colony outgrows it.

use crate::context::{Ctx, Rec};
use crate::layout::host_device_struct;

host_device_struct! {
    /// The uniform of colony.wgsl (`Params`; its WGSL is generated from this list).
    pub(crate) struct Uniform as "Params" {
        n: u32, nc: u32, key_lo: u32, key_hi: u32,
        seed: u32, per_x: u32, per_y: u32, nbx: u32,
        nby: u32, cap: u32, division: u32, redraw: u32,
        next_pid: u32, next_cid: u32, nkeep: u32, force_build: u32,
        lx: f32, ly: f32, ox: f32, oy: f32,
        inv_bx: f32, inv_by: f32, rlist2: f32, eps: f32,
        sigma_bar: f32, rpp2: f32, inv_rpp: f32, gamma_t: f32,
        gamma_c: f32, gamma_b: f32, amp_t: f32, amp_c: f32,
        amp_b: f32, g: f32, f_mot: f32, h: f32,
        dt: f32, amp_theta: f32, p_apo: f32, rc2: f32,
        r_d: f32, mu: f32, birth_lo: u32, birth_hi: u32,
        skin2: f32,
        /// R_ELJ².
        relj2: f32,
        // A uniform is a multiple of 16 bytes.
        pad2: u32, pad3: u32,
    }
}

host_device_struct! {
    /// A cell on the device (`Cell` of colony.wgsl).
    pub(crate) struct DevCell as "Cell" {
        cid: u32, generation: u32, birth_lo: u32, birth_hi: u32,
        parent_lo: u32, parent_hi: u32, theta: f32, pad: u32,
    }
}

/// Slots of the status buffer.
pub(crate) const S_DISP: usize = 0;
pub(crate) const S_MINX: usize = 1;
pub(crate) const S_DIE: usize = 5;
pub(crate) const S_DIV: usize = 6;
pub(crate) const S_NTOT: usize = 7;
pub(crate) const S_BUILDS: usize = 9;
pub(crate) const STATUS_WORDS: usize = 10;
/// Words of `decide`'s indirect arguments: 11 size classes of (x, y, z).
pub(crate) const DARGS: u64 = 33;
/// Most items of one scan: `decide` writes three levels of 256.
pub(crate) const SCAN_MAX: u32 = 256 * 256 * 256;

/// One set of the arrays that permutations rewrite.
pub(crate) struct Set {
    pub pv: wgpu::Buffer,
    pub f: wgpu::Buffer,
    pub pid: wgpu::Buffer,
    pub cell: wgpu::Buffer,
}

/// A prefix sum over the first `n` words of a buffer, level by level.
pub(crate) struct Scan {
    levels: Vec<(wgpu::Buffer, wgpu::Buffer, wgpu::BindGroup)>,
}

impl Scan {
    fn new(ctx: &Ctx, target: &wgpu::Buffer, cap: u64) -> Scan {
        let mut levels = Vec::new();
        let mut n = cap.max(1);
        let mut data = target.clone();
        loop {
            let blocks = n.div_ceil(256);
            let sums = ctx.storage("scan sums", 4 * blocks);
            let u = ctx.uniform("scan n", 16);
            let bg = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scan"),
                layout: &ctx.scan_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: u.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: data.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: sums.as_entire_binding(),
                    },
                ],
            });
            levels.push((u, sums.clone(), bg));
            if blocks == 1 {
                break;
            }
            data = sums;
            n = blocks;
        }
        Scan { levels }
    }

    /// [`Scan::record`] with the workgroup counts of each level read from `args` at
    /// `offset` (three levels at most, each 12 bytes; zero workgroups when not building).
    pub fn record_indirect(
        &self,
        ctx: &Ctx,
        rec: &mut Rec,
        n: u32,
        args: &wgpu::Buffer,
        offset: u64,
    ) {
        self.record_with(ctx, rec, n, |pass, l, _| {
            pass.dispatch_workgroups_indirect(args, offset + 12 * l as u64)
        });
    }

    /// Records an exclusive scan of the first `n` words (n within the capacity).
    pub fn record(&self, ctx: &Ctx, rec: &mut Rec, n: u32) {
        self.record_with(ctx, rec, n, |pass, _, m| {
            pass.dispatch_workgroups(m.div_ceil(256), 1, 1)
        });
    }

    /// Writes each level's length, then the block scans up and the additions down;
    /// `go(pass, level, length)` dispatches one level.
    fn record_with(
        &self,
        ctx: &Ctx,
        rec: &mut Rec,
        n: u32,
        go: impl Fn(&mut wgpu::ComputePass<'static>, usize, u32),
    ) {
        let mut ns = Vec::new();
        let mut m = n.max(1);
        for (u, _, _) in &self.levels {
            ctx.queue
                .write_buffer(u, 0, bytemuck::cast_slice(&[m, 0u32, 0, 0]));
            ns.push(m);
            if m <= 256 {
                break;
            }
            m = m.div_ceil(256);
        }
        let pass = rec.pass();
        for (l, &m) in ns.iter().enumerate() {
            pass.set_pipeline(&ctx.scan_block);
            pass.set_bind_group(0, &self.levels[l].2, &[]);
            go(pass, l, m);
        }
        for l in (0..ns.len().saturating_sub(1)).rev() {
            pass.set_pipeline(&ctx.scan_add);
            pass.set_bind_group(0, &self.levels[l].2, &[]);
            go(pass, l, ns[l]);
        }
    }
}

pub(crate) struct Buffers {
    /// Particles and cells the arrays hold room for.
    pub n_cap: u32,
    pub c_cap: u32,
    pub bins_cap: u32,
    pub nl_cap: u32,
    pub uniform: wgpu::Buffer,
    pub sets: [Set; 2],
    pub wv: wgpu::Buffer,
    pub ref_pos: wgpu::Buffer,
    pub nl: wgpu::Buffer,
    pub ncount: wgpu::Buffer,
    #[allow(dead_code)] // reached through the bind groups only
    pub bin_of: wgpu::Buffer,
    #[allow(dead_code)] // reached through the bind groups only
    pub bcount: wgpu::Buffer,
    #[allow(dead_code)] // reached through the bind groups only
    pub bstart: wgpu::Buffer,
    pub order: wgpu::Buffer,
    pub keep_off: wgpu::Buffer,
    pub div_off: wgpu::Buffer,
    pub status: wgpu::Buffer,
    pub flags: wgpu::Buffer,
    #[allow(dead_code)] // reached through the bind groups only
    pub ncnt: wgpu::Buffer,
    /// Workgroup counts of the build kernels, written by `decide`, and their copy
    /// that the indirect dispatches read.
    pub dargs: wgpu::Buffer,
    pub dind: wgpu::Buffer,
    /// Bind groups with set 0 or set 1 current.
    pub groups: [wgpu::BindGroup; 2],
    pub scan_bins: Scan,
    pub scan_nl: Scan,
    pub scan_keep: Scan,
    pub scan_div: Scan,
}

/// Neighbour-list entries reserved per particle (the average is about 40 at the
/// default R_PP + skin and the densest tissues; the list is stored compactly).
pub(crate) const NL_PER_PARTICLE: u32 = 96;

impl Buffers {
    pub fn new(ctx: &Ctx, n_cap: u32, bins_cap: u32) -> Buffers {
        let n_cap = n_cap.max(64).next_multiple_of(64);
        let c_cap = n_cap / 2;
        // One binding may not exceed the device's limit: the list is the largest.
        let max_words = (ctx.limits.max_storage_buffer_binding_size / 4).min(u64::from(u32::MAX));
        let nl_cap = (u64::from(n_cap) * u64::from(NL_PER_PARTICLE)).min(max_words) as u32;
        let bins_cap = bins_cap.max(64);
        let n = u64::from(n_cap);
        let c = u64::from(c_cap);
        let set = |k: usize| Set {
            pv: ctx.storage(&format!("pv{k}"), 16 * n),
            f: ctx.storage(&format!("f{k}"), 16 * n),
            pid: ctx.storage(&format!("pid{k}"), 4 * n),
            cell: ctx.storage(&format!("cell{k}"), 32 * c),
        };
        let sets = [set(0), set(1)];
        let uniform = ctx.uniform("params", std::mem::size_of::<Uniform>() as u64);
        let wv = ctx.storage("virial", 16 * n);
        let ref_pos = ctx.storage("ref_pos", 8 * n);
        let nl = ctx.storage("nlist", 4 * u64::from(nl_cap));
        let ncount = ctx.storage("ncount", 4 * (n + 1));
        let bin_of = ctx.storage("bin_of", 4 * n);
        let bcount = ctx.storage("bcount", 4 * (u64::from(bins_cap) + 1));
        let bstart = ctx.storage("bstart", 4 * (u64::from(bins_cap) + 1));
        // `order` also carries the probe's 4 words per item.
        let order = ctx.storage("order", 16 * n);
        let keep_off = ctx.storage("keep_off", 4 * c);
        let div_off = ctx.storage("div_off", 4 * c);
        let status = ctx.storage("status", 4 * STATUS_WORDS as u64);
        let flags = ctx.storage("flags", 4 * c);
        let ncnt = ctx.storage("ncnt", 4 * (n + 1));
        let dargs = ctx.storage("dispatch args", 4 * DARGS);
        let dind = ctx.indirect("indirect args", 4 * DARGS);
        let group = |cur: usize| {
            let (s, d) = (&sets[cur], &sets[1 - cur]);
            let bufs: [&wgpu::Buffer; 23] = [
                &uniform, &s.pv, &s.f, &s.pid, &s.cell, &d.pv, &d.f, &d.pid, &d.cell, &wv,
                &ref_pos, &nl, &ncount, &bin_of, &bcount, &bstart, &order, &keep_off, &div_off,
                &status, &flags, &ncnt, &dargs,
            ];
            let entries: Vec<wgpu::BindGroupEntry> = bufs
                .iter()
                .enumerate()
                .map(|(b, buf)| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: buf.as_entire_binding(),
                })
                .collect();
            ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("colony"),
                layout: &ctx.layout,
                entries: &entries,
            })
        };
        let groups = [group(0), group(1)];
        let scan_bins = Scan::new(ctx, &bstart, u64::from(bins_cap) + 1);
        let scan_nl = Scan::new(ctx, &ncnt, n + 1);
        let scan_keep = Scan::new(ctx, &keep_off, c);
        let scan_div = Scan::new(ctx, &div_off, c);
        Buffers {
            n_cap,
            c_cap,
            bins_cap,
            nl_cap,
            uniform,
            sets,
            wv,
            ref_pos,
            nl,
            ncount,
            bin_of,
            bcount,
            bstart,
            order,
            keep_off,
            div_off,
            status,
            flags,
            ncnt,
            dargs,
            dind,
            groups,
            scan_bins,
            scan_nl,
            scan_keep,
            scan_div,
        }
    }

    /// A larger copy: the current set, reference positions, virial, neighbour list and
    /// pending fates carried over.
    pub fn grown(&self, ctx: &Ctx, cur: usize, n: u32, bins: u32) -> Buffers {
        let nb = Buffers::new(
            ctx,
            n.max(self.n_cap).saturating_mul(3) / 2,
            bins.max(self.bins_cap).saturating_mul(3) / 2,
        );
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let (s, d) = (&self.sets[cur], &nb.sets[cur]);
        let n = u64::from(self.n_cap);
        enc.copy_buffer_to_buffer(&s.pv, 0, &d.pv, 0, 16 * n);
        enc.copy_buffer_to_buffer(&s.f, 0, &d.f, 0, 16 * n);
        enc.copy_buffer_to_buffer(&s.pid, 0, &d.pid, 0, 4 * n);
        enc.copy_buffer_to_buffer(&s.cell, 0, &d.cell, 0, 32 * u64::from(self.c_cap));
        enc.copy_buffer_to_buffer(&self.wv, 0, &nb.wv, 0, 16 * n);
        enc.copy_buffer_to_buffer(&self.ref_pos, 0, &nb.ref_pos, 0, 8 * n);
        enc.copy_buffer_to_buffer(&self.status, 0, &nb.status, 0, 4 * STATUS_WORDS as u64);
        // The neighbour list too: growing must not change when the list is rebuilt (a
        // restart, which allocates afresh, would otherwise take another path).
        enc.copy_buffer_to_buffer(&self.nl, 0, &nb.nl, 0, 4 * u64::from(self.nl_cap));
        enc.copy_buffer_to_buffer(&self.ncount, 0, &nb.ncount, 0, 4 * (n + 1));
        // And the fates decided for the next events (a colony grows at its events).
        let c = 4 * u64::from(self.c_cap);
        enc.copy_buffer_to_buffer(&self.flags, 0, &nb.flags, 0, c);
        enc.copy_buffer_to_buffer(&self.keep_off, 0, &nb.keep_off, 0, c);
        enc.copy_buffer_to_buffer(&self.div_off, 0, &nb.div_off, 0, c);
        ctx.queue.submit([enc.finish()]);
        nb
    }
}
