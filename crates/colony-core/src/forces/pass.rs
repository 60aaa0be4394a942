//! The force passes of DPD-VV: all forces at new positions (step 3), the dissipative
//! ones with new velocities (step 5), and after events only those of the particles the
//! events touched. The within-cell pair and the per-particle terms are done here for
//! every pass; pairs between cells by the per-pair loop below or the batched driver.

use super::{ForceBuffers, Kernel, PairView, ParticleCtx, Shared, batch, growth};
use super::{Isa, motility, substrate};
use crate::neighbor::{LIGHT_BLOCK, NeighborList, for_each_group_in, for_each_stripe_in};
use crate::rng::{self, Purpose};
use crate::state::State;
use crate::team::for_blocks;
use crate::{PAR_MIN, PAR_MIN_LIGHT};

/// Which parts to (re)compute: step 3 of DPD-VV computes all, step 5 only dissipative;
/// after events, `Dirty` recomputes all forces of the particles the events touched.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Pass {
    All,
    Dissipative,
    Dirty,
}

/// Within-cell pair (growth, dissipative, random), no cutoff: the force on a.
/// `xi` draws the pair's number (only with `all`).
#[inline(always)]
pub(super) fn cell_pair(
    k: &Kernel,
    v: &PairView,
    a: usize,
    b: usize,
    all: bool,
    xi: impl FnOnce() -> f64,
) -> ([f64; 2], [f64; 2]) {
    let (pos, vel) = (v.pos, v.vel);
    let dr =
        v.bx.min_image([pos[a][0] - pos[b][0], pos[a][1] - pos[b][1]]);
    let (_, e) = growth::axis(dr);
    let dv = [vel[a][0] - vel[b][0], vel[a][1] - vel[b][1]];
    let fdm = growth::dissipative(k, e, dv);
    let cr = if all {
        let f = growth::growth_random(k, growth::random(k, xi()));
        [f * e[0], f * e[1]]
    } else {
        [0.0; 2]
    };
    (cr, [fdm * e[0], fdm * e[1]])
}

/// Per-particle terms of particle i of cell c: its share of the cell pair, substrate
/// friction and (with `all`) substrate noise from `xi`, motility and added terms.
/// Returns (F^CR, F^D).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn own_terms(
    k: &Kernel,
    v: &PairView,
    i: usize,
    sign: f64,
    cell: ([f64; 2], [f64; 2], [f64; 2]),
    all: bool,
    xi: impl FnOnce() -> [f64; 2],
    extra: impl FnOnce() -> ParticleCtx,
) -> ([f64; 2], [f64; 2]) {
    let (cell_cr, cell_d, cell_p) = cell;
    let fb = substrate::friction(k, v.vel[i]);
    let d = [sign * cell_d[0] + fb[0], sign * cell_d[1] + fb[1]];
    let mut f = [0.0; 2];
    if all {
        f = [sign * cell_cr[0], sign * cell_cr[1]];
        if substrate::has_noise(k) {
            let n = substrate::noise(k, xi());
            f[0] += n[0];
            f[1] += n[1];
        }
        let m = motility::force(k, cell_p);
        f[0] += m[0];
        f[1] += m[1];
        if !k.extra.is_empty() {
            let ctx = extra();
            for t in &k.extra {
                let x = t.force(&ctx);
                f[0] += x[0];
                f[1] += x[1];
            }
        }
    }
    (f, d)
}

/// Computes per-particle forces `f_cr` (not in `Pass::Dissipative`) and `f_d`, random
/// numbers keyed by `key_step`. Per particle the terms are summed in a fixed order: own
/// terms, then pairs stripe by stripe.
pub(crate) fn compute(
    state: &mut State,
    nl: &mut NeighborList,
    buf: &mut ForceBuffers,
    k: &Kernel,
    key_step: u64,
    pass: Pass,
) {
    // `all`: conservative and random parts too; `dirty`: only particles events touched.
    let all = pass != Pass::Dissipative;
    let only_dirty = pass == Pass::Dirty;
    let nc = state.cells.len();
    let n_particles = state.particles.len();
    buf.cell_cr.resize(nc, [0.0; 2]);
    buf.cell_d.resize(nc, [0.0; 2]);
    buf.cell_p.resize(nc, [0.0; 2]);
    let parts = &mut state.particles;
    let view = PairView {
        pos: &parts.pos,
        vel: &parts.vel,
        ids: &parts.id,
        bx: &state.sim_box,
    };
    let cells = &state.cells;
    let cell_of = &parts.cell;
    let dirty = &nl.dirty;
    let (f_cr, f_d) = (&mut parts.f_cr, &mut parts.f_d);
    let sign = |i: usize, c: usize| if cells.a[c] as usize == i { 1.0 } else { -1.0 };
    // The full pass of a batched kernel seeds the random streams a block at a time;
    // the reference and the dirty pass draw them one by one (the same numbers).
    let batched = pass == Pass::All && k.isa != Isa::Reference;
    let ids = view.ids;
    // Cells are renumbered by events, so their buffers are redone in every pass (in a
    // dirty pass, those of the cells it will read).
    let team = buf.team.get(n_particles);
    let (scr, sd, sp) = (
        Shared::new(&mut buf.cell_cr),
        Shared::new(&mut buf.cell_d),
        Shared::new(&mut buf.cell_p),
    );
    for_blocks(team, nc, batch::B, PAR_MIN, |c0, len| {
        // SAFETY: blocks are disjoint and in bounds (for_blocks).
        let (cr, d, p) = unsafe { (scr.slice(c0, len), sd.slice(c0, len), sp.slice(c0, len)) };
        let ends = |c: usize| (cells.a[c] as usize, cells.b[c] as usize);
        let st = batched.then(|| {
            let mut index = [0u64; super::STREAM_BLOCK];
            for (l, x) in index.iter_mut().enumerate().take(cr.len()) {
                let (a, b) = ends(c0 + l);
                *x = rng::pair_index(ids[a], ids[b]);
            }
            super::streams(k.seed, key_step, Purpose::CellNoise, &index)
        });
        for l in 0..cr.len() {
            let c = c0 + l;
            let (a, b) = ends(c);
            if only_dirty && !dirty[a] && !dirty[b] {
                // Read only for dirty particles until the next full pass.
                continue;
            }
            let (fcr, fd) = cell_pair(k, &view, a, b, all, || match &st {
                Some(st) => st.lane(l).normal(),
                None => {
                    rng::pair_normal_purpose(k.seed, key_step, Purpose::CellNoise, ids[a], ids[b])
                }
            });
            d[l] = fd;
            if all {
                cr[l] = fcr;
                p[l] = motility::polarity(k, cells.theta[c]);
            }
        }
    });
    // Own terms of each particle: its cell pair, substrate friction and noise, motility.
    let (cell_cr, cell_d, cell_p) = (&buf.cell_cr, &buf.cell_d, &buf.cell_p);
    let (pcr, pd) = (Shared::new(f_cr), Shared::new(f_d));
    if batched {
        buf.f4.resize(n_particles, [0.0; 4]);
    }
    let p4 = Shared::new(&mut buf.f4);
    for_blocks(team, n_particles, batch::B, PAR_MIN, |i0, len| {
        // SAFETY: as above.
        let (cr, d) = unsafe { (pcr.slice(i0, len), pd.slice(i0, len)) };
        let st = batched.then(|| {
            let mut index = [0u64; super::STREAM_BLOCK];
            index[..cr.len()].copy_from_slice(&ids[i0..i0 + cr.len()]);
            super::streams(k.seed, key_step, Purpose::SubstrateNoise, &index)
        });
        for l in 0..cr.len() {
            let i = i0 + l;
            if only_dirty && !dirty[i] {
                continue;
            }
            let c = cell_of[i] as usize;
            let cell = (cell_cr[c], cell_d[c], cell_p[c]);
            let (fcr, fd) = own_terms(
                k,
                &view,
                i,
                sign(i, c),
                cell,
                all,
                || match &st {
                    Some(st) => st.lane(l).normal2(),
                    None => rng::particle_normal2(k.seed, key_step, ids[i]),
                },
                || ParticleCtx {
                    id: ids[i],
                    pos: view.pos[i],
                    theta: cells.theta[c],
                    step: key_step,
                },
            );
            if batched {
                // SAFETY: as above (i is in this block).
                unsafe { *p4.at(i) = [fcr[0], fcr[1], fd[0], fd[1]] };
            } else {
                d[l] = fd;
                if all {
                    cr[l] = fcr;
                }
            }
        }
    });
    // Pairs between cells, Newton's third law through the striped loop; the force on i
    // is summed in registers, pair by pair in list order.
    let independent = nl.independent();
    // A dirty pass visits only the stripes that can hold pairs of dirty particles.
    let mask = only_dirty
        .then(|| nl.stripes_of((0..nl.dirty.len() as u32).filter(|&i| nl.dirty[i as usize])));
    let (stripes, pair_e, dirty) = (&nl.stripes, &mut nl.pair_e, &nl.dirty);
    // Only a full pass leaves every pair's F^C + F^R; a dirty one changes some of them.
    let keep = pass == Pass::All && buf.keep_pair_cr;
    buf.pair_cr_fresh &= !all;
    if keep {
        buf.pair_cr.resize_with(stripes.len(), Vec::new);
        for (c, st) in buf.pair_cr.iter_mut().zip(stripes) {
            c.resize(st.len(), [0.0; 2]);
        }
    }
    let pc = Shared::new(&mut buf.pair_cr);
    if all {
        pair_e.resize_with(stripes.len(), Vec::new);
        for (e, st) in pair_e.iter_mut().zip(stripes) {
            e.resize(st.len(), [0.0; 2]);
        }
        let pe = Shared::new(pair_e);
        if !only_dirty && k.isa != Isa::Reference {
            for_each_stripe_in(team, stripes, independent, None, |s| {
                // SAFETY: a stripe is processed by one task at a time, and stripes
                // running together share no particle (for_each_stripe).
                unsafe {
                    let out = batch::StripeOut {
                        f: p4,
                        pair_e: pe.at(s),
                    };
                    let kept = keep.then(|| pc.at(s).as_mut_slice());
                    batch::stripe_all(k.isa, k, &view, &stripes[s], key_step, out, kept);
                }
            });
            let f4 = &buf.f4;
            for_blocks(team, n_particles, LIGHT_BLOCK, PAR_MIN_LIGHT, |i0, len| {
                // SAFETY: blocks are disjoint and in bounds (for_blocks).
                let (cr, d) = unsafe { (pcr.slice(i0, len), pd.slice(i0, len)) };
                for (l, (cr, d)) in cr.iter_mut().zip(d).enumerate() {
                    let f = f4[i0 + l];
                    (*cr, *d) = ([f[0], f[1]], [f[2], f[3]]);
                }
            });
            buf.pair_cr_fresh = keep;
            return;
        }
        // With `only_dirty`, a pair adds to its dirty ends only: the other end's force
        // already holds this unchanged pair (it would be dirty if the pair were new).
        let write = |i: usize| !only_dirty || dirty[i];
        for_each_group_in(
            team.filter(|_| !only_dirty),
            stripes,
            independent,
            mask.as_deref(),
            |i, js, stripe, off| {
                let (mut ci, mut di) = ([0.0; 2], [0.0; 2]);
                let wi = write(i);
                // SAFETY: a stripe is processed by one task at a time.
                let pe_s = unsafe { pe.at(stripe) };
                let mut pc_s = keep.then(|| unsafe { pc.at(stripe) });
                for (o, p) in js.iter().enumerate() {
                    let j = p[1] as usize;
                    let wj = write(j);
                    if !wi && !wj {
                        continue;
                    }
                    let slot = &mut pe_s[off + o];
                    let pf = k.pair(&view, i, j, key_step);
                    if let Some(c) = pc_s.as_mut() {
                        c[off + o] = pf.as_ref().map_or([0.0; 2], |f| f.cr);
                    }
                    match pf {
                        Some(pf) => {
                            *slot = pf.q;
                            di[0] += pf.d[0];
                            di[1] += pf.d[1];
                            ci[0] += pf.cr[0];
                            ci[1] += pf.cr[1];
                            if wj {
                                // SAFETY: for_each_group never runs two groups sharing a particle.
                                unsafe {
                                    let dj = pd.at(j);
                                    dj[0] -= pf.d[0];
                                    dj[1] -= pf.d[1];
                                    let cj = pcr.at(j);
                                    cj[0] -= pf.cr[0];
                                    cj[1] -= pf.cr[1];
                                }
                            }
                        }
                        None => *slot = [0.0; 2],
                    }
                }
                if wi {
                    // SAFETY: as above; i belongs to this group only.
                    unsafe {
                        let d = pd.at(i);
                        d[0] += di[0];
                        d[1] += di[1];
                        let c = pcr.at(i);
                        c[0] += ci[0];
                        c[1] += ci[1];
                    }
                }
            },
        );
        buf.pair_cr_fresh = keep;
    } else {
        let pe = &*pair_e;
        for_each_stripe_in(team, stripes, independent, None, |s| {
            assert_eq!(pe[s].len(), stripes[s].len());
            // SAFETY: as the full pass above; the pair cache is aligned with the list.
            unsafe { batch::stripe_dissipative(view.vel, &stripes[s], &pe[s], pd) };
        });
    }
}
