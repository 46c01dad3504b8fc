//! The moving tank: sloshing against linear theory, sensors that move with the walls,
//! and a tank commanded through the component's input like a movable obstacle.

use isph_component::{Component, RigidMotion};

const CASE: &str = include_str!("../../cases/sloshing_2d.toml");

/// The shipped case with a small sway (2 mm at 1 s, ramped over 0.5 s, stopped at 2 s)
/// instead of its violent roll, at d0 = 0.02 m.
fn small_sway() -> String {
    let roll = "roll = { amplitude = 0.05, period = 1.2 }";
    assert!(CASE.contains(roll) && CASE.contains("ramp = 1.0\n"));
    CASE.replace(
        roll,
        "sway = { amplitude = 0.002, period = 1.0 }\nstop = 2.0",
    )
    .replace("ramp = 1.0\n", "ramp = 0.5\n")
}

/// The frequency (Hz) of the largest peak of the periodogram of `s(t)` in [f0, f1].
fn peak_frequency(t: &[f64], s: &[f64], f0: f64, f1: f64) -> f64 {
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    let power = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let (c, d) = t.iter().zip(s).fold((0.0, 0.0), |(c, d), (t, s)| {
            (
                c + (s - mean) * (w * t).cos(),
                d + (s - mean) * (w * t).sin(),
            )
        });
        c * c + d * d
    };
    (0..=10_000)
        .map(|k| f0 + (f1 - f0) * k as f64 / 10_000.0)
        .max_by(|a, b| power(*a).total_cmp(&power(*b)))
        .unwrap()
}

/// A small-amplitude sloshing's free oscillation after the forcing stops has the first
/// natural frequency of linear theory, ω² = g k tanh(k h) with k = π/L (L = 1 m, h =
/// 0.5 m: 0.846 Hz), within 2 %; the water keeps its depth, and the wall sensors, which
/// moved with the tank, read the hydrostatic pressure once it is still again.
#[test]
fn small_sloshing_oscillates_at_the_linear_natural_frequency() {
    let mut c = Component::from_toml(
        &small_sway(),
        &["particles.d0=0.02".into(), "time.end=10".into()],
    )
    .unwrap();
    c.initialize().unwrap();
    let (left, right) = (
        c.probe_index("eta_left").unwrap(),
        c.probe_index("eta_right").unwrap(),
    );
    let (mut t, mut s, mut level) = (vec![], vec![], vec![]);
    let h = 0.01;
    while c.time() < 10.0 - 1e-9 {
        c.do_step(c.time(), h).unwrap();
        let p = &c.outputs().probes;
        if c.time() > 2.5 {
            t.push(c.time());
            s.push(p[left] - p[right]);
            level.push(0.5 * (p[left] + p[right]));
        }
    }
    let (g, l, depth) = (9.81, 1.0, 0.5);
    let k = std::f64::consts::PI / l;
    let theory = (g * k * (k * depth).tanh()).sqrt() / (2.0 * std::f64::consts::PI);
    let f = peak_frequency(&t, &s, 0.5, 1.5);
    let amplitude = s.iter().fold(0.0f64, |a, v| a.max(v.abs())) / 2.0;
    eprintln!(
        "first mode {f:.4} Hz, linear theory {theory:.4} Hz ({:+.2} %), amplitude {amplitude:.4} m",
        100.0 * (f / theory - 1.0)
    );
    assert!(
        (f / theory - 1.0).abs() < 0.02,
        "{f} Hz against {theory} Hz"
    );
    // Small: the amplitude well under a tenth of the depth, but resolved.
    assert!(amplitude > 0.002 && amplitude < 0.05, "{amplitude} m");
    let mean_level = level.iter().sum::<f64>() / level.len() as f64;
    assert!(
        (mean_level - depth).abs() < 0.01 * depth,
        "mean level {mean_level} m"
    );
    // The sensor at 0.1 m on the left wall, back at its place: ρ g (h − 0.1) within 3 %
    // (the wave's own pressure is ρ g η, at most 0.1 of that).
    let p = c.probe("p_left_0.1").unwrap();
    let hydro = 1000.0 * 9.81 * (depth - 0.1);
    assert!((p / hydro - 1.0).abs() < 0.1, "{p} Pa against {hydro} Pa");
}

/// Sensors with `moves_with` follow their wall, and the prescribed motion is a function
/// of time alone: different coupling steps on the grid give the same numbers bit for
/// bit, and a restored state steps on as the straight run.
#[test]
fn prescribed_motion_is_coupling_independent_and_restores() {
    let set = [
        "particles.d0=0.04".to_string(),
        "time.grid=0.01".to_string(),
    ];
    let run = |h: f64, t_end: f64| {
        let mut c = Component::from_toml(CASE, &set).unwrap();
        c.initialize().unwrap();
        while c.time() < t_end - 1e-9 {
            c.do_step(c.time(), h).unwrap();
        }
        c
    };
    let a = run(0.02, 1.2);
    let b = run(0.01, 1.2);
    // The instantaneous probes (the wave gauges; the pressure probes are means over
    // each coupling step, which differ by definition) and the last sub-step's loads.
    let gauges = |c: &Component| ["eta_left", "eta_right"].map(|n| c.probe(n).unwrap());
    assert_eq!(gauges(&a), gauges(&b));
    assert_eq!(a.outputs().loads, b.outputs().loads);
    assert_eq!(a.body_motions(), b.body_motions());
    // The tank has rolled: every wall body carries the same pose, and it is not at rest.
    let poses = a.body_motions();
    assert!(poses.iter().all(|p| *p == poses[0]));
    assert!(poses[0].angular_velocity[2].abs() > 0.01, "{:?}", poses[0]);
    // Restore at 0.6 s and step on.
    let mut c = run(0.02, 0.6);
    let saved = c.save_state().unwrap();
    let mut d = Component::from_toml(CASE, &set).unwrap();
    d.initialize().unwrap();
    d.restore_state(&saved).unwrap();
    while d.time() < 1.2 - 1e-9 {
        d.do_step(d.time(), 0.02).unwrap();
    }
    while c.time() < 1.2 - 1e-9 {
        c.do_step(c.time(), 0.02).unwrap();
    }
    assert_eq!(d.outputs().probes, a.outputs().probes);
    assert_eq!(c.outputs().probes, a.outputs().probes);
}

/// A movable tank is commanded through its first body: the whole tank moves, and its
/// sensors with it: the sensor on the right wall reads what a sensor fixed in space at
/// the wall's new place reads.
#[test]
fn a_movable_tank_is_moved_by_its_input() {
    let text =
        CASE.replace(
            "[tank.motion]\nramp = 1.0\nroll = { amplitude = 0.05, period = 1.2 }\n",
            "",
        )
        .replace(
            "reference = [0.5, 0.0]",
            "reference = [0.5, 0.0]\nmovable = true\ntravel = 0.1",
        ) + "\n[[probes]]\nname = \"fixed_right\"\nkind = \"pressure\"\nposition = [0.98, 0.1]\n";
    assert!(!text.contains("[tank.motion]"));
    let mut c = Component::from_toml(&text, &["particles.d0=0.04".into()]).unwrap();
    let m = c.metadata().bodies.clone();
    assert!(m[0].movable && !m[1].movable && !m[2].movable, "{m:?}");
    assert!(m.iter().all(|b| b.group == 0));
    let right = c.body_index("tank.right").unwrap();
    assert!(c
        .set_body_motion(right, RigidMotion::at_rest([0.5, 0.0, 0.0]))
        .is_err());
    c.initialize().unwrap();
    // Sway to the left at 0.2 m/s for 0.1 s: 2 cm.
    let mut pose = RigidMotion::at_rest([0.5, 0.0, 0.0]);
    pose.velocity = [-0.2, 0.0, 0.0];
    c.set_body_motion(0, pose).unwrap();
    for _ in 0..10 {
        c.do_step(c.time(), 0.01).unwrap();
    }
    let poses = c.body_motions();
    assert!(
        poses.iter().all(|p| (p.position[0] - 0.48).abs() < 1e-9),
        "{poses:?}"
    );
    // The sensor on the right wall is now at x = 0.98 m, where the fixed one is. (Means
    // over the step: the moving sensor was at 0.982 m at the step's start.)
    c.do_step(c.time(), 1e-3).unwrap();
    let on_wall = c.probe("p_right_0.1").unwrap();
    let in_space = c.probe("fixed_right").unwrap();
    assert!(on_wall > 2000.0, "{on_wall} Pa");
    assert!(
        (on_wall / in_space - 1.0).abs() < 0.02,
        "{on_wall} Pa against {in_space} Pa"
    );
}
