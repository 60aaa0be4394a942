// The model's step on the device, in f32 (positions, velocities, forces, virial);
// integer ids, counts and random counters in u32. Particle i belongs to cell i >> 1
// (slot i & 1: 0 holds the smaller id), so a cell needs no index arrays. No
// floating-point atomics: each particle gathers its own terms in a fixed order, and
// the integer reductions (maximum, counts) do not depend on scheduling. No integer `%`
// (reported to miscompile on one driver): bins wrap by one addition or subtraction.

// `Params` (the uniform) and `Cell` are generated from colony-gpu/src/buffers.rs and put
// in front of this file (layout.rs).

@group(0) @binding(0) var<uniform> P: Params;
// Current arrays (src) and the other set (dst) that permutations and events fill.
@group(0) @binding(1) var<storage, read_write> pv: array<vec4<f32>>;     // pos.xy, vel.zw
@group(0) @binding(2) var<storage, read_write> f: array<vec4<f32>>;      // F^C+F^R .xy, F^D .zw
@group(0) @binding(3) var<storage, read_write> pid: array<u32>;
@group(0) @binding(4) var<storage, read_write> cell: array<Cell>;
@group(0) @binding(5) var<storage, read_write> pv2: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> f2: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> pid2: array<u32>;
@group(0) @binding(8) var<storage, read_write> cell2: array<Cell>;
@group(0) @binding(9) var<storage, read_write> wv: array<vec4<f32>>;     // ½ Σ r ⊗ F: xx xy yx yy
@group(0) @binding(10) var<storage, read_write> ref_pos: array<vec2<f32>>;
@group(0) @binding(11) var<storage, read_write> nl: array<u32>;
@group(0) @binding(12) var<storage, read_write> ncount: array<u32>;
@group(0) @binding(13) var<storage, read_write> bin_of: array<u32>;
@group(0) @binding(14) var<storage, read_write> bcount: array<atomic<u32>>;
@group(0) @binding(15) var<storage, read_write> bstart: array<u32>;
@group(0) @binding(16) var<storage, read_write> order: array<u32>;
@group(0) @binding(17) var<storage, read_write> keep_off: array<u32>;
@group(0) @binding(18) var<storage, read_write> div_off: array<u32>;
@group(0) @binding(19) var<storage, read_write> status: array<atomic<u32>>;
@group(0) @binding(20) var<storage, read_write> flags: array<u32>;
@group(0) @binding(21) var<storage, read_write> ncnt: array<u32>;     // neighbour counts, scanned
// Workgroup counts of the build kernels (indirect dispatch): zero when not rebuilding.
@group(0) @binding(22) var<storage, read_write> dargs: array<u32>;

// status slots
const S_DISP: u32 = 0u;   // max |r - r_ref|², f32 bits (inf for NaN)
const S_MINX: u32 = 1u;   // bounding box, order-preserving f32 bits
const S_MINY: u32 = 2u;
const S_MAXX: u32 = 3u;
const S_MAXY: u32 = 4u;
const S_DIE: u32 = 5u;
const S_DIV: u32 = 6u;
const S_NTOT: u32 = 7u;   // neighbour-list entries (copied from the scan's total)
const S_BUILD: u32 = 8u;  // 1: this step rebuilds the list (decided on the device)
const S_BUILDS: u32 = 9u; // rebuilds since the status was reset

const TAU: f32 = 6.283185307179586;

// Purposes of random numbers (the counter's last word), as on the CPU.
const PAIR_NOISE: u32 = 1u;
const CELL_NOISE: u32 = 2u;
const SUBSTRATE_NOISE: u32 = 3u;
const POLARITY: u32 = 4u;
const APOPTOSIS: u32 = 5u;
const DIVISION: u32 = 6u;

// ---- Philox4x32-10 (Salmon et al. 2011), keyed by (seed, "coln"), counter (ids, step, purpose).

fn mulhilo(a: u32, b: u32) -> vec2<u32> {
    // 32x32 -> 64 bits from 16-bit halves (WGSL has no 64-bit integers).
    let a0 = a & 0xffffu; let a1 = a >> 16u;
    let b0 = b & 0xffffu; let b1 = b >> 16u;
    let t0 = a0 * b0;
    let t1 = a1 * b0 + (t0 >> 16u);
    let t2 = a0 * b1 + (t1 & 0xffffu);
    let hi = a1 * b1 + (t1 >> 16u) + (t2 >> 16u);
    return vec2<u32>(hi, a * b);
}

fn philox(c_in: vec4<u32>, k_in: vec2<u32>) -> vec4<u32> {
    var c = c_in;
    var k = k_in;
    for (var r = 0u; r < 10u; r = r + 1u) {
        let p0 = mulhilo(0xD2511F53u, c.x);
        let p1 = mulhilo(0xCD9E8D57u, c.z);
        c = vec4<u32>(p1.x ^ c.y ^ k.x, p1.y, p0.x ^ c.w ^ k.y, p0.y);
        k = k + vec2<u32>(0x9E3779B9u, 0xBB67AE85u);
    }
    return c;
}

fn draw(i0: u32, i1: u32, purpose: u32) -> vec4<u32> {
    return philox(vec4<u32>(i0, i1, P.key_lo, (P.key_hi << 8u) | purpose), vec2<u32>(P.seed, 0x636f6c6eu));
}

// Uniform in [0, 1) and (0, 1] from the top 24 bits.
fn unit(x: u32) -> f32 { return f32(x >> 8u) * 5.9604645e-8; }
fn unit_open(x: u32) -> f32 { return (f32(x >> 8u) + 1.0) * 5.9604645e-8; }

// Two N(0,1) by Box-Muller.
fn normal2(x: vec4<u32>) -> vec2<f32> {
    let r = sqrt(-2.0 * log(unit_open(x.x)));
    let t = TAU * unit(x.y);
    return vec2<f32>(r * cos(t), r * sin(t));
}

// ---- geometry

fn min_image(d_in: vec2<f32>) -> vec2<f32> {
    var d = d_in;
    if (P.per_x != 0u) { d.x = d.x - P.lx * round(d.x / P.lx); }
    if (P.per_y != 0u) { d.y = d.y - P.ly * round(d.y / P.ly); }
    return d;
}

fn wrap(r_in: vec2<f32>) -> vec2<f32> {
    var r = r_in;
    if (P.per_x != 0u) { r.x = r.x - P.lx * floor(r.x / P.lx + 0.5); }
    if (P.per_y != 0u) { r.y = r.y - P.ly * floor(r.y / P.ly + 0.5); }
    return r;
}

fn bin_coord(x: f32, o: f32, inv_b: f32, nb: u32) -> u32 {
    // Clamped: out-of-grid particles share the edge bins, which keeps every pair
    // within one bin of each other (clamping is monotone).
    let b = i32(floor((x - o) * inv_b));
    return u32(clamp(b, 0, i32(nb) - 1));
}

fn bin_index(r: vec2<f32>) -> u32 {
    return bin_coord(r.y, P.oy, P.inv_by, P.nby) * P.nbx + bin_coord(r.x, P.ox, P.inv_bx, P.nbx);
}

// order-preserving map of f32 bits onto u32
fn ord(x: f32) -> u32 {
    let b = bitcast<u32>(x);
    return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

// ---- force laws (docs/model.md §3): each in a file beside its CPU twin in colony-core's
// src/forces/ (elj.wgsl next to elj.rs, ...), put in front of this file (layout.rs).

fn outer(r: vec2<f32>, fo: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(r.x * fo.x, r.x * fo.y, r.y * fo.x, r.y * fo.y);
}

var<workgroup> red: array<u32, 64>;
var<workgroup> red2: array<u32, 64>;
var<workgroup> red3: array<u32, 64>;
var<workgroup> red4: array<u32, 64>;
var<workgroup> red5: array<u32, 64>;

// DPD-VV steps 1-2: half kick, drift; the largest displacement since the last build and
// the bounding box.
@compute @workgroup_size(64)
fn kick_drift(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let i = gid.x;
    var d2b = 0u;
    var mnx = 0xffffffffu; var mny = 0xffffffffu; var mxx = 0u; var mxy = 0u;
    if (i < P.n) {
        var q = pv[i];
        let fi = f[i];
        let v = q.zw + P.h * (fi.xy + fi.zw);
        let r = q.xy + P.dt * v;
        pv[i] = vec4<f32>(r, v);
        let d = r - ref_pos[i];
        let d2 = dot(d, d);
        d2b = select(0x7f800000u, bitcast<u32>(d2), d2 == d2 && d2 < 3.0e38);
        mnx = ord(r.x); mny = ord(r.y); mxx = mnx; mxy = mny;
    }
    red[lid.x] = d2b; red2[lid.x] = mnx; red3[lid.x] = mny; red4[lid.x] = mxx; red5[lid.x] = mxy;
    workgroupBarrier();
    for (var s = 32u; s > 0u; s = s >> 1u) {
        if (lid.x < s) {
            red[lid.x] = max(red[lid.x], red[lid.x + s]);
            red2[lid.x] = min(red2[lid.x], red2[lid.x + s]);
            red3[lid.x] = min(red3[lid.x], red3[lid.x + s]);
            red4[lid.x] = max(red4[lid.x], red4[lid.x + s]);
            red5[lid.x] = max(red5[lid.x], red5[lid.x + s]);
        }
        workgroupBarrier();
    }
    if (lid.x == 0u) {
        atomicMax(&status[S_DISP], red[0]);
        atomicMin(&status[S_MINX], red2[0]);
        atomicMin(&status[S_MINY], red3[0]);
        atomicMax(&status[S_MAXX], red4[0]);
        atomicMax(&status[S_MAXY], red5[0]);
    }
}

// DPD-VV step 4.
@compute @workgroup_size(64)
fn kick(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) { return; }
    let q = pv[i];
    let fi = f[i];
    pv[i] = vec4<f32>(q.xy, q.zw + P.h * (fi.xy + fi.zw));
}

// Rotational diffusion of the polarity (step 6, done before the force pass as on the CPU).
@compute @workgroup_size(64)
fn polarity(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if (c >= P.nc) { return; }
    let xi = normal2(draw(cell[c].cid, 0u, POLARITY));
    cell[c].theta = motility_diffuse(cell[c].theta, xi.x, P.amp_theta);
}

// Barostat: every length scales by mu.
@compute @workgroup_size(64)
fn rescale(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) { return; }
    let q = pv[i];
    pv[i] = vec4<f32>(q.xy * P.mu, q.zw);
    ref_pos[i] = ref_pos[i] * P.mu;
}

// The within-cell pair of the cell whose first particle is a: separation, axis (along
// x for coincident particles) and the dissipative magnitude.
struct CellPair { dab: vec2<f32>, e: vec2<f32>, fdc: f32 }

fn cell_pair(a: u32) -> CellPair {
    let qa = pv[a];
    let qb = pv[a + 1u];
    let dab = min_image(qa.xy - qb.xy);
    let e = growth_axis(dab);
    return CellPair(dab, e, growth_dissipative(e, qa.zw - qb.zw, P.gamma_c));
}

// DPD-VV step 3: every force at the current positions, random numbers keyed by the
// step; W gets ½ r ⊗ (F^C + F^R).
@compute @workgroup_size(64)
fn forces_all(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) { return; }
    let c = i >> 1u;
    let a = c << 1u;
    let qi = pv[i];
    // within the cell: growth, dissipative, random; no cutoff
    let cp = cell_pair(a);
    let dab = cp.dab;
    let e = cp.e;
    let fdc = cp.fdc;
    let ida = pid[a];
    let idb = pid[a + 1u];
    let xc = normal2(draw(min(ida, idb), max(ida, idb), CELL_NOISE)).x;
    let fc = growth_growth_random(P.g, growth_random(xc, P.amp_c)) * e;
    let sgn = select(-1.0, 1.0, i == a);
    var fcr = sgn * fc;
    var fd = sgn * fdc * e + substrate_friction(qi.zw, P.gamma_b);
    var w = outer(0.5 * dab, fc);
    if (substrate_has_noise(P.amp_b)) {
        fcr = fcr + substrate_noise(normal2(draw(pid[i], 0u, SUBSTRATE_NOISE)), P.amp_b);
    }
    if (P.f_mot != 0.0) {
        let th = cell[c].theta;
        fcr = fcr + motility_force(motility_polarity(th, P.f_mot), P.f_mot);
    }
    let idi = pid[i];
    let k1 = min(ncount[i + 1u], P.cap);
    for (var k = ncount[i]; k < k1; k = k + 1u) {
        let j = nl[k];
        let qj = pv[j];
        let d = min_image(qi.xy - qj.xy);
        let r2 = dot(d, d);
        if (r2 < P.rpp2) {
            let r = sqrt(r2);
            let inv_r = 1.0 / r;
            let ep = d * inv_r;
            let wt = dpd_weight(r, P.inv_rpp);
            let idj = pid[j];
            let xi = normal2(draw(min(idi, idj), max(idi, idj), PAIR_NOISE)).x;
            let fm = dpd_conservative_random(
                dpd_conservative(r2, r, inv_r, P.relj2, P.eps, P.sigma_bar) + added_pair_force(r),
                dpd_random(wt, xi, P.amp_t),
            );
            let fp = fm * ep;
            fcr = fcr + fp;
            fd = fd + dpd_dissipative(wt, dot(ep, qi.zw - qj.zw), P.gamma_t) * ep;
            w = w + outer(0.5 * d, fp);
        }
    }
    f[i] = vec4<f32>(fcr, fd);
    wv[i] = w;
}

// DPD-VV step 5: the dissipative forces with the new velocities; W gets ½ r ⊗ F^D.
@compute @workgroup_size(64)
fn forces_diss(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) { return; }
    let a = (i >> 1u) << 1u;
    let qi = pv[i];
    let cp = cell_pair(a);
    let dab = cp.dab;
    let fdc = cp.fdc * cp.e;
    let sgn = select(-1.0, 1.0, i == a);
    var fd = sgn * fdc + substrate_friction(qi.zw, P.gamma_b);
    var w = outer(0.5 * dab, fdc);
    let k1 = min(ncount[i + 1u], P.cap);
    for (var k = ncount[i]; k < k1; k = k + 1u) {
        let j = nl[k];
        let qj = pv[j];
        let d = min_image(qi.xy - qj.xy);
        let r2 = dot(d, d);
        if (r2 < P.rpp2) {
            let r = sqrt(r2);
            let ep = d / r;
            let wt = dpd_weight(r, P.inv_rpp);
            let fp = dpd_dissipative(wt, dot(ep, qi.zw - qj.zw), P.gamma_t) * ep;
            fd = fd + fp;
            w = w + outer(0.5 * d, fp);
        }
    }
    let fi = f[i];
    f[i] = vec4<f32>(fi.xy, fd);
    wv[i] = wv[i] + w;
}

// ---- neighbour search: cells sorted in space by counting sort, then particles binned.

// Whether to rebuild: a particle moved half the skin since the last build, or the host
// asks (after events, a new state or a rescaling). The build kernels below do nothing
// otherwise, and gather copies in place, so the host need not wait for the drift.
@compute @workgroup_size(1)
fn decide() {
    let d2 = bitcast<f32>(atomicLoad(&status[S_DISP]));
    let b = select(0u, 1u, P.force_build != 0u || !(d2 <= 0.25 * P.skin2));
    atomicStore(&status[S_BUILD], b);
    atomicAdd(&status[S_BUILDS], b);
    // Per size class (cells, particles, bins, particles + 1, bins + 1): x, y, z workgroups.
    let m = array<u32, 5>(P.nc, P.n, P.nbx * P.nby, P.n + 1u, P.nbx * P.nby + 1u);
    for (var k = 0u; k < 5u; k = k + 1u) {
        dargs[3u * k] = b * ((m[k] + 63u) / 64u);
        dargs[3u * k + 1u] = 1u;
        dargs[3u * k + 2u] = 1u;
    }
    // The two scans of the build (bins + 1, particles + 1), three levels of 256 each.
    let top = array<u32, 2>(P.nbx * P.nby + 1u, P.n + 1u);
    for (var q = 0u; q < 2u; q = q + 1u) {
        var w = top[q];
        for (var l = 0u; l < 3u; l = l + 1u) {
            let k = 5u + 3u * q + l;
            w = (w + 255u) / 256u;
            dargs[3u * k] = b * w;
            dargs[3u * k + 1u] = 1u;
            dargs[3u * k + 2u] = 1u;
        }
    }
}

fn built() -> bool {
    return atomicLoad(&status[S_BUILD]) != 0u;
}

// The bin counts zeroed, and turned into the scan's input (zeroed again, for the
// scatters' cursors): kernels rather than copies keep the build in one compute pass.
@compute @workgroup_size(64)
fn clear_bins(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x <= P.nbx * P.nby) { atomicStore(&bcount[gid.x], 0u); }
}

@compute @workgroup_size(64)
fn start_bins(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x <= P.nbx * P.nby) {
        bstart[gid.x] = atomicLoad(&bcount[gid.x]);
        atomicStore(&bcount[gid.x], 0u);
    }
}

// The list's length, checked by the host against its capacity.
@compute @workgroup_size(1)
fn list_length() {
    atomicStore(&status[S_NTOT], ncount[P.n]);
}

// Bin of each cell (by its first particle) and the bin counts.
@compute @workgroup_size(64)
fn bin_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if (c >= P.nc || !built()) { return; }
    let b = bin_index(wrap(pv[c << 1u].xy));
    bin_of[c] = b;
    atomicAdd(&bcount[b], 1u);
}

@compute @workgroup_size(64)
fn bin_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n || !built()) { return; }
    let b = bin_index(pv[i].xy);
    bin_of[i] = b;
    atomicAdd(&bcount[b], 1u);
}

// Scatter into the bins (slots within a bin in any order; the sorts fix it).
@compute @workgroup_size(64)
fn scatter_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.nc || !built()) { return; }
    let b = bin_of[i];
    order[bstart[b] + atomicAdd(&bcount[b], 1u)] = i;
}

@compute @workgroup_size(64)
fn scatter_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n || !built()) { return; }
    let b = bin_of[i];
    order[bstart[b] + atomicAdd(&bcount[b], 1u)] = i;
}

// Each bin's members by a stable key (cell id for cells, index for particles), so the
// order does not depend on scheduling. Bins hold a few members: insertion sort.
fn key_of(v: u32, by_cid: bool) -> u32 {
    if (by_cid) { return cell[v].cid; }
    return v;
}

fn sort_bin(b: u32, by_cid: bool) {
    let lo = bstart[b];
    let hi = bstart[b + 1u];
    for (var x = lo + 1u; x < hi; x = x + 1u) {
        let v = order[x];
        let kv = key_of(v, by_cid);
        var y = x;
        loop {
            if (y <= lo) { break; }
            let u = order[y - 1u];
            if (key_of(u, by_cid) <= kv) { break; }
            order[y] = u;
            y = y - 1u;
        }
        order[y] = v;
    }
}

@compute @workgroup_size(64)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < P.nbx * P.nby && built()) { sort_bin(gid.x, true); }
}

@compute @workgroup_size(64)
fn sort_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < P.nbx * P.nby && built()) { sort_bin(gid.x, false); }
}

// Cells (and their particles) into sorted order in the other set, positions wrapped;
// copy_back returns them, so the current set stays current (run only when rebuilding).
@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= P.nc) { return; }
    let o = order[k];
    cell2[k] = cell[o];
    for (var s = 0u; s < 2u; s = s + 1u) {
        let q = pv[2u * o + s];
        let r = wrap(q.xy);
        ref_pos[2u * k + s] = r;
        pv2[2u * k + s] = vec4<f32>(r, q.zw);
        f2[2u * k + s] = f[2u * o + s];
        pid2[2u * k + s] = pid[2u * o + s];
    }
}

@compute @workgroup_size(64)
fn copy_back(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if (k >= P.nc) { return; }
    cell[k] = cell2[k];
    for (var s = 2u * k; s < 2u * k + 2u; s = s + 1u) {
        pv[s] = pv2[s];
        f[s] = f2[s];
        pid[s] = pid2[s];
    }
}

fn axis_range(nb: u32, per: u32) -> vec2<i32> {
    // Neighbour bins along an axis: -1..1, fewer where the axis has under 3 bins (each
    // bin visited once).
    if (nb == 1u) { return vec2<i32>(0, 0); }
    if (nb == 2u && per != 0u) { return vec2<i32>(0, 1); }
    return vec2<i32>(-1, 1);
}

fn wrap_bin(b: i32, nb: u32, per: u32) -> i32 {
    var x = b;
    if (per != 0u) {
        if (x < 0) { x = x + i32(nb); }
        if (x >= i32(nb)) { x = x - i32(nb); }
    }
    return x;
}

// Full neighbour list (both directions) within R_PP + skin, partner excluded, in a
// fixed order (bins row by row, members by index), stored compactly: a counting pass,
// a scan of the counts (ncnt), then the filling pass, which makes them the offsets (ncount).
fn visit(i: u32, fill: bool) -> u32 {
    let ri = pv[i].xy;
    let bx = i32(bin_coord(ri.x, P.ox, P.inv_bx, P.nbx));
    let by = i32(bin_coord(ri.y, P.oy, P.inv_by, P.nby));
    let rx = axis_range(P.nbx, P.per_x);
    let ry = axis_range(P.nby, P.per_y);
    var at = 0u;
    if (fill) { at = ncnt[i]; }
    var cnt = 0u;
    for (var dy = ry.x; dy <= ry.y; dy = dy + 1) {
        let y = wrap_bin(by + dy, P.nby, P.per_y);
        if (y < 0 || y >= i32(P.nby)) { continue; }
        for (var dx = rx.x; dx <= rx.y; dx = dx + 1) {
            let x = wrap_bin(bx + dx, P.nbx, P.per_x);
            if (x < 0 || x >= i32(P.nbx)) { continue; }
            let b = u32(y) * P.nbx + u32(x);
            for (var s = bstart[b]; s < bstart[b + 1u]; s = s + 1u) {
                let j = order[s];
                if (j == i || j == (i ^ 1u)) { continue; }
                let d = min_image(ri - pv[j].xy);
                if (dot(d, d) < P.rlist2) {
                    if (fill && at + cnt < P.cap) { nl[at + cnt] = j; }
                    cnt = cnt + 1u;
                }
            }
        }
    }
    return cnt;
}

@compute @workgroup_size(64)
fn count_nlist(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (!built()) { return; }
    if (i < P.n) { ncnt[i] = visit(i, false); }
    if (i == P.n) { ncnt[i] = 0u; }
}

@compute @workgroup_size(64)
fn fill_nlist(@builtin(global_invocation_id) gid: vec3<u32>) {
    // The scanned counts become the list's offsets only when it was rebuilt.
    let i = gid.x;
    if (!built()) { return; }
    if (i < P.n) { _ = visit(i, true); }
    if (i <= P.n) { ncount[i] = ncnt[i]; }
}

// ---- division and apoptosis (docs/model.md §5), decided from (seed, step, cell id).

// flags: 0 lives, 1 dies, 2 divides; keep_off/div_off get 0/1 for the scans.
@compute @workgroup_size(64)
fn fate(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>) {
    let c = gid.x;
    var fl = 0u;
    if (c < P.nc) {
        if (P.p_apo > 0.0 && unit(draw(cell[c].cid, 0u, APOPTOSIS).x) < P.p_apo) {
            fl = 1u;
        } else if (P.division != 0u) {
            let d = min_image(pv[2u * c].xy - pv[2u * c + 1u].xy);
            if (dot(d, d) >= P.rc2) { fl = 2u; }
        }
        flags[c] = fl;
        keep_off[c] = select(1u, 0u, fl == 1u);
        div_off[c] = select(0u, 1u, fl == 2u);
    }
    red[lid.x] = select(0u, 1u, fl == 1u);
    red2[lid.x] = select(0u, 1u, fl == 2u);
    workgroupBarrier();
    for (var s = 32u; s > 0u; s = s >> 1u) {
        if (lid.x < s) {
            red[lid.x] = red[lid.x] + red[lid.x + s];
            red2[lid.x] = red2[lid.x] + red2[lid.x + s];
        }
        workgroupBarrier();
    }
    if (lid.x == 0u) {
        atomicAdd(&status[S_DIE], red[0]);
        atomicAdd(&status[S_DIV], red2[0]);
    }
}

// After the scans: survivors keep their order (a dividing cell's first daughter takes
// its place, with particles a and a'), second daughters (b, b') are appended in the
// order of the scan, which also gives the new ids.
@compute @workgroup_size(64)
fn apply_events(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if (c >= P.nc) { return; }
    let fl = flags[c];
    if (fl == 1u) { return; }
    let k = keep_off[c];
    let m = cell[c];
    let qa = pv[2u * c];
    let qb = pv[2u * c + 1u];
    if (fl == 0u) {
        cell2[k] = m;
        pv2[2u * k] = qa; pv2[2u * k + 1u] = qb;
        f2[2u * k] = f[2u * c]; f2[2u * k + 1u] = f[2u * c + 1u];
        pid2[2u * k] = pid[2u * c]; pid2[2u * k + 1u] = pid[2u * c + 1u];
        return;
    }
    let dv = div_off[c];
    let u = draw(m.cid, 0u, DIVISION);
    let pa = TAU * unit(u.x);
    let pb = TAU * unit(u.y);
    var th = vec2<f32>(m.theta, m.theta);
    if (P.redraw != 0u) { th = vec2<f32>(TAU * unit(u.z), TAU * unit(u.w)); }
    let k2 = P.nkeep + dv;
    let ids = P.next_pid + 2u * dv;
    let cids = P.next_cid + 2u * dv;
    var d1 = m;
    d1.cid = cids; d1.generation = m.generation + 1u;
    d1.birth_lo = P.birth_lo; d1.birth_hi = P.birth_hi;
    d1.parent_lo = m.cid; d1.parent_hi = 0u; d1.theta = th.x;
    var d2 = d1;
    d2.cid = cids + 1u; d2.theta = th.y;
    cell2[k] = d1;
    cell2[k2] = d2;
    let z = vec4<f32>(0.0);
    pv2[2u * k] = qa;
    pv2[2u * k + 1u] = vec4<f32>(qa.xy + P.r_d * vec2<f32>(cos(pa), sin(pa)), qa.zw);
    pv2[2u * k2] = qb;
    pv2[2u * k2 + 1u] = vec4<f32>(qb.xy + P.r_d * vec2<f32>(cos(pb), sin(pb)), qb.zw);
    f2[2u * k] = z; f2[2u * k + 1u] = z; f2[2u * k2] = z; f2[2u * k2 + 1u] = z;
    pid2[2u * k] = pid[2u * c];
    pid2[2u * k + 1u] = ids;
    pid2[2u * k2] = pid[2u * c + 1u];
    pid2[2u * k2 + 1u] = ids + 1u;
}

// Self-checks of what others found broken on some drivers (f32 sin/cos/log, the
// 32-bit products of Philox): counters i → order[4i..4i+4], functions → wv[i].
@compute @workgroup_size(64)
fn probe(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= P.n) { return; }
    let u = draw(i, i * 2654435761u, 1u + (i & 7u));
    order[4u * i] = u.x; order[4u * i + 1u] = u.y; order[4u * i + 2u] = u.z; order[4u * i + 3u] = u.w;
    let x = f32(i) * 1.0e-2 - 20.0;
    wv[i] = vec4<f32>(sin(x), cos(x), log(f32(i) + 1.0), f32(wrap_bin(i32(i & 15u) - 8, 5u, 1u)));
}
