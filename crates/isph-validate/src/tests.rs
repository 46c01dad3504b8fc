use super::*;

fn case() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::read_to_string(root.join("cases/hydrostatic_2d.toml")).expect("case")
}

/// The measured stiffness is the linearisation of the solver step: for a random
/// displacement r of every fluid coordinate, one step's velocity change is K r.
/// Coarse still tank (d0 = 0.04 m, 200 fluid particles) on the shipped scheme from
/// rest (no pressure memory yet: the step is the projection with air ghosts and
/// Neumann wall rows), α = 0 (no kink in the α-term).
#[test]
fn stiffness_is_the_linear_one_step_response() {
    let set: Vec<String> = ["particles.d0=0.04", "ppe.alpha=0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut solver = solver_2d(&case(), &set).unwrap();
    let state0 = solver.state().clone();
    let st = stiffness::measure(&mut solver, 1e-5).unwrap();
    let n = st.pos.len();
    assert_eq!(n, 200);
    assert_eq!(st.eigenvalues.len(), 2 * n);
    // The solver is left at its initial state.
    assert_eq!(solver.state(), &state0);
    let p = &state0.particles;
    let mut ids: Vec<u32> = (0..p.len())
        .filter(|&i| p.kind[i] == isph_core::Kind::Fluid)
        .map(|i| p.id[i])
        .collect();
    ids.sort_unstable();
    // A deterministic pseudo-random displacement of 1e-5 m per coordinate.
    let mut seed = 12345u64;
    let r: Vec<f64> = (0..2 * n)
        .map(|_| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            1e-5 * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
        })
        .collect();
    let zero = vec![0.0; 2 * n];
    let u0 = stiffness::displaced_response(&mut solver, &state0, &ids, &zero).unwrap();
    let u1 = stiffness::displaced_response(&mut solver, &state0, &ids, &r).unwrap();
    let kr = &st.k * nalgebra::DVector::from_column_slice(&r);
    let mut err = 0.0;
    let mut nrm = 0.0;
    for b in 0..n {
        for e in 0..2 {
            let a = (u1[b][e] - u0[b][e]) / st.dt;
            err += (a - kr[2 * b + e]).powi(2);
            nrm += kr[2 * b + e].powi(2);
        }
    }
    let rel = (err / nrm).sqrt();
    println!(
        "‖Δu/Δt − K r‖/‖K r‖ = {rel:.2e}, ‖K r‖ = {:.3e} m/s², largest σ = {:.3} 1/s",
        nrm.sqrt(),
        stiffness::growth_rate(st.eigenvalues[0])
    );
    assert!(rel < 0.02, "the one-step response is not K r: {rel:.3e}");
}

/// The one-step map J = ∂(x′, u′)/∂(x, u) is the linearisation of the solver step
/// (a random disturbance of every fluid coordinate and velocity component moves the
/// next state by J r), and on the coarse still lattice (d0 = 0.04, the shipped
/// scheme from rest, whose first step has no pressure memory, α = 0) it has no
/// growing mode: what K alone predicts (the bulk
/// flutter, σ = 1.95 1/s) is damped by the projection of the velocity. Measured
/// 2026-12-17: fastest σ = 0.008 1/s.
#[test]
fn the_still_lattice_one_step_map_is_stable() {
    let set: Vec<String> = ["particles.d0=0.04", "ppe.alpha=0"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut solver = solver_2d(&case(), &set).unwrap();
    let state0 = solver.state().clone();
    let map = stiffness::measure_map(&mut solver, 1e-5, 1e-5).unwrap();
    let n = map.pos.len();
    assert_eq!(n, 200);
    assert_eq!(map.rates.len(), 4 * n);
    assert_eq!(solver.state(), &state0);
    let p = &state0.particles;
    let mut fluid: Vec<(u32, usize)> = (0..p.len())
        .filter(|&i| p.kind[i] == isph_core::Kind::Fluid)
        .map(|i| (p.id[i], i))
        .collect();
    fluid.sort_unstable();
    let mut seed = 777u64;
    let mut rnd = |scale: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        scale * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
    };
    let r: Vec<f64> = (0..4 * n).map(|_| rnd(1e-5)).collect();
    let mut disturbed = state0.clone();
    for (a, &(_, i)) in fluid.iter().enumerate() {
        for c in 0..2 {
            disturbed.particles.pos[i][c] += r[2 * a + c];
            disturbed.particles.vel[i][c] += r[2 * n + 2 * a + c];
        }
    }
    let next = |solver: &mut isph_core::Solver<2>, st: &isph_core::State<2>| {
        solver.set_state(st.clone()).unwrap();
        solver.step(f64::INFINITY).unwrap();
        let q = solver.particles();
        let mut by_id: Vec<(u32, [f64; 4])> = (0..q.len())
            .filter(|&i| q.kind[i] == isph_core::Kind::Fluid)
            .map(|i| {
                (
                    q.id[i],
                    [q.pos[i][0], q.pos[i][1], q.vel[i][0], q.vel[i][1]],
                )
            })
            .collect();
        by_id.sort_unstable_by_key(|e| e.0);
        let mut v = vec![0.0; 4 * n];
        for (a, (_, s)) in by_id.iter().enumerate() {
            v[2 * a] = s[0];
            v[2 * a + 1] = s[1];
            v[2 * n + 2 * a] = s[2];
            v[2 * n + 2 * a + 1] = s[3];
        }
        v
    };
    let s0 = next(&mut solver, &state0);
    let s1 = next(&mut solver, &disturbed);
    let jr = &map.j * nalgebra::DVector::from_column_slice(&r);
    // Compare the parts of the response that J adds to the identity: the position
    // change is dominated by r itself.
    let (mut err, mut nrm) = (0.0, 0.0);
    for k in 0..4 * n {
        let (d, l) = if k < 2 * n {
            (s1[k] - s0[k] - r[k], jr[k] - r[k])
        } else {
            (s1[k] - s0[k], jr[k])
        };
        err += (d - l).powi(2);
        nrm += l.powi(2);
    }
    let rel = (err / nrm).sqrt();
    let fastest = stiffness::map_growth_rate(map.rates[0], map.dt);
    println!("‖Δs − J r‖/‖(J − I) r‖ = {rel:.2e}; fastest σ = {fastest:.4} 1/s");
    assert!(rel < 0.02, "the one-step response is not J r: {rel:.3e}");
    assert!(
        fastest < 0.1,
        "the still lattice has a growing mode: σ = {fastest:.3} 1/s, ν = {}",
        map.rates[0]
    );
}

/// `report` on a folder that does not exist names it.
#[test]
fn report_of_a_missing_folder_names_it() {
    let dir = std::env::temp_dir().join(format!("isph-validate-none-{}", std::process::id()));
    let err = report_all(&dir, &dir).unwrap_err();
    let msg = format!("{err:#}");
    assert!(msg.contains(&dir.display().to_string()), "{msg}");
}

/// `report` on a folder with only a Zhou run reports it (it used to stop at the
/// missing dam-break runs) and writes no empty dam-break figures; on an empty folder
/// it is an error naming the folder.
#[test]
fn report_of_a_zhou_only_folder() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // Only the Zhou reference: the dam-break references are not needed.
    let reference = std::env::temp_dir().join(format!("isph-validate-ref-{}", std::process::id()));
    std::fs::create_dir_all(&reference).unwrap();
    std::fs::copy(
        root.join("tests/reference/zhou1999_buchner2002_dambreak_pressure.csv"),
        reference.join("zhou1999_buchner2002_dambreak_pressure.csv"),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("isph-validate-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let err = report_all(&dir, &reference).expect_err("empty folder");
    assert!(err.to_string().contains("no runs"), "{err}");
    std::fs::copy(
        root.join("docs/validation/zhou_d0_0.01_alpha_0.01.csv"),
        dir.join("zhou_d0_0.01_alpha_0.01.csv"),
    )
    .unwrap();
    report_all(&dir, &reference).expect("Zhou-only report");
    assert!(!dir.join("dam_break.json").exists());
    assert!(dir.join("zhou_pressure.png").exists());
    let fig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("zhou.json")).unwrap()).unwrap();
    let run = &fig["zhou_d0_0.01_alpha_0.01"];
    // The run's P1 first reaches 0.3 ρgH at t√(g/H) ≈ 2.90 (docs/validation.md);
    // the digitised experiment at 2.62.
    let impact = run["impact_t_nd"].as_f64().expect("impact");
    assert!((impact - 2.90).abs() < 0.01, "impact {impact}");
    let exp = fig["reference"]["trixi"]["impact_t_nd"].as_f64().unwrap();
    assert!((exp - 2.6155).abs() < 1e-3, "experiment impact {exp}");
    assert!(
        run["mean_level_last_sloshing_period"].is_null(),
        "1.5 s run"
    );
    // A long run whose level sloshes in the first mode about 0.22 m: the settled
    // depth averages the sloshing out, the last 0.2 s do not.
    let mut csv = String::from("t,p1,front,level_0p5,level_1p61,level_2p7\n");
    for k in 0..=1600 {
        let t = k as f64 * 0.005;
        let h = 0.22 + 0.03 * (std::f64::consts::TAU * t / 4.35 + 2.5).sin();
        csv += &format!("{t},0,3.22,{h},{h},{h}\n");
    }
    std::fs::write(dir.join("zhou_long.csv"), csv).unwrap();
    report_all(&dir, &reference).expect("long run");
    let fig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("zhou.json")).unwrap()).unwrap();
    let settled = fig["zhou_long"]["mean_level_last_sloshing_period"]
        .as_f64()
        .expect("settled depth");
    let last = fig["zhou_long"]["mean_level_last_0p2_s"].as_f64().unwrap();
    assert!((settled - 0.22).abs() < 5e-4, "settled {settled}");
    assert!((last - 0.22).abs() > 0.02, "last 0.2 s {last}");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&reference).ok();
}

/// A run stopped at a restart file and continued with `--resume` to a later end
/// time records bitwise the rows of the straight run.
#[test]
fn resumed_run_equals_straight_run() {
    let dir = std::env::temp_dir().join(format!("isph-validate-resume-{}", std::process::id()));
    let (a, b) = (dir.join("a"), dir.join("b"));
    let set = |end: f64| {
        vec![
            "particles.d0=0.04".to_string(),
            "ppe.tolerance=1e-7".to_string(),
            format!("time.end={end}"),
        ]
    };
    let text = case();
    let every = Restart {
        interval: Some(0.02),
        resume: true,
    };
    let (_, straight, e1, _) =
        run_case(&text, &set(0.1), 0.01, &a, "h", Restart::default()).expect("straight");
    run_case(&text, &set(0.05), 0.01, &b, "h", every).expect("first part");
    // Mark a recorded row in the restart file: the resumed run must carry it over
    // rather than recompute from the start.
    let (state, mut rows) = read_checkpoint(&b.join("h.ckpt")).expect("restart file");
    assert_eq!(rows.len(), 6);
    rows[2][1] = -1.0;
    write_checkpoint(&b.join("h.ckpt"), &state, &rows).expect("rewrite");
    let (_, mut resumed, e2, _) =
        run_case(&text, &set(0.1), 0.01, &b, "h", every).expect("resumed");
    assert_eq!(resumed[2][1], -1.0, "rows not taken from the restart file");
    resumed[2][1] = straight[2][1];
    assert!(e1.is_none() && e2.is_none(), "{e1:?} {e2:?}");
    assert_eq!(straight.len(), 11);
    assert!(
        straight.iter().any(|r| r[1] != 0.0),
        "pressure probe never moved"
    );
    let bits = |r: &[Vec<f64>]| -> Vec<Vec<u64>> {
        r.iter()
            .map(|r| r.iter().map(|v| v.to_bits()).collect())
            .collect()
    };
    assert_eq!(bits(&straight), bits(&resumed));
    // A damaged restart file is an error naming it, not a panic.
    std::fs::write(b.join("h.ckpt"), b"ISPHVCK1\x05").expect("write");
    let err = run_case(&text, &set(0.1), 0.01, &b, "h", every).unwrap_err();
    assert!(err.to_string().contains("h.ckpt"), "{err}");
    // A header asking for more rows than the file holds.
    let mut big = CKPT_MAGIC.to_vec();
    big.extend_from_slice(&0u64.to_le_bytes());
    big.extend_from_slice(&u64::MAX.to_le_bytes());
    big.extend_from_slice(&3u64.to_le_bytes());
    std::fs::write(b.join("h.ckpt"), &big).expect("write");
    let err = run_case(&text, &set(0.1), 0.01, &b, "h", every).unwrap_err();
    assert!(err.to_string().contains("h.ckpt"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
