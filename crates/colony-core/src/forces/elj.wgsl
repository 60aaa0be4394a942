// Twin of elj.rs (docs/model.md §3.1), in f32: the extended Lennard-Jones force. Pure
// functions of their arguments (no bindings), so the per-law test (colony-gpu's
// tests/laws.rs) evaluates them on their own; the kernels pass P's fields.

// r_m = 2^(1/6) σ, the LJ minimum (elj::R_M).
const R_M: f32 = 1.122462048309373;

// LJ force magnitude from 1/s (elj.rs's lj_force_inv).
fn lj_inv(s: f32, eps: f32) -> f32 {
    let s2 = s * s;
    let s6 = s2 * s2 * s2;
    return 24.0 * eps * s6 * (2.0 * s6 - 1.0) * s;
}

// Force magnitude −dV/dr (positive = repulsive) given r and 1/r (elj::force_inv).
fn elj_force(r: f32, inv_r: f32, eps: f32, sigma_bar: f32) -> f32 {
    let tail = r >= R_M + sigma_bar;
    let s = select(inv_r, 1.0 / (r - sigma_bar), tail);
    return select(0.0, lj_inv(s, eps), r < R_M || tail);
}
