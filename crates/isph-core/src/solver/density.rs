//! Density and the free surface (steps 2–3 of spec §8): the kernel-summed densities
//! (Asai 2012, Eq. (3.2)), the free-surface flags (neighbour count, Sec. 3.5, or density
//! ratio), the wet and dry dummies (spec §5.2), the air ghosts over the surface and
//! their owners, and the release of isolated fluid.
//!
//! Reads the positions, kinds and neighbour list; writes ρ, the free-surface flags and
//! the air ghosts (scratch).

use super::*;

impl<const D: usize> Solver<D> {
    /// Steps 2–3: kernel-summed density (Asai 2012, Eq. (3.2)), free-surface flags by
    /// neighbour count (Sec. 3.5), wet/dry dummies (spec §5.2). Returns the number of
    /// PPE unknowns and of free-surface particles.
    pub(super) fn densities_and_flags(&mut self) -> (usize, usize) {
        let p = &mut self.state.particles;
        let sc = &mut self.scratch;
        let nl = &sc.nl;
        let n = p.len();
        let m = self.params.mass();
        let w0 = self.kernel.w(0.0);
        let kind = &p.kind;
        let pos = &p.pos;
        let gn = self.params.gravity.norm();
        // Unit vector against gravity; with no gravity nothing is "above".
        let (up, half_d0) = if gn > 0.0 {
            (-self.params.gravity / gn, 0.5 * self.params.d0)
        } else {
            (SVector::<f64, D>::zeros(), f64::INFINITY)
        };
        p.rho.par_iter_mut().enumerate().for_each(|(i, rho)| {
            let s: f64 = nl.w[nl.start[i]..nl.start[i + 1]].iter().sum();
            *rho = m * (w0 + s);
        });
        sc.active.resize(n, false);
        sc.excluded.resize(n, false);
        // Free surface (Asai 2012, Sec. 3.5): a particle with fewer than N_th neighbours
        // (fluid and dummy, self included) within 3h has p = 0. The test is applied to
        // the dummies that fluid can reach as well as to fluid, as in MPS (Koshizuka &
        // Oka 1996): a wall under air or above the waterline then has p = 0 instead of
        // a floating pressure (ARCHITECTURE.md, "walls and the free surface").
        // Dummies with no fluid within 3h ("dry") are excluded from the PPE (spec §5.2 (b)).
        let criterion = self.params.surface_criterion;
        let under2 = (UNDER_DUMMY * self.params.d0).powi(2);
        let ghosts = self.params.scheme.air_ghosts();
        let rho = &p.rho;
        let rref = self.rho_ref;
        let neumann = self.params.scheme.wall_rows == WallRows::Neumann;
        let v = self.params.volume();
        sc.active
            .par_iter_mut()
            .zip(sc.excluded.par_iter_mut())
            .zip(p.free_surface.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((act, exc), fs))| {
                let row = &nl.j[nl.start[i]..nl.start[i + 1]];
                let touched = kind[i] == Kind::Fluid
                    || if neumann {
                        let fluid: f64 = (nl.start[i]..nl.start[i + 1])
                            .filter(|&k| kind[nl.j[k] as usize] == Kind::Fluid)
                            .map(|k| nl.w[k])
                            .sum();
                        v * fluid >= WET_DUMMY_FLUID
                    } else {
                        row.iter().any(|&j| kind[j as usize] == Kind::Fluid)
                    };
                // Fluid with no fluid above it (by more than d0/2): a wall particle
                // higher than i does not confine it and is not counted, or the wall
                // above the waterline would hide the free surface where it meets the
                // wall (ARCHITECTURE.md, "walls and the free surface").
                let count = || {
                    if kind[i] != Kind::Fluid {
                        return nl.count[i];
                    }
                    let submerged = row.iter().any(|&j| {
                        let j = j as usize;
                        kind[j] == Kind::Fluid && (pos[j] - pos[i]).dot(&up) > half_d0
                    });
                    if submerged {
                        return nl.count[i];
                    }
                    1 + row
                        .iter()
                        .filter(|&&j| {
                            let j = j as usize;
                            kind[j] == Kind::Fluid || (pos[j] - pos[i]).dot(&up) <= half_d0
                        })
                        .count() as u32
                };
                let surface = touched
                    && if ghosts && kind[i] == Kind::Wall {
                        // With air ghosts a dummy is air (p = 0) only where no fluid
                        // within 3h reaches its level (to within d0/2), the wall above
                        // the waterline, and none lies right under it (within
                        // `UNDER_DUMMY` of its vertical), the underside of a floating
                        // body or a lid the water touches. Elsewhere it is a PPE unknown,
                        // as the fluid next to it (ARCHITECTURE.md, "Air ghosts").
                        !row.iter().any(|&j| {
                            let j = j as usize;
                            if kind[j] != Kind::Fluid {
                                return false;
                            }
                            let d = pos[j] - pos[i];
                            let v = d.dot(&up);
                            v > -half_d0 || (v < 0.0 && (d - up * v).norm_squared() < under2)
                        })
                    } else {
                        match criterion {
                            SurfaceCriterion::NeighbourCount { threshold } => count() < threshold,
                            SurfaceCriterion::Density { ratio } => rho[i] < ratio * rref,
                        }
                    };
                *fs = surface;
                // With air ghosts the free surface is where the ghosts are: the surface
                // fluid keeps its flag (it lays the ghosts) but is a PPE unknown.
                // Spray, a surface particle with at most two others in its support
                // (ρ < SPRAY_DENSITY ρ_ref), is not a continuum but a drop in the air:
                // p = 0, as the paper's free surface. As an unknown its row coupled to
                // ghosts only, and the α-term's density deficit of a lone particle
                // (82 %) drove it to −1e3 … −1e10 ρgH (ARCHITECTURE.md, "Air ghosts").
                let spray = rho[i] < SPRAY_DENSITY * rref;
                *act = touched && (!surface || (ghosts && kind[i] == Kind::Fluid && !spray));
                *exc = !touched;
            });
        let n_unknowns = sc.active.iter().filter(|a| **a).count();
        let n_fs = p.free_surface.iter().filter(|a| **a).count();
        (n_unknowns, n_fs)
    }

    /// Step 3b (with air ghosts): lay this step's ghosts (crate::ghosts).
    pub(super) fn build_air_ghosts(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        sc.air.build(&crate::ghosts::GhostInput {
            grid: &self.grid,
            pos: &p.pos,
            kind: &p.kind,
            free_surface: &p.free_surface,
            active: &sc.active,
            nl: &sc.nl,
            kernel: &self.kernel,
            d0: self.params.d0,
            origin: self.lattice_origin,
            volume: self.params.volume(),
            mass: self.params.mass(),
            rho_ref: self.rho_ref,
        });
    }

    /// With air ghosts the surface fluid is a PPE unknown; a particle with neither a
    /// particle nor a ghost within 3h (a lone drop the ghost lattice missed) has no
    /// coupling in the PPE (a zero row, which stopped the CG with a 0/0 in the
    /// preconditioner), so it is made air: p = 0. Returns how many were released.
    pub(super) fn release_isolated(&mut self) -> usize {
        let sc = &mut self.scratch;
        let (nl, air) = (&sc.nl, &sc.air);
        let mut released = 0;
        for (i, a) in sc.active.iter_mut().enumerate() {
            if *a && nl.start[i + 1] == nl.start[i] && air.r_start[i + 1] == air.r_start[i] {
                *a = false;
                released += 1;
            }
        }
        released
    }

    /// With air ghosts, the free-surface fluid particle nearest to each dummy above
    /// the waterline (an air dummy: inactive, flagged as surface), or u32::MAX.
    /// Without ghosts it stays all u32::MAX (`ghosts` is a fixed parameter).
    pub(super) fn find_air_owners(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let nl = &sc.nl;
        let active = &sc.active;
        let free_surface = &p.free_surface;
        let ghosts = self.params.scheme.air_ghosts();
        sc.air_owner.resize(n, u32::MAX);
        if ghosts {
            sc.air_owner.par_iter_mut().enumerate().for_each(|(j, o)| {
                *o = u32::MAX;
                if p.kind[j] != Kind::Wall || active[j] || !free_surface[j] {
                    return;
                }
                let mut best = f64::INFINITY;
                let mut nearest = usize::MAX;
                for &k in &nl.j[nl.start[j]..nl.start[j + 1]] {
                    let k = k as usize;
                    let d = (p.pos[k] - p.pos[j]).norm_squared();
                    if p.kind[k] == Kind::Fluid && d < best {
                        (best, nearest) = (d, k);
                    }
                }
                if nearest != usize::MAX && free_surface[nearest] {
                    *o = nearest as u32;
                }
            });
        }
    }
}
