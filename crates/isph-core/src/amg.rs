//! Geometric-aggregation algebraic multigrid, used as a preconditioner of the PPE's CG
//! (an extension of the paper's Jacobi-PCG, chosen with
//! `ppe.preconditioner = "amg"`).
//!
//! Aggregates are the cells of nested grids over the particles (2 d0, 4 d0, …): the
//! PPE is a particle Laplacian, so geometry gives well-shaped aggregates at no search
//! cost. The prolongation is piecewise constant and the coarse operators are Galerkin,
//! A_c = Pᵀ A P. One application is a symmetric cycle with damped-Jacobi smoothing
//! (V(1,1), with two visits of each coarse level above `W_CYCLE_ROWS` unknowns),
//! over-corrected coarse corrections (`OVER_CORRECTION`) and an envelope Cholesky solve
//! on the coarsest level, so it is an SPD preconditioner for CG. The cycle's two fine-level products use a compact f32 copy
//! of the fine matrix (nonzero couplings only); the CG's own product stays in f64, so
//! the converged pressure is that of the f64 system. Setup runs every step (the matrix
//! changes); every loop has a fixed order (the Galerkin products build fixed chunks of
//! rows in parallel), so the result does not depend on the thread count, and all
//! buffers are kept, so nothing is allocated once they have grown.

use crate::csr::CsrMatrix;
use crate::neighbours::par_rows_mut;
use rayon::prelude::*;

/// Damping of the Jacobi smoother. CG iterations per step at 0.65 / 0.8 / 0.9 / 1.0
/// (docs/performance.md, "Issue 32, third pass"): the standard dam break to 0.4 s
/// 16.3 / 14.1 / 13.1 / 13.3, the small one 10.7 / 10.1 / 9.9 / 10.0, Zhou at d0 = 0.01
/// 16.0 / 13.6 / 12.9 / 12.8, the still tank 10.8 / 8.4 / 7.8 / 8.2, SPHERIC at d0 =
/// 0.04 (3D) 13.4 / 11.1 / 9.8 / 9.0.
const OMEGA: f64 = 0.9;
/// Over-correction of the coarse-grid corrections in a hierarchy of more than one coarse
/// level: the prolonged correction is scaled by this factor. A piecewise-constant
/// prolongation underestimates a smooth error's amplitude, and the scaling restores
/// most of it (over-correction, Blaheta 1986; Braess 1995). Fewer CG
/// iterations per step at 1.5 against 1: the standard dam break 23.4 → 16.1, Zhou at
/// d0 = 0.01 22.1 → 16.4, the still tank 14.7 → 11.8, SPHERIC at d0 = 0.04 (3D) 14.8 →
/// 13.5 (1.7: 16.2 and 14.7 on the first and last). A two-level hierarchy, whose one coarse level is
/// solved exactly, keeps 1 (the small dam break: 11.3 at 1, 12.1 at 1.5). The cycle
/// stays symmetric, so it is still an SPD preconditioner.
const OVER_CORRECTION: f64 = 1.5;
/// A coarse level of more than this many unknowns is solved by two cycles of the next
/// (a W-cycle there), a smaller one by one (a V-cycle). The V-cycle's CG iterations per
/// step grow with N (the standard dam break's layout from t = 0: 10.1 at 6 800
/// particles, 12.4 at 23 600, 16.3 at 87 000, 20.3 at 174 000); with the W-cycle on the
/// large levels 10.1, 9.6, 9.6, 10.1, and the CG phase 0 %, −4 to −10 %, −16 %, −30 %
/// (SPHERIC at d0 = 0.02, 3D: 15.0 → 10.4 iterations, −23 %; docs/performance.md,
/// "Issue 32, fourth pass"). Below the bound the second visit of the small levels
/// (each visited 2^depth times in a full W-cycle, the coarsest solve with them) costs
/// more than it saves. The second cycle x ← x + B(b − A x) has the operator 2B − BAB,
/// SPD while the eigenvalues of BA stay below 2: with over-correction ω_c < 2 they stay
/// at most ω_c, since the two cycles map (0, 2) into (0, 1].
const W_CYCLE_ROWS: usize = 2000;
/// Stop coarsening at this many unknowns (then an envelope Cholesky solve).
const COARSEST: usize = 400;
/// At most this many levels below the fine one.
const MAX_LEVELS: usize = 12;

/// One coarse level: its Galerkin matrix and the map from the finer level.
#[derive(Debug, Clone, Default)]
struct Level {
    n: usize,
    /// CSR of the off-diagonal entries A_IJ (I ≠ J).
    start: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
    diag: Vec<f64>,
    /// Members (finer-level nodes) of each node: `members[mstart[I]..mstart[I + 1]]`.
    mstart: Vec<usize>,
    members: Vec<u32>,
    /// Grid cell of each node (at this level's cell size).
    key: Vec<[i64; 3]>,
    b: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    xw: Vec<f64>,
}

/// Scratch and hierarchy of the AMG preconditioner.
#[derive(Debug, Clone, Default)]
pub struct Amg {
    /// Levels in use: `levels[..depth]` (buffers beyond are kept for reuse).
    depth: usize,
    levels: Vec<Level>,
    /// Fine node → level-1 node (u32::MAX for rows outside the PPE).
    fine_parent: Vec<u32>,
    /// Level ℓ node → level ℓ+1 node, for ℓ ≥ 1 (index ℓ − 1).
    parents: Vec<Vec<u32>>,
    order: Vec<([i64; 3], u32)>,
    /// Scratch of the Galerkin products, one per fixed row chunk.
    chunks: Vec<RowChunk>,
    chol: Vec<f64>,
    /// First nonzero column of each row of the coarsest operator (its envelope).
    chol_first: Vec<usize>,
    chol_ok: bool,
    fine_r: Vec<f64>,
    /// The fine matrix's nonzero off-diagonal couplings as (column, f32 value), row
    /// offsets in `fine_start`: the smoother's copy of `a` (see `Amg::compact_fine`).
    fine_start: Vec<usize>,
    fine_ent: Vec<(u32, f32)>,
}

impl Amg {
    /// Number of levels below the fine one (after [`Amg::setup`]).
    pub fn n_levels(&self) -> usize {
        self.depth
    }

    /// Unknowns per level, fine first.
    pub fn sizes(&self, n_fine: usize) -> Vec<usize> {
        std::iter::once(n_fine)
            .chain(self.levels[..self.depth].iter().map(|l| l.n))
            .collect()
    }

    /// Build the hierarchy for `a`. `cell[i]` is the 2 d0 grid cell of row i's particle,
    /// `None` for rows outside the PPE (identity rows).
    pub fn setup(&mut self, a: &CsrMatrix<'_>, cell: &[Option<[i64; 3]>]) {
        let n = a.diag.len();
        self.fine_parent.clear();
        self.fine_parent.resize(n, u32::MAX);
        // Level 1 from the fine rows.
        self.order.clear();
        self.order.extend(
            cell.iter()
                .enumerate()
                .filter_map(|(i, c)| c.map(|c| (c, i as u32))),
        );
        let mut depth = 0;
        if self.order.len() > COARSEST {
            self.order.par_sort_unstable();
            if self.levels.is_empty() {
                self.levels.push(Level::default());
            }
            group(&self.order, &mut self.levels[0], &mut self.fine_parent);
            galerkin_fine(a, &self.fine_parent, &mut self.levels[0], &mut self.chunks);
            depth = 1;
            while depth < MAX_LEVELS && self.levels[depth - 1].n > COARSEST {
                let (done, rest) = self.levels.split_at_mut(depth);
                let fine = &done[depth - 1];
                self.order.clear();
                self.order.extend(
                    fine.key
                        .iter()
                        .enumerate()
                        .map(|(i, k)| ([k[0] >> 1, k[1] >> 1, k[2] >> 1], i as u32)),
                );
                self.order.par_sort_unstable();
                let mut next = if rest.is_empty() {
                    Level::default()
                } else {
                    std::mem::take(&mut rest[0])
                };
                if self.parents.len() < depth {
                    self.parents.push(Vec::new());
                }
                let parent = &mut self.parents[depth - 1];
                parent.clear();
                parent.resize(fine.n, u32::MAX);
                group(&self.order, &mut next, parent);
                if next.n as f64 > 0.9 * fine.n as f64 {
                    // The grid no longer coarsens (a thin region): stop here (the
                    // buffers are kept for the next setup).
                    if rest.is_empty() {
                        self.levels.push(next);
                    } else {
                        rest[0] = next;
                    }
                    break;
                }
                galerkin_coarse(fine, parent, &mut next, &mut self.chunks);
                if rest.is_empty() {
                    self.levels.push(next);
                } else {
                    rest[0] = next;
                }
                depth += 1;
            }
        }
        self.depth = depth;
        if depth > 0 {
            self.compact_fine(a);
        }
        // Dense Cholesky of the coarsest operator.
        self.chol_ok = false;
        if let Some(l) = self.levels[..depth].last() {
            let m = l.n;
            self.chol.clear();
            self.chol.resize(m * m, 0.0);
            for i in 0..m {
                self.chol[i * m + i] = l.diag[i];
                for k in l.start[i]..l.start[i + 1] {
                    self.chol[i * m + l.col[k] as usize] = l.val[k];
                }
            }
            self.chol_ok = cholesky(&mut self.chol, m, &mut self.chol_first);
        }
    }

    /// The V-cycle's copy of the fine matrix: only its nonzero couplings, values in
    /// f32 (8 instead of 12 bytes per coupling, and the zero couplings of the
    /// neighbour-list storage skipped), so the two fine products of a cycle move fewer
    /// bytes. The cycle stays a fixed symmetric operator, so CG still converges to its
    /// tolerance on the exact f64 system: the rounding changes the preconditioner,
    /// never the solution.
    fn compact_fine(&mut self, a: &CsrMatrix<'_>) {
        let n = a.diag.len();
        self.fine_start.resize(n + 1, 0);
        // Row lengths into fine_start[1..], then the prefix sum.
        self.fine_start[1..]
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, len)| {
                *len = a.coef[a.start[i]..a.start[i + 1]]
                    .iter()
                    .filter(|c| **c != 0.0)
                    .count();
            });
        self.fine_start[0] = 0;
        for i in 0..n {
            self.fine_start[i + 1] += self.fine_start[i];
        }
        self.fine_ent.resize(self.fine_start[n], (0, 0.0));
        par_rows_mut(&self.fine_start, &mut self.fine_ent, &|i, row| {
            let ks = a.start[i]..a.start[i + 1];
            let nz = a.col[ks.clone()]
                .iter()
                .zip(&a.coef[ks])
                .filter(|(_, c)| **c != 0.0);
            for (e, (&j, &c)) in row.iter_mut().zip(nz) {
                *e = (j, c as f32);
            }
        });
    }

    /// q = Ã x with the f32 copy of the fine matrix (diagonal in f64), for K vectors
    /// stored interleaved (`x[i * K + l]` is row i of vector l): the matrix is read
    /// once for all of them, and each vector's row sum runs in the order of K = 1.
    fn fine_apply<const K: usize>(&self, diag: &[f64], x: &[f64], q: &mut [f64]) {
        let (st, ent) = (&self.fine_start, &self.fine_ent);
        q.par_chunks_mut(K).enumerate().for_each(|(i, qi)| {
            let mut acc = [0.0; K];
            for (l, a) in acc.iter_mut().enumerate() {
                *a = diag[i] * x[i * K + l];
            }
            for &(j, c) in &ent[st[i]..st[i + 1]] {
                let c = f64::from(c);
                let xj = &x[j as usize * K..(j as usize + 1) * K];
                for (a, xj) in acc.iter_mut().zip(xj) {
                    *a -= c * xj;
                }
            }
            qi.copy_from_slice(&acc);
        });
    }

    /// z = M⁻¹ r: one V(1,1) cycle (Jacobi where there is no hierarchy).
    pub fn apply(&mut self, a: &CsrMatrix<'_>, r: &[f64], z: &mut [f64]) {
        self.apply_lanes::<1>(a, r, z);
    }

    /// z = M⁻¹ r for K right-hand sides stored interleaved (`r[i * K + l]`), in one
    /// pass over each level's matrix: each vector gets the result of [`Amg::apply`]
    /// bit for bit.
    pub fn apply_lanes<const K: usize>(&mut self, a: &CsrMatrix<'_>, r: &[f64], z: &mut [f64]) {
        let n = r.len() / K;
        debug_assert!(r.len() == n * K && z.len() == r.len() && a.diag.len() == n);
        if self.depth == 0 {
            z.par_chunks_mut(K).enumerate().for_each(|(i, zi)| {
                for (l, zl) in zi.iter_mut().enumerate() {
                    *zl = r[i * K + l] / a.diag[i];
                }
            });
            return;
        }
        // Pre-smoothing from zero: z = ω D⁻¹ r; residual.
        z.par_chunks_mut(K).enumerate().for_each(|(i, zi)| {
            for (l, zl) in zi.iter_mut().enumerate() {
                *zl = OMEGA * r[i * K + l] / a.diag[i];
            }
        });
        let mut fr = std::mem::take(&mut self.fine_r);
        fr.resize(n * K, 0.0);
        self.fine_apply::<K>(a.diag, z, &mut fr);
        self.fine_r = fr;
        self.fine_r
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, q)| *q = r[i] - *q);
        // Restrict to level 1.
        {
            let l = &mut self.levels[0];
            let fr = &self.fine_r;
            let (ms, mem) = (&l.mstart, &l.members);
            l.b.resize(l.n * K, 0.0);
            l.b.par_chunks_mut(K).enumerate().for_each(|(c, b)| {
                restrict_row::<K>(&mem[ms[c]..ms[c + 1]], fr, b);
            });
        }
        self.coarse_solve::<K>(0);
        // Prolong and correct; rows outside the PPE are identity rows.
        let fp = &self.fine_parent;
        let x1 = &self.levels[0].x;
        let oc = if self.depth > 1 { OVER_CORRECTION } else { 1.0 };
        z.par_chunks_mut(K).enumerate().for_each(|(i, zi)| {
            let p = fp[i];
            if p != u32::MAX {
                for (l, zl) in zi.iter_mut().enumerate() {
                    *zl += oc * x1[p as usize * K + l];
                }
            }
        });
        // Post-smoothing.
        let mut fr = std::mem::take(&mut self.fine_r);
        self.fine_apply::<K>(a.diag, z, &mut fr);
        self.fine_r = fr;
        let fr = &self.fine_r;
        z.par_chunks_mut(K).enumerate().for_each(|(i, zi)| {
            for (l, zl) in zi.iter_mut().enumerate() {
                let k = i * K + l;
                *zl += OMEGA * (r[k] - fr[k]) / a.diag[i];
            }
        });
    }

    /// Solve coarse level `c` for its `b` into its `x`: one cycle, and on a level of
    /// more than `W_CYCLE_ROWS` unknowns (not the coarsest) a second one on the first's
    /// residual, x ← x + B(b − A x): a W-cycle where the levels are large (Hackbusch
    /// 1985, ch. 2), so that the iteration count stops growing with N (`W_CYCLE_ROWS`).
    fn coarse_solve<const K: usize>(&mut self, c: usize) {
        self.cycle::<K>(c);
        if c + 1 < self.depth && self.levels[c].n > W_CYCLE_ROWS {
            let l = &mut self.levels[c];
            let m = l.n * K;
            l.xw.clear();
            l.xw.extend_from_slice(&l.x[..m]);
            residual::<K>(l);
            let (b, r) = (&mut l.b, &l.r);
            b[..m].copy_from_slice(&r[..m]);
            self.cycle::<K>(c);
            let l = &mut self.levels[c];
            for (x, xw) in l.x[..m].iter_mut().zip(&l.xw) {
                *x += xw;
            }
        }
    }

    /// Solve level `d` (0 = the first coarse level) for its `b` into its `x` (K
    /// interleaved vectors).
    fn cycle<const K: usize>(&mut self, d: usize) {
        let last = d + 1 == self.depth;
        if last {
            let l = &mut self.levels[d];
            l.x.resize(l.n * K, 0.0);
            if self.chol_ok {
                l.x.copy_from_slice(&l.b[..l.n * K]);
                cholesky_solve::<K>(&self.chol, l.n, &self.chol_first, &mut l.x);
            } else {
                // Singular coarsest operator (no Dirichlet row in reach): Jacobi sweeps.
                l.x.iter_mut().for_each(|v| *v = 0.0);
                l.r.resize(l.n * K, 0.0);
                for _ in 0..20 {
                    smooth::<K>(l);
                }
            }
            return;
        }
        {
            let l = &mut self.levels[d];
            l.x.resize(l.n * K, 0.0);
            l.r.resize(l.n * K, 0.0);
            let (b, diag) = (&l.b, &l.diag);
            l.x.iter_mut()
                .enumerate()
                .for_each(|(k, x)| *x = OMEGA * b[k] / diag[k / K]);
            residual::<K>(l);
        }
        {
            let (head, tail) = self.levels.split_at_mut(d + 1);
            let (f, c) = (&head[d], &mut tail[0]);
            c.b.resize(c.n * K, 0.0);
            let (ms, mem) = (&c.mstart, &c.members);
            c.b.par_chunks_mut(K)
                .with_min_len(MIN_ROWS)
                .enumerate()
                .for_each(|(cn, b)| restrict_row::<K>(&mem[ms[cn]..ms[cn + 1]], &f.r, b));
        }
        self.coarse_solve::<K>(d + 1);
        let (head, tail) = self.levels.split_at_mut(d + 1);
        let (f, c) = (&mut head[d], &tail[0]);
        let parent = &self.parents[d];
        let oc = OVER_CORRECTION;
        f.x[..f.n * K]
            .par_chunks_mut(K)
            .with_min_len(MIN_ROWS)
            .enumerate()
            .for_each(|(i, x)| {
                for (l, xl) in x.iter_mut().enumerate() {
                    *xl += oc * c.x[parent[i] as usize * K + l];
                }
            });
        residual::<K>(f);
        let (r, diag) = (&f.r, &f.diag);
        f.x[..f.n * K]
            .par_chunks_mut(K)
            .with_min_len(MIN_ROWS)
            .enumerate()
            .for_each(|(i, x)| {
                for (l, xl) in x.iter_mut().enumerate() {
                    *xl += OMEGA * r[i * K + l] / diag[i];
                }
            });
    }
}

/// b = the sum over `members` of the finer level's `fine` (K interleaved vectors).
#[inline]
fn restrict_row<const K: usize>(members: &[u32], fine: &[f64], b: &mut [f64]) {
    for (l, bl) in b.iter_mut().enumerate() {
        *bl = members.iter().map(|&i| fine[i as usize * K + l]).sum();
    }
}

/// Rows per rayon task on the coarse levels (the small ones stay on one thread).
const MIN_ROWS: usize = 2048;

/// r = b − A x on a coarse level, K interleaved vectors (rows in parallel; each row
/// sums in a fixed order).
fn residual<const K: usize>(l: &mut Level) {
    let (diag, x, start, col, val, b) = (&l.diag, &l.x, &l.start, &l.col, &l.val, &l.b);
    l.r[..l.n * K]
        .par_chunks_mut(K)
        .with_min_len(MIN_ROWS)
        .enumerate()
        .for_each(|(i, r)| {
            let mut acc = [0.0; K];
            for (lane, a) in acc.iter_mut().enumerate() {
                *a = diag[i] * x[i * K + lane];
            }
            for k in start[i]..start[i + 1] {
                let (v, j) = (val[k], col[k] as usize);
                for (lane, a) in acc.iter_mut().enumerate() {
                    *a += v * x[j * K + lane];
                }
            }
            for (lane, r) in r.iter_mut().enumerate() {
                *r = b[i * K + lane] - acc[lane];
            }
        });
}

/// One damped-Jacobi sweep on a coarse level (K interleaved vectors).
fn smooth<const K: usize>(l: &mut Level) {
    residual::<K>(l);
    for k in 0..l.n * K {
        l.x[k] += OMEGA * l.r[k] / l.diag[k / K];
    }
}

/// Group sorted (key, node) pairs into the nodes of `lvl`; write the parent map.
fn group(order: &[([i64; 3], u32)], lvl: &mut Level, parent: &mut [u32]) {
    lvl.mstart.clear();
    lvl.members.clear();
    lvl.key.clear();
    let mut last: Option<[i64; 3]> = None;
    for &(k, i) in order {
        if last != Some(k) {
            lvl.mstart.push(lvl.members.len());
            lvl.key.push(k);
            last = Some(k);
        }
        parent[i as usize] = (lvl.key.len() - 1) as u32;
        lvl.members.push(i);
    }
    lvl.mstart.push(lvl.members.len());
    lvl.n = lvl.key.len();
}

/// Number of fixed row chunks of the Galerkin products: each chunk builds its rows on
/// its own scratch, so the product runs in parallel and its result does not depend on
/// the thread count.
const CHUNKS: usize = 16;

mod cholesky;
mod galerkin;
use cholesky::{cholesky, cholesky_solve};
use galerkin::{galerkin_coarse, galerkin_fine, RowChunk};

#[cfg(test)]
mod tests;
