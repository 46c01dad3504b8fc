//! The FMU against a real importer, FMPy: validation, simulation against the run of
//! the same case through `isph-runner` (what `isph run` does), rollback with the FMU
//! state, Discard on a CG failure, independent instances.

mod common;
use common::*;
use std::process::Command;

fn py(py: &std::path::Path, args: &[&str]) -> String {
    let o = Command::new(py).args(args).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{args:?} failed:\n{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[test]
fn fmpy_validate_finds_no_problems() {
    let Some(p) = python() else { return };
    for (case, name) in [
        ("cases/dam_break_2d.toml", "validate_dam"),
        ("examples/iceoryx2_rigid_body/case.toml", "validate_plate"),
        ("cases/hydrostatic_3d.toml", "validate_3d"),
    ] {
        let fmu = bundle(case, name);
        let out = py(&p, &["-m", "fmpy", "validate", fmu.to_str().unwrap()]);
        assert!(out.contains("No problems found"), "{case}: {out}");
    }
}

#[test]
fn fmpy_simulate_gives_the_cli_corner_pressure_bit_for_bit() {
    let Some(p) = python() else { return };
    let fmu = bundle("cases/dam_break_2d.toml", "simulate_dam");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu_simulate");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("fmpy.csv");
    py(
        &p,
        &[
            "-m",
            "fmpy",
            "simulate",
            fmu.to_str().unwrap(),
            "--start-values",
            "d0",
            "0.02",
            "--stop-time",
            "0.5",
            "--output-interval",
            "0.01",
            "--output-file",
            csv.to_str().unwrap(),
        ],
    );
    // The same case through the runner of `isph run`, coupling every 0.01 s.
    let sets: Vec<String> = [
        "particles.d0=0.02",
        "time.end=0.5",
        "output.probe_interval=0.01",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let mut case = isph_case::load_file(&root().join("cases/dam_break_2d.toml"), &sets).unwrap();
    case.case.output.frame_interval = None;
    let cli_dir = dir.join("cli");
    isph_runner::run(&case, Some(&root().join("cases")), &cli_dir, 1, false, &[]).unwrap();
    let (hc, cli) = isph_io::read_probe_csv(&cli_dir.join("probes.csv")).unwrap();
    let kc = hc.iter().position(|h| h == "p_corner").unwrap();
    // FMPy's CSV: quoted header, then rows.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.trim_matches('"').to_string())
        .collect();
    let kf = head.iter().position(|h| h == "probe.p_corner").unwrap();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), cli.len(), "one row per communication point");
    let (mut max_diff, mut max_p) = (0.0f64, 0.0f64);
    for (f, c) in rows.iter().zip(&cli) {
        assert!((f[0] - c[0]).abs() < 1e-12, "times {} and {}", f[0], c[0]);
        max_diff = max_diff.max((f[kf] - c[kc]).abs());
        max_p = max_p.max(c[kc].abs());
    }
    println!(
        "fmpy simulate vs isph run: {} points to 0.5 s, max |Δp_corner| = {max_diff:e} Pa \
         (max p_corner {max_p:.1} Pa)",
        rows.len()
    );
    assert!(max_p > 100.0, "the surge reaches the corner in 0.5 s");
    // Bit for bit: FMPy's master clock and the runner's output times differ in their
    // last bits, and both snap to the case's time grid (issue 33).
    assert!(max_diff == 0.0, "corner pressure differs by {max_diff} Pa");
}

fn check(args: &[&str]) {
    let Some(p) = python() else { return };
    let script = root().join("adapters/isph-fmu/tests/fmu_checks.py");
    let mut a = vec![script.to_str().unwrap()];
    a.extend_from_slice(args);
    let out = py(&p, &a);
    println!("{}", out.trim());
}

#[test]
fn fmu_state_rolls_back_and_repeats_the_step_bit_identically() {
    let fmu = bundle("cases/dam_break_2d.toml", "rollback_dam");
    check(&[fmu.to_str().unwrap(), "rollback"]);
}

#[test]
fn cg_failure_is_a_discard_that_keeps_the_state() {
    let fmu = bundle("cases/dam_break_2d.toml", "discard_dam");
    // The same case with a CG allowed a single iteration.
    let text = std::fs::read_to_string(root().join("cases/dam_break_2d.toml")).unwrap();
    let text = text.replace("[ppe]", "[ppe]\nmax_iterations = 1");
    let case = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cg1.toml");
    std::fs::write(&case, text).unwrap();
    check(&[fmu.to_str().unwrap(), "discard", case.to_str().unwrap()]);
}

#[test]
fn instances_in_one_process_are_independent() {
    let fmu = bundle("cases/dam_break_2d.toml", "instances_dam");
    check(&[fmu.to_str().unwrap(), "instances"]);
}

#[test]
fn misuse_is_an_error_with_a_message_and_the_instance_stays_usable() {
    let fmu = bundle("cases/dam_break_2d.toml", "errors_dam");
    check(&[fmu.to_str().unwrap(), "errors"]);
}

/// examples/fmu_fmpy: FMPy runs the spring-plate FMU with a velocity input on the plate.
#[test]
fn fmpy_example_drives_the_plate_through_its_input() {
    let Some(p) = python() else { return };
    let fmu = bundle("examples/iceoryx2_rigid_body/case.toml", "example_plate");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("example_forces");
    let script = root().join("examples/fmu_fmpy/drive_plate.py");
    let text = py(
        &p,
        &[
            script.to_str().unwrap(),
            "--fmu",
            fmu.to_str().unwrap(),
            "--d0",
            "0.04",
            "--out",
            out.to_str().unwrap(),
            "--no-plot",
        ],
    );
    println!("{}", text.trim());
    let (h, rows) = isph_io::read_probe_csv(&out.with_extension("csv")).unwrap();
    assert_eq!(h[1], "body.plate.fx");
    assert_eq!(rows.len(), 61, "0 to 0.3 s every 5 ms");
    assert!(
        rows.iter().any(|r| r[1].abs() > 1.0),
        "the surge loads the plate"
    );
}
