use super::*;

#[test]
fn envelope_cholesky_solves_a_banded_spd_system() {
    // An SPD matrix with a ragged envelope (rows start at different columns).
    let m = 40;
    let mut a = vec![0.0; m * m];
    for i in 0..m {
        a[i * m + i] = 4.0 + (i % 3) as f64;
        let w = 1 + i % 5;
        for j in i.saturating_sub(w)..i {
            let v = -0.3 / (1.0 + (i - j) as f64);
            a[i * m + j] = v;
            a[j * m + i] = v;
        }
    }
    let x_exact: Vec<f64> = (0..m).map(|i| (i as f64 * 0.37).cos()).collect();
    let b: Vec<f64> = (0..m)
        .map(|i| (0..m).map(|j| a[i * m + j] * x_exact[j]).sum())
        .collect();
    let mut l = a.clone();
    let mut first = Vec::new();
    assert!(cholesky(&mut l, m, &mut first));
    // The envelope is the rows' first nonzero columns (row 12 starts 3 before it).
    assert_eq!(first[12], 12 - (1 + 12 % 5));
    let mut x = b.clone();
    cholesky_solve::<1>(&l, m, &first, &mut x);
    let err = x
        .iter()
        .zip(&x_exact)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-12, "max error {err}");
    // Not SPD: refused.
    let mut bad = a.clone();
    bad[5 * m + 5] = -1.0;
    assert!(!cholesky(&mut bad, m, &mut first));
}
