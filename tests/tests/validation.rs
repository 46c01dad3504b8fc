//! Physics validation at coarse resolution (d0 = 0.02 m, CI-sized); the full-resolution
//! runs and plots are in docs/validation.md (`isph-validate`).

use isph_core::Kind;
use isph_tests::{repo, solver2, ASAI2012};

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

/// The shipped still tank (cases/hydrostatic_2d.toml: the shipped scheme at CFL steps)
/// at d0 = 0.02 m for 2 s, the three checks: p_bottom averaged over
/// t ∈ [1.5, 2] s within 1 % of ρ g (H − y), no particle leaves the tank, and the
/// kinetic energy decays.
#[test]
fn hydrostatic_tank_two_seconds_coarse() {
    let (err, ke_early, ke_late) = still_tank_in_the_tank(&[]);
    assert!(err.abs() < 0.01, "p_bottom error {:.2} %", 100.0 * err);
    assert!(
        ke_late < 0.3 * ke_early,
        "the kinetic energy does not decay: {ke_early:.3e} J/m over [0.1, 0.5] s, {ke_late:.3e} over [1.5, 2] s"
    );
}

/// The same still tank with the paper's scheme (`ASAI2012`): p_bottom within 2 %
/// and no particle leaves, but the kinetic energy grows: a noise mode of the paper's
/// gradient forms grows from about 0.6 s (ARCHITECTURE.md, "The paper's scheme").
/// Measured: p_bottom +0.74 %, E_k 3.9e-3 → 0.82 J/m. The growth is asserted, so that
/// this test says when it stops.
#[test]
fn hydrostatic_tank_asai2012_coarse() {
    let (err, ke_early, ke_late) = still_tank_in_the_tank(&ASAI2012);
    assert!(err.abs() < 0.02, "p_bottom error {:.2} %", 100.0 * err);
    assert!(
        ke_late > ke_early,
        "the paper's energy no longer grows: {ke_early:.3e} → {ke_late:.3e} J/m"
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

/// The shipped scheme at fixed steps of 1e-4 s (`time.stepping = "fixed"`), 2 s at
/// d0 = 0.02 m: the pressure whose corrector gradient balances gravity is the scheme's
/// fixed point, whatever the Morris Laplacian's error on it, and the kinetic energy of
/// the start decays. Measured (the probe reading the applied pressure, 2026-12-20):
/// mean E_k 1.04e-8 J/m over [0.25, 0.5] s and 1.44e-9 over [1.5, 2] s, p_bottom
/// −0.10 %.
#[test]
fn hydrostatic_tank_fixed_steps_coarse() {
    let (p, ke_early, ke, lost) = still_tank(&["time.stepping=fixed", "time.dt=1e-4"]);
    assert_eq!(lost, 0, "particles lost");
    let exact = 1000.0 * 9.81 * (0.4 - 0.005);
    let err = (p - exact) / exact;
    eprintln!(
        "coarse still tank, fixed steps of 1e-4 s: p_bottom {p:.1} Pa ({:+.2} %), E_k {ke_early:.3e} J/m over [0.25, 0.5] s, {ke:.3e} over [1.5, 2] s",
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

/// Dam-break surge front at d0 = 0.02 m (the shipped scheme at CFL steps) against
/// Martin & Moyce (1952, n² = 2) and Koshizuka & Oka (1996) for T = t√(2g/L) ≤ 2.5;
/// no particle lost.
#[test]
fn dam_break_front_coarse() {
    let (worst, front, lost) = dam_break_front(&["particles.d0=0.02"]);
    eprintln!("coarse dam break: max |ΔZ| = {worst:.3} for T ≤ 2.5, {lost} lost");
    // Measured 0.374 at d0 = 0.02 (0.338 before the increment was under-relaxed)
    // without the gate-opening shift of the experiments (the simulated front leads
    // them; docs/validation.md).
    assert_eq!(lost, 0, "particles lost");
    assert!(worst < 0.4, "max |ΔZ| = {worst:.3}");
    // The front moves forward monotonically (no spurious retreat of the leading edge).
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// The same with the paper's scheme (`ASAI2012`). Measured max |ΔZ| 0.284.
#[test]
fn dam_break_front_asai2012_coarse() {
    let mut set = vec!["particles.d0=0.02"];
    set.extend_from_slice(&ASAI2012);
    let (worst, front, _) = dam_break_front(&set);
    eprintln!("coarse dam break, Asai 2012: max |ΔZ| = {worst:.3} for T ≤ 2.5");
    assert!(worst < 0.35, "max |ΔZ| = {worst:.3}");
    assert!(front.windows(2).all(|w| w[1].1 >= w[0].1 - 0.02));
}

/// No fluid particle is ever inside a wall at the largest Courant number a case may
/// set (`isph_case::MAX_CFL`, with a largest step of 10 ms so that it binds), the
/// coarse dam break to 1 s, checked after every step:
/// the wall guard (ARCHITECTURE.md, "Wall guard"). Water that splashes over the 0.6 m
/// walls and falls outside the tank is not inside a wall.
#[test]
fn no_particle_enters_a_wall_at_the_largest_courant_number_coarse() {
    let cfl = format!("time.cfl={}", isph_case::MAX_CFL);
    // A largest step of 10 ms, so that the Courant limit is the one that binds.
    let (mut s, _, _) = solver2(
        "dam_break_2d.toml",
        &["particles.d0=0.02", &cfl, "time.dt=0.01"],
    );
    let d0 = 0.02;
    let slab = 4.0 * d0;
    let (mut steps, mut dt_max) = (0, 0.0f64);
    while s.time() < 1.0 {
        let r = s.step(f64::INFINITY).unwrap();
        steps += 1;
        dt_max = dt_max.max(r.dt);
        let p = s.particles();
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let (x, y) = (p.pos[i][0], p.pos[i][1]);
            let in_side = y < 0.6 && ((-slab..0.0).contains(&x) || (0.8..0.8 + slab).contains(&x));
            let in_floor = (-slab..0.0).contains(&y) && (-slab..0.8 + slab).contains(&x);
            assert!(
                !(in_side || in_floor),
                "fluid particle {} inside a wall at t = {:.4} s: ({x:.4}, {y:.4})",
                p.id[i],
                s.time()
            );
        }
    }
    eprintln!(
        "coarse dam break at CFL {}: {steps} steps, largest {dt_max:.2e} s, {} lost over the walls",
        isph_case::MAX_CFL,
        s.state().n_lost
    );
}

/// The dam break to 1.5 s, past the far-wall impact (about 0.35 s) and the plunging
/// wave: the energy does not come back in bursts. Measured at Δt = 1e-4 s, E_k sampled
/// every step (the largest after 0.6 s against the largest before): with the memory
/// fade 0.1 s (2026-12-18) 23.4 against 85.6 J/m, none lost; with the whole memory
/// (`ppe.memory_fade = 0`) 142.8 against 100.2 J/m, 6 lost. The splashing after the
/// impact is chaotic, so the bounds leave room for another realisation.
#[test]
fn dam_break_without_energy_bursts_coarse() {
    let (mut s, _, _) = solver2("dam_break_2d.toml", &["particles.d0=0.02"]);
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
        "coarse dam break to 1.5 s: largest E_k {before:.1} J/m before 0.6 s, {after:.1} after, {lost} lost"
    );
    assert!(lost <= 2, "{lost} particles lost");
    assert!(
        after < 0.6 * before,
        "energy burst after the impact: {after:.1} J/m against {before:.1} before 0.6 s"
    );
}

/// The shipped dam break (d0 = 0.01 m, CFL steps) through the component, coupled
/// every 0.5 ms, to 0.6 s: the far wall's corner reads the impact when the jet gets
/// there, its 20 ms means after the impact stay loaded, and its noise, the RMS of the
/// samples about their 10 ms moving mean from 20 ms after the corner gets wet, is at
/// most 0.2 ρgH, the bound (H = 0.4 m the column height). The pressure probe
/// reports its Δt-weighted mean over each coupling step (ARCHITECTURE.md, "Pressure
/// probes"). Measured (2026-12-21): front at 0.79 m 0.300 s, corner wet 0.317 s,
/// lowest 20 ms mean +0.41 ρgH, noise 0.14 ρgH, none lost (samples of the last
/// sub-step: noise 0.13); since 2026-12-22 one jet-tip droplet leaves the domain, and
/// at most two may. With the air ghosts coupled to the dry wall ahead of the jet
/// the corner read 0 from 0.30 to 0.67 s (docs/research/2026-12-20-ghosts-across-the-gap.md);
/// the paper's scheme reads 20 ms means down to −5.8 ρgH and a noise of 2.0 ρgH.
#[test]
fn dam_break_corner_pressure_is_loaded_and_smooth() {
    let path = repo().join("cases/dam_break_2d.toml");
    let mut c = isph_component::Component::from_file(&path, &[]).expect("case loads");
    c.initialize().unwrap();
    let (front, corner) = (
        c.probe_index("front").unwrap(),
        c.probe_index("p_corner").unwrap(),
    );
    let rgh = 1000.0 * 9.81 * 0.4;
    let h = 5e-4;
    let mut rows: Vec<(f64, f64, f64)> = vec![];
    while c.time() < 0.6 - 1e-9 {
        c.do_step(c.time(), h).unwrap();
        let o = c.outputs();
        rows.push((o.time, o.probes[front], o.probes[corner] / rgh));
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
    let p: Vec<f64> = rows.iter().map(|r| r.2).collect();
    let first = rows.iter().position(|r| r.0 >= t_wet + 0.02).unwrap();
    // 20 ms running means (40 samples) from 20 ms after the corner gets wet.
    let k = 40;
    let lowest = (first..p.len() - k)
        .map(|i| p[i..i + k].iter().sum::<f64>() / k as f64)
        .fold(f64::INFINITY, f64::min);
    // The noise: samples about their centred 10 ms (21-sample) mean.
    let m = 10;
    let dev: Vec<f64> = (first.max(m)..p.len() - m)
        .map(|i| p[i] - p[i - m..=i + m].iter().sum::<f64>() / (2 * m + 1) as f64)
        .collect();
    let noise = (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt();
    eprintln!(
        "dam break: front at 0.79 m {t_front:.4} s, corner wet {t_wet:.4} s, lowest 20 ms mean after {lowest:+.2} ρgH, noise {noise:.3} ρgH, {} lost",
        c.lost_particles()
    );
    assert!(
        t_wet - t_front < 0.05,
        "the corner reads pressure {:.3} s after the front reached the wall",
        t_wet - t_front
    );
    assert!(lowest > 0.05, "20 ms mean of p_corner {lowest:.2} ρgH");
    assert!(noise <= 0.2, "p_corner noise {noise:.3} ρgH");
    // The run-up along the far wall throws its tip's droplets above the tank: one that
    // leaves the domain is counted lost (spray, as in the coarse energy test,
    // `dam_break_without_energy_bursts_coarse`; 2026-12-22: one, at 0.55-0.6 s,
    // launched to 1.28 m over the 0.6 m tank).
    assert!(
        c.lost_particles() <= 2,
        "{} particles lost",
        c.lost_particles()
    );
}

/// Still tanks of other shapes than the shipped one (depths 0.2–1 m, widths 0.2–2 m,
/// the shipped still tank's settings at d0 = 0.02 m, CFL steps), 2 s each through the
/// component: none lost, the fluid's RMS speed below 1e-3 √(gH) at every 0.05 s after
/// 1 s, and the floor carrying the water's weight, ρ g W D, within 1 % (the floor's
/// load averaged over [1.5, 2] s; the side walls take the rest of the vertical load
/// through the corners' pair forces).
#[test]
fn still_tanks_of_other_shapes_hold_still_coarse() {
    let path = repo().join("cases/hydrostatic_2d.toml");
    let (rho, g, d0): (f64, f64, f64) = (1000.0, 9.81, 0.02);
    for (width, depth) in [(0.2, 0.2), (0.2, 1.0), (2.0, 0.2), (2.0, 1.0)] {
        let set: Vec<String> = vec![
            format!("particles.d0={d0}"),
            "tank.split_walls=true".into(),
            format!("tank.max=[{width}, {}]", 1.5 * depth),
            format!("water.0.max=[{width}, {depth}]"),
            format!("probes.0.position=[{}, {}]", 0.5 * width, 0.5 * d0),
            format!("probes.1.position=[{}, 0.0]", 0.5 * width),
            "output.frame_interval=10.0".into(),
        ];
        let mut c = isph_component::Component::from_file(&path, &set).expect("case loads");
        c.initialize().unwrap();
        let floor = c.body_index("tank.bottom").unwrap();
        let bound = 1e-3 * (g * depth).sqrt();
        let (mut fy, mut n, mut worst) = (0.0, 0, 0.0f64);
        while c.time() < 2.0 - 1e-9 {
            c.do_step(c.time(), 0.05).unwrap();
            let t = c.time();
            if t > 1.0 {
                let isph_component::ParticleView::D2(p) = c.particles() else {
                    unreachable!("a 2D case")
                };
                let fluid: Vec<f64> = (0..p.len())
                    .filter(|&i| p.kind[i] == Kind::Fluid)
                    .map(|i| p.vel[i].norm_squared())
                    .collect();
                let rms = (fluid.iter().sum::<f64>() / fluid.len() as f64).sqrt();
                worst = worst.max(rms);
            }
            if t > 1.5 {
                fy += c.outputs().mean_loads[floor].force[1];
                n += 1;
            }
        }
        let weight = rho * g * width * depth;
        let err = (-fy / n as f64 - weight) / weight;
        eprintln!(
            "still tank {width} m × {depth} m: floor load {:+.3} % of the weight, largest RMS speed after 1 s {worst:.2e} m/s (bound {bound:.2e}), {} lost",
            100.0 * err,
            c.lost_particles()
        );
        assert_eq!(c.lost_particles(), 0, "{width} × {depth}: particles lost");
        assert!(
            worst < bound,
            "{width} × {depth}: RMS speed {worst:.2e} m/s"
        );
        assert!(
            err.abs() < 0.01,
            "{width} × {depth}: floor load {:+.2} % of the weight",
            100.0 * err
        );
    }
}
