//! The Galerkin products A_c = Pᵀ A P of the aggregation hierarchy, built in fixed
//! chunks of rows in parallel so that the result does not depend on the thread count.

use super::{Level, CHUNKS};
use crate::csr::CsrMatrix;
use rayon::prelude::*;

/// Scratch of one chunk of coarse rows: a dense accumulator over the coarse nodes
/// (`marker` is `u32::MAX` and `acc` zero outside the row being built) and the rows
/// built so far.
#[derive(Debug, Clone, Default)]
pub(super) struct RowChunk {
    marker: Vec<u32>,
    acc: Vec<f64>,
    touched: Vec<u32>,
    col: Vec<u32>,
    val: Vec<f64>,
    diag: Vec<f64>,
    len: Vec<usize>,
}

impl RowChunk {
    #[inline]
    fn add(&mut self, c: u32, v: f64) {
        if self.marker[c as usize] == u32::MAX {
            self.marker[c as usize] = 0;
            self.touched.push(c);
        }
        self.acc[c as usize] += v;
    }

    /// Store the accumulated row `row` (its diagonal apart) and clear the accumulator.
    fn finish_row(&mut self, row: usize) {
        let mut d = 0.0;
        let before = self.col.len();
        for &c in &self.touched {
            let v = self.acc[c as usize];
            if c as usize == row {
                d += v;
            } else {
                self.col.push(c);
                self.val.push(v);
            }
            self.acc[c as usize] = 0.0;
            self.marker[c as usize] = u32::MAX;
        }
        self.touched.clear();
        self.diag.push(d);
        self.len.push(self.col.len() - before);
    }
}

/// Build the rows of a coarse level with `n` nodes: `row(c, chunk)` adds the
/// contributions of node c, chunk by chunk in parallel; then the chunks are joined in
/// order into `lvl`.
pub(super) fn galerkin_rows(
    n: usize,
    chunks: &mut Vec<RowChunk>,
    row: impl Fn(usize, &mut RowChunk) + Sync,
) {
    chunks.resize_with(CHUNKS, RowChunk::default);
    chunks.par_iter_mut().enumerate().for_each(|(k, ch)| {
        // The accumulator is all clear between rows, so growing it is enough.
        ch.marker.resize(n, u32::MAX);
        ch.acc.resize(n, 0.0);
        ch.col.clear();
        ch.val.clear();
        ch.diag.clear();
        ch.len.clear();
        for c in k * n / CHUNKS..(k + 1) * n / CHUNKS {
            row(c, ch);
            ch.finish_row(c);
        }
    });
}

/// Join the chunks' rows into the CSR of `lvl`.
pub(super) fn join_rows(lvl: &mut Level, chunks: &[RowChunk]) {
    lvl.start.clear();
    lvl.col.clear();
    lvl.val.clear();
    lvl.diag.clear();
    lvl.start.push(0);
    let mut s = 0;
    for ch in chunks {
        lvl.col.extend_from_slice(&ch.col);
        lvl.val.extend_from_slice(&ch.val);
        lvl.diag.extend_from_slice(&ch.diag);
        for &l in &ch.len {
            s += l;
            lvl.start.push(s);
        }
    }
}

/// Level 1 = Pᵀ A P from the fine matrix (A_ij = −coef, rows outside the PPE dropped).
pub(super) fn galerkin_fine(
    a: &CsrMatrix<'_>,
    parent: &[u32],
    lvl: &mut Level,
    chunks: &mut Vec<RowChunk>,
) {
    let (ms, mem) = (&lvl.mstart, &lvl.members);
    galerkin_rows(lvl.n, chunks, |c, ch| {
        for &i in &mem[ms[c]..ms[c + 1]] {
            let i = i as usize;
            ch.add(c as u32, a.diag[i]);
            for k in a.start[i]..a.start[i + 1] {
                let pj = parent[a.col[k] as usize];
                if pj != u32::MAX && a.coef[k] != 0.0 {
                    ch.add(pj, -a.coef[k]);
                }
            }
        }
    });
    join_rows(lvl, chunks);
}

/// Level ℓ+1 = Pᵀ A_ℓ P.
pub(super) fn galerkin_coarse(
    fine: &Level,
    parent: &[u32],
    lvl: &mut Level,
    chunks: &mut Vec<RowChunk>,
) {
    let (ms, mem) = (&lvl.mstart, &lvl.members);
    galerkin_rows(lvl.n, chunks, |c, ch| {
        for &i in &mem[ms[c]..ms[c + 1]] {
            let i = i as usize;
            ch.add(c as u32, fine.diag[i]);
            for k in fine.start[i]..fine.start[i + 1] {
                ch.add(parent[fine.col[k] as usize], fine.val[k]);
            }
        }
    });
    join_rows(lvl, chunks);
}
