//! Solver behaviour on the shipped cases at coarse resolution.

use isph_core::{Solver, SolverError};
use isph_tests::{case, solver2};

/// The first PPE solves (30 steps) of a still tank give the hydrostatic pressure ρ g (H − y) at
/// the bottom probe, within 2 %. (The long-time checks are
/// `hydrostatic_tank_two_seconds_coarse` in validation.rs.)
#[test]
fn hydrostatic_pressure_from_the_ppe() {
    let (mut solver, probes, mut v) = solver2("hydrostatic_2d.toml", &[]);
    let mut acc = 0.0;
    let steps = 30;
    for _ in 0..steps {
        solver.step(f64::INFINITY).unwrap();
        solver.evaluate_probes(&probes, &mut v);
        acc += v[0];
    }
    let mean = acc / steps as f64;
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (mean - exact).abs() / exact;
    assert!(
        err < 0.02,
        "p_bottom {mean:.1} Pa vs {exact:.1} Pa ({:.2} %)",
        100.0 * err
    );
    // The water level probe sees the 0.4 m surface.
    assert!((v[1] - 0.4).abs() < 0.01, "level {}", v[1]);
}

/// One thread and two threads give bitwise-identical probes and particles: the shipped
/// scheme (its air ghosts' sites, parents and pair lists are built in parallel, the
/// memory fade's mean strain rate is summed in particle order) at CFL steps, with its
/// AMG preconditioner.
#[test]
fn deterministic_across_thread_counts() {
    deterministic_with(&["particles.d0=0.02"]);
}

/// The same with the Jacobi preconditioner.
#[test]
fn deterministic_across_thread_counts_with_jacobi() {
    deterministic_with(&["particles.d0=0.02", "ppe.preconditioner=\"jacobi\""]);
}

/// The same with the paper's scheme.
#[test]
fn deterministic_across_thread_counts_with_the_papers_scheme() {
    deterministic_with(&["particles.d0=0.02", "scheme=asai2012", "time.dt=2e-4"]);
}

fn deterministic_with(overrides: &[&str]) {
    let name = "dam_break_2d.toml";
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut solver, probes, mut v) = solver2(name, overrides);
            let mut out = vec![];
            for _ in 0..40 {
                solver.step(f64::INFINITY).unwrap();
                solver.evaluate_probes(&probes, &mut v);
                out.extend(v.iter().map(|x| x.to_bits()));
            }
            (out, solver.particles().clone())
        })
    };
    let (a, pa) = run(1);
    let (b, pb) = run(2);
    assert_eq!(a, b, "probe histories differ between 1 and 2 threads");
    assert_eq!(pa, pb, "particle states differ between 1 and 2 threads");
}

/// A CG that cannot converge within its iteration cap is an error value naming the
/// step, the iterations and the residual, and leaves the state untouched.
#[test]
fn cg_failure_is_an_error_value() {
    let (mut solver, _, _) = solver2(
        "hydrostatic_2d.toml",
        &[
            "particles.d0=0.02",
            "ppe.max_iterations=3",
            // The relative tolerance alone: three iterations cannot reach it.
            "ppe.divergence_error=0",
        ],
    );
    let before = solver.particles().pos.clone();
    match solver.step(f64::INFINITY) {
        Err(SolverError::CgNotConverged {
            step,
            iterations,
            residual,
            ..
        }) => {
            assert_eq!(step, 0);
            assert_eq!(iterations, 3);
            assert!(residual > 1e-9);
        }
        other => panic!("expected CgNotConverged, got {other:?}"),
    }
    let mut after = solver.particles().pos.clone();
    let mut b = before;
    let key = |x: &nalgebra::Vector2<f64>| (x[0].to_bits(), x[1].to_bits());
    b.sort_by_key(key);
    after.sort_by_key(key);
    assert_eq!(b, after, "a failed step must not move particles");
    assert_eq!(solver.time(), 0.0);
}

/// A non-finite state is reported as an error, not a panic.
#[test]
fn non_finite_state_is_an_error_value() {
    let (mut solver, _, _) = solver2("hydrostatic_2d.toml", &["particles.d0=0.02"]);
    let mut st = solver.state().clone();
    let i = st
        .particles
        .kind
        .iter()
        .position(|k| *k == isph_core::Kind::Fluid)
        .unwrap();
    st.particles.vel[i][0] = f64::NAN;
    solver.set_state(st).unwrap();
    let e = solver.step(f64::INFINITY).unwrap_err();
    assert!(
        matches!(
            e,
            SolverError::NonFinite { .. } | SolverError::CgNotConverged { .. }
        ),
        "{e}"
    );
}

/// The 3D code path builds and steps the coarse 3D tank with hydrostatic pressure.
#[test]
fn three_dimensional_hydrostatic_first_steps() {
    let c = case("hydrostatic_3d.toml", &[]);
    let s = c.build::<3>().unwrap();
    let mut solver = Solver::new(s.params.clone(), s.particles).unwrap();
    let mut v = vec![0.0; s.probes.len()];
    let (mut acc, mut n) = (0.0, 0);
    // 300 steps of 4e-4 s. The column is only 10 particles deep, so the start-up
    // transient rings for a while; average p_bottom over t ∈ [0.02, 0.12] s.
    for _ in 0..300 {
        solver.step(f64::INFINITY).unwrap();
        let t = solver.time();
        if (0.02..=0.12).contains(&t) {
            solver.evaluate_probes(&s.probes, &mut v);
            acc += v[0];
            n += 1;
        }
    }
    let acc = acc / n as f64;
    let exact = 1000.0 * 9.81 * (0.4 - 0.02);
    let err = (acc - exact).abs() / exact;
    assert!(
        err < 0.05,
        "3D p_bottom {acc:.1} vs {exact:.1} ({:.2} %)",
        100.0 * err
    );
}

/// The AMG preconditioner reaches the same tolerance as Jacobi: the probes of a short
/// dam break agree to the CG tolerance's level, with far fewer iterations.
#[test]
fn amg_preconditioner_gives_the_jacobi_solution_with_fewer_iterations() {
    let run = |pc: &str| {
        let set = format!("ppe.preconditioner=\"{pc}\"");
        let (mut solver, probes, mut v) = solver2(
            "dam_break_2d.toml",
            // Both to a tight relative tolerance (the α part too: its shipped 1e-3
            // leaves differences of that order), so that the solutions compare.
            &[
                "particles.d0=0.01",
                &set,
                "ppe.divergence_error=0",
                "ppe.tolerance=1e-9",
                "ppe.alpha_tolerance=1e-9",
            ],
        );
        let mut its = 0;
        let mut out = vec![];
        for _ in 0..100 {
            its += solver.step(f64::INFINITY).unwrap().cg_iterations;
        }
        solver.evaluate_probes(&probes, &mut v);
        out.extend_from_slice(&v);
        let p_max = solver
            .particles()
            .p
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        (out, its, solver.particles().p.clone(), p_max)
    };
    let (vj, ij, pj, scale) = run("jacobi");
    let (va, ia, pa, _) = run("amg");
    let dp = pj
        .iter()
        .zip(&pa)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    println!(
        "100 steps at d0 = 0.01: CG iterations Jacobi {ij}, AMG {ia}; max |Δp| = {dp:.3e} Pa \
         (max p {scale:.1} Pa); probes {vj:?} vs {va:?}"
    );
    assert!(ia * 4 < ij, "AMG {ia} vs Jacobi {ij} iterations");
    assert!(dp < 1e-5 * scale, "pressures differ by {dp} Pa");
    for (a, b) in vj.iter().zip(&va) {
        assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "probe {a} vs {b}");
    }
}

/// `ppe.divergence_error` stops each CG solve of the shipped scheme once the divergence
/// its residual leaves is below the bound: over the first 30 steps of the coarse dam
/// break it takes fewer CG iterations than the relative tolerance alone, and the
/// particles stay where a converged solve puts them to within a small fraction of d0.
#[test]
fn divergence_error_stops_the_cg_early() {
    let run = |eta: &str| {
        let set = format!("ppe.divergence_error={eta}");
        let (mut s, _, _) = solver2("dam_break_2d.toml", &["particles.d0=0.02", &set]);
        let its: usize = (0..30)
            .map(|_| s.step(f64::INFINITY).unwrap().cg_iterations)
            .sum();
        (its, s.particles().pos.clone(), s.particles().id.clone())
    };
    let (exact, x0, id0) = run("0");
    let (loose, x1, id1) = run("1e-4");
    let by_id = |x: &[nalgebra::Vector2<f64>], id: &[u32]| {
        let mut v: Vec<_> = id.iter().copied().zip(x.iter().copied()).collect();
        v.sort_by_key(|p| p.0);
        v
    };
    let (a, b) = (by_id(&x0, &id0), by_id(&x1, &id1));
    let dx = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.1 - q.1).norm())
        .fold(0.0f64, f64::max);
    eprintln!("30 steps at d0 = 0.02: CG iterations {exact} (relative tolerances alone) vs {loose} (1e-4 1/s); largest position difference {dx:.2e} m");
    assert!(loose < exact, "{loose} vs {exact} iterations");
    assert!(dx < 0.05 * 0.02, "positions differ by {dx} m");
}
