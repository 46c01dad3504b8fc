//! The static Smagorinsky eddy viscosity (Asai 2012, Sec. 2.5; spec §7):
//! ν_t = (C_s Δ)² |S̄| from the SPH strain rate.
//!
//! Reads the velocities and neighbour list; writes ν_t (scratch) and
//! `State::nu_t_max`.

use super::*;

impl<const D: usize> Solver<D> {
    /// Step 4: static Smagorinsky eddy viscosity ν_T = (C_s Δ)² |S| (Asai 2012,
    /// Sec. 2.5) with the Violeau & Issa (2007) scalar strain-rate estimator (spec §7):
    /// |S|² ≈ −(d+2) Σ_j V_j (u_ij·r_ij)²/r_ij⁴ (r_ij·∇_iW_ij).
    pub(super) fn eddy_viscosity(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        sc.nu_t.resize(n, 0.0);
        let Some(sps) = self.params.sps else {
            sc.nu_t.iter_mut().for_each(|v| *v = 0.0);
            return;
        };
        let nl = &sc.nl;
        let v = self.params.volume();
        let c2 = (sps.cs * sps.delta).powi(2);
        sc.nu_t.par_iter_mut().enumerate().for_each(|(i, nt)| {
            *nt = if p.kind[i] == Kind::Fluid {
                c2 * Self::strain_rate(i, v, nl, p)
            } else {
                0.0
            };
        });
    }

    /// The scalar strain rate |S| at particle i (1/s) from the velocities of the last
    /// step, by the Violeau & Issa (2007) estimator (spec §7):
    /// |S|² ≈ −(d+2) Σ_j V_j (u_ij·r_ij)²/r_ij⁴ (r_ij·∇_iW_ij).
    pub(super) fn strain_rate(i: usize, v: f64, nl: &NeighbourList, p: &Particles<D>) -> f64 {
        let dp2 = (D + 2) as f64;
        let mut s2 = 0.0;
        for k in nl.start[i]..nl.start[i + 1] {
            let j = nl.j[k] as usize;
            let x = p.pos[i] - p.pos[j];
            let r2 = x.norm_squared();
            let uij = p.vel[i] - p.vel[j];
            // r·∇W = F r², so (u·r)²/r⁴ · r·∇W = (u·r)² F / r².
            s2 -= dp2 * v * uij.dot(&x).powi(2) * nl.grad[k] / r2;
        }
        s2.max(0.0).sqrt()
    }
}
