//! Jacobi (diagonal-scaling) preconditioned conjugate gradient (Asai 2012, Sec. 3.6,
//! their ref. [27]) on the symmetric PPE matrix stored along the neighbour list.
//!
//! The matrix is `A = diag(d) − C`, where `C` holds one coefficient per neighbour pair
//! (zero for pairs that touch a Dirichlet or an excluded particle). Reductions are summed
//! over fixed-size blocks in a fixed order, so the result is bitwise identical for any
//! number of threads.

use crate::amg::Amg;
use rayon::prelude::*;

/// Block size of the deterministic reductions.
const BLOCK: usize = 2048;

/// Scratch vectors of the PCG, kept between solves so no step allocates.
#[derive(Debug, Clone, Default)]
pub struct PcgScratch {
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    q: Vec<f64>,
    partial: Vec<f64>,
}

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PcgResult {
    /// Iterations performed.
    pub iterations: usize,
    /// Final relative residual ‖r‖₂/‖b‖₂.
    pub residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
}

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
}

fn dot(a: &[f64], b: &[f64], partial: &mut Vec<f64>) -> f64 {
    a.par_chunks(BLOCK)
        .zip(b.par_chunks(BLOCK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect_into_vec(partial);
    partial.iter().sum()
}

/// z = M⁻¹ r: Jacobi, or the AMG V-cycle when one is given (already set up for `a`).
fn precondition(a: &CsrMatrix<'_>, amg: &mut Option<&mut Amg>, r: &[f64], z: &mut [f64]) {
    match amg {
        Some(m) => m.apply(a, r, z),
        None => z
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, zi)| *zi = r[i] / a.diag[i]),
    }
}

/// Solve `A x = b` from the initial guess in `x`, preconditioned by Jacobi (the paper's
/// choice, `amg = None`) or by an AMG V-cycle set up for `a`. Returns the iteration count
/// and the relative residual; not converging is reported in the result, not as a panic.
pub fn solve(
    a: &CsrMatrix<'_>,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    s: &mut PcgScratch,
    amg: Option<&mut Amg>,
) -> PcgResult {
    solve_operator(&mut |x, q| a.apply(x, q), a, b, x, tol, max_iter, s, amg)
}

/// Solve `B x = b` for a symmetric positive-definite operator given as `op(x, q)`:
/// q = B x (matrix-free), preconditioned with the matrix `a` as in [`solve`] (Jacobi on
/// its diagonal or the AMG V-cycle set up for it). `a` should be spectrally close to B.
#[allow(clippy::too_many_arguments)]
pub fn solve_operator(
    op: &mut dyn FnMut(&[f64], &mut [f64]),
    a: &CsrMatrix<'_>,
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    s: &mut PcgScratch,
    mut amg: Option<&mut Amg>,
) -> PcgResult {
    let n = b.len();
    s.r.resize(n, 0.0);
    s.z.resize(n, 0.0);
    s.d.resize(n, 0.0);
    s.q.resize(n, 0.0);
    let bnorm = dot(b, b, &mut s.partial).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return PcgResult {
            iterations: 0,
            residual: 0.0,
            converged: true,
        };
    }
    // r = b − A x, z = M⁻¹ r, d = z.
    op(x, &mut s.q);
    s.r.par_iter_mut()
        .enumerate()
        .for_each(|(i, r)| *r = b[i] - s.q[i]);
    precondition(a, &mut amg, &s.r, &mut s.z);
    s.d.copy_from_slice(&s.z);
    let mut rnorm = dot(&s.r, &s.r, &mut s.partial).sqrt();
    if rnorm / bnorm < tol {
        return PcgResult {
            iterations: 0,
            residual: rnorm / bnorm,
            converged: true,
        };
    }
    let mut rz = dot(&s.r, &s.z, &mut s.partial);
    for it in 1..=max_iter {
        op(&s.d, &mut s.q);
        let dq = dot(&s.d, &s.q, &mut s.partial);
        if dq.is_nan() || dq <= 0.0 {
            // Loss of positive definiteness (or breakdown): report non-convergence.
            return PcgResult {
                iterations: it,
                residual: rnorm / bnorm,
                converged: false,
            };
        }
        let step = rz / dq;
        x.par_iter_mut()
            .zip(s.r.par_iter_mut())
            .enumerate()
            .for_each(|(i, (xi, ri))| {
                *xi += step * s.d[i];
                *ri -= step * s.q[i];
            });
        rnorm = dot(&s.r, &s.r, &mut s.partial).sqrt();
        if rnorm / bnorm < tol {
            return PcgResult {
                iterations: it,
                residual: rnorm / bnorm,
                converged: true,
            };
        }
        precondition(a, &mut amg, &s.r, &mut s.z);
        let rz_new = dot(&s.r, &s.z, &mut s.partial);
        let beta = rz_new / rz;
        rz = rz_new;
        s.d.par_iter_mut().zip(s.z.par_iter()).for_each(|(d, z)| {
            *d = *z + beta * *d;
        });
    }
    PcgResult {
        iterations: max_iter,
        residual: rnorm / bnorm,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_1d_poisson() {
        // Tridiagonal [-1 2 -1] with Dirichlet ends, n unknowns.
        let n = 200;
        let mut start = vec![0usize];
        let mut col = vec![];
        let mut coef = vec![];
        for i in 0..n {
            if i > 0 {
                col.push((i - 1) as u32);
                coef.push(1.0);
            }
            if i + 1 < n {
                col.push((i + 1) as u32);
                coef.push(1.0);
            }
            start.push(col.len());
        }
        let diag = vec![2.0; n];
        let a = CsrMatrix {
            start: &start,
            col: &col,
            coef: &coef,
            diag: &diag,
        };
        let exact: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut b = vec![0.0; n];
        a.apply(&exact, &mut b);
        let mut x = vec![0.0; n];
        let mut s = PcgScratch::default();
        let res = solve(&a, &b, &mut x, 1e-12, 1000, &mut s, None);
        assert!(res.converged, "{res:?}");
        let err = x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-8, "max error {err}");
        // Warm start from the solution converges at once.
        let res2 = solve(&a, &b, &mut x, 1e-9, 1000, &mut s, None);
        assert_eq!(res2.iterations, 0);
        // An iteration cap that is too small is reported.
        let mut y = vec![0.0; n];
        let res3 = solve(&a, &b, &mut y, 1e-12, 3, &mut s, None);
        assert!(!res3.converged);
    }
}
