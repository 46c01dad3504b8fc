//! The `isph` binary end to end.

use std::path::PathBuf;
use std::process::Command;

fn isph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_isph"))
}

/// Run `isph` with `args` in the repository root.
fn run(args: &[&str]) -> std::process::Output {
    isph().args(args).current_dir(repo()).output().unwrap()
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = repo().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn run_writes_probes_summary_and_frames() {
    let out = scratch("cli_run");
    let st = isph()
        .args(["run", "cases/dam_break_2d.toml", "--out"])
        .arg(&out)
        .args([
            "--set",
            "time.end=0.01",
            "--set",
            "particles.d0=0.02",
            "--set",
            "output.probe_interval=0.002",
            "--set",
            "output.frame_interval=0.005",
            "--threads",
            "1",
        ])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    // Without a terminal (stdout is a pipe here) the run still ends with its one
    // summary line: steps, wall time, where the files are.
    let stdout = String::from_utf8_lossy(&st.stdout);
    let last = stdout.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("dam_break_2d: t = 0.01 s in ")
            && last.contains(" steps, ")
            && last.ends_with(&format!("files in {}", out.display())),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), "t,front,p_corner,rho_a");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 6, "t = 0, 0.002, ..., 0.01");
    assert!((rows[5][0] - 0.01).abs() < 1e-9);
    // The front starts at the column's face, x = 0.2 m.
    assert!((rows[0][1] - 0.2).abs() < 1e-9);
    // The split tank's wall loads, at the probe times: the collapsing column presses
    // on the floor (−y) and on the left wall (−x); the surge has not reached the right.
    let loads = std::fs::read_to_string(out.join("loads.csv")).unwrap();
    let mut lines = loads.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,tank.bottom.fx,tank.bottom.fy,tank.bottom.mz,tank.left.fx,tank.left.fy,\
         tank.left.mz,tank.right.fx,tank.right.fy,tank.right.mz"
    );
    let lrows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(lrows.len(), 6);
    let last = &lrows[5];
    assert!(
        last[2] < 0.0 && last[4] < 0.0,
        "floor {} left {}",
        last[2],
        last[4]
    );
    assert_eq!(last[7], 0.0, "nothing on the right wall yet");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "n_fluid",
        "n_wall",
        "steps",
        "t_end",
        "wall_time_s",
        "cg_iterations_mean",
        "cg_iterations_max",
        "probes",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["n_fluid"], 200);
    // CFL steps of at most time.dt = 1e-3 s over 0.01 s.
    let steps = summary["steps"].as_u64().unwrap();
    assert!((10..=100).contains(&steps), "{steps} steps");
    assert_eq!(summary["probes"][1]["name"], "p_corner");
    assert_eq!(summary["probes"][1]["kind"], "pressure");
    let pvd = std::fs::read_to_string(out.join("frames.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3);
    // Binary frames: the XML head is text, the appended arrays are not.
    let vtp = std::fs::read(out.join("frames/frame_00002.vtp")).unwrap();
    let vtp = String::from_utf8_lossy(&vtp);
    for field in ["pressure", "velocity", "density", "free_surface"] {
        assert!(
            vtp.contains(&format!("Name=\"{field}\"")),
            "frame lacks {field}"
        );
    }
}

/// `isph check --frame` writes the initial particles of a case with an STL obstacle
/// (found relative to the case file) for ParaView.
#[test]
fn check_writes_the_initial_particles() {
    let dir = scratch("check_frame");
    let frame = dir.join("initial.vtp");
    // Run from another folder: the mesh path is the case file's.
    let o = isph()
        .args(["check"])
        .arg(repo().join("cases/stl_obstacle_3d.toml"))
        .arg("--frame")
        .arg(&frame)
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("body            block (192 dummy particles)"),
        "{s}"
    );
    let vtp = std::fs::read(&frame).unwrap();
    let head = String::from_utf8_lossy(&vtp[..400.min(vtp.len())]);
    assert!(head.contains("NumberOfPoints=\"11136\""), "{head}");
}

#[test]
fn check_prints_counts_and_memory() {
    let o = run(&["check", "cases/hydrostatic_2d.toml"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("fluid particles 3200"), "{s}");
    assert!(s.contains("memory estimate"), "{s}");
    assert!(
        s.contains("projection      isph: incremental (memory fade 0.1 s)"),
        "{s}"
    );
    assert!(s.contains("CFL 0.4, dt at most 0.001 s"), "{s}");
    let o = isph()
        .args([
            "check",
            "cases/dam_break_2d.toml",
            "--set",
            "scheme=asai2012",
            "--set",
            "time.dt=1e-4",
        ])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("projection      asai2012: the paper's"), "{s}");
    assert!(s.contains("fixed dt 0.0001 s"), "{s}");
}

#[test]
fn bad_override_key_fails_with_its_name() {
    let o = isph()
        .args([
            "check",
            "cases/hydrostatic_2d.toml",
            "--set",
            "ppe.alpah=0.1",
        ])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("alpah"), "{e}");
}

#[test]
fn failed_run_keeps_probes_and_reports_the_error() {
    let out = scratch("cli_cg_fail");
    let o = isph()
        .args(["run", "cases/hydrostatic_2d.toml", "--out"])
        .arg(&out)
        .args([
            "--set",
            "particles.d0=0.02",
            "--set",
            "ppe.max_iterations=3",
        ])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("did not converge") && e.contains("step 0"),
        "{e}"
    );
    let csv = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert!(csv.starts_with("t,p_bottom,level\n"));
    assert_eq!(
        csv.lines().count(),
        2,
        "header and the t = 0 row stay on disk"
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("did not converge"));
}

/// The summary without what depends on the machine (wall times, speed, threads).
fn summary_without_timing(dir: &std::path::Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in [
        "wall_time_s",
        "particle_steps_per_second",
        "phase_seconds",
        "threads",
    ] {
        assert!(m.remove(k).is_some(), "summary has {k}");
    }
    v
}

/// A run killed with SIGKILL mid-way and resumed from its restart file (on another
/// thread count) writes the straight run's probes.csv, loads.csv, frames and summary
/// (its wall times apart) byte for byte; the killed run's probes.csv holds no torn
/// row; a damaged or missing restart file is refused with its path.
#[test]
fn a_killed_run_resumes_to_the_straight_runs_files() {
    let (straight, killed) = (scratch("cli_resume_straight"), scratch("cli_resume_killed"));
    let set = [
        "--set",
        "particles.d0=0.02",
        "--set",
        "time.end=1.5",
        "--set",
        "output.frame_interval=0.1",
    ];
    let st = isph()
        .args(["run", "cases/dam_break_2d.toml", "--threads", "2", "--out"])
        .arg(&straight)
        .args(set)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let mut child = isph()
        .args(["run", "cases/dam_break_2d.toml", "--threads", "2", "--out"])
        .arg(&killed)
        .args(set)
        .args(["--checkpoint-interval", "0.1"])
        .current_dir(repo())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once it has passed its third restart point (t = 0.3 s: 61 rows of
    // 0.005 s after the header), before its end.
    let rows = |dir: &std::path::Path| {
        std::fs::read_to_string(dir.join("probes.csv")).map_or(0, |t| t.lines().count())
    };
    let t0 = std::time::Instant::now();
    while rows(&killed) < 75 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        assert!(t0.elapsed().as_secs() < 600, "the run made no progress");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let full = rows(&straight);
    assert!(rows(&killed) < full, "killed mid-way");
    let csv = std::fs::read_to_string(killed.join("probes.csv")).unwrap();
    assert!(csv.ends_with('\n'), "a torn last row");
    let cols = csv.lines().next().unwrap().split(',').count();
    assert!(
        csv.lines().all(|l| l.split(',').count() == cols),
        "a torn row"
    );
    // Refused: no restart file, a damaged one.
    let nothing = scratch("cli_resume_nothing");
    let o = run(&["run", "--resume", nothing.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("cannot resume from") && e.contains("restart.isph"),
        "{e}"
    );
    let damaged = scratch("cli_resume_damaged");
    let mut b = std::fs::read(killed.join("restart.isph")).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 1;
    std::fs::write(damaged.join("restart.isph"), b).unwrap();
    let o = run(&["run", "--resume", damaged.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("checksum"), "{e}");
    // Resumed on one thread.
    let o = isph()
        .args(["run", "--threads", "1", "--resume"])
        .arg(&killed)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("resuming from"));
    for f in ["probes.csv", "loads.csv", "frames.pvd"] {
        let (a, b) = (
            std::fs::read(straight.join(f)).unwrap(),
            std::fs::read(killed.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs from the straight run's");
    }
    let frames: Vec<_> = std::fs::read_dir(straight.join("frames"))
        .unwrap()
        .collect();
    assert_eq!(frames.len(), 16);
    for f in frames {
        let name = f.unwrap().file_name();
        let a = std::fs::read(straight.join("frames").join(&name)).unwrap();
        let b = std::fs::read(killed.join("frames").join(&name)).unwrap();
        assert!(a == b, "frame {name:?} differs");
    }
    assert_eq!(
        summary_without_timing(&straight),
        summary_without_timing(&killed)
    );
    // A fresh run into the folder removes the restart file that no longer describes it.
    let o = isph()
        .args(["run", "cases/dam_break_2d.toml", "--out"])
        .arg(&killed)
        .args(["--set", "particles.d0=0.02", "--set", "time.end=0.01"])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !killed.join("restart.isph").exists(),
        "a stale restart file is left"
    );
}

/// `isph run` loads a C plugin from the case's [[plugins]] and from --plugin, and a
/// plugin that fails stops the run with its name while keeping the probes.
#[test]
fn run_with_c_plugins() {
    if Command::new("gcc").arg("--version").output().is_err() {
        assert!(std::env::var_os("CI").is_none(), "gcc is required under CI");
        eprintln!("SKIPPED: gcc is not installed");
        return;
    }
    let out = scratch("cli_plugin");
    let so = out.join("libplate.so");
    let cc = Command::new("gcc")
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-shared",
            "-fPIC",
            "-Iinclude",
        ])
        .arg("examples/c_plugin_rigid_body/plate.c")
        .arg("-o")
        .arg(&so)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(
        cc.status.success(),
        "{}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let so_s = so.display().to_string();
    let path_set = format!("plugins.0.path=\"{so_s}\"");
    let res = out.join("ok");
    let st = run(&[
        "run",
        "examples/c_plugin_rigid_body/case.toml",
        "--out",
        res.to_str().unwrap(),
        "--set",
        &path_set,
        "--set",
        "time.end=0.02",
    ]);
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    assert!(res.join("probes.csv").exists());
    // A second instance from --plugin with a config naming a body that does not exist:
    // its create() fails, and the run stops naming it.
    let bad = out.join("bad");
    let flag = format!("second={so_s},body=nothing mass=1 stiffness=0 damping=0");
    let st = run(&[
        "run",
        "examples/c_plugin_rigid_body/case.toml",
        "--out",
        bad.to_str().unwrap(),
        "--set",
        &path_set,
        "--set",
        "time.end=0.02",
        "--plugin",
        &flag,
    ]);
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("second") && err.contains("create"), "{err}");
}

/// Without the `iceoryx2` feature, asking for the adapter says how to get it, before
/// anything runs.
#[cfg(not(feature = "iceoryx2"))]
#[test]
fn iceoryx2_plugin_without_the_feature_is_a_clear_error() {
    let out = scratch("cli_iox2");
    let o = run(&[
        "run",
        "cases/dam_break_2d.toml",
        "--plugin",
        "iceoryx2",
        "--set",
        "particles.d0=0.04",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("iceoryx2") && err.contains("--features iceoryx2"),
        "{err}"
    );
}

/// With the feature, `isph run --plugin iceoryx2` publishes (under the default prefix
/// `isph/<case name>`; the case name is made unique here).
#[cfg(feature = "iceoryx2")]
#[test]
fn iceoryx2_plugin_with_the_feature_runs() {
    let out = scratch("cli_iox2");
    let name = format!("cli_iox2_{}", std::process::id());
    let o = run(&[
        "run",
        "cases/dam_break_2d.toml",
        "--plugin",
        "iceoryx2",
        "--set",
        "particles.d0=0.04",
        "--set",
        "time.end=0.02",
        "--set",
        &format!("name=\"{name}\""),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A user's error prints the message and its causes alone, also with `RUST_BACKTRACE=1`
/// set (common among Rust users): no stack backtrace after it.
#[test]
fn a_malformed_case_prints_no_backtrace() {
    let d = scratch("malformed_case");
    let case = d.join("bad.toml");
    std::fs::write(
        &case,
        "name = \"bad\"\ndimension = 2\n[particles]\nd0 = -1\n",
    )
    .unwrap();
    let o = isph()
        .args(["check", case.to_str().unwrap()])
        .env("RUST_BACKTRACE", "1")
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.starts_with("Error: "), "{e}");
    assert!(e.contains("missing field `time`"), "{e}");
    assert!(!e.to_lowercase().contains("backtrace"), "{e}");
}

/// Rows of a CSV file after its header, parsed.
fn csv_rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// `isph run` couples at its output times, and on the case's grid those give the same
/// results bit for bit (issue 33): the coarse dam break through its impact, written
/// every 0.005, 0.01 and 0.02 s, has the same front (an instantaneous probe) at every
/// common time, and its p_corner (the mean over each coupling step) every 0.01 s
/// equals the component's driven in 0.01 s steps from its own clock (t += h), which is
/// what the C, Fortran and Python examples do (crates/isph-capi/tests/examples.rs).
#[test]
fn output_intervals_on_the_grid_do_not_change_the_results() {
    let mut runs = Vec::new();
    for dt in ["0.005", "0.01", "0.02"] {
        let out = scratch(&format!("cli_grid_{dt}"));
        let st = isph()
            .args(["run", "cases/dam_break_2d.toml", "--out"])
            .arg(&out)
            .args(["--set", "particles.d0=0.02", "--set", "time.end=0.44"])
            .args(["--set", "output.frame_interval=0.22"])
            .args(["--set", &format!("output.probe_interval={dt}")])
            .current_dir(repo())
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        runs.push(csv_rows(&out.join("probes.csv")));
    }
    // Columns: t, front, p_corner, rho_a.
    for (what, rows) in [("0.01 s", &runs[1]), ("0.02 s", &runs[2])] {
        let mut common = 0;
        for r in rows {
            let b = runs[0]
                .iter()
                .find(|b| b[0] == r[0])
                .expect("a common time");
            assert!(
                b[1] == r[1],
                "written every {what}: front {} at t = {}, {} every 0.005 s",
                r[1],
                r[0],
                b[1]
            );
            common += 1;
        }
        assert!(common >= 23, "{what}: {common} rows");
    }
    let mut c = isph_component::Component::from_file(
        &repo().join("cases/dam_break_2d.toml"),
        &["particles.d0=0.02".into()],
    )
    .unwrap();
    c.initialize().unwrap();
    let corner = c.probe_index("p_corner").unwrap();
    let mut t = 0.0;
    for r in &runs[1][1..] {
        c.do_step(t, 0.01).unwrap();
        t += 0.01;
        let p = c.outputs().probes[corner];
        assert!(
            p == r[2],
            "t = {}: p_corner {p} through the component, {} from isph run",
            r[0],
            r[2]
        );
    }
    let peak = runs[1].iter().map(|r| r[2]).fold(0.0, f64::max);
    assert!(
        peak > 3000.0,
        "the impact is in the compared span: peak p_corner {peak} Pa"
    );
}
