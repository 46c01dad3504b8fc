//! Projection and advection (steps 8–9 of spec §8): the pressure gradient in the
//! paper's forms (Asai 2012, Eqs. (2.14), (2.15)) or the adjoint form with the air
//! ghosts, the corrector (Eqs. (2.6)/(2.17)), the wall guard, the blow-up limits, and
//! the advection that commits the step.
//!
//! Reads the pressures, u*, the neighbour list and the ghosts; writes the velocities
//! and positions of the state (only once every check has passed).

use super::*;

impl<const D: usize> Solver<D> {
    /// Corrector u = u* − (Δt/ρ0)⟨∇p⟩ with the paper's gradient forms: Asai 2012,
    /// Eq. (2.14) next to the free surface, Eq. (2.15) with the kernel correction
    /// elsewhere.
    pub(super) fn paper_gradient_correct(
        v: f64,
        dt_over_rho: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        pr: &[f64],
        u_star: &[SVector<f64, D>],
        vel_new: &mut [SVector<f64, D>],
    ) {
        vel_new.par_iter_mut().enumerate().for_each(|(i, un)| {
            if p.kind[i] != Kind::Fluid {
                *un = p.vel[i];
                return;
            }
            let row = nl.start[i]..nl.start[i + 1];
            let near_surface = p.free_surface[i]
                || nl.j[row.clone()]
                    .iter()
                    .any(|&j| p.free_surface[j as usize]);
            let mut grad = SVector::<f64, D>::zeros();
            if near_surface {
                // Next to the free surface the kernel support is cut by the air, which
                // is at the ambient pressure p = 0 (Nair & Tomar 2014): summing the
                // missing air neighbours as p = 0 turns the difference form into
                // Asai 2012, Eq. (2.14), ⟨∇p⟩_i = Σ_j V_j p_j ∇_iW_ij. The difference
                // form would keep the self term −p_i Σ_j V_j ∇_iW_ij, which pushes a
                // particle with excess pressure into the bulk and feeds an odd–even
                // pressure mode under the surface (ARCHITECTURE.md, "pressure gradient").
                for k in row {
                    let j = nl.j[k] as usize;
                    grad += (v * pr[j] * nl.grad[k]) * (p.pos[i] - p.pos[j]);
                }
            } else {
                // Asai 2012, Eq. (2.15) difference form with the kernel-gradient
                // correction of Bonet & Lok (1999) / Khayyer et al. (2008, CISPH; the
                // paper's ref. [14]): ∇p_i = L_i Σ_j V_j (p_j − p_i) ∇_iW_ij,
                // L_i = [Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij]⁻¹, exact for linear pressure.
                let mut m = nalgebra::SMatrix::<f64, D, D>::zeros();
                for k in row {
                    let j = nl.j[k] as usize;
                    let x = p.pos[i] - p.pos[j];
                    let g = nl.grad[k];
                    grad += (v * (pr[j] - pr[i]) * g) * x;
                    m -= (v * g) * (x * x.transpose());
                }
                grad = match m.try_inverse() {
                    Some(l) if l.norm() < 10.0 * (D as f64).sqrt() => l * grad,
                    _ => grad,
                };
            }
            *un = u_star[i] - dt_over_rho * grad;
        });
    }

    /// Corrector with the exact adjoint of the PPE's difference divergence including
    /// the air ghosts (crate::ghosts), G = −Dᵀ in the volume-weighted inner product:
    /// ⟨∇p⟩_i = Σ_j V (p_i + p_j) ∇_iW_ij + p_i Σ_g V ∇_iW_ig + Σ_{g of i} Σ_k V p_k ∇_gW_gk,
    /// with p = 0 off the PPE unknowns (free surface, dry dummies, ghosts). In the bulk
    /// it is the symmetric form (Asai 2012, Eq. (2.17)); next to the surface the ghosts
    /// complete its support, and each ghost's share goes to its parent.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn adjoint_gradient_correct(
        v: f64,
        dt_over_rho: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        pr: &[f64],
        u_star: &[SVector<f64, D>],
        ghost_grad: &mut Vec<SVector<f64, D>>,
        vel_new: &mut [SVector<f64, D>],
    ) {
        // No tension: with p_i + p_j < 0 the symmetric form attracts the pair and the
        // surface particles clump (the tensile instability).
        let pk = |k: usize| pr[k].max(0.0);
        Self::fill_ghost_grad(v, p, closure, &pk, ghost_grad);
        let gg = &*ghost_grad;
        vel_new.par_iter_mut().enumerate().for_each(|(i, un)| {
            *un = if p.kind[i] == Kind::Fluid {
                u_star[i] - dt_over_rho * Self::adjoint_gradient_at(i, v, nl, p, closure, gg, &pk)
            } else {
                p.vel[i]
            };
        });
    }

    /// Each ghost's share of the adjoint gradient, Σ_k V p_k ∇_gW_gk, with the pressure
    /// of particle k given by `pk` (crate::ghosts).
    pub(super) fn fill_ghost_grad(
        v: f64,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        pk: &(impl Fn(usize) -> f64 + Sync),
        ghost_grad: &mut Vec<SVector<f64, D>>,
    ) {
        let air = closure.air;
        crate::ghosts::resize_slack(ghost_grad, air.len(), SVector::zeros());
        ghost_grad.par_iter_mut().enumerate().for_each(|(g, gg)| {
            let mut s = SVector::<f64, D>::zeros();
            for &(k, f) in &air.g_pairs[air.g_start[g]..air.g_start[g + 1]] {
                let k = k as usize;
                // The adjoint of the dummy rows' ghost velocity (`assemble`).
                if closure.wall_across(&p.pos, &p.kind, g, k) {
                    continue;
                }
                s += (v * pk(k) * f) * (air.pos[g] - p.pos[k]);
            }
            *gg = s;
        });
    }

    /// The adjoint gradient G = −Dᵀ at fluid particle i (`adjoint_gradient_correct`):
    /// Σ_j V (p_i + p_j) ∇_iW_ij + p_i Σ_g V ∇_iW_ig + Σ_{g of i} (ghost share), with the
    /// pressures given by `pk` and the ghost shares by `fill_ghost_grad`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn adjoint_gradient_at(
        i: usize,
        v: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        gg: &[SVector<f64, D>],
        pk: &impl Fn(usize) -> f64,
    ) -> SVector<f64, D> {
        let air = closure.air;
        let pi = pk(i);
        let mut grad = SVector::<f64, D>::zeros();
        for k in nl.start[i]..nl.start[i + 1] {
            let j = nl.j[k] as usize;
            grad += (v * (pi + pk(j)) * nl.grad[k]) * (p.pos[i] - p.pos[j]);
        }
        for &(g, f) in &air.r_pairs[air.r_start[i]..air.r_start[i + 1]] {
            grad += (v * pi * f) * (p.pos[i] - air.pos[g as usize]);
        }
        for &g in &air.own[air.own_start[i]..air.own_start[i + 1]] {
            grad += gg[g as usize];
        }
        grad
    }

    /// The wall guard (`WallGuard::QuarterSpacing`): no fluid particle ends a step closer
    /// than `WALL_GUARD_DISTANCE`·d0 to a dummy particle it approaches. For each dummy
    /// j in reach, the particle's displacement towards it relative to the wall,
    /// (Δt (u_i − u_j) + δx_α,i + s_i)·e_ij, is cut to what leaves that distance by the
    /// shift s_i along −e_ij, which the advection adds to the position. The velocity is
    /// left as it is, so the next step's PPE sees the approach and builds the pressure
    /// that stops it (an impact's load is the pressure's, not the guard's). A wet
    /// lattice's nearest row sits d0 from the first dummy row, so the guard acts only
    /// where the pressure has let a particle within a quarter spacing of the wall's
    /// surface line. (The Manchester GPU ISPH removes the velocity into the nearest
    /// wall, Chow et al. 2018.)
    pub(super) fn wall_guard(
        d0: f64,
        dt: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        vel: &[SVector<f64, D>],
        disp: Option<&[SVector<f64, D>]>,
        shift: &mut [SVector<f64, D>],
    ) {
        let r_min = WALL_GUARD_DISTANCE * d0;
        shift.par_iter_mut().enumerate().for_each(|(i, s)| {
            *s = SVector::zeros();
            if p.kind[i] != Kind::Fluid {
                return;
            }
            let dx = disp.map_or(SVector::zeros(), |d| d[i]);
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                if p.kind[j] != Kind::Wall {
                    continue;
                }
                let e = p.pos[j] - p.pos[i];
                let r = e.norm();
                let step = dt * (vel[i] - p.vel[j]) + dx + *s;
                if r - step.norm() >= r_min || r == 0.0 {
                    continue;
                }
                let e = e / r;
                let excess = step.dot(&e) - (r - r_min).max(0.0);
                if excess > 0.0 {
                    *s -= excess * e;
                }
            }
        });
    }

    /// The blow-up check (`Params::limits`) on this step's new fluid velocities `vel`
    /// (positions not yet advanced) against the energy budget `budget` (J): the
    /// largest speed, then the kinetic energy. Sums run in particle order, so the
    /// outcome does not depend on the thread count.
    pub(super) fn check_limits(
        params: &Params<D>,
        p: &Particles<D>,
        vel: &[SVector<f64, D>],
        budget: f64,
        (step, time): (u64, f64),
    ) -> Result<(), SolverError> {
        let lim = params.limits;
        let (mut vmax, mut fastest, mut ek, mut n) = (0.0f64, 0, 0.0, 0usize);
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let u2 = vel[i].norm_squared();
            if u2 > vmax {
                (vmax, fastest) = (u2, i);
            }
            ek += u2;
            n += 1;
        }
        let vmax = vmax.sqrt();
        if vmax > lim.max_speed {
            return Err(SolverError::Unphysical {
                step,
                time,
                what: "fluid speed (m/s)",
                value: vmax,
                limit: lim.max_speed,
                particle: Some(p.id[fastest]),
            });
        }
        let m = params.mass();
        let ek = 0.5 * m * ek;
        // A floor for a fluid with no energy to release (no gravity, at rest): the
        // kinetic energy of a hundredth of the speed limit (of 1 m/s with no speed
        // limit, so that the energy check stays on).
        let u_floor = if lim.max_speed.is_finite() {
            0.01 * lim.max_speed
        } else {
            1.0
        };
        let floor = 0.5 * m * n as f64 * u_floor * u_floor;
        let limit = lim.energy_factor * budget.max(floor);
        if ek > limit {
            return Err(SolverError::Unphysical {
                step,
                time,
                what: if D == 2 {
                    "fluid kinetic energy (J/m)"
                } else {
                    "fluid kinetic energy (J)"
                },
                value: ek,
                limit,
                particle: None,
            });
        }
        Ok(())
    }

    /// Steps 8–9: corrector u^{n+1} = u* − (Δt/ρ0)∇p (Asai 2012, Eqs. (2.6)/(2.17)),
    /// then x^{n+1} = x^n + Δt u^{n+1}. Commits the step only when everything is finite
    /// and inside the domain. Returns the largest fluid speed.
    pub(super) fn correct_and_advect(&mut self, dt: f64) -> Result<f64, SolverError> {
        let sc = &mut self.scratch;
        let st = &mut self.state;
        let p = &st.particles;
        let n = p.len();
        let nl = &sc.nl;
        let v = self.params.volume();
        let rho0 = self.params.rho0;
        let incremental = self.params.scheme.incremental();
        if incremental {
            // The velocity takes the divergence part only; the α part moves the
            // particles (below).
            sc.p_prev.resize(n, 0.0);
            sc.p_prev
                .par_iter_mut()
                .zip(sc.x.par_iter().zip(sc.x_alpha.par_iter()))
                .for_each(|(pd, (x, xa))| *pd = x - xa);
        }
        let pr = if incremental { &sc.p_prev } else { &sc.x };
        let u_star = &sc.u_star;
        sc.vel_new.resize(n, SVector::zeros());
        // The incremental correction's density-invariance part as a displacement,
        // δx = −(Δt²/ρ0) G p_α: the paper's α pressure moves the particles by this in
        // its step, and the next projection takes the velocity it leaves back out; here
        // it never enters the velocity, so the increment does not integrate it.
        sc.disp_alpha.resize(n, SVector::zeros());
        let with_disp = incremental && sc.x_alpha.iter().any(|x| *x != 0.0);
        // The surface closure of the adjoint gradient, for the displacement and the
        // corrector alike (with air ghosts only).
        let closure = SurfaceClosure {
            half_d0: 0.5 * self.params.d0,
            air: &sc.air,
        };
        if with_disp {
            let xa = &sc.x_alpha;
            let pk = |k: usize| xa[k].max(0.0);
            Self::fill_ghost_grad(v, p, &closure, &pk, &mut sc.ghost_grad);
            let gg = &*sc.ghost_grad;
            let c = dt * dt / rho0;
            sc.disp_alpha.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = if p.kind[i] == Kind::Fluid {
                    -c * Self::adjoint_gradient_at(i, v, nl, p, &closure, gg, &pk)
                } else {
                    SVector::zeros()
                };
            });
        }
        if self.params.scheme.air_ghosts() {
            Self::adjoint_gradient_correct(
                v,
                dt / rho0,
                nl,
                p,
                &closure,
                pr,
                u_star,
                &mut sc.ghost_grad,
                &mut sc.vel_new,
            );
        } else {
            Self::paper_gradient_correct(v, dt / rho0, nl, p, pr, u_star, &mut sc.vel_new);
        }
        // A fluid particle may leave the domain (it is removed at the next sort); a
        // non-finite velocity is an error and the step is not committed.
        let bad = (0..n)
            .into_par_iter()
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .find_first(|&i| !sc.vel_new[i].iter().all(|c| c.is_finite()));
        if let Some(i) = bad {
            return Err(SolverError::NonFinite {
                step: st.step,
                time: st.time,
                particle: p.id[i],
                quantity: "velocity",
            });
        }
        let guard = self.params.scheme.wall_guard == WallGuard::QuarterSpacing;
        if guard {
            let disp = with_disp.then_some(&sc.disp_alpha[..]);
            sc.guard_shift.resize(n, SVector::zeros());
            Self::wall_guard(
                self.params.d0,
                dt,
                nl,
                p,
                &sc.vel_new,
                disp,
                &mut sc.guard_shift,
            );
        }
        let mut wall_work = st.wall_work;
        if !st.loads.is_empty() {
            // The loads take the pressure as the corrector applies it to the velocity
            // (the no-tension clamp with the air ghosts). With the increment that is
            // the divergence part only: its α part moves the particles and leaves
            // their momentum alone, so no wall takes its push. Into scratch, so that a
            // refused step leaves the last loads.
            let closure = self.params.scheme.air_ghosts().then_some(&closure);
            sc.loads.resize(st.loads.len(), BodyLoad::default());
            let power = Self::body_loads(&self.params, nl, p, pr, closure, &sc.nu_t, &mut sc.loads);
            wall_work += power * dt;
        }
        Self::check_limits(
            &self.params,
            p,
            &sc.vel_new,
            self.energy_start + wall_work,
            (st.step, st.time),
        )?;
        st.wall_work = wall_work;
        let nb = st.loads.len();
        st.loads.copy_from_slice(&sc.loads[..nb]);
        let p = &mut st.particles;
        std::mem::swap(&mut p.vel, &mut sc.vel_new);
        // The pressure kept is the one the corrector applied; with the increment its
        // α part, which only displaces the particles, is kept apart.
        p.p.copy_from_slice(pr);
        if self.params.scheme.incremental() {
            p.p_alpha.copy_from_slice(&sc.x_alpha);
        }
        let vel = &p.vel;
        let kind = &p.kind;
        let disp = &sc.disp_alpha;
        let shift = &sc.guard_shift;
        p.pos.par_iter_mut().enumerate().for_each(|(i, x)| {
            if kind[i] == Kind::Fluid {
                *x += dt * vel[i];
                if with_disp {
                    *x += disp[i];
                }
                if guard {
                    *x += shift[i];
                }
            }
        });
        let vel = &p.vel;
        let kind = &p.kind;
        st.time += dt;
        st.step += 1;
        let vmax = vel
            .iter()
            .zip(kind)
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(u, _)| u.norm())
            .fold(0.0, f64::max);
        Ok(vmax)
    }
}
