//! The pressure Poisson equation (Asai 2012, Eq. (3.9)): the incremental source, the
//! assembly of the Morris Laplacian matrix with its wall rows and the air ghosts' rows,
//! and the CG solve with its preconditioner (crate::pcg, crate::amg).
//!
//! Reads u*, ρ, the flags, the ghosts and the neighbour list; writes the matrix and the
//! right-hand side (scratch) and the pressures p and p_α of the state.

use super::*;

impl<const D: usize> Solver<D> {
    /// The incremental pressure correction (Goda 1979; van Kan 1986): the last step's
    /// pressure p^n on this step's unknowns (zero at the free surface, the dry dummies
    /// and the ghosts), and the velocity u** = u* − (Δt/ρ0) G p^n whose divergence is
    /// the PPE's source; the PPE then solves for the increment δp and the corrector
    /// applies p^{n+1} = p^n + δp to u*. A state with G p = ρ0 (g + viscous) has
    /// u** with no divergence, δp = 0, and is the scheme's fixed point, whatever the
    /// Morris Laplacian's error on it. Each step the memory p^n fades by exp(−τ_f S̄)
    /// with the fluid's mean strain rate S̄ (`Params::incremental_fade`), which is 1
    /// at rest.
    pub(super) fn incremental_source(&mut self, dt: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let v = self.params.volume();
        // The memory's fade, exp(−τ_f S̄) with S̄ the fluid's mean strain rate
        // (`Params::incremental_fade`). It is uniform: a fade varying from particle to
        // particle puts a rough field into G p^n, which the Morris PPE corrects least
        // (the coarse dam break then bursts again). The sum runs in particle order, so
        // that the result does not depend on the thread count.
        let memory_fade = match self.params.scheme.projection {
            Projection::Incremental { memory_fade } => memory_fade,
            Projection::Pressure => 0.0,
        };
        let fade = if memory_fade > 0.0 {
            let nl = &sc.nl;
            sc.strain.resize(n, 0.0);
            sc.strain.par_iter_mut().enumerate().for_each(|(i, s)| {
                *s = if p.kind[i] == Kind::Fluid {
                    Self::strain_rate(i, v, nl, p)
                } else {
                    0.0
                };
            });
            let n_fluid = p.kind.iter().filter(|k| **k == Kind::Fluid).count();
            let s_mean = sc.strain.iter().sum::<f64>() / n_fluid.max(1) as f64;
            (-memory_fade * s_mean).exp()
        } else {
            1.0
        };
        sc.p_prev.resize(n, 0.0);
        let active = &sc.active;
        sc.p_prev
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, pp)| *pp = if active[i] { fade * p.p[i] } else { 0.0 });
        let closure = SurfaceClosure {
            half_d0: 0.5 * self.params.d0,
            air: &sc.air,
        };
        sc.u_src.resize(n, SVector::zeros());
        let pr = &sc.p_prev;
        let pk = |k: usize| pr[k].max(0.0);
        Self::fill_ghost_grad(v, p, &closure, &pk, &mut sc.ghost_grad);
        let gg = &*sc.ghost_grad;
        let nl = &sc.nl;
        let u_star = &sc.u_star;
        let dt_over_rho = dt / self.params.rho0;
        sc.u_src.par_iter_mut().enumerate().for_each(|(i, un)| {
            *un = if p.kind[i] == Kind::Fluid {
                u_star[i] - dt_over_rho * Self::adjoint_gradient_at(i, v, nl, p, &closure, gg, &pk)
            } else {
                u_star[i]
            };
        });
    }

    /// Steps 6–7: source term and Morris-Laplacian matrix of the stabilized PPE,
    /// Asai 2012, Eq. (3.9):
    /// ⟨∇²p⟩_i = (ρ0/Δt)⟨∇·u*⟩_i + α(ρ_ref − ⟨ρ⟩_i)/Δt², solved as −L p = −b.
    pub(super) fn assemble(&mut self, dt: f64, alpha: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let nl = &sc.nl;
        let v = self.params.volume();
        let rho0 = self.params.rho0;
        let eta2 = self.params.eta2_over_h2 * self.params.h * self.params.h;
        let active = &sc.active;
        let excluded = &sc.excluded;
        // The incremental correction's source is the divergence of u* less the last
        // pressure's push (`incremental_source`).
        let u_star = if self.params.scheme.incremental() {
            &sc.u_src
        } else {
            &sc.u_star
        };
        let free_surface = &p.free_surface;
        let ghosts = self.params.scheme.air_ghosts();
        let air = &sc.air;
        let split = self.params.scheme.incremental();
        let neumann = self.params.scheme.wall_rows == WallRows::Neumann;
        let half_d0 = 0.5 * self.params.d0;
        let air_owner = &sc.air_owner;
        let closure = SurfaceClosure { half_d0, air };
        // Dirichlet p = 0 at the free surface, not at the air point (Gibou et al. 2002,
        // the ghost-fluid method): with the surface half a spacing outside its owner
        // (a surface particle a, outward normal n̂), the pair from row i to the air point
        // y crosses it at the fraction θ = (n̂·x_a + d0/2 − n̂·x_i)/(n̂·(y − x_i)), and
        // the linear pressure through p = 0 there puts −p_i (1 − θ)/θ at y: in the row
        // of i only the coefficient changes, by 1/θ (the matrix stays symmetric).
        let air_scale = |i: usize, y: &SVector<f64, D>, a: usize| -> f64 {
            let nh = air.normal[a];
            let den = nh.dot(&(y - p.pos[i]));
            if den <= 0.0 {
                return 1.0;
            }
            let theta = (nh.dot(&p.pos[a]) + half_d0 - nh.dot(&p.pos[i])) / den;
            1.0 / theta.clamp(THETA_MIN, 1.0)
        };
        // Weight of the pair (i, j) in the Morris Laplacian (`WallRows::Neumann`).
        let pair_scale = |i: usize, j: usize| -> f64 {
            let mut s = match (neumann, p.kind[i], p.kind[j]) {
                (true, Kind::Wall, Kind::Wall) => 0.0,
                (true, Kind::Wall, Kind::Fluid) | (true, Kind::Fluid, Kind::Wall) => 0.5,
                _ => 1.0,
            };
            if air_owner[j] != u32::MAX && s > 0.0 {
                s *= air_scale(i, &p.pos[j], air_owner[j] as usize);
            }
            s
        };
        // One pass over the pairs: each row's coefficients (stored), its diagonal, and
        // its source (the row's three scalars in `row_out`, copied out below).
        sc.coef.resize(nl.n_pairs(), 0.0);
        sc.row_out.resize(n, [0.0; 3]);
        par_rows_mut_with(&nl.start, &mut sc.coef, &mut sc.row_out, &|i, row, out| {
            let [b, ba, d] = out;
            *ba = 0.0;
            if !active[i] {
                *b = 0.0;
                *d = 1.0;
                row.iter_mut().for_each(|c| *c = 0.0);
                return;
            }
            let mut div = 0.0;
            let mut diag = 0.0;
            let s = nl.start[i];
            for (kk, c) in row.iter_mut().enumerate() {
                let k = s + kk;
                let j = nl.j[k] as usize;
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let g = nl.grad[k];
                // Asai 2012, Eq. (2.18): ⟨∇·u⟩_i = Σ V_j (u_j − u_i)·∇_iW_ij.
                div += v * (u_star[j] - u_star[i]).dot(&x) * g;
                *c = 0.0;
                if !excluded[j] {
                    // Eq. (2.21): coefficient of (p_i − p_j) is 2 V_j (r·∇W)/(r²+η²);
                    // the matrix holds it off the diagonal where j is an unknown.
                    let cij = -pair_scale(i, j) * 2.0 * v * g * r2 / (r2 + eta2);
                    diag += cij;
                    if active[j] {
                        *c = cij;
                    }
                }
            }
            if ghosts {
                // Air ghosts (crate::ghosts) carry their parent's velocity in the
                // divergence and sit at p = 0 in the Morris Laplacian. They are not
                // counted in the α-term's density: their sites stay on the initial
                // lattice while a moving face leaves it, and the ghost-completed
                // density then errs both ways (ARCHITECTURE.md, "Air ghosts").
                for &(g, f) in &air.r_pairs[air.r_start[i]..air.r_start[i + 1]] {
                    let g = g as usize;
                    let x = p.pos[i] - air.pos[g];
                    let r2 = x.norm_squared();
                    // A dummy across the surface from the ghost's parent sees the
                    // ghost move with the wall (`SurfaceClosure::wall_across`).
                    let uj = match air.parent[g] {
                        _ if closure.wall_across(&p.pos, &p.kind, g, i) => u_star[i],
                        u32::MAX => SVector::zeros(),
                        par => u_star[par as usize],
                    };
                    div += v * (uj - u_star[i]).dot(&x) * f;
                    let mut scale = match (neumann, p.kind[i]) {
                        (true, Kind::Wall) => 0.5,
                        _ => 1.0,
                    };
                    if air.parent[g] != u32::MAX {
                        scale *= air_scale(i, &air.pos[g], air.parent[g] as usize);
                    }
                    diag -= scale * 2.0 * v * f * r2 / (r2 + eta2);
                }
            }
            let deficit = p.rho_ref[i] - p.rho[i];
            // Dummies, and fluid particles with a free-surface neighbour, relax only
            // compression: there the density deficit is kernel truncation (a wall's
            // outer layers, partial wetting, the surface rows), not a density error,
            // and relaxing it creates suction (ARCHITECTURE.md, "α-term").
            let truncated = p.kind[i] == Kind::Wall
                || nl.j[nl.start[i]..nl.start[i + 1]]
                    .iter()
                    .any(|&j| free_surface[j as usize]);
            let deficit = if truncated { deficit.min(0.0) } else { deficit };
            let relax = alpha * deficit / (dt * dt);
            if split {
                // The incremental correction solves the α part whole and the
                // divergence part as an increment (`solve_ppe`).
                *b = -rho0 / dt * div;
                *ba = -relax;
            } else {
                *b = -(rho0 / dt * div + relax);
            }
            *d = diag;
        });
        let ro = &sc.row_out;
        sc.rhs.resize(n, 0.0);
        sc.rhs_alpha.resize(n, 0.0);
        sc.diag.resize(n, 0.0);
        sc.rhs
            .par_iter_mut()
            .zip(sc.rhs_alpha.par_iter_mut())
            .zip(sc.diag.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((b, ba), d))| [*b, *ba, *d] = ro[i]);
    }

    /// Benchmark the sparse matrix–vector product of the last step's PPE matrix:
    /// `reps` products q = A x; returns (seconds per product, bytes it moves). The byte
    /// count is the streaming minimum: per row the offset, diagonal, x_i and q_i
    /// (4 × 8 bytes), per stored coefficient its column index and value (4 + 8 bytes);
    /// the gathered x_j are taken as cache hits (neighbours are cell-sorted).
    pub fn spmv_benchmark(&mut self, reps: usize) -> (f64, f64) {
        let sc = &mut self.scratch;
        let n = sc.diag.len();
        if n == 0 || sc.coef.len() != sc.nl.n_pairs() {
            return (0.0, 0.0);
        }
        let a = CsrMatrix {
            start: &sc.nl.start,
            col: &sc.nl.j,
            coef: &sc.coef,
            diag: &sc.diag,
        };
        sc.pcg_bench.resize(n, 1.0);
        sc.tmp_f.resize(n, 0.0);
        a.apply(&sc.pcg_bench, &mut sc.tmp_f);
        let t = std::time::Instant::now();
        for _ in 0..reps.max(1) {
            a.apply(&sc.pcg_bench, &mut sc.tmp_f);
            std::hint::black_box(&sc.tmp_f);
        }
        let per = t.elapsed().as_secs_f64() / reps.max(1) as f64;
        let bytes = 32.0 * n as f64 + 12.0 * sc.coef.len() as f64;
        (per, bytes)
    }

    /// Step 7: PCG (Jacobi or AMG). The paper's scheme starts from the last pressure
    /// (spec §4.6); the shipped one solves its α part from the last p_α and its
    /// increment from (1 − f) pⁿ, the two in lock step (`pcg::solve_pair`).
    pub(super) fn solve_ppe(&mut self, dt: f64) -> Result<pcg::PcgResult, SolverError> {
        let sc = &mut self.scratch;
        let p = &self.state.particles;
        let n = p.len();
        sc.x.resize(n, 0.0);
        let incremental = self.params.scheme.incremental();
        let pp = &sc.p_prev;
        sc.x.par_iter_mut().enumerate().for_each(|(i, x)| {
            // The paper's scheme starts from the last pressure. The increment starts
            // from (1 − f) pⁿ = pⁿ − p_prev, its value where the pressure has settled
            // (the fixed point of pⁿ⁺¹ = (1 − ω) pⁿ + ω (f pⁿ + δp) is δp = (1 − f) p):
            // the same solution to the tolerance, with fewer iterations (the standard
            // case's first 0.1 s 16.4 -> 15.4 per step, docs/performance.md).
            *x = match (sc.active[i], incremental) {
                (false, _) => 0.0,
                (true, false) => p.p[i],
                (true, true) => p.p[i] - pp[i],
            };
        });
        let a = CsrMatrix {
            start: &sc.nl.start,
            col: &sc.nl.j,
            coef: &sc.coef,
            diag: &sc.diag,
        };
        let amg = match self.params.cg.preconditioner {
            crate::Preconditioner::Jacobi => None,
            crate::Preconditioner::Amg => {
                // Aggregates: the cells of a 2 d0 grid (crate::amg).
                let s0 = 2.0 * self.params.d0;
                sc.agg_cell.clear();
                sc.agg_cell.extend((0..n).map(|i| {
                    sc.active[i].then(|| {
                        let mut c = [0i64; 3];
                        for (k, ck) in c.iter_mut().enumerate().take(D) {
                            *ck = (p.pos[i][k] / s0).floor() as i64;
                        }
                        c
                    })
                }));
                sc.amg.setup(&a, &sc.agg_cell);
                Some(&mut sc.amg)
            }
        };
        let (step, time, tolerance) = (self.state.step, self.state.time, self.params.cg.tolerance);
        // The relative tolerance that leaves at most the case's divergence error
        // (`CgParams::divergence_error`): RMS(r) Δt/ρ0 ≤ η, i.e. ‖r‖ ≤ η ρ0 √N / Δt.
        // The paper's scheme solves the whole pressure each step, not an increment whose
        // leftover the next step's source takes up: it keeps the relative tolerance.
        let eta = if self.params.scheme.incremental() {
            self.params.cg.divergence_error
        } else {
            0.0
        };
        let eta_abs = if eta > 0.0 {
            let n_unknowns = sc.active.iter().filter(|a| **a).count();
            eta * self.params.rho0 * (n_unknowns as f64).sqrt() / dt
        } else {
            0.0
        };
        let tol_for = |b: &[f64]| -> f64 {
            if eta_abs == 0.0 {
                return tolerance;
            }
            let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
            if bnorm > 0.0 {
                tolerance.max((eta_abs / bnorm).min(0.5))
            } else {
                tolerance
            }
        };
        let tol_alpha = tol_for(&sc.rhs_alpha).max(self.params.cg.alpha_tolerance);
        let tol_div = tol_for(&sc.rhs);
        let cg_failed = |r: &pcg::PcgResult, tolerance: f64| SolverError::CgNotConverged {
            step,
            time,
            iterations: r.iterations,
            residual: r.residual,
            tolerance,
        };
        // The α part of the incremental scheme, on the Morris Laplacian, solved whole
        // each step, warm-started from the last one: its source is a density error, not
        // a divergence, and carried from step to step it would integrate that error (an
        // integral controller on the density). (A zero source returns x = 0 at once.)
        // The two solves of the incremental scheme run together (`pcg::solve_pair`:
        // one pass over the matrices for both while both iterate, each the result of
        // its own solve bit for bit).
        let mut alpha_iterations = 0;
        let mut res = if incremental {
            sc.x_alpha.resize(n, 0.0);
            sc.x_alpha.par_iter_mut().enumerate().for_each(|(i, x)| {
                *x = if sc.active[i] { p.p_alpha[i] } else { 0.0 };
            });
            let [ra, rd] = pcg::solve_pair(
                &a,
                [&sc.rhs_alpha, &sc.rhs],
                [&mut sc.x_alpha, &mut sc.x],
                [tol_alpha, tol_div],
                self.params.cg.max_iterations,
                &mut sc.pcg,
                amg,
            );
            if !ra.converged {
                return Err(cg_failed(&ra, tol_alpha));
            }
            alpha_iterations = ra.iterations;
            rd
        } else {
            pcg::solve(
                &a,
                &sc.rhs,
                &mut sc.x,
                tol_div,
                self.params.cg.max_iterations,
                &mut sc.pcg,
                amg,
            )
        };
        if incremental {
            // p^{n+1} = (1 − ω) p^n + ω (f p^n + δp) for the divergence part, plus this
            // step's α part (`INCREMENT_RELAXATION`; p_prev holds f p^n).
            let w = INCREMENT_RELAXATION;
            let active = &sc.active;
            sc.x.par_iter_mut()
                .zip(sc.x_alpha.par_iter())
                .zip(sc.p_prev.par_iter())
                .enumerate()
                .for_each(|(i, ((x, xa), pp))| {
                    let pn = if active[i] { p.p[i] } else { 0.0 };
                    *x = (1.0 - w) * pn + w * (pp + *x) + xa;
                });
            res.iterations += alpha_iterations;
        }
        if !res.converged {
            return Err(cg_failed(&res, tol_div));
        }
        if let Some(i) = sc.x.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite {
                step: self.state.step,
                time: self.state.time,
                particle: p.id[i],
                quantity: "pressure",
            });
        }
        Ok(res)
    }
}
