//! The walls: kinematics of the moving bodies and the loads the fluid puts on each body
//! (the pair pressure force of the momentum-conserving form, Asai 2012, Eq. (2.17), and
//! the reaction of the Morris viscous term, Eq. (2.19), over the fluid–dummy pairs).
//!
//! Reads the pressures, velocities and neighbour list; writes `State::loads` (through
//! scratch, committed with the step) and the moving bodies' positions and velocities.

use super::*;

impl<const D: usize> Solver<D> {
    /// Hydrodynamic loads on the solid bodies from the fluid–dummy pairs of this step:
    /// the pair pressure force of the momentum-conserving form (Asai 2012, Eq. (2.17)),
    /// f_j = V_i V_j (p_i + p_j) ∇_iW_ij on dummy j from fluid i, plus the reaction of
    /// the Morris viscous term (Eq. (2.19)), −ρ0 V_i V_j (ν_i + ν_j) F_ij (u_i − u_j).
    /// The pressures are those the corrector applies: with the air ghosts the adjoint
    /// gradient's no-tension clamp max(p, 0) and its dry-dummy closure (`closure`), so
    /// that the load on the walls is the reaction of the force the fluid feels from
    /// them; the paper forms apply p unclamped. Summed in particle order, so the result
    /// does not depend on the thread count.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn body_loads(
        params: &Params<D>,
        nl: &NeighbourList,
        p: &Particles<D>,
        pr: &[f64],
        closure: Option<&SurfaceClosure<'_, D>>,
        nu_t: &[f64],
        loads: &mut [BodyLoad],
    ) -> f64 {
        let mut power = 0.0;
        let v = params.volume();
        let rho0 = params.rho0;
        let nu = params.nu;
        let eta2 = params.eta2_over_h2 * params.h * params.h;
        let pk = |k: usize| match closure {
            Some(_) => pr[k].max(0.0),
            None => pr[k],
        };
        loads.iter_mut().for_each(|l| *l = BodyLoad::default());
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let pi = pk(i);
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                if p.kind[j] != Kind::Wall {
                    continue;
                }
                let pj = pk(j);
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let g = nl.grad[k];
                let fp = (v * v * (pi + pj) * g) * x;
                let f = g * r2 / (r2 + eta2);
                let fv =
                    (-rho0 * v * v * (2.0 * nu + nu_t[i] + nu_t[j]) * f) * (p.vel[i] - p.vel[j]);
                let fj = pad3(&(fp + fv));
                let xj = pad3(&p.pos[j]);
                let l = &mut loads[p.body[j] as usize];
                for a in 0..3 {
                    l.force[a] += fj[a];
                }
                l.moment[0] += xj[1] * fj[2] - xj[2] * fj[1];
                l.moment[1] += xj[2] * fj[0] - xj[0] * fj[2];
                l.moment[2] += xj[0] * fj[1] - xj[1] * fj[0];
                // The wall's power on the fluid: the reaction −f_j at u_j.
                power -= (fp + fv).dot(&p.vel[j]);
            }
        }
        power
    }

    /// Prescribe the rigid motion of one body: `f(id, position)` returns the new position
    /// and velocity (m, m/s) of each of its dummy particles. Takes effect in the next step.
    /// Fails, changing nothing, when a particle would leave the domain or is not finite.
    pub fn set_body_kinematics(
        &mut self,
        body: u16,
        f: impl Fn(u32) -> (SVector<f64, D>, SVector<f64, D>) + Sync,
    ) -> Result<(), SolverError> {
        let p = &self.state.particles;
        let domain = self.params.domain;
        let bad = (0..p.len()).find(|&i| {
            if p.body[i] != body {
                return false;
            }
            let (x, u) = f(p.id[i]);
            !(domain.contains(&x) && u.iter().all(|c| c.is_finite()))
        });
        if let Some(i) = bad {
            let (x, _) = f(p.id[i]);
            return Err(SolverError::LeftDomain {
                step: self.state.step,
                time: self.state.time,
                particle: p.id[i],
                position: pad3(&x),
            });
        }
        let p = &mut self.state.particles;
        let (body_of, id) = (&p.body, &p.id);
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter_mut())
            .enumerate()
            .for_each(|(i, (x, u))| {
                if body_of[i] == body {
                    (*x, *u) = f(id[i]);
                }
            });
        Ok(())
    }

    /// Number of solid bodies (largest body index + 1).
    pub fn n_bodies(&self) -> usize {
        self.state.loads.len()
    }
}
