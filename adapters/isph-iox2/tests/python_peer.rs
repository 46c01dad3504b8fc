//! A real Python subscriber (PyPI `iceoryx2`, examples/iceoryx2_python) against the
//! adapter on the 2D dam break: what it receives equals the probes.csv of the run.

mod common;
use common::*;
use std::process::{Command, Stdio};

/// Compare received rows with the CSV rows of the same times, bit for bit (both print
/// f64 with 17 significant digits).
fn assert_rows_match(csv: &[Vec<f64>], got: &[Vec<f64>]) {
    for r in got {
        let row = csv
            .iter()
            .find(|c| c[0] == r[0])
            .unwrap_or_else(|| panic!("received t = {} is not a row of probes.csv", r[0]));
        assert_eq!(
            row, r,
            "received values differ from probes.csv at t = {}",
            r[0]
        );
    }
}

fn python_run(lockstep: bool, test: &str) {
    let Some(py) = python() else { return };
    let prefix = prefix(test);
    let out = out_dir(test);
    let received = out.with_extension("received.csv");
    let n_steps = 31; // t = 0, 0.01, …, 0.3
    let mut args = vec!["--prefix".to_string(), prefix.clone(), "--quiet".into()];
    args.extend(["--csv".into(), received.display().to_string()]);
    let idle = if lockstep { "20" } else { "5" };
    args.extend([
        "--steps".into(),
        n_steps.to_string(),
        "--idle".into(),
        idle.into(),
    ]);
    if lockstep {
        args.push("--lockstep".into());
    }
    // The subscriber first: it waits for the adapter's services.
    let sub = Command::new(&py)
        .arg(root().join("examples/iceoryx2_python/subscriber.py"))
        .args(&args)
        .env("IOX2_LOG_LEVEL", "Error")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the Python subscriber");
    let mut extra = vec![
        "--coupling-dt",
        "0.01",
        "--set",
        "particles.d0=0.02",
        "--set",
        "time.end=0.3",
    ];
    if lockstep {
        extra.extend(["--lockstep", "--timeout", "60"]);
    }
    let ad = adapter("cases/dam_break_2d.toml", &prefix, &out, &extra);
    let ao = wait_with_output(ad, 600, "isph-iox2");
    let so = wait_with_output(sub, 60, "the Python subscriber");
    assert!(
        ao.status.success(),
        "isph-iox2 failed: {}",
        String::from_utf8_lossy(&ao.stderr)
    );
    assert!(
        so.status.success(),
        "the Python subscriber failed: {}{}",
        String::from_utf8_lossy(&so.stdout),
        String::from_utf8_lossy(&so.stderr)
    );
    let (h_csv, csv) = read_csv(&out.join("probes.csv"));
    let (h_got, got) = read_csv(&received);
    assert_eq!(
        h_csv, h_got,
        "the subscriber names the probes as the case does"
    );
    assert_eq!(
        csv.len(),
        n_steps,
        "probes.csv has one row per coupling step"
    );
    assert_rows_match(&csv, &got);
    if lockstep {
        assert_eq!(got.len(), n_steps, "in lockstep every step is received");
    } else {
        // Free running, a subscriber that starts late misses the first steps (history
        // keeps only the latest); it must still see most of them.
        assert!(
            got.len() >= n_steps / 2,
            "received only {} of {n_steps} steps",
            got.len()
        );
    }
    println!(
        "python subscriber: {} of {} steps received, all equal to probes.csv",
        got.len(),
        csv.len()
    );
}

#[test]
fn python_subscriber_in_lockstep_receives_every_step_of_probes_csv() {
    python_run(true, "py-lockstep");
}

#[test]
fn python_subscriber_free_running_receives_probes_csv_values() {
    python_run(false, "py-free");
}
