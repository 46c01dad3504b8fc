//! Air ghost particles over the free surface (ARCHITECTURE.md, "Air ghosts").
//!
//! Ghosts fill the empty sites of a d0 lattice (the initial one) within the kernel
//! support of the free-surface particles, on their air side (`AirGhosts::build`). A
//! ghost is air at the ambient pressure p = 0 whose velocity is that of its nearest
//! fluid particle, its parent: in the difference divergence (Asai 2012, Eq. (2.18)) it
//! completes the kernel support that the air cuts off, so that a uniform velocity has
//! no divergence next to the surface either. The corrector's pressure gradient is the
//! exact adjoint of that divergence (crate::solver), so the projection cannot add
//! kinetic energy, and through the ghosts the surface rows get the pressure support
//! that the truncated kernel otherwise takes from them.

use crate::kernel::QuinticSpline;
use crate::neighbours::{par_rows_mut, Grid, NeighbourList};
use crate::particles::Kind;
use nalgebra::SVector;
use rayon::prelude::*;

/// The air ghosts of one step: positions, parents and the ghost–particle pairs within
/// the kernel support, in both directions. Scratch: rebuilt every step.
#[derive(Debug, Clone, Default)]
pub struct AirGhosts<const D: usize> {
    /// Ghost positions (m), in lattice-site order.
    pub pos: Vec<SVector<f64, D>>,
    /// Parent of each ghost: the nearest fluid particle (index into the sorted
    /// particle arrays), whose velocity the ghost carries.
    pub parent: Vec<u32>,
    /// The ghosts whose parent is particle i are `own[own_start[i]..own_start[i + 1]]`.
    pub own_start: Vec<usize>,
    /// See `own_start`.
    pub own: Vec<u32>,
    /// Ghost g's particle neighbours are `g_pairs[g_start[g]..g_start[g + 1]]`:
    /// (particle index, kernel gradient factor F with ∇_gW_gj = F (x_g − x_j)).
    pub g_start: Vec<usize>,
    /// See `g_start`.
    pub g_pairs: Vec<(u32, f64)>,
    /// Particle i's ghost neighbours are `r_pairs[r_start[i]..r_start[i + 1]]`:
    /// (ghost index, F), ordered by ghost index.
    pub r_start: Vec<usize>,
    /// See `r_start`.
    pub r_pairs: Vec<(u32, f64)>,
    /// Outward unit normal n̂ = −Σ_j V_j ∇_iW_ij / |…| of each free-surface fluid
    /// particle (the sum leaves out the dry dummies above the waterline), zero for
    /// every other particle.
    pub normal: Vec<SVector<f64, D>>,
    c_start: Vec<usize>,
    keys: Vec<u64>,
    valid: Vec<bool>,
    cursor: Vec<usize>,
}

/// What the ghost construction reads of one step.
pub struct GhostInput<'a, const D: usize> {
    /// Neighbour-search grid with the particles sorted into it.
    pub grid: &'a Grid<D>,
    /// Particle positions (m), sorted by cell.
    pub pos: &'a [SVector<f64, D>],
    /// Particle kinds.
    pub kind: &'a [Kind],
    /// Free-surface flags of this step.
    pub free_surface: &'a [bool],
    /// PPE unknowns of this step. A fluid particle that is not one (spray) neither
    /// lays nor parents ghosts.
    pub active: &'a [bool],
    /// This step's neighbour list.
    pub nl: &'a NeighbourList,
    /// The kernel.
    pub kernel: &'a QuinticSpline,
    /// Particle spacing d0 (m): the ghost lattice's spacing.
    pub d0: f64,
    /// A point of the ghost lattice (m): an initial fluid particle position.
    pub origin: SVector<f64, D>,
    /// Particle volume V (m^D).
    pub volume: f64,
    /// Particle mass (kg, or kg/m in 2D).
    pub mass: f64,
    /// Reference (lattice) density (kg/m³).
    pub rho_ref: f64,
}

/// Largest kernel-summed particle density at a ghost site, as a fraction of the
/// lattice density.
const MAX_SITE_DENSITY: f64 = 0.7;

/// Resize `v` to `n`, reserving half as much again when it must grow, so that a ghost
/// count that creeps up from step to step does not reallocate every step.
pub(crate) fn resize_slack<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) {
    if n > v.capacity() {
        v.reserve_exact(n + n / 2 - v.len());
    }
    v.resize(n, fill);
}

fn reserve_slack<T>(v: &mut Vec<T>, n: usize) {
    if n > v.capacity() {
        v.reserve_exact(n + n / 2 - v.len());
    }
}

const KEY_BITS: u32 = 21;
const KEY_OFF: i64 = 1 << (KEY_BITS - 1);

fn encode<const D: usize>(c: &[i64; D]) -> u64 {
    let mut k = 0u64;
    for a in 0..D {
        k = (k << KEY_BITS) | ((c[a] + KEY_OFF) as u64 & ((1 << KEY_BITS) - 1));
    }
    k
}

fn decode<const D: usize>(mut k: u64) -> [i64; D] {
    let mut c = [0i64; D];
    for a in (0..D).rev() {
        c[a] = (k & ((1 << KEY_BITS) - 1)) as i64 - KEY_OFF;
        k >>= KEY_BITS;
    }
    c
}

impl<const D: usize> AirGhosts<D> {
    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there are no ghosts.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Whether particle k lies across the free surface from ghost g's parent a: more
    /// than d0/2 beyond a along its outward normal, n̂_a·(x_k − x_a) > d0/2 (the surface
    /// lies d0/2 outside its particles). A ghost couples to a dummy wall particle only
    /// on the water's side of the surface: a ghost in the air gap between a jet and the
    /// wall ahead of it would carry the jet's velocity into the wall's PPE rows, and
    /// the wall would push the jet back while it is still 2–3 d0 away
    /// (docs/research/2026-12-20-ghosts-across-the-gap.md). Where the surface meets a
    /// wall it runs along (the still tank's contact line) n̂_a is parallel to the wall
    /// and the coupling stays, which holds the contact line's hydrostatic balance.
    pub fn across_surface(
        &self,
        g: usize,
        pos: &[SVector<f64, D>],
        k: usize,
        half_d0: f64,
    ) -> bool {
        match self.parent[g] {
            u32::MAX => false,
            a => {
                let a = a as usize;
                self.normal[a].dot(&(pos[k] - pos[a])) > half_d0
            }
        }
    }

    /// Rebuild the ghosts for this step: the sites of the d0 lattice through `origin`
    /// that lie within the kernel support of a free-surface fluid particle, on the air
    /// side of it (n̂·(y − x_i) ≥ 0, n̂ = −Σ_j V_j ∇_iW_ij / |…|), inside the domain, and
    /// farther than 3d0/4 from every particle.
    pub fn build(&mut self, inp: &GhostInput<'_, D>) {
        let n = inp.pos.len();
        let support = inp.kernel.support();
        let r2max = support * support;
        let block2 = (0.75 * inp.d0).powi(2);
        let (grid, pos, nl, d0, origin) = (inp.grid, inp.pos, inp.nl, inp.d0, inp.origin);
        let reach = (support / d0).ceil() as i64;
        let side = (2 * reach + 1) as usize;
        let n_sites = side.pow(D as u32);
        // Outward normal of a surface particle, or None.
        let normal = |i: usize| -> Option<SVector<f64, D>> {
            if inp.kind[i] != Kind::Fluid || !inp.free_surface[i] || !inp.active[i] {
                return None;
            }
            let mut gc = SVector::<f64, D>::zeros();
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                // The dry wall above the waterline (dummies flagged as air) is not part
                // of the water's surface: counted, it tilts the normal of the particles
                // where the surface meets the wall away from it, and that tilt gave the
                // surface rows next to the side walls a static instability
                // (docs/research/2026-12-21-architecture-record.md: σ 2.97 → 2.13 1/s at d0 = 0.02).
                // Nor is a dummy out of the PPE (a dry one at the kernel's edge).
                if inp.kind[j] == Kind::Wall && (inp.free_surface[j] || !inp.active[j]) {
                    continue;
                }
                gc += (inp.volume * nl.grad[k]) * (pos[i] - pos[j]);
            }
            let len = gc.norm();
            (len > 0.0 && len.is_finite()).then(|| -gc / len)
        };
        // Candidate lattice sites of surface particle i, passed to `f` as keys.
        let sites = |i: usize, nhat: &SVector<f64, D>, f: &mut dyn FnMut(u64)| {
            let rel = (pos[i] - origin) / d0;
            let mut base = [0i64; D];
            for a in 0..D {
                base[a] = rel[a].round() as i64;
            }
            for s in 0..n_sites {
                let mut rem = s;
                let mut c = [0i64; D];
                let mut y = origin;
                for a in 0..D {
                    c[a] = base[a] + (rem % side) as i64 - reach;
                    rem /= side;
                    y[a] += c[a] as f64 * d0;
                }
                let dy = y - pos[i];
                if dy.norm_squared() < r2max && dy.dot(nhat) >= 0.0 {
                    f(encode(&c));
                }
            }
        };
        resize_slack(&mut self.normal, n, SVector::<f64, D>::zeros());
        self.normal
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, nh)| *nh = normal(i).unwrap_or_else(SVector::zeros));
        let normals = &self.normal;
        let normal = |i: usize| (normals[i] != SVector::<f64, D>::zeros()).then_some(normals[i]);
        resize_slack(&mut self.cursor, n, 0);
        self.cursor.par_iter_mut().enumerate().for_each(|(i, cnt)| {
            *cnt = 0;
            if let Some(nhat) = normal(i) {
                sites(i, &nhat, &mut |_| *cnt += 1);
            }
        });
        self.c_start.resize(n + 1, 0);
        self.c_start[0] = 0;
        for i in 0..n {
            self.c_start[i + 1] = self.c_start[i] + self.cursor[i];
        }
        resize_slack(&mut self.keys, self.c_start[n], 0);
        par_rows_mut(&self.c_start, &mut self.keys, &|i, row: &mut [u64]| {
            if let Some(nhat) = normal(i) {
                let mut k = 0;
                sites(i, &nhat, &mut |key| {
                    row[k] = key;
                    k += 1;
                });
            }
        });
        self.keys.par_sort_unstable();
        self.keys.dedup();
        // Keep the sites in the domain and away from every particle.
        let keys = &self.keys;
        let kernel = inp.kernel;
        resize_slack(&mut self.valid, keys.len(), false);
        self.valid.par_iter_mut().enumerate().for_each(|(s, ok)| {
            let c = decode::<D>(keys[s]);
            let mut y = origin;
            for a in 0..D {
                y[a] += c[a] as f64 * d0;
            }
            *ok = match grid.coords(&y) {
                None => false,
                Some(cell) => {
                    let mut free = true;
                    let mut wsum = 0.0;
                    grid.for_each_range(&cell, |s, e| {
                        for xj in &pos[s..e] {
                            let r2 = (y - xj).norm_squared();
                            free &= r2 >= block2;
                            if r2 < r2max {
                                wsum += kernel.w(r2.sqrt());
                            }
                        }
                    });
                    // A hole inside the fluid is not air: its particle density is
                    // near full (a site one d0 over a flat surface has about 0.35).
                    free && inp.mass * wsum < MAX_SITE_DENSITY * inp.rho_ref
                }
            };
        });
        self.pos.clear();
        let n_valid = self.valid.iter().filter(|v| **v).count();
        reserve_slack(&mut self.pos, n_valid);
        for (s, &key) in self.keys.iter().enumerate() {
            if self.valid[s] {
                let c = decode::<D>(key);
                let mut y = origin;
                for a in 0..D {
                    y[a] += c[a] as f64 * d0;
                }
                self.pos.push(y);
            }
        }
        let ng = self.pos.len();
        // Ghost → particle pairs within the support.
        let gpos = &self.pos;
        resize_slack(&mut self.cursor, ng.max(n), 0);
        self.cursor.truncate(ng);
        self.cursor.par_iter_mut().enumerate().for_each(|(g, cnt)| {
            let y = gpos[g];
            let mut m = 0;
            if let Some(c) = grid.coords(&y) {
                grid.for_each_range(&c, |s, e| {
                    m += pos[s..e]
                        .iter()
                        .filter(|xj| (y - *xj).norm_squared() < r2max)
                        .count();
                });
            }
            *cnt = m;
        });
        resize_slack(&mut self.g_start, ng + 1, 0);
        self.g_start[0] = 0;
        for g in 0..ng {
            self.g_start[g + 1] = self.g_start[g] + self.cursor[g];
        }
        resize_slack(&mut self.g_pairs, self.g_start[ng], (0, 0.0));
        par_rows_mut(&self.g_start, &mut self.g_pairs, &|g,
                                                         row: &mut [(
            u32,
            f64,
        )]| {
            let y = gpos[g];
            let mut k = 0;
            if let Some(c) = grid.coords(&y) {
                grid.for_each_range(&c, |s, e| {
                    for (jj, xj) in pos[s..e].iter().enumerate() {
                        let r2 = (y - xj).norm_squared();
                        if r2 < r2max {
                            row[k] = ((s + jj) as u32, kernel.grad_factor(r2.sqrt()));
                            k += 1;
                        }
                    }
                });
            }
        });
        // Parent: the nearest fluid particle that is a PPE unknown (not spray).
        resize_slack(&mut self.parent, ng, 0);
        let (g_start, g_pairs) = (&self.g_start, &self.g_pairs);
        self.parent.par_iter_mut().enumerate().for_each(|(g, par)| {
            let mut best = (f64::INFINITY, u32::MAX);
            for &(j, _) in &g_pairs[g_start[g]..g_start[g + 1]] {
                if inp.kind[j as usize] == Kind::Fluid && inp.active[j as usize] {
                    let d = (gpos[g] - pos[j as usize]).norm_squared();
                    if d < best.0 {
                        best = (d, j);
                    }
                }
            }
            *par = best.1;
        });
        self.own_start.clear();
        self.own_start.resize(n + 1, 0);
        for &par in &self.parent {
            if par != u32::MAX {
                self.own_start[par as usize + 1] += 1;
            }
        }
        for i in 0..n {
            self.own_start[i + 1] += self.own_start[i];
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.own_start[..n]);
        resize_slack(&mut self.own, self.own_start[n], 0);
        for (g, &par) in self.parent.iter().enumerate() {
            if par != u32::MAX {
                let c = &mut self.cursor[par as usize];
                self.own[*c] = g as u32;
                *c += 1;
            }
        }
        // The transpose, particle → ghosts, in ghost order.
        self.r_start.clear();
        self.r_start.resize(n + 1, 0);
        for &(j, _) in &self.g_pairs {
            self.r_start[j as usize + 1] += 1;
        }
        for i in 0..n {
            self.r_start[i + 1] += self.r_start[i];
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.r_start[..n]);
        resize_slack(&mut self.r_pairs, self.g_pairs.len(), (0, 0.0));
        for g in 0..ng {
            for &(j, f) in &self.g_pairs[self.g_start[g]..self.g_start[g + 1]] {
                let c = &mut self.cursor[j as usize];
                self.r_pairs[*c] = (g as u32, f);
                *c += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// A dummy beyond the surface of a ghost's parent (across the air gap ahead of a
    /// jet) is across; one beside or below the parent (the wall the water runs along)
    /// is not, nor is any particle for a ghost without a parent.
    #[test]
    fn a_wall_ahead_of_the_surface_is_across_and_one_beside_it_is_not() {
        let d0 = 0.01;
        // Particle 0 is a jet tip facing +x.
        let mut air = AirGhosts::<2> {
            parent: vec![0],
            normal: vec![Vector2::new(1.0, 0.0); 4],
            ..Default::default()
        };
        let pos = vec![
            Vector2::new(0.0, 0.0),
            Vector2::new(3.0 * d0, 0.0),
            Vector2::new(0.0, -d0),
            Vector2::new(0.4 * d0, -2.0 * d0),
        ];
        assert!(air.across_surface(0, &pos, 1, 0.5 * d0));
        assert!(!air.across_surface(0, &pos, 2, 0.5 * d0));
        assert!(!air.across_surface(0, &pos, 3, 0.5 * d0));
        air.parent = vec![u32::MAX];
        assert!(!air.across_surface(0, &pos, 1, 0.5 * d0));
    }
}
