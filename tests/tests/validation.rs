//! Physics validation at coarse resolution (d0 = 0.02 m, CI-sized); the full-resolution
//! runs and plots are in docs/validation.md (`isph-validate`).

use isph_core::Kind;
use isph_tests::{repo, solver2, NOT_INCREMENTAL, PAPER_FORMS, STILL_WATER};

/// Still tank at d0 = 0.02 m for 2 s with `overrides`: checks every 50 steps that no
/// fluid particle leaves the tank, and returns the error of p_bottom averaged over
/// t ∈ [1.5, 2] s against ρ g (H − y) and the mean kinetic energy (J/m) over
/// [0.1, 0.5] s and over [1.5, 2] s.
fn still_tank_in_the_tank(overrides: &[&str]) -> (f64, f64, f64) {
    let mut all = vec!["particles.d0=0.02"];
    all.extend_from_slice(overrides);
    let (mut s, probes, mut v) = solver2("hydrostatic_2d.toml", &all);
    let m = 1000.0 * 0.02 * 0.02;
    let (mut p_acc, mut n_p) = (0.0, 0);
    let (mut ke_early, mut n_early, mut ke_late, mut n_late) = (0.0, 0, 0.0, 0);
    let mut k = 0u64;
    while s.time() < 2.0 - 1e-9 {
        s.step(2.0 - s.time()).unwrap();
        k += 1;
        if !k.is_multiple_of(50) {
            continue;
        }
        let t = s.time();
        let p = s.particles();
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                let x = p.pos[i];
                assert!(
                    (0.0..=0.8).contains(&x[0]) && x[1] >= 0.0,
                    "fluid particle {} left the tank at t = {t}: {x:?}",
                    p.id[i]
                );
            }
        }
        let ke: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| 0.5 * m * p.vel[i].norm_squared())
            .sum();
        if (0.1..=0.5).contains(&t) {
            ke_early += ke;
            n_early += 1;
        }
        if t >= 1.5 {
            ke_late += ke;
            n_late += 1;
            s.evaluate_probes(&probes, &mut v);
            p_acc += v[0];
            n_p += 1;
        }
    }
    assert_eq!(s.state().n_lost, 0, "particles lost");
    let p = p_acc / n_p as f64;
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    let (ke_early, ke_late) = (ke_early / n_early as f64, ke_late / n_late as f64);
    eprintln!(
        "coarse still tank {overrides:?}: p_bottom {p:.1} Pa vs {exact:.1} ({:+.2} %), E_k {ke_early:.3e} → {ke_late:.3e} J/m",
        100.0 * err
    );
    (err, ke_early, ke_late)
}

/// The shipped still tank (cases/hydrostatic_2d.toml: air ghosts, Neumann wall rows,
/// the incremental correction with its default memory fade) at d0 = 0.02 m for 2 s,
/// the three checks: p_bottom averaged over t ∈ [1.5, 2] s within 2 % of
/// ρ g (H − y), no particle leaves the tank, and the kinetic energy decays. Measured
/// 2026-12-18: p_bottom −0.25 %, mean E_k 1.88e-8 J/m over [0.1, 0.5] s and 1.44e-9 over
/// [1.5, 2] s; since the probe reads the applied pressure (without the α part,
/// 2026-12-20) p_bottom −0.10 %.
#[test]
fn hydrostatic_tank_two_seconds_coarse() {
    let (err, ke_early, ke_late) = still_tank_in_the_tank(&[]);
    assert!(err.abs() < 0.02, "p_bottom error {:.2} %", 100.0 * err);
    assert!(
        ke_late < 0.3 * ke_early,
        "the kinetic energy does not decay: {ke_early:.3e} J/m over [0.1, 0.5] s, {ke_late:.3e} over [1.5, 2] s"
    );
}

/// The same still tank with the paper's scheme (`PAPER_FORMS`): p_bottom within 2 %
/// and no particle leaves, but the kinetic energy grows: a noise mode of the paper's
/// gradient forms grows from about 0.6 s (ARCHITECTURE.md, "Known problems"). Measured:
/// p_bottom +0.74 %, E_k 3.9e-3 → 0.82 J/m. The growth is asserted, so that this test
/// says when it stops.
#[test]
fn hydrostatic_tank_paper_forms_coarse() {
    let (err, ke_early, ke_late) = still_tank_in_the_tank(&PAPER_FORMS);
    assert!(err.abs() < 0.02, "p_bottom error {:.2} %", 100.0 * err);
    assert!(
        ke_late > ke_early,
        "the paper forms' energy no longer grows: {ke_early:.3e} → {ke_late:.3e} J/m"
    );
}

/// Runs the still tank (cases/hydrostatic_2d.toml at d0 = 0.02 m) with `overrides` to
/// 2 s and returns p_bottom averaged over [1.5, 2] s, the mean kinetic energy (J/m)
/// over [0.25, 0.5] s and over [1.5, 2] s (sampled every 50 steps), and the particles lost.
fn still_tank(overrides: &[&str]) -> (f64, f64, f64, u64) {
    let mut all = vec!["particles.d0=0.02"];
    all.extend_from_slice(overrides);
    let (mut s, probes, mut v) = solver2("hydrostatic_2d.toml", &all);
    let m = 1000.0 * 0.02 * 0.02;
    let (mut p_acc, mut n) = (0.0, 0);
    let (mut ke_early, mut n_early, mut ke_late) = (0.0, 0, 0.0);
    let mut k = 0u64;
    while s.time() < 2.0 - 1e-9 {
        s.step(2.0 - s.time()).unwrap();
        k += 1;
        let t = s.time();
        let early = (0.25..=0.5).contains(&t);
        if !k.is_multiple_of(50) || !(early || t >= 1.5) {
            continue;
        }
        let p = s.particles();
        let ke = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| 0.5 * m * p.vel[i].norm_squared())
            .sum::<f64>();
        if early {
            ke_early += ke;
            n_early += 1;
        } else {
            ke_late += ke;
            s.evaluate_probes(&probes, &mut v);
            p_acc += v[0];
            n += 1;
        }
    }
    (
        p_acc / n as f64,
        ke_early / n_early as f64,
        ke_late / n as f64,
        s.state().n_lost,
    )
}

/// The same still tank with air ghosts (`free_surface.air_ghosts = true`, the adjoint
/// gradient; ARCHITECTURE.md, "Air ghosts"): p_bottom within 2 %, nobody leaves, and
/// the kinetic energy over [1.5, 2] s stays at the noise level — below 0.02 J/m, where
/// the paper's gradient forms reach 0.82 J/m and grow (measured 8.0e-4 J/m here,
/// p_bottom −0.61 %; 7.5e-4 J/m before the contact-line normal fix, 2.3e-3 J/m and
/// −0.42 % before the ghosts' Dirichlet correction).
#[test]
fn hydrostatic_tank_air_ghosts_coarse() {
    let (p, _, ke, lost) = still_tank(&["ppe.wall_rows=morris", "ppe.incremental=false"]);
    assert_eq!(lost, 0, "particles lost");
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, air ghosts: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke:.3e} J/m over [1.5, 2] s",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "p_bottom {p:.1} vs {exact:.1}");
    assert!(ke < 0.02, "kinetic energy {ke:.3e} J/m over [1.5, 2] s");
}

/// The still tank with air ghosts and the Neumann wall rows (`ppe.wall_rows =
/// "neumann"`; ARCHITECTURE.md, "Wall rows"): the hydrostatic pressure solves the PPE
/// on the still lattice, so the start is quieter and p_bottom closer. Measured: mean
/// E_k over [0.25, 0.5] s 6.8e-6 J/m (the paper's wall rows with the same ghosts
/// 2.8e-5), p_bottom −0.12 % over [1.5, 2] s (−0.61 %); over [1.5, 2] s 4.5e-4 against
/// 8.0e-4 J/m (7.2e-4 before the contact-line normal fix, ARCHITECTURE.md).
#[test]
fn hydrostatic_tank_neumann_wall_rows_coarse() {
    let (p, ke_early, ke, lost) = still_tank(&NOT_INCREMENTAL);
    assert_eq!(lost, 0, "particles lost");
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, Neumann wall rows: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke_early:.3e} J/m over [0.25, 0.5] s, {ke:.3e} over [1.5, 2] s",
        100.0 * err
    );
    assert!(err.abs() < 0.005, "p_bottom {p:.1} vs {exact:.1}");
    assert!(
        ke_early < 2e-5,
        "kinetic energy {ke_early:.3e} J/m over [0.25, 0.5] s"
    );
    assert!(ke < 0.02, "kinetic energy {ke:.3e} J/m over [1.5, 2] s");
}

/// The still tank with the exact projection (`ppe.exact_projection = 1e-2`, air ghosts;
/// ARCHITECTURE.md, "Exact projection"), 1 s at d0 = 0.02 m: p_bottom over [0.5, 1] s
/// within 2 %, nobody leaves, and the mean kinetic energy over [0.5, 1] s below
/// 2e-5 J/m (measured 9.1e-7 J/m, p_bottom −0.59 %; with the Morris Laplacian and the
/// same ghosts it is ≈ 2e-4 J/m there and growing).
#[test]
fn hydrostatic_tank_exact_projection_coarse() {
    let (mut s, probes, mut v) = solver2(
        "hydrostatic_2d.toml",
        &[
            "particles.d0=0.02",
            "ppe.wall_rows=morris",
            "ppe.incremental=false",
            "ppe.exact_projection=1e-2",
        ],
    );
    let m = 1000.0 * 0.02 * 0.02;
    let (mut p_acc, mut ke_acc, mut n) = (0.0, 0.0, 0);
    let mut k = 0u64;
    while s.time() < 1.0 - 1e-9 {
        s.step(1.0 - s.time()).unwrap();
        k += 1;
        if !k.is_multiple_of(50) || s.time() < 0.5 {
            continue;
        }
        let p = s.particles();
        ke_acc += (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| 0.5 * m * p.vel[i].norm_squared())
            .sum::<f64>();
        s.evaluate_probes(&probes, &mut v);
        p_acc += v[0];
        n += 1;
    }
    assert_eq!(s.state().n_lost, 0, "particles lost");
    let (p, ke) = (p_acc / n as f64, ke_acc / n as f64);
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, exact projection: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke:.3e} J/m over [0.5, 1] s",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "p_bottom {p:.1} vs {exact:.1}");
    assert!(ke < 2e-5, "kinetic energy {ke:.3e} J/m over [0.5, 1] s");
}

/// The still tank with the linear ghost pressure (`free_surface.ghost_pressure =
/// "linear"`, with the exact projection, air ghosts and Neumann wall rows, α = 0;
/// ARCHITECTURE.md, "Linear ghost pressure"): the still lattice is then the scheme's
/// equilibrium, and the kinetic energy of the start decays. 3 s at d0 = 0.04 m. Measured
/// 2026-12-17: mean E_k 2.92e-8 J/m over [1.25, 1.75] s and 2.59e-8 over [2.5, 3] s,
/// p_bottom −0.16 % over [1.5, 2] s; with p = 0 at the ghosts (the default) the energy
/// grows ×14 between the same windows (1.4e-7 → 1.9e-6 J/m).
#[test]
fn hydrostatic_tank_linear_ghost_pressure_decays_coarse() {
    let (mut s, probes, mut v) = solver2(
        "hydrostatic_2d.toml",
        &[
            "particles.d0=0.04",
            "ppe.alpha=0",
            "ppe.incremental=false",
            "ppe.exact_projection=1e-2",
            "free_surface.ghost_pressure=linear",
        ],
    );
    let m = 1000.0 * 0.04 * 0.04;
    let (mut mid, mut late, mut p_acc) = ((0.0, 0), (0.0, 0), (0.0, 0));
    let mut k = 0u64;
    while s.time() < 3.0 - 1e-9 {
        s.step(3.0 - s.time()).unwrap();
        k += 1;
        if !k.is_multiple_of(50) {
            continue;
        }
        let t = s.time();
        let p = s.particles();
        let ke = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| 0.5 * m * p.vel[i].norm_squared())
            .sum::<f64>();
        if (1.25..=1.75).contains(&t) {
            mid = (mid.0 + ke, mid.1 + 1);
        }
        if t >= 2.5 {
            late = (late.0 + ke, late.1 + 1);
        }
        if (1.5..=2.0).contains(&t) {
            s.evaluate_probes(&probes, &mut v);
            p_acc = (p_acc.0 + v[0], p_acc.1 + 1);
        }
    }
    assert_eq!(s.state().n_lost, 0, "particles lost");
    let (ke_mid, ke_late) = (mid.0 / mid.1 as f64, late.0 / late.1 as f64);
    let p = p_acc.0 / p_acc.1 as f64;
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, linear ghost pressure: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke_mid:.3e} J/m over [1.25, 1.75] s, {ke_late:.3e} over [2.5, 3] s",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "p_bottom {p:.1} vs {exact:.1}");
    assert!(
        ke_late < ke_mid,
        "the kinetic energy grows: {ke_mid:.3e} J/m over [1.25, 1.75] s, {ke_late:.3e} over [2.5, 3] s"
    );
    assert!(
        ke_late < 1e-6,
        "kinetic energy {ke_late:.3e} J/m over [2.5, 3] s"
    );
}

/// The still tank with the incremental pressure correction (`ppe.incremental = true`,
/// with air ghosts and Neumann wall rows, the case's α = 0.15; ARCHITECTURE.md,
/// "Incremental pressure correction"), 2 s at d0 = 0.02 m: the pressure whose
/// corrector gradient balances gravity is then the scheme's fixed point, whatever the
/// Morris Laplacian's error on it, and the kinetic energy of the start decays. Measured
/// 2026-12-18 (memory fade 1000): mean E_k 1.04e-8 J/m over [0.25, 0.5] s and
/// 1.44e-9 over [1.5, 2] s, p_bottom −0.25 % (fade 10: 1.63e-8, 1.45e-9, −0.24 %;
/// 2026-12-20, the probe reading the applied pressure: 1.04e-8, 1.44e-9, −0.10 %);
/// without the increment (`hydrostatic_tank_neumann_wall_rows_coarse`)
/// 7.5e-6 and 4.5e-4 J/m, growing.
#[test]
fn hydrostatic_tank_incremental_correction_decays_coarse() {
    let (p, ke_early, ke, lost) = still_tank(&[
        "free_surface.air_ghosts=true",
        "ppe.wall_rows=neumann",
        "ppe.incremental=true",
    ]);
    assert_eq!(lost, 0, "particles lost");
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, incremental correction: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke_early:.3e} J/m over [0.25, 0.5] s, {ke:.3e} over [1.5, 2] s",
        100.0 * err
    );
    assert!(err.abs() < 0.01, "p_bottom {p:.1} vs {exact:.1}");
    assert!(
        ke < 0.3 * ke_early,
        "the kinetic energy does not decay: {ke_early:.3e} J/m over [0.25, 0.5] s, {ke:.3e} over [1.5, 2] s"
    );
    assert!(
        ke_early < 1e-6,
        "kinetic energy {ke_early:.3e} J/m over [0.25, 0.5] s"
    );
}

fn reference(name: &str, kind: &str, t: usize, z: usize) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(repo().join("tests/reference").join(name)).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[0] == kind)
        .map(|f| (f[t].parse().unwrap(), f[z].parse().unwrap()))
        .collect()
}

/// Runs the 2D dam break with `overrides` to T = t√(2g/L) = 2.6 and returns the
/// largest |ΔZ| of the surge front against Martin & Moyce (1952, n² = 2) and
/// Koshizuka & Oka (1996) for T ≤ 2.5, the front history (T, Z) and the particles lost.
fn dam_break_front(overrides: &[&str]) -> (f64, Vec<(f64, f64)>, u64) {
    let (mut s, probes, mut v) = solver2("dam_break_2d.toml", overrides);
    let l: f64 = 0.2;
    let tt = (2.0 * 9.81 / l).sqrt();
    let t_end = 2.6 / tt;
    let mut front = vec![(0.0, 1.0)];
    while s.time() < t_end {
        s.step(f64::INFINITY).unwrap();
        s.evaluate_probes(&probes, &mut v);
        front.push((s.time() * tt, v[0] / l));
    }
    let z_at = |t: f64| {
        let k = front.iter().position(|p| p.0 >= t).unwrap();
        let (a, b) = (front[k - 1], front[k]);
        a.1 + (t - a.0) / (b.0 - a.0) * (b.1 - a.1)
    };
    let mut worst: f64 = 0.0;
    for (name, kind, t, z) in [
        ("martin_moyce_1952_surge_front.csv", "2", 5, 6),
        ("koshizuka_oka_1996_surge_front.csv", "experiment", 2, 3),
    ] {
        for (tr, zr) in reference(name, kind, t, z) {
            if tr > 0.0 && tr <= 2.5 {
                worst = worst.max((z_at(tr) - zr).abs());
            }
        }
    }
    let lost = s.state().n_lost;
    (worst, front, lost)
}

/// Dam-break surge front at d0 = 0.02 m against Martin & Moyce (1952, n² = 2) and
/// Koshizuka & Oka (1996) for T = t√(2g/L) ≤ 2.5.
#[test]
fn dam_break_front_coarse() {
    let (worst, front, _) = dam_break_front(&["particles.d0=0.02"]);
    eprintln!("coarse dam break: max |ΔZ| = {worst:.3} for T ≤ 2.5");
    // Measured 0.25–0.3 at d0 = 0.01–0.02 (the simulated front leads the experiments,
    // whose early data include the gate opening); the aim is 0.1.
    assert!(worst < 0.35, "max |ΔZ| = {worst:.3}");
    // The front moves forward monotonically (no spurious retreat of the leading edge).
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// The same dam break with air ghosts at the case's α = 0.15 (ARCHITECTURE.md, "Air
/// ghosts"): it runs (before the ghosts were taken out of the α-term's density it blew
/// up at 0.1 s) and loses no particle. Measured max |ΔZ| 0.304 (paper's forms 0.284).
/// Until the ghosts stopped coupling to the dry floor and wall ahead of the jet
/// (`AirGhosts::across_surface`, 2026-12-20) it was 0.207: that coupling braked the
/// jet. The faster front is as close to the experiments with their gate-opening shift
/// (+0.175 in T): 0.151 for the still-water projection against the paper's 0.148
/// (docs/research/2026-12-20-ghosts-across-the-gap.md).
#[test]
fn dam_break_front_air_ghosts_coarse() {
    let (worst, front, lost) =
        dam_break_front(&["particles.d0=0.02", "free_surface.air_ghosts=true"]);
    eprintln!("coarse dam break, air ghosts: max |ΔZ| = {worst:.3} for T ≤ 2.5, {lost} lost");
    assert_eq!(lost, 0, "particles lost");
    assert!(worst < 0.35, "max |ΔZ| = {worst:.3}");
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// The dam break with air ghosts and the Neumann wall rows (`ppe.wall_rows =
/// "neumann"`, α = 0.15): no particle lost. Measured max |ΔZ| 0.312 for T ≤ 2.5
/// (0.139 before the ghosts stopped braking the jet through the dry floor ahead of it,
/// `dam_break_front_air_ghosts_coarse`; the paper's forms 0.284).
#[test]
fn dam_break_front_neumann_wall_rows_coarse() {
    let (worst, front, lost) = dam_break_front(&[
        "particles.d0=0.02",
        "free_surface.air_ghosts=true",
        "ppe.wall_rows=neumann",
    ]);
    eprintln!(
        "coarse dam break, Neumann wall rows: max |ΔZ| = {worst:.3} for T ≤ 2.5, {lost} lost"
    );
    assert_eq!(lost, 0, "particles lost");
    assert!(worst < 0.35, "max |ΔZ| = {worst:.3}");
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// The dam break with the incremental pressure correction to 1.5 s, past the far-wall
/// impact (about 0.35 s) and the plunging wave: the energy does not come back in
/// bursts. Measured, E_k sampled every step (the largest after 0.6 s against the
/// largest before): with the default fade (`ppe.incremental_fade` 1000, 2026-12-18)
/// 23.4 against 85.6 J/m, none lost; with c = 10 (2026-12-17) 38.5 against 89.9 J/m,
/// 1 lost; with the whole memory (`ppe.incremental_fade = 0`) 142.8 against 100.2 J/m,
/// 6 lost. (Sampled every 0.01 s by `isph-validate dam-break` to 2 s: 24.6 against
/// 89.8 J/m and none lost with c = 10, 245.8 J/m at 0.99 s and 4 lost with the whole
/// memory; without the increment 20.4 against 92.1 J/m, none lost.) The splashing after
/// the impact is chaotic, so the bounds leave room for another realisation.
#[test]
fn dam_break_incremental_correction_without_energy_bursts_coarse() {
    let (mut s, _, _) = solver2(
        "dam_break_2d.toml",
        &[
            "particles.d0=0.02",
            "free_surface.air_ghosts=true",
            "ppe.wall_rows=neumann",
            "ppe.incremental=true",
        ],
    );
    let m = s.params().rho0 * s.params().volume();
    let (mut before, mut after): (f64, f64) = (0.0, 0.0);
    while s.time() < 1.5 {
        s.step(f64::INFINITY).unwrap();
        let p = s.particles();
        let ek: f64 = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .map(|i| 0.5 * m * p.vel[i].norm_squared())
            .sum();
        if s.time() <= 0.6 {
            before = before.max(ek);
        } else {
            after = after.max(ek);
        }
    }
    let lost = s.state().n_lost;
    eprintln!(
        "coarse dam break, incremental correction to 1.5 s: largest E_k {before:.1} J/m before 0.6 s, {after:.1} after, {lost} lost"
    );
    assert!(lost <= 2, "{lost} particles lost");
    assert!(
        after < 0.6 * before,
        "energy burst after the impact: {after:.1} J/m against {before:.1} before 0.6 s"
    );
}

/// The dam break with the incremental pressure correction (air ghosts, Neumann wall
/// rows, α = 0.15, the α part as a displacement; ARCHITECTURE.md, "Incremental
/// pressure correction"): no particle lost. Measured max |ΔZ| 0.338 for T ≤ 2.5
/// (0.165 before the ghosts stopped braking the jet through the dry floor ahead of it,
/// `dam_break_front_air_ghosts_coarse`; the paper's forms 0.284; with the experiments'
/// gate-opening shift of +0.175 in T 0.151 against the paper's 0.148). The still
/// tank's scheme (`STILL_WATER`), with its keys named.
#[test]
fn dam_break_front_incremental_correction_coarse() {
    let (worst, front, lost) = dam_break_front(&[
        "particles.d0=0.02",
        "free_surface.air_ghosts=true",
        "ppe.wall_rows=neumann",
        "ppe.incremental=true",
    ]);
    eprintln!(
        "coarse dam break, incremental correction: max |ΔZ| = {worst:.3} for T ≤ 2.5, {lost} lost"
    );
    assert_eq!(lost, 0, "particles lost");
    assert!(worst < 0.37, "max |ΔZ| = {worst:.3}");
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// The dam break with the still-water projection (`STILL_WATER`, d0 = 0.01 m): the far
/// wall's corner reads the impact when the jet gets there, and its pressure after the
/// impact is not suction. The air ghosts couple to a wall only on the water's side of
/// the surface (`AirGhosts::across_surface`); when the ghosts in the air gap ahead of
/// the jet carried its velocity into the far wall's dummy rows, the wall pushed the
/// jet back 2–3 d0 before contact and p_corner read 0 from 0.30 to 0.67 s
/// (docs/research/2026-12-20-ghosts-across-the-gap.md). Measured (2026-12-20, every
/// step, to 0.5 s): the front reaches 0.79 m at 0.3013 s, the corner is wet (over
/// 0.05 ρgH, H = 0.4 m the column height) at 0.3314 s, and the lowest 20 ms mean from
/// 20 ms after that is +0.48 ρgH; none lost. (Before spray was air, p = 0, the front
/// probe's drops flew less far ahead: 0.3029 s, wet 0.3216 s, +1.23 ρgH.) With the
/// cavity the corner got wet 0.37 s after the front. The paper's scheme reads −0.55 ρgH
/// over the same window. The probe reads the pressure that the corrector applies
/// (max(p, 0) per particle, without the α part), so the bound asks for the corner to
/// stay loaded, not only free of suction: measured (2026-12-20, every step) +0.13 ρgH,
/// a froth at the corner (at 0.5 s every fluid particle within 4 cm of it is a surface
/// particle, ρ = 790–880 kg/m³); +0.48 when the probe read p + p_α unclamped.
#[test]
fn dam_break_corner_pressure_follows_the_front_still_water_projection() {
    let (mut s, probes, mut v) = solver2("dam_break_2d.toml", &STILL_WATER);
    let rgh = 1000.0 * 9.81 * 0.4;
    let mut rows: Vec<(f64, f64, f64)> = vec![];
    while s.time() < 0.5 {
        s.step(f64::INFINITY).unwrap();
        s.evaluate_probes(&probes, &mut v);
        rows.push((s.time(), v[0], v[1] / rgh));
    }
    let t_front = rows
        .iter()
        .find(|r| r.1 >= 0.79)
        .expect("front reaches 0.79 m")
        .0;
    let t_wet = rows
        .iter()
        .find(|r| r.2.abs() > 0.05)
        .expect("corner gets wet")
        .0;
    // 20 ms running means (200 steps of 1e-4 s) from 20 ms after the impact.
    let p: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let k = 200;
    let first = rows.iter().position(|r| r.0 >= t_wet + 0.02).unwrap();
    let lowest = (first..p.len() - k)
        .map(|i| p[i..i + k].iter().sum::<f64>() / k as f64)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "dam break, still-water projection: front at 0.79 m {t_front:.4} s, corner wet {t_wet:.4} s, lowest 20 ms mean after {lowest:+.2} ρgH, {} lost",
        s.state().n_lost
    );
    assert!(
        t_wet - t_front < 0.05,
        "the corner reads pressure {:.3} s after the front reached the wall",
        t_wet - t_front
    );
    assert!(lowest > 0.05, "20 ms mean of p_corner {lowest:.2} ρgH");
}
