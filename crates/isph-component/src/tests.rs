use super::*;

fn case_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../cases")
        .join(name)
}

fn hydro(extra: &[&str]) -> Component {
    let mut o: Vec<String> = vec!["tank.split_walls=true".into()];
    o.extend(extra.iter().map(|s| s.to_string()));
    let mut c = Component::from_file(&case_path("hydrostatic_2d.toml"), &o).unwrap();
    c.initialize().unwrap();
    c
}

#[test]
fn hydrostatic_wall_force_is_rho_g_h2_over_2() {
    let mut c = hydro(&[]);
    let right = c.body_index("tank.right").unwrap();
    let bottom = c.body_index("tank.bottom").unwrap();
    let (mut fx, mut fy, mut n) = (0.0, 0.0, 0);
    let h = 0.002;
    for k in 0..50 {
        c.do_step(c.time(), h).unwrap();
        if k >= 10 {
            fx += c.outputs().loads[right].force[0];
            fy += c.outputs().loads[bottom].force[1];
            n += 1;
        }
    }
    let (fx, fy) = (fx / n as f64, fy / n as f64);
    eprintln!("right wall {fx:.2} N/m, floor {fy:.2} N/m");
    // ρ g H² / 2 per metre of span on the right wall; the floor carries the weight.
    let exact_wall = 1000.0 * 9.81 * 0.4 * 0.4 / 2.0;
    let exact_floor = -1000.0 * 9.81 * 0.4 * 0.8;
    let e1 = (fx - exact_wall) / exact_wall;
    let e2 = (fy - exact_floor) / exact_floor;
    assert!(
        e1.abs() < 0.05,
        "right wall {fx:.1} N/m vs {exact_wall:.1} ({:.1} %)",
        100.0 * e1
    );
    assert!(
        e2.abs() < 0.05,
        "floor {fy:.1} N/m vs {exact_floor:.1} ({:.1} %)",
        100.0 * e2
    );
    // Moment about the wall's foot (0.8, 0): ρ g H³/6, turning the wall outwards (−z).
    let m = c.outputs().loads[right].moment[2];
    assert!(m < 0.0, "moment {m}");
}

#[test]
fn mean_loads_are_the_dt_weighted_mean_of_the_sub_step_loads() {
    // One component couples every 20 solver steps, the other every step: the mean
    // load of the first is the Δt-weighted mean of the second's sub-step loads (fixed
    // steps of 1e-4 s, so that both take the same ones). The same for the pressure
    // probe, here moved under the column.
    let set = [
        "particles.d0=0.02",
        "time.stepping=fixed",
        "time.dt=1e-4",
        "probes.1.position=[0.05, 0.01]",
    ];
    let mut coarse = dam(&set);
    let mut fine = dam(&set);
    let left = coarse.body_index("tank.left").unwrap();
    let probe = coarse.probe_index("p_corner").unwrap();
    assert_eq!(coarse.outputs().mean_loads[left], BodyLoad::default());
    for _ in 0..3 {
        coarse.do_step(coarse.time(), 20e-4).unwrap();
        let (mut f, mut m, mut p) = ([0.0; 3], 0.0, 0.0);
        for _ in 0..20 {
            fine.do_step(fine.time(), 1e-4).unwrap();
            p += fine.outputs().probes[probe] / 20.0;
            let l = fine.outputs().loads[left];
            let one = fine.outputs().mean_loads[left];
            assert!(
                (one.force[0] - l.force[0]).abs() <= 1e-12 * l.force[0].abs(),
                "one sub-step: mean = last"
            );
            for (fk, lk) in f.iter_mut().zip(l.force) {
                *fk += lk / 20.0;
            }
            m += l.moment[2] / 20.0;
        }
        let mean = coarse.outputs().mean_loads[left];
        let last = coarse.outputs().loads[left];
        eprintln!(
            "left wall: mean {:?}, last {:?}, by hand {f:?}",
            mean.force, last.force
        );
        for (a, b) in mean.force.iter().zip(f) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "force: {a} vs {b}"
            );
        }
        assert!((mean.moment[2] - m).abs() <= 1e-9 * m.abs().max(1.0));
        let pc = coarse.outputs().probes[probe];
        assert!(
            (pc - p).abs() <= 1e-9 * p.abs() && p > 1000.0,
            "pressure probe: {pc} vs the sub-steps' mean {p}"
        );
        assert!(
            mean.force[0] < 0.0,
            "the column pushes the left wall outwards"
        );
    }
    // After a restore, the mean is the restored last load.
    let saved = coarse.save_state().unwrap();
    coarse.do_step(coarse.time(), 20e-4).unwrap();
    coarse.restore_state(&saved).unwrap();
    assert_eq!(
        coarse.outputs().mean_loads[left],
        coarse.outputs().loads[left]
    );
}

const PLATE: &str = r#"
[[obstacles]]
name = "plate"
min = [0.38, 0.2]
max = [0.42, 0.6]
movable = true
"#;

fn with_plate() -> Component {
    let base = std::fs::read_to_string(case_path("hydrostatic_2d.toml")).unwrap();
    let text = format!("{base}\n{PLATE}");
    let mut c = Component::from_toml(&text, &[]).unwrap();
    c.initialize().unwrap();
    c
}

#[test]
fn pushed_plate_feels_more_force_than_plate_at_rest() {
    let mut rest = with_plate();
    let mut pushed = with_plate();
    let b = pushed.body_index("plate").unwrap();
    assert!(rest.metadata().bodies[b].movable);
    let r0 = pushed.body_motions()[b];
    let mut m = r0;
    m.velocity = [0.2, 0.0, 0.0];
    pushed.set_body_motion(b, m).unwrap();
    let (mut f_rest, mut f_push) = (0.0, 0.0);
    for _ in 0..20 {
        rest.do_step(rest.time(), 0.002).unwrap();
        pushed.do_step(pushed.time(), 0.002).unwrap();
        f_rest += rest.outputs().loads[b].force[0].abs();
        f_push += pushed.outputs().loads[b].force[0];
    }
    eprintln!("plate: pushed {f_push:.2}, at rest {f_rest:.2} (sums of Fx over 20 steps)");
    // Moving in +x, the water resists: a force in −x, much larger than the noise at rest.
    assert!(
        f_push < 0.0 && -f_push > 3.0 * f_rest,
        "pushed {f_push:.1}, at rest {f_rest:.1}"
    );
    let x = pushed.body_motions()[b].position[0];
    assert!(
        (x - (r0.position[0] + 0.2 * 0.04)).abs() < 1e-12,
        "plate at {x}"
    );
    // A fixed body refuses motion.
    let tank = pushed.body_index("tank").unwrap();
    assert!(matches!(
        pushed.set_body_motion(tank, m),
        Err(ComponentError::NotMovable(_))
    ));
}

fn dam(extra: &[&str]) -> Component {
    let o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    let mut c = Component::from_file(&case_path("dam_break_2d.toml"), &o).unwrap();
    c.initialize().unwrap();
    c
}

#[test]
fn restored_run_continues_bit_identically() {
    restored_run_continues(&[]);
}

/// The paper's scheme (no pressure memory) restores as well.
#[test]
fn restored_run_of_the_papers_scheme_continues_bit_identically() {
    restored_run_continues(&["scheme=asai2012", "time.dt=1e-4"]);
}

fn restored_run_continues(extra: &[&str]) {
    let dam = |more: &[&str]| {
        let mut all = extra.to_vec();
        all.extend_from_slice(more);
        dam(&all)
    };
    let mut a = dam(&[]);
    for _ in 0..3 {
        a.do_step(a.time(), 0.002).unwrap();
    }
    let saved = a.save_state().unwrap();
    let t_saved = a.time();
    for _ in 0..3 {
        a.do_step(a.time(), 0.002).unwrap();
    }
    let mut b = dam(&[]);
    b.restore_state(&saved).unwrap();
    assert_eq!(b.time(), t_saved);
    assert_eq!(b.outputs().steps, 3);
    for _ in 0..3 {
        b.do_step(b.time(), 0.002).unwrap();
    }
    assert_eq!(a.outputs(), b.outputs());
    assert_eq!(a.save_state().unwrap(), b.save_state().unwrap());
}

#[test]
fn foreign_or_damaged_state_is_rejected() {
    let a = dam(&[]);
    let saved = a.save_state().unwrap();
    let mut other = dam(&["particles.d0=0.02"]);
    let e = other.restore_state(&saved).unwrap_err().to_string();
    assert!(e.contains("different case"), "{e}");
    let mut c = dam(&[]);
    let mut bad = saved.clone();
    bad[8] = 99; // format version
    let e = c.restore_state(&bad).unwrap_err().to_string();
    assert!(e.contains("format 99"), "{e}");
    let mut bad = saved.clone();
    let k = bad.len() / 2;
    bad[k] ^= 0xff;
    let e = c.restore_state(&bad).unwrap_err().to_string();
    assert!(e.contains("checksum"), "{e}");
    let e = c.restore_state(&saved[..10]).unwrap_err().to_string();
    assert!(e.contains("cannot restore"), "{e}");
    // A longer run is the same case: only the end time differs.
    let mut longer = dam(&["time.end=3.0"]);
    longer.restore_state(&saved).unwrap();
}

#[test]
fn lifecycle_and_argument_errors() {
    let mut c = Component::from_file(&case_path("dam_break_2d.toml"), &[]).unwrap();
    assert!(matches!(
        c.do_step(0.0, 0.01),
        Err(ComponentError::Lifecycle { .. })
    ));
    c.initialize().unwrap();
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            c.do_step(0.0, h),
            Err(ComponentError::InvalidArgument(_))
        ));
    }
    assert!(matches!(
        c.do_step(0.5, 0.01),
        Err(ComponentError::InvalidArgument(_))
    ));
    assert!(matches!(
        c.probe("nope"),
        Err(ComponentError::UnknownProbe(_))
    ));
    c.do_step(0.0, 0.001).unwrap();
    assert!((c.time() - 0.001).abs() < 1e-15);
    assert!(c.probe("front").unwrap() > 0.19);
    let n = c.free_surface_count();
    assert!(n > 0);
    let mut pos = vec![0.0; 3 * n];
    let mut vel = vec![0.0; 3 * n];
    assert_eq!(c.copy_free_surface(&mut pos, &mut vel).unwrap(), n);
    assert!(pos.iter().all(|v| v.is_finite()));
    assert!(c.copy_free_surface(&mut pos[..3], &mut vel).is_err());
    c.terminate().unwrap();
    assert!(matches!(
        c.do_step(c.time(), 0.01),
        Err(ComponentError::Lifecycle { .. })
    ));
    assert!(c.save_state().is_err());
    assert!(c.terminate().is_err());
}

struct Panicky {
    after: u32,
}
impl Plugin for Panicky {
    fn name(&self) -> &str {
        "panicky"
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        _: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.after += 1;
        if self.after == 2 {
            panic!("boom");
        }
        if self.after == 3 {
            return Err("refused".into());
        }
        Ok(())
    }
}

#[test]
fn failing_plugin_is_named_and_leaves_a_consistent_state() {
    let mut c = Component::from_file(&case_path("dam_break_2d.toml"), &[]).unwrap();
    c.add_plugin(Box::new(Panicky { after: 0 })).unwrap();
    c.initialize().unwrap();
    c.do_step(0.0, 0.001).unwrap();
    let e = c.do_step(c.time(), 0.001).unwrap_err().to_string();
    assert!(e.contains("panicky") && e.contains("boom"), "{e}");
    let e = c.do_step(c.time(), 0.001).unwrap_err().to_string();
    assert!(e.contains("panicky") && e.contains("refused"), "{e}");
    // The solver went on consistently: same as a run without the plugin.
    let mut d = dam(&[]);
    for _ in 0..3 {
        d.do_step(d.time(), 0.001).unwrap();
    }
    assert_eq!(c.outputs().probes, d.outputs().probes);
}

#[test]
fn solver_failure_rolls_back() {
    let mut c = dam(&["ppe.max_iterations=3"]);
    let before = c.save_state().unwrap();
    let e = c.do_step(0.0, 0.001).unwrap_err();
    assert!(matches!(e, ComponentError::Solver(_)), "{e}");
    assert_eq!(c.time(), 0.0);
    assert_eq!(c.save_state().unwrap(), before);
}

#[test]
fn fingerprints_differ_between_cases() {
    let a = dam(&[]);
    let b = dam(&["ppe.alpha=0.0"]);
    assert_ne!(state::fingerprint(a.case()), state::fingerprint(b.case()));
}

#[test]
fn adapter_kind_without_its_factory_is_a_clear_error() {
    let text = std::fs::read_to_string(case_path("hydrostatic_2d.toml")).unwrap()
        + "\n[[plugins]]\nkind = \"iceoryx2\"\n";
    let e = match Component::from_toml(&text, &["particles.d0=0.04".into()]) {
        Ok(_) => panic!("an iceoryx2 entry must not load without the adapter"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("iceoryx2") && e.contains("isph-iox2 run"), "{e}");
}

/// When the last fluid leaves the tank, the next step fails with an error naming it,
/// and so does every step after it; the component neither panics nor moves.
#[test]
fn losing_all_the_fluid_is_an_error_and_stays_one() {
    // Gravity upwards out of the open tank: the column leaves through the top.
    let o: Vec<String> = vec![
        "particles.d0=0.04".into(),
        "constants.gravity=[0.0, 400.0]".into(),
    ];
    let mut c = Component::from_file(&case_path("dam_break_2d.toml"), &o).unwrap();
    c.initialize().unwrap();
    // One solver step per call, so that the last particle leaves in a call that
    // succeeds and the next call starts from a state with no fluid in the domain.
    let h = 1e-4;
    let mut err = None;
    for _ in 0..3000 {
        match c.do_step(c.time(), h) {
            Ok(_) => {}
            Err(e) => {
                err = Some(e.to_string());
                break;
            }
        }
    }
    let e = err.expect("the fluid leaves the tank");
    assert!(e.contains("fluid"), "{e}");
    let t = c.time();
    for _ in 0..2 {
        let again = c.do_step(t, h).unwrap_err().to_string();
        assert_eq!(again, e);
        assert_eq!(c.time(), t);
    }
}

/// A blow-up is an error that names what grew and when, and leaves the last good
/// state: the coarse dam break at a fixed Δt = 0.1 s (a hundred times its CFL step)
/// throws the column with more kinetic energy than its potential energy can give
/// (measured: 407.6 J/m in its second step against the limit 284.5, 1.25 × the 227.6
/// J/m the fluid can have), and the same case with `limits.energy_factor = inf` and a
/// speed limit of 1 m/s stops on the speed instead. The shipped defaults leave the
/// coarse dam break at its CFL steps at 0.22 of the speed limit and 0.33 of the
/// energy limit (docs/reliability.md).
#[test]
fn a_blow_up_stops_with_what_grew_and_keeps_the_last_good_state() {
    let coarse = [
        "particles.d0=0.02",
        "time.stepping=\"fixed\"",
        "time.dt=0.1",
    ];
    let mut c = dam(&coarse);
    let (mut last_t, mut last_state) = (c.time(), c.save_state().unwrap());
    let e = loop {
        match c.do_step(c.time(), 0.1) {
            Ok(_) => (last_t, last_state) = (c.time(), c.save_state().unwrap()),
            Err(e) => break e,
        }
        assert!(c.time() < 1.0, "no blow-up by 1 s");
    };
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            ComponentError::Solver(isph_core::SolverError::Unphysical { .. })
        ) && msg.contains("fluid kinetic energy (J/m)")
            && msg.contains("the state is that of the step before"),
        "{msg}"
    );
    // Rolled back to the last good coupling point: the refused step changed nothing,
    // its saved state is the one saved before it, byte for byte.
    assert_eq!(c.time(), last_t);
    assert!(c.save_state().unwrap() == last_state, "the state moved");
    assert!(c.outputs().probes.iter().all(|v| v.is_finite()));
    // The speed limit.
    let mut more = coarse.to_vec();
    more.extend(["limits.energy_factor=inf", "limits.max_speed=1.0"]);
    let mut c = dam(&more);
    let e = loop {
        if let Err(e) = c.do_step(c.time(), 0.1) {
            break e.to_string();
        }
        assert!(c.time() < 1.0, "no blow-up by 1 s");
    };
    assert!(
        e.contains("fluid speed (m/s)") && e.contains("particle id"),
        "{e}"
    );
    // Bad limits are refused when the case loads.
    let o = vec!["limits.max_speed=-1".to_string()];
    let Err(e) = Component::from_file(&case_path("dam_break_2d.toml"), &o) else {
        panic!("a negative speed limit was accepted");
    };
    let e = e.to_string();
    assert!(e.contains("max_speed"), "{e}");
}

/// Several components in one process share nothing (issue 33's load check): eight
/// coarse dam breaks stepped at once on eight threads (over the same rayon pool) give
/// the outputs and state of one stepped alone, bit for bit.
#[test]
fn eight_components_on_eight_threads_equal_one_alone() {
    let run = || {
        let mut c = dam(&["particles.d0=0.02"]);
        for _ in 0..40 {
            c.do_step(c.time(), 0.005).unwrap();
        }
        (c.outputs().clone(), c.save_state().unwrap())
    };
    let alone = run();
    let threads: Vec<_> = (0..8).map(|_| std::thread::spawn(run)).collect();
    for (k, t) in threads.into_iter().enumerate() {
        let (outputs, state) = t.join().expect("a component's thread panicked");
        assert!(outputs == alone.0, "component {k}: outputs differ");
        assert!(state == alone.1, "component {k}: state differs");
    }
}

/// Any coupling sequence whose points lie on the case's grid (`time.grid`, by default
/// `time.dt`) gives the same results bit for bit (issue 33): the coarse dam break
/// through its impact, coupled every 0.01 s with the caller's clock summed (t += h) or
/// multiplied (t = k·h), every 0.02 s, and in an irregular sequence of grid multiples,
/// has the same state and instantaneous wall loads at every 0.02 s.
#[test]
fn coupling_sequences_on_the_grid_give_the_same_results_bit_for_bit() {
    type Snapshot = (Vec<u8>, Vec<BodyLoad>, u64);
    // Steps from `steps`, cycled; the caller's clock summed or multiplied.
    let run = |steps: &[f64], summed: bool| -> Vec<(f64, Snapshot)> {
        let mut c = dam(&["particles.d0=0.02"]);
        let (mut t, mut k, mut snaps) = (0.0f64, 0usize, Vec::new());
        let mut ticks = 0u64; // elapsed milliseconds, to name the 0.02 s points
        while ticks < 440 {
            let h = steps[k % steps.len()];
            c.do_step(t, h).unwrap();
            k += 1;
            ticks += (h * 1000.0).round() as u64;
            t = if summed { t + h } else { ticks as f64 / 1000.0 };
            if ticks.is_multiple_of(20) {
                let o = c.outputs();
                // The saved state less the coupling steps' count (bytes 56..64, see
                // state::encode) and the checksum over it: the solver's state.
                let b = c.save_state().unwrap();
                let solver = [&b[..56], &b[64..b.len() - 8]].concat();
                snaps.push((o.time, (solver, o.loads.clone(), o.solver_steps)));
            }
        }
        snaps
    };
    let base = run(&[0.01], true);
    assert_eq!(base.len(), 22);
    let others = [
        ("0.01 s, t = k h", run(&[0.01], false)),
        ("0.02 s", run(&[0.02], true)),
        (
            "0.004, 0.016, 0.01, 0.002, 0.008 s",
            run(&[0.004, 0.016, 0.01, 0.002, 0.008], true),
        ),
    ];
    for (what, snaps) in &others {
        let common: Vec<_> = snaps
            .iter()
            .filter_map(|(t, s)| base.iter().find(|(tb, _)| tb == t).map(|(_, b)| (t, s, b)))
            .collect();
        assert!(common.len() >= 11, "{what}: {} common times", common.len());
        for (t, s, b) in common {
            assert!(
                s.2 == b.2,
                "{what}: {} solver steps at t = {t}, {} coupled every 0.01 s",
                s.2,
                b.2
            );
            assert!(s.1 == b.1, "{what}: wall loads differ at t = {t}");
            assert!(s.0 == b.0, "{what}: state differs at t = {t}");
        }
    }
    // The times themselves are the grid's decimal ones.
    assert_eq!(base[18].0, 0.38);
}

/// A step below the time resolution would not move the clock (its end snaps back to the
/// grid point the component is on): refused, nothing changed. A call ending off the
/// grid works, and the next one takes the component back onto it.
#[test]
fn a_step_below_the_time_resolution_is_refused_and_off_grid_ends_work() {
    let mut c = dam(&["particles.d0=0.02"]);
    c.do_step(0.0, 0.01).unwrap();
    let before = c.save_state().unwrap();
    let e = c.do_step(c.time(), 1e-12).unwrap_err();
    assert!(
        matches!(e, ComponentError::InvalidArgument(_))
            && e.to_string().contains("time resolution"),
        "{e}"
    );
    assert!(c.save_state().unwrap() == before && c.time() == 0.01);
    c.do_step(c.time(), 0.0101).unwrap();
    assert_eq!(c.time(), 0.01 + 0.0101);
    c.do_step(c.time(), 0.0099).unwrap();
    assert_eq!(c.time(), 0.03, "back on the grid");
}
