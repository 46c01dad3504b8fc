//! Jacobi (diagonal-scaling) preconditioned conjugate gradient (Asai 2012, Sec. 3.6,
//! their ref. [27]) on the symmetric PPE matrix stored along the neighbour list.
//!
//! The matrix is `A = diag(d) − C`, where `C` holds one coefficient per neighbour pair
//! (zero for pairs that touch a Dirichlet or an excluded particle). Reductions are summed
//! over fixed-size blocks in a fixed order, so the result is bitwise identical for any
//! number of threads.

use crate::amg::Amg;
pub use crate::csr::CsrMatrix;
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
    /// The residual, preconditioned residual, direction and product of two solves run
    /// together ([`solve_pair`]), interleaved (`r2[2 i + l]` is row i of solve l).
    r2: Vec<f64>,
    z2: Vec<f64>,
    d2: Vec<f64>,
    q2: Vec<f64>,
    partial2: Vec<[f64; 2]>,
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

/// The two dot products (a_l, b_l) of interleaved pairs of vectors, each summed in the
/// blocks and order of [`dot`].
fn dot_pair(a: &[f64], b: &[f64], partial: &mut Vec<[f64; 2]>) -> [f64; 2] {
    a.par_chunks(2 * BLOCK)
        .zip(b.par_chunks(2 * BLOCK))
        .map(|(x, y)| {
            [0, 1].map(|l| {
                x.iter()
                    .skip(l)
                    .step_by(2)
                    .zip(y.iter().skip(l).step_by(2))
                    .map(|(p, q)| p * q)
                    .sum::<f64>()
            })
        })
        .collect_into_vec(partial);
    [0, 1].map(|l| partial.iter().map(|p| p[l]).sum())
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
    let rnorm = dot(&s.r, &s.r, &mut s.partial).sqrt();
    if rnorm / bnorm < tol {
        return PcgResult {
            iterations: 0,
            residual: rnorm / bnorm,
            converged: true,
        };
    }
    let rz = dot(&s.r, &s.z, &mut s.partial);
    iterate(op, a, x, tol, max_iter, s, amg, bnorm, rz, rnorm, 1)
}

/// The CG iterations from `first` on, with `s.r`, `s.z` and `s.d` set, rz = (r, z) and
/// rnorm = ‖r‖.
#[allow(clippy::too_many_arguments)]
fn iterate(
    op: &mut dyn FnMut(&[f64], &mut [f64]),
    a: &CsrMatrix<'_>,
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    s: &mut PcgScratch,
    mut amg: Option<&mut Amg>,
    bnorm: f64,
    mut rz: f64,
    mut rnorm: f64,
    first: usize,
) -> PcgResult {
    for it in first..=max_iter {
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

/// Solve `A x_l = b_l` for two right-hand sides at once: two CG recurrences in lock
/// step, whose products with A and preconditioner applications take both vectors in
/// one pass over the matrices (interleaved storage), until one has converged; the
/// other then goes on alone. Each solve gets the result of [`solve`] bit for bit
/// (the two recurrences share no scalar, and every row and block sum runs in the
/// single solve's order), for fewer bytes moved: the PPE's matrix passes are bound by
/// memory bandwidth.
pub fn solve_pair(
    a: &CsrMatrix<'_>,
    b: [&[f64]; 2],
    x: [&mut [f64]; 2],
    tol: [f64; 2],
    max_iter: usize,
    s: &mut PcgScratch,
    mut amg: Option<&mut Amg>,
) -> [PcgResult; 2] {
    let n = a.diag.len();
    let [x0, x1] = x;
    assert!(
        b.iter().all(|v| v.len() == n) && x0.len() == n && x1.len() == n,
        "solve_pair: every vector has the matrix's {n} rows"
    );
    // Start each recurrence alone (as `solve` does), then interleave its vectors.
    s.r.resize(n, 0.0);
    s.z.resize(n, 0.0);
    s.d.resize(n, 0.0);
    s.q.resize(n, 0.0);
    for v in [&mut s.r2, &mut s.z2, &mut s.d2, &mut s.q2] {
        v.resize(2 * n, 0.0);
    }
    let mut bnorm = [0.0; 2];
    let mut rnorm = [0.0; 2];
    let mut rz = [0.0; 2];
    // A solve that needs no iteration (a zero source, or one the guess meets) ends here,
    // as in `solve_operator`.
    let mut at_once: [Option<PcgResult>; 2] = [None, None];
    for (l, (bl, xl)) in b.iter().zip([&mut *x0, &mut *x1]).enumerate() {
        bnorm[l] = dot(bl, bl, &mut s.partial).sqrt();
        if bnorm[l] == 0.0 {
            xl.iter_mut().for_each(|v| *v = 0.0);
            at_once[l] = Some(PcgResult {
                iterations: 0,
                residual: 0.0,
                converged: true,
            });
            continue;
        }
        a.apply(xl, &mut s.q);
        s.r.par_iter_mut()
            .enumerate()
            .for_each(|(i, r)| *r = bl[i] - s.q[i]);
        precondition(a, &mut amg, &s.r, &mut s.z);
        rnorm[l] = dot(&s.r, &s.r, &mut s.partial).sqrt();
        if rnorm[l] / bnorm[l] < tol[l] {
            at_once[l] = Some(PcgResult {
                iterations: 0,
                residual: rnorm[l] / bnorm[l],
                converged: true,
            });
            continue;
        }
        rz[l] = dot(&s.r, &s.z, &mut s.partial);
        interleave(&s.r, l, &mut s.r2);
        interleave(&s.z, l, &mut s.z2);
        interleave(&s.z, l, &mut s.d2);
    }
    match at_once {
        [Some(r0), Some(r1)] => return [r0, r1],
        [Some(done), None] | [None, Some(done)] => {
            // The other goes on alone from its first iteration.
            let l = usize::from(at_once[0].is_some());
            let alone = Alone {
                l,
                bnorm,
                rz,
                rnorm,
                first: 1,
            };
            return alone.go_on(a, [x0, x1], tol, max_iter, s, amg, done);
        }
        [None, None] => {}
    }
    let res = |l: usize, it: usize, rnorm: &[f64; 2], converged: bool| PcgResult {
        iterations: it,
        residual: rnorm[l] / bnorm[l],
        converged,
    };
    for it in 1..=max_iter {
        a.apply_pair(&s.d2, &mut s.q2);
        let dq = dot_pair(&s.d2, &s.q2, &mut s.partial2);
        let broken = [0, 1].map(|l| dq[l].is_nan() || dq[l] <= 0.0);
        if broken[0] || broken[1] {
            // Loss of positive definiteness (or breakdown) in one: it is reported; the
            // other goes on alone from this iteration.
            if broken[0] && broken[1] {
                return [res(0, it, &rnorm, false), res(1, it, &rnorm, false)];
            }
            let l = usize::from(broken[0]);
            let alone = Alone {
                l,
                bnorm,
                rz,
                rnorm,
                first: it,
            };
            let failed = res(1 - l, it, &rnorm, false);
            return alone.go_on(a, [x0, x1], tol, max_iter, s, amg, failed);
        }
        let step = [rz[0] / dq[0], rz[1] / dq[1]];
        {
            let (d2, q2) = (&s.d2, &s.q2);
            x0.par_iter_mut()
                .zip(x1.par_iter_mut())
                .zip(s.r2.par_chunks_mut(2))
                .enumerate()
                .for_each(|(i, ((a0, a1), r))| {
                    *a0 += step[0] * d2[2 * i];
                    *a1 += step[1] * d2[2 * i + 1];
                    r[0] -= step[0] * q2[2 * i];
                    r[1] -= step[1] * q2[2 * i + 1];
                });
        }
        let rr = dot_pair(&s.r2, &s.r2, &mut s.partial2);
        rnorm = [rr[0].sqrt(), rr[1].sqrt()];
        let done = [0, 1].map(|l| rnorm[l] / bnorm[l] < tol[l]);
        if done[0] && done[1] {
            return [res(0, it, &rnorm, true), res(1, it, &rnorm, true)];
        }
        // Both vectors through the preconditioner (the one that has converged, if
        // any, is not used again): it costs little more than one.
        match amg.as_deref_mut() {
            Some(m) => m.apply_lanes::<2>(a, &s.r2, &mut s.z2),
            None => {
                s.z2.par_chunks_mut(2)
                    .zip(s.r2.par_chunks(2))
                    .enumerate()
                    .for_each(|(i, (z, r))| {
                        z[0] = r[0] / a.diag[i];
                        z[1] = r[1] / a.diag[i];
                    })
            }
        }
        let rz_new = dot_pair(&s.r2, &s.z2, &mut s.partial2);
        let beta = [rz_new[0] / rz[0], rz_new[1] / rz[1]];
        rz = rz_new;
        s.d2.par_chunks_mut(2)
            .zip(s.z2.par_chunks(2))
            .for_each(|(d, z)| {
                d[0] = z[0] + beta[0] * d[0];
                d[1] = z[1] + beta[1] * d[1];
            });
        if done[0] || done[1] {
            // One has converged: the other goes on alone.
            let l = usize::from(done[0]);
            let alone = Alone {
                l,
                bnorm,
                rz,
                rnorm,
                first: it + 1,
            };
            let finished = res(1 - l, it, &rnorm, true);
            return alone.go_on(a, [x0, x1], tol, max_iter, s, amg, finished);
        }
    }
    [
        res(0, max_iter, &rnorm, false),
        res(1, max_iter, &rnorm, false),
    ]
}

/// Lane `l` of [`solve_pair`] going on alone from iteration `first`, with the scalars
/// of both lanes at that point.
struct Alone {
    l: usize,
    bnorm: [f64; 2],
    rz: [f64; 2],
    rnorm: [f64; 2],
    first: usize,
}

impl Alone {
    /// Take lane `l`'s vectors out of the interleaved pairs, run its CG to the end with
    /// [`iterate`], and return both results, `other` for the lane that has ended.
    #[allow(clippy::too_many_arguments)]
    fn go_on(
        self,
        a: &CsrMatrix<'_>,
        x: [&mut [f64]; 2],
        tol: [f64; 2],
        max_iter: usize,
        s: &mut PcgScratch,
        amg: Option<&mut Amg>,
        other: PcgResult,
    ) -> [PcgResult; 2] {
        let l = self.l;
        lane(&s.r2, l, &mut s.r);
        lane(&s.z2, l, &mut s.z);
        lane(&s.d2, l, &mut s.d);
        let [x0, x1] = x;
        let xl = if l == 0 { x0 } else { x1 };
        let rest = iterate(
            &mut |x, q| a.apply(x, q),
            a,
            xl,
            tol[l],
            max_iter,
            s,
            amg,
            self.bnorm[l],
            self.rz[l],
            self.rnorm[l],
            self.first,
        );
        if l == 0 {
            [rest, other]
        } else {
            [other, rest]
        }
    }
}

/// Write vector `v` into lane `l` of the interleaved pair `out`.
fn interleave(v: &[f64], l: usize, out: &mut [f64]) {
    out.par_chunks_mut(2)
        .zip(v.par_iter())
        .for_each(|(o, vi)| o[l] = *vi);
}

/// Copy lane `l` of the interleaved pair `v` into `out`.
fn lane(v: &[f64], l: usize, out: &mut [f64]) {
    out.par_iter_mut()
        .zip(v.par_chunks(2))
        .for_each(|(o, vi)| *o = vi[l]);
}

#[cfg(test)]
mod tests;
