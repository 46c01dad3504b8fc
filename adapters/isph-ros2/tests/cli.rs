//! The `isph-ros2` binary: bad names are refused before anything runs; a run without
//! any subscriber goes to its end.

mod common;
use common::*;
use std::process::Command;

fn isph_ros2(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_isph-ros2"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// These fail in the argument and case checks, before any DDS entity exists, so they
/// run anywhere (no traffic).
#[test]
fn malformed_names_are_rejected_before_the_run_starts() {
    let out = scratch("ros2-bad-names");
    let o = out.to_str().unwrap();
    for (args, expect) in [
        (vec!["--namespace", "/bad name"], "--namespace"),
        (vec!["--namespace", "relative/9ns"], "segment `9ns`"),
        (vec!["--namespace", "/a//b"], "segment"),
        (
            vec!["--set", r#"plugins=[{kind="ros2", namespace="/2d"}]"#],
            "plugins.0.namespace",
        ),
        (vec!["--set", r#"probes.0.name="front-x""#], "front-x"),
    ] {
        let mut a = vec!["run", "cases/dam_break_2d.toml", "--out", o];
        a.extend(args.iter().copied());
        let r = isph_ros2(&a);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} must fail");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!out.join("probes.csv").exists(), "{args:?}: nothing ran");
    }
}

#[test]
fn run_without_subscribers_goes_to_its_end() {
    if !dds_allowed("run_without_subscribers_goes_to_its_end") {
        return;
    }
    let out = scratch("ros2-no-peer");
    let r = isph_ros2(&[
        "run",
        "cases/dam_break_2d.toml",
        "--domain-id",
        "43",
        "--namespace",
        // Relative, as rclcpp and rclpy accept it: made /isph_test/alone.
        "isph_test/alone",
        "--set",
        "particles.d0=0.04",
        "--set",
        "time.end=0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (_, rows) = isph_io::read_probe_csv(&out.join("probes.csv")).unwrap();
    assert_eq!(rows.last().unwrap()[0], 0.1);
}
