//! The force laws reachable from outside the crate, for the GPU backend's per-law test
//! (colony-gpu's tests/laws.rs), which evaluates each law's WGSL twin on the device and
//! compares it with these. Each method calls the law's function and nothing else, named
//! as its WGSL twin is; not part of the API.

use super::{Kernel, dpd, elj, growth, motility, substrate};
use crate::config::Params;

/// The laws with the constants derived from one set of parameters.
#[derive(Clone, Debug)]
pub struct Laws(Kernel);

impl Laws {
    pub fn new(p: &Params) -> Self {
        Laws(Kernel::new(p, super::Isa::Reference))
    }

    pub fn elj_force(&self, r: f64, inv_r: f64) -> f64 {
        elj::force_inv(r, inv_r, self.0.eps, self.0.sigma_bar)
    }

    /// dpd::geometry's weight w.
    pub fn dpd_weight(&self, r: f64) -> f64 {
        let g = dpd::geometry(&self.0, [r, 0.0], r * r);
        g.w
    }

    /// dpd::magnitudes' ELJ part, from r², r and 1/r as given (the geometry the kernels
    /// computed).
    pub fn dpd_conservative(&self, r2: f64, r: f64, inv_r: f64) -> f64 {
        let g = self.geom(r2, r, inv_r);
        dpd::magnitudes(&self.0, &g, [0.0; 2]).elj
    }

    /// dpd::magnitudes' dissipative part at weight w, with e·v_ij = `ev`.
    pub fn dpd_dissipative(&self, w: f64, ev: f64) -> f64 {
        let mut g = self.geom(1.0, 1.0, 1.0);
        g.w = w;
        dpd::magnitudes(&self.0, &g, [ev, 0.0]).dissipative
    }

    pub fn dpd_random(&self, w: f64, xi: f64) -> f64 {
        dpd::random(&self.0, w, xi)
    }

    pub fn dpd_conservative_random(&self, elj: f64, random: f64) -> f64 {
        dpd::conservative_random(elj, random)
    }

    pub fn growth_axis(&self, dr: [f64; 2]) -> [f64; 2] {
        growth::axis(dr).1
    }

    pub fn growth_dissipative(&self, e: [f64; 2], dv: [f64; 2]) -> f64 {
        growth::dissipative(&self.0, e, dv)
    }

    pub fn growth_random(&self, xi: f64) -> f64 {
        growth::random(&self.0, xi)
    }

    pub fn growth_growth_random(&self, random: f64) -> f64 {
        growth::growth_random(&self.0, random)
    }

    pub fn substrate_friction(&self, v: [f64; 2]) -> [f64; 2] {
        substrate::friction(&self.0, v)
    }

    pub fn substrate_has_noise(&self) -> bool {
        substrate::has_noise(&self.0)
    }

    pub fn substrate_noise(&self, xi: [f64; 2]) -> [f64; 2] {
        substrate::noise(&self.0, xi)
    }

    pub fn motility_polarity(&self, theta: f64) -> [f64; 2] {
        motility::polarity(&self.0, theta)
    }

    pub fn motility_force(&self, p: [f64; 2]) -> [f64; 2] {
        motility::force(&self.0, p)
    }

    /// motility::diffuse_polarity on one cell (id, step s): the new θ and the normal
    /// number ξ it drew (drawn again here from the same stream, for the WGSL twin).
    pub fn motility_diffuse(p: &Params, theta: f64, id: u64, s: u64) -> (f64, f64) {
        let mut th = [theta];
        motility::diffuse_polarity(p, &mut th, &[id], s, None);
        let xi = crate::rng::normal(&mut crate::rng::stream(
            p.seed,
            s,
            crate::rng::Purpose::Polarity,
            id,
        ));
        (th[0], xi)
    }

    fn geom(&self, r2: f64, r: f64, inv_r: f64) -> dpd::PairGeom {
        dpd::PairGeom {
            r2,
            r,
            inv_r,
            e: [1.0, 0.0],
            w: 1.0 - r * self.0.inv_rpp,
        }
    }
}
