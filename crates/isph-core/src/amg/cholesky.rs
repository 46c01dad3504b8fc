//! The coarsest level's exact solve: an envelope Cholesky factor and its two sweeps.

/// In-place envelope (profile) Cholesky of a dense-stored SPD m×m matrix, lower
/// triangle: `first[i]` is the first nonzero column of row i, which L keeps (George &
/// Liu 1981, ch. 4), so the work is Σ_i (i − first[i])² rather than m³/3. False if not
/// SPD. Only exact zeros are skipped, so the factor is the dense one.
pub(super) fn cholesky(a: &mut [f64], m: usize, first: &mut Vec<usize>) -> bool {
    first.clear();
    first.extend((0..m).map(|i| (0..i).find(|&k| a[i * m + k] != 0.0).unwrap_or(i)));
    for i in 0..m {
        let fi = first[i];
        // Row i of L: L_ij for first[i] ≤ j < i, then the diagonal.
        for j in fi..i {
            let f = fi.max(first[j]);
            let mut s = a[i * m + j];
            for k in f..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s / a[j * m + j];
        }
        let mut d = a[i * m + i];
        for k in fi..i {
            d -= a[i * m + k] * a[i * m + k];
        }
        // Not SPD (or NaN): fall back.
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        a[i * m + i] = d.sqrt();
    }
    true
}

/// Solve L Lᵀ x = b in place (L from [`cholesky`], with its envelope `first`); both
/// sweeps run along L's rows.
pub(super) fn cholesky_solve<const K: usize>(l: &[f64], m: usize, first: &[usize], x: &mut [f64]) {
    for i in 0..m {
        let mut s = [0.0; K];
        s.copy_from_slice(&x[i * K..(i + 1) * K]);
        for k in first[i]..i {
            let lik = l[i * m + k];
            for (lane, sl) in s.iter_mut().enumerate() {
                *sl -= lik * x[k * K + lane];
            }
        }
        for (lane, sl) in s.iter().enumerate() {
            x[i * K + lane] = sl / l[i * m + i];
        }
    }
    for i in (0..m).rev() {
        let mut xi = [0.0; K];
        for (lane, v) in xi.iter_mut().enumerate() {
            x[i * K + lane] /= l[i * m + i];
            *v = x[i * K + lane];
        }
        for k in first[i]..i {
            let lik = l[i * m + k];
            for (lane, v) in xi.iter().enumerate() {
                x[k * K + lane] -= lik * v;
            }
        }
    }
}
