//! The PPE matrix in compressed-row form along the neighbour list: what the
//! preconditioners ([`crate::amg`]) and the CG ([`crate::pcg`]) both read, so that
//! neither depends on the other for it.

use rayon::prelude::*;

/// The PPE matrix in neighbour-list (CSR) form.
pub struct CsrMatrix<'a> {
    /// Row offsets (length N + 1).
    pub start: &'a [usize],
    /// Column indices.
    pub col: &'a [u32],
    /// Off-diagonal coefficients c_ij (A_ij = −c_ij).
    pub coef: &'a [f64],
    /// Diagonal entries.
    pub diag: &'a [f64],
}

impl CsrMatrix<'_> {
    /// q = A x.
    pub fn apply(&self, x: &[f64], q: &mut [f64]) {
        q.par_iter_mut().enumerate().for_each(|(i, qi)| {
            let (s, e) = (self.start[i], self.start[i + 1]);
            let mut acc = self.diag[i] * x[i];
            for k in s..e {
                acc -= self.coef[k] * x[self.col[k] as usize];
            }
            *qi = acc;
        });
    }

    /// q = A x for two vectors stored interleaved (`x[2 i + l]`): the matrix is read
    /// once for both, and each row sum runs in the order of [`CsrMatrix::apply`].
    pub fn apply_pair(&self, x: &[f64], q: &mut [f64]) {
        q.par_chunks_mut(2).enumerate().for_each(|(i, qi)| {
            let (s, e) = (self.start[i], self.start[i + 1]);
            let mut acc = [self.diag[i] * x[2 * i], self.diag[i] * x[2 * i + 1]];
            for k in s..e {
                let (c, j) = (self.coef[k], self.col[k] as usize);
                acc[0] -= c * x[2 * j];
                acc[1] -= c * x[2 * j + 1];
            }
            qi.copy_from_slice(&acc);
        });
    }
}
