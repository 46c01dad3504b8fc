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

// The solves with the AMG preconditioner (the AMG's own tests are in amg.rs).
use crate::amg::Amg;

type Problem = (
    Vec<usize>,
    Vec<u32>,
    Vec<f64>,
    Vec<f64>,
    Vec<Option<[i64; 3]>>,
);

/// A 2D five-point Poisson problem on an n×n grid with Dirichlet boundary rows,
/// stored like the PPE (identity rows for the boundary, zero couplings to them).
fn poisson(n: usize) -> Problem {
    let id = |i: usize, j: usize| i * n + j;
    let boundary = |i: usize, j: usize| i == 0 || j == 0 || i + 1 == n || j + 1 == n;
    let (mut start, mut col, mut coef, mut diag, mut cell) =
        (vec![0], vec![], vec![], vec![], vec![]);
    for i in 0..n {
        for j in 0..n {
            if boundary(i, j) {
                diag.push(1.0);
                cell.push(None);
            } else {
                diag.push(4.0);
                // 2 d0 cells: two grid points per cell side.
                cell.push(Some([(i / 2) as i64, (j / 2) as i64, 0]));
                for (a, b) in [(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)] {
                    col.push(id(a, b) as u32);
                    coef.push(if boundary(a, b) { 0.0 } else { 1.0 });
                }
            }
            start.push(col.len());
        }
    }
    (start, col, coef, diag, cell)
}

/// Two solves run together give each solve's own result bit for bit, with either
/// preconditioner, whichever converges first, with a zero right-hand side or a
/// guess that already meets the tolerance in either, and at an iteration cap.
#[test]
fn solve_pair_matches_two_solves_bit_for_bit() {
    // 100 × 100: the first coarse level has 2 401 unknowns, so the W-cycle's second
    // visit runs.
    let n = 100;
    let (start, col, coef, diag, cell) = poisson(n);
    let a = CsrMatrix {
        start: &start,
        col: &col,
        coef: &coef,
        diag: &diag,
    };
    let source = |m: usize| -> Vec<f64> {
        (0..n * n)
            .map(|k| {
                if cell[k].is_some() {
                    ((k * m) % 17) as f64 - 8.0
                } else {
                    0.0
                }
            })
            .collect()
    };
    let (b0, b1, zero) = (source(7919), source(104_729), vec![0.0; n * n]);
    let wave: Vec<f64> = (0..n * n).map(|k| (k as f64 * 0.01).sin()).collect();
    let mut amg = Amg::default();
    amg.setup(&a, &cell);
    // A guess that already meets the tolerance: b0's solution.
    let mut solved = vec![0.0; n * n];
    let mut s = PcgScratch::default();
    assert!(solve(&a, &b0, &mut solved, 1e-12, 10_000, &mut s, Some(&mut amg)).converged);
    // (tolerances, sources, guesses, iteration cap)
    let cases = [
        ([1e-3, 1e-9], [&b0, &b1], [&wave, &zero], 10_000),
        ([1e-9, 1e-4], [&b0, &b1], [&wave, &zero], 10_000),
        ([1e-6, 1e-6], [&zero, &b1], [&wave, &zero], 10_000),
        ([1e-6, 1e-6], [&b1, &zero], [&zero, &wave], 10_000),
        ([1e-6, 1e-9], [&b0, &b1], [&solved, &wave], 10_000),
        ([1e-12, 1e-12], [&b0, &b1], [&wave, &zero], 3),
    ];
    for use_amg in [false, true] {
        for (tols, rhs, guess, cap) in cases {
            let mut s = PcgScratch::default();
            let (mut x0, mut x1) = (guess[0].clone(), guess[1].clone());
            let mut amg_ref = amg.clone();
            let pc = use_amg.then_some(&mut amg_ref);
            let r0 = solve(&a, rhs[0], &mut x0, tols[0], cap, &mut s, pc);
            let pc = use_amg.then_some(&mut amg_ref);
            let r1 = solve(&a, rhs[1], &mut x1, tols[1], cap, &mut s, pc);
            let (mut y0, mut y1) = (guess[0].clone(), guess[1].clone());
            let mut s2 = PcgScratch::default();
            let [q0, q1] = solve_pair(
                &a,
                [rhs[0].as_slice(), rhs[1].as_slice()],
                [&mut y0, &mut y1],
                tols,
                cap,
                &mut s2,
                use_amg.then_some(&mut amg),
            );
            let what = format!("amg {use_amg}, tolerances {tols:?}, cap {cap}");
            assert_eq!(r0.converged && r1.converged, cap > 3, "{what}");
            assert_eq!((q0, q1), (r0, r1), "{what}");
            assert_eq!(y0, x0, "{what}");
            assert_eq!(y1, x1, "{what}");
        }
    }
}

#[test]
fn amg_pcg_solves_poisson_in_few_iterations_and_matches_jacobi() {
    let n = 130;
    let (start, col, coef, diag, cell) = poisson(n);
    let a = CsrMatrix {
        start: &start,
        col: &col,
        coef: &coef,
        diag: &diag,
    };
    let b: Vec<f64> = (0..n * n)
        .map(|k| {
            if cell[k].is_some() {
                ((k * 7919) % 13) as f64 - 6.0
            } else {
                0.0
            }
        })
        .collect();
    let mut s = PcgScratch::default();
    let mut xj = vec![0.0; n * n];
    let rj = solve(&a, &b, &mut xj, 1e-9, 10_000, &mut s, None);
    let mut amg = Amg::default();
    amg.setup(&a, &cell);
    assert!(amg.n_levels() >= 2, "sizes {:?}", amg.sizes(n * n));
    let mut xa = vec![0.0; n * n];
    let ra = solve(&a, &b, &mut xa, 1e-9, 10_000, &mut s, Some(&mut amg));
    assert!(rj.converged && ra.converged);
    println!(
        "Poisson {n}×{n}: Jacobi-PCG {} iterations, AMG-PCG {} (levels {:?})",
        rj.iterations,
        ra.iterations,
        amg.sizes(n * n)
    );
    assert!(
        ra.iterations * 5 < rj.iterations,
        "AMG {} vs Jacobi {}",
        ra.iterations,
        rj.iterations
    );
    let scale = xj.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = xj
        .iter()
        .zip(&xa)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(
        diff < 1e-6 * scale,
        "solutions differ by {diff} (scale {scale})"
    );
    // Set up again on the same matrix (buffers reused): the same iterations.
    amg.setup(&a, &cell);
    let mut xb = vec![0.0; n * n];
    let rb = solve(&a, &b, &mut xb, 1e-9, 10_000, &mut s, Some(&mut amg));
    assert_eq!(rb.iterations, ra.iterations);
    assert_eq!(xb, xa);
}
