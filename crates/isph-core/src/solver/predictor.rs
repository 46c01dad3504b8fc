//! The predictor (step 5 of spec §8; Asai 2012, Eq. (2.5)): the intermediate velocity
//! u* from gravity and the Morris viscous term (Eq. (2.19)) with ν + ν_t.
//!
//! Reads the velocities, ν_t and the neighbour list; writes u* (scratch).

use super::*;

impl<const D: usize> Solver<D> {
    /// Step 5: predictor without pressure (Asai 2012, Eq. (2.5)), with the Morris
    /// viscous term (Eq. (2.19)) and ν_e = ν + ν_T. Wall particles keep their velocity.
    pub(super) fn predictor(&mut self, dt: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        sc.u_star.resize(n, SVector::zeros());
        let nl = &sc.nl;
        let nu_t = &sc.nu_t;
        let v = self.params.volume();
        let nu = self.params.nu;
        let eta2 = self.params.eta2_over_h2 * self.params.h * self.params.h;
        let g = self.params.gravity;
        sc.u_star.par_iter_mut().enumerate().for_each(|(i, us)| {
            if p.kind[i] != Kind::Fluid {
                *us = p.vel[i];
                return;
            }
            let nui = nu + nu_t[i];
            let mut visc = SVector::<f64, D>::zeros();
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let f = nl.grad[k] * r2 / (r2 + eta2);
                let nuj = nu + nu_t[j];
                visc += (v * (nui + nuj) * f) * (p.vel[i] - p.vel[j]);
            }
            *us = p.vel[i] + dt * (visc + g);
        });
    }
}
