//! Cell-linked-list neighbour search with particles kept sorted by cell.
//!
//! The cell size is half the kernel support 3h, so the neighbours of a particle lie in
//! the (2·2 + 1)^D block of cells around its own: that block covers (7.5h)^D instead of
//! the (9h)^D of support-sized cells, 31 % fewer distance tests in 2D and 42 % fewer in
//! 3D for the same neighbours. Because the particle arrays are sorted by cell (x
//! fastest), the five cells along x of every (y, z) row are one contiguous index range. The neighbour list is compressed sparse rows (CSR): `start[i]..start[i+1]`
//! indexes `j` and the gradient factor `F(r_ij) = (dW/dr)/r`.

use crate::kernel::QuinticSpline;
use crate::params::Aabb;
use nalgebra::SVector;
use rayon::prelude::*;

/// The most cells a neighbour grid may have (2²⁸: 1 GiB of cell offsets); a domain
/// this many kernel supports across is refused before anything is allocated.
pub const MAX_CELLS: usize = 1 << 28;

/// A uniform grid of cells covering the domain.
#[derive(Debug, Clone)]
pub struct Grid<const D: usize> {
    origin: SVector<f64, D>,
    inv_cell: f64,
    dims: [usize; D],
    strides: [usize; D],
    /// `cell_start[c]..cell_start[c+1]` are the (sorted) particles of cell c.
    pub cell_start: Vec<u32>,
}

/// Cells per support length: a neighbour is at most this many cells away.
const REACH: usize = 2;

impl<const D: usize> Grid<D> {
    /// Grid for neighbours within `support` (m) covering `domain`: cells of
    /// `support / 2`.
    pub fn new(domain: &Aabb<D>, support: f64) -> Self {
        debug_assert!(Self::cells_for(domain, support) <= MAX_CELLS as f64);
        let cell = support / REACH as f64;
        let mut dims = [1usize; D];
        let mut strides = [1usize; D];
        let mut s = 1usize;
        for k in 0..D {
            dims[k] = (((domain.max[k] - domain.min[k]) / cell).ceil() as usize).max(1);
            strides[k] = s;
            s *= dims[k];
        }
        Self {
            origin: domain.min,
            inv_cell: 1.0 / cell,
            dims,
            strides,
            cell_start: vec![0; s + 1],
        }
    }

    /// How many cells [`Grid::new`] would make for `domain` and `support` (in f64, so
    /// that a huge count does not overflow): checked against [`MAX_CELLS`] before the
    /// grid is allocated.
    pub fn cells_for(domain: &Aabb<D>, support: f64) -> f64 {
        let cell = support / REACH as f64;
        (0..D)
            .map(|k| ((domain.max[k] - domain.min[k]) / cell).ceil().max(1.0))
            .product()
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// Integer cell coordinates of `x`, or `None` outside the grid.
    #[inline]
    pub fn coords(&self, x: &SVector<f64, D>) -> Option<[usize; D]> {
        let mut c = [0usize; D];
        for k in 0..D {
            let f = ((x[k] - self.origin[k]) * self.inv_cell).floor();
            if !(f >= 0.0 && f < self.dims[k] as f64) {
                return None;
            }
            c[k] = f as usize;
        }
        Some(c)
    }

    /// Linear cell index of integer coordinates.
    #[inline]
    pub fn linear(&self, c: &[usize; D]) -> usize {
        (0..D).map(|k| c[k] * self.strides[k]).sum()
    }

    /// Visit the contiguous particle index ranges of the cells around cell coordinates `c`.
    #[inline]
    pub fn for_each_range(&self, c: &[usize; D], mut f: impl FnMut(usize, usize)) {
        // Iterate over the (2 REACH + 1)^(D-1) rows orthogonal to x.
        const W: usize = 2 * REACH + 1;
        let rows = W.pow(D as u32 - 1);
        'rows: for r in 0..rows {
            let mut cc = *c;
            let mut rr = r;
            for k in 1..D {
                let off = (rr % W) as isize - REACH as isize;
                rr /= W;
                let v = c[k] as isize + off;
                if v < 0 || v >= self.dims[k] as isize {
                    continue 'rows;
                }
                cc[k] = v as usize;
            }
            let x_lo = c[0].saturating_sub(REACH);
            let x_hi = (c[0] + REACH).min(self.dims[0] - 1);
            cc[0] = x_lo;
            let lo = self.linear(&cc);
            cc[0] = x_hi;
            let hi = self.linear(&cc);
            let s = self.cell_start[lo] as usize;
            let e = self.cell_start[hi + 1] as usize;
            if e > s {
                f(s, e);
            }
        }
    }
}

/// CSR neighbour list (self excluded).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// Row offsets, length N + 1.
    pub start: Vec<usize>,
    /// Neighbour indices.
    pub j: Vec<u32>,
    /// Gradient factor F(r_ij) = (dW/dr)/r per pair (1/m^(D+2)).
    pub grad: Vec<f64>,
    /// Kernel value W(r_ij) per pair (1/m^D).
    pub w: Vec<f64>,
    /// Neighbour count per particle (self included), for the free-surface test.
    pub count: Vec<u32>,
}

impl NeighbourList {
    /// Total number of stored pairs.
    pub fn n_pairs(&self) -> usize {
        self.j.len()
    }

    /// Rebuild from sorted positions. `cells[i]` are the cell coordinates of particle i.
    /// Reuses the allocations of the previous build.
    pub fn build<const D: usize>(
        &mut self,
        grid: &Grid<D>,
        pos: &[SVector<f64, D>],
        cells: &[[usize; D]],
        kernel: &QuinticSpline,
    ) {
        let n = pos.len();
        let r2max = kernel.support() * kernel.support();
        // Pass 1: counts.
        self.count.resize(n, 0);
        self.count.par_iter_mut().enumerate().for_each(|(i, cnt)| {
            let xi = pos[i];
            let mut c = 1u32;
            // Branch-free: once the particles have mixed, which candidate is within
            // reach is random, and a branch per candidate is mispredicted half the time.
            grid.for_each_range(&cells[i], |s, e| {
                for (j, xj) in pos[s..e].iter().enumerate() {
                    c += u32::from((s + j != i) & ((xi - xj).norm_squared() < r2max));
                }
            });
            *cnt = c;
        });
        // Prefix sum.
        self.start.resize(n + 1, 0);
        self.start[0] = 0;
        for i in 0..n {
            self.start[i + 1] = self.start[i] + (self.count[i] as usize - 1);
        }
        let total = self.start[n];
        self.j.resize(total, 0);
        self.grad.resize(total, 0.0);
        self.w.resize(total, 0.0);
        // Pass 2: fill rows in parallel by recursive splitting of the output slices.
        let ctx = FillCtx {
            grid,
            pos,
            cells,
            kernel,
            r2max,
            start: &self.start,
        };
        fill_rec(0, n, 0, &ctx, &mut self.j, &mut self.grad, &mut self.w);
    }
}

/// Candidates packed per batch in the fill pass (a stack buffer).
const CANDIDATES: usize = 128;

struct FillCtx<'a, const D: usize> {
    grid: &'a Grid<D>,
    pos: &'a [SVector<f64, D>],
    cells: &'a [[usize; D]],
    kernel: &'a QuinticSpline,
    r2max: f64,
    start: &'a [usize],
}

fn fill_rec<const D: usize>(
    lo: usize,
    hi: usize,
    base: usize,
    ctx: &FillCtx<'_, D>,
    j_out: &mut [u32],
    g_out: &mut [f64],
    w_out: &mut [f64],
) {
    if hi - lo <= 512 {
        let mut jb = [0u32; CANDIDATES];
        let mut rb = [0.0f64; CANDIDATES];
        for i in lo..hi {
            let mut k = ctx.start[i] - base;
            let xi = ctx.pos[i];
            ctx.grid.for_each_range(&ctx.cells[i], |s, e| {
                // Branch-free as the count: the candidates within reach are first packed
                // into a stack buffer (each written, the cursor advanced by the test),
                // then the kernel is evaluated on them.
                let mut b0 = s;
                while b0 < e {
                    let b1 = (b0 + CANDIDATES).min(e);
                    let mut m = 0;
                    for (jj, xj) in ctx.pos[b0..b1].iter().enumerate() {
                        let j = b0 + jj;
                        let r2 = (xi - xj).norm_squared();
                        jb[m] = j as u32;
                        rb[m] = r2;
                        m += usize::from((j != i) & (r2 < ctx.r2max));
                    }
                    for (&j, &r2) in jb[..m].iter().zip(&rb[..m]) {
                        let (w, g) = ctx.kernel.w_and_grad_factor(r2.sqrt());
                        j_out[k] = j;
                        g_out[k] = g;
                        w_out[k] = w;
                        k += 1;
                    }
                    b0 = b1;
                }
            });
        }
        return;
    }
    let mid = (lo + hi) / 2;
    let split = ctx.start[mid] - base;
    let (jl, jr) = j_out.split_at_mut(split);
    let (gl, gr) = g_out.split_at_mut(split);
    let (wl, wr) = w_out.split_at_mut(split);
    rayon::join(
        || fill_rec(lo, mid, base, ctx, jl, gl, wl),
        || fill_rec(mid, hi, ctx.start[mid], ctx, jr, gr, wr),
    );
}

/// Run `f(i, row_i)` in parallel over the rows of a CSR-aligned array: `row_i` is
/// `data[start[i]..start[i+1]]`. Splits the slice recursively, so nothing is allocated.
pub fn par_rows_mut<T: Send>(
    start: &[usize],
    data: &mut [T],
    f: &(impl Fn(usize, &mut [T]) + Sync),
) {
    let n = start.len() - 1;
    rows_rec(0, n, start, data, f);
}

fn rows_rec<T: Send>(
    lo: usize,
    hi: usize,
    start: &[usize],
    data: &mut [T],
    f: &(impl Fn(usize, &mut [T]) + Sync),
) {
    if hi - lo <= 512 {
        let base = start[lo];
        for i in lo..hi {
            f(i, &mut data[start[i] - base..start[i + 1] - base]);
        }
        return;
    }
    let mid = (lo + hi) / 2;
    let (l, r) = data.split_at_mut(start[mid] - start[lo]);
    rayon::join(
        || rows_rec(lo, mid, start, l, f),
        || rows_rec(mid, hi, start, r, f),
    );
}

/// Run `f(i, row_i, &mut per_row[i])` in parallel over the rows of a CSR-aligned array
/// and one value per row, splitting both recursively (nothing is allocated).
pub fn par_rows_mut_with<T: Send, U: Send>(
    start: &[usize],
    data: &mut [T],
    per_row: &mut [U],
    f: &(impl Fn(usize, &mut [T], &mut U) + Sync),
) {
    let n = start.len() - 1;
    assert_eq!(per_row.len(), n, "one value per row");
    rows_with_rec(0, n, start, data, per_row, f);
}

fn rows_with_rec<T: Send, U: Send>(
    lo: usize,
    hi: usize,
    start: &[usize],
    data: &mut [T],
    per_row: &mut [U],
    f: &(impl Fn(usize, &mut [T], &mut U) + Sync),
) {
    if hi - lo <= 512 {
        let base = start[lo];
        for (i, u) in (lo..hi).zip(per_row.iter_mut()) {
            f(i, &mut data[start[i] - base..start[i + 1] - base], u);
        }
        return;
    }
    let mid = (lo + hi) / 2;
    let (l, r) = data.split_at_mut(start[mid] - start[lo]);
    let (ul, ur) = per_row.split_at_mut(mid - lo);
    rayon::join(
        || rows_with_rec(lo, mid, start, l, ul, f),
        || rows_with_rec(mid, hi, start, r, ur, f),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn matches_brute_force() {
        // Pseudo-random points, sorted by cell as the solver keeps them.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let domain = Aabb {
            min: Vector2::new(0.0, 0.0),
            max: Vector2::new(1.0, 0.7),
        };
        let kernel = QuinticSpline::new(0.013, 2);
        let mut grid = Grid::new(&domain, kernel.support());
        let mut pos: Vec<Vector2<f64>> = (0..3000)
            .map(|_| Vector2::new(rnd(), 0.7 * rnd()))
            .collect();
        pos.sort_by_key(|x| grid.linear(&grid.coords(x).unwrap()));
        let cells: Vec<[usize; 2]> = pos.iter().map(|x| grid.coords(x).unwrap()).collect();
        let mut counts = vec![0u32; grid.n_cells() + 1];
        for c in &cells {
            counts[grid.linear(c) + 1] += 1;
        }
        for c in 0..grid.n_cells() {
            counts[c + 1] += counts[c];
        }
        grid.cell_start = counts;
        let mut nl = NeighbourList::default();
        nl.build(&grid, &pos, &cells, &kernel);
        let r2 = kernel.support().powi(2);
        let mut total = 0;
        for i in 0..pos.len() {
            let mut brute: Vec<u32> = (0..pos.len())
                .filter(|&j| j != i && (pos[i] - pos[j]).norm_squared() < r2)
                .map(|j| j as u32)
                .collect();
            let mut got = nl.j[nl.start[i]..nl.start[i + 1]].to_vec();
            brute.sort();
            got.sort();
            assert_eq!(brute, got, "particle {i}");
            assert_eq!(nl.count[i] as usize, got.len() + 1);
            total += got.len();
        }
        assert!(total > 10_000, "test too sparse: {total} pairs");
    }
}
