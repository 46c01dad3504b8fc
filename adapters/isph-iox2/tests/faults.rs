//! Faults: a consumer killed mid-run, an adapter killed and restarted, a command for a
//! body that is not movable.

mod common;
use common::*;
use isph_iox2::{BodyCommandV1, Consumer, COMMAND_LAST, COMMAND_MOTION};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Nodes of the dead process `pid` still registered (other tests kill processes too).
fn dead_nodes_of(pid: u32) -> usize {
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let mut n = 0;
    Node::<ipc::Service>::list(Config::global_config(), |s| {
        if let NodeState::Dead(d) = s {
            if d.details().as_ref().map(|x| x.process_id().value() as u32) == Some(pid) {
                n += 1;
            }
        }
        CallbackProgression::Continue
    })
    .unwrap();
    n
}

const DAM: &str = "cases/dam_break_2d.toml";

/// Remove what the killed process `pid` left in shared memory, as the next program to
/// start would; check that it is gone.
fn clean_up_after(pid: u32) {
    use iceoryx2::prelude::*;
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    node.try_cleanup_dead_nodes();
    assert_eq!(
        dead_nodes_of(pid),
        0,
        "the killed process's node is removed"
    );
}

/// Start the Python subscriber and SIGKILL it once it has printed `n` steps; returns
/// its pid.
fn python_killed_after(py: &std::path::Path, prefix: &str, lockstep: bool, n: usize) -> u32 {
    let mut args = vec!["--prefix", prefix, "--idle", "30"];
    if lockstep {
        args.push("--lockstep");
    }
    let mut sub: Child = Command::new(py)
        .arg(root().join("examples/iceoryx2_python/subscriber.py"))
        .args(&args)
        .env("IOX2_LOG_LEVEL", "Error")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start the Python subscriber");
    let lines = BufReader::new(sub.stdout.take().unwrap()).lines();
    let mut seen = 0;
    for l in lines {
        if l.expect("read the subscriber").starts_with("step ") {
            seen += 1;
            if seen == n {
                break;
            }
        }
    }
    assert_eq!(seen, n, "the subscriber ended before {n} steps");
    sub.kill().expect("kill the subscriber");
    sub.wait().unwrap();
    sub.id()
}

#[test]
fn killed_consumer_does_not_stop_a_free_run() {
    let Some(py) = python() else { return };
    let prefix = prefix("kill-free");
    let out = out_dir("kill-free");
    let ad = adapter(
        DAM,
        &prefix,
        &out,
        &[
            "--coupling-dt",
            "0.01",
            "--set",
            "particles.d0=0.02",
            "--set",
            "time.end=0.3",
        ],
    );
    let pid = python_killed_after(&py, &prefix, false, 3);
    let o = wait_with_output(ad, 300, "isph-iox2");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, rows) = read_csv(&out.join("probes.csv"));
    assert_eq!(
        rows.len(),
        31,
        "the run went on to its end after the consumer died"
    );
    clean_up_after(pid);
}

#[test]
fn killed_consumer_in_lockstep_stops_the_run_after_the_timeout_keeping_the_probes() {
    let Some(py) = python() else { return };
    let prefix = prefix("kill-lock");
    let out = out_dir("kill-lock");
    let ad = adapter(
        DAM,
        &prefix,
        &out,
        &[
            "--lockstep",
            "--timeout",
            "2",
            "--coupling-dt",
            "0.01",
            "--set",
            "particles.d0=0.02",
            "--set",
            "time.end=0.3",
        ],
    );
    let pid = python_killed_after(&py, &prefix, true, 4);
    let started = std::time::Instant::now();
    let o = wait_with_output(ad, 120, "isph-iox2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success(),
        "the run must fail once the consumer is gone"
    );
    assert!(err.contains("lockstep: no command"), "{err}");
    assert!(
        err.contains("probes.csv"),
        "the error says where the probes are: {err}"
    );
    assert!(started.elapsed() < Duration::from_secs(60));
    let (_, rows) = read_csv(&out.join("probes.csv"));
    assert!(
        (4..31).contains(&rows.len()),
        "probes up to the stop are kept: {} rows",
        rows.len()
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        summary.contains("lockstep"),
        "summary.json records the error"
    );
    clean_up_after(pid);
}

#[test]
fn restarted_adapter_cleans_up_the_dead_one_and_serves_a_new_consumer() {
    let prefix = prefix("restart");
    let out1 = out_dir("restart-1");
    let sets = ["--coupling-dt", "0.01", "--set", "particles.d0=0.02"];
    let mut first = adapter(
        DAM,
        &prefix,
        &out1,
        &[&sets[..], &["--set", "time.end=5"]].concat(),
    );
    {
        let mut c = Consumer::connect(&prefix, true, Duration::from_secs(30)).unwrap();
        let s = c
            .next_step(Duration::from_secs(60))
            .unwrap()
            .expect("a step");
        assert!(s.header.n_free_surface > 0 && !s.free_surface.is_empty());
    }
    let pid = first.id();
    first.kill().unwrap(); // SIGKILL: its node and ports stay behind
    first.wait().unwrap();
    assert_eq!(
        dead_nodes_of(pid),
        1,
        "the killed adapter left its node behind"
    );

    let out2 = out_dir("restart-2");
    let second = adapter(
        DAM,
        &prefix,
        &out2,
        &[
            &sets[..],
            &["--set", "time.end=0.1", "--lockstep", "--timeout", "30"],
        ]
        .concat(),
    );
    let mut c = Consumer::connect(&prefix, true, Duration::from_secs(30)).unwrap();
    let mut steps = Vec::new();
    while steps.len() < 11 {
        let s = c
            .next_step(Duration::from_secs(60))
            .unwrap()
            .expect("the new adapter publishes");
        // Only the new run's steps count (a leftover of the killed run would be later).
        if steps.is_empty() && s.header.step != 0 {
            c.send(s.header.step, &[]).unwrap();
            continue;
        }
        steps.push(s.header.step);
        c.send(s.header.step, &[]).unwrap();
    }
    let o = wait_with_output(second, 120, "restarted isph-iox2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // The restarted adapter or the new consumer, whichever starts first, removes the
    // killed adapter's node.
    assert!(
        err.contains("cleaned up") || c.cleaned_dead_nodes() > 0,
        "the dead node is cleaned up: {err}"
    );
    assert_eq!(dead_nodes_of(pid), 0, "the dead node is gone");
    assert_eq!(steps, (0..11).collect::<Vec<u64>>());
}

#[test]
fn command_for_a_body_that_is_not_movable_is_logged_once_and_ignored() {
    let prefix = prefix("fixed-body");
    let out = out_dir("fixed-body");
    let ad = adapter(
        DAM,
        &prefix,
        &out,
        &[
            "--lockstep",
            "--timeout",
            "30",
            "--coupling-dt",
            "0.01",
            "--set",
            "particles.d0=0.02",
            "--set",
            "time.end=0.1",
        ],
    );
    let mut c = Consumer::connect(&prefix, false, Duration::from_secs(30)).unwrap();
    let push = BodyCommandV1 {
        velocity: [1.0, 0.0, 0.0],
        orientation: [1.0, 0.0, 0.0, 0.0],
        ..Default::default()
    };
    let mut refs = Vec::new();
    loop {
        let s = c
            .next_step(Duration::from_secs(60))
            .unwrap()
            .expect("a step");
        refs.push(s.loads[2].reference);
        if s.header.step == 10 {
            break;
        }
        // tank.right (index 2) is fixed; index 99 does not exist.
        c.send(s.header.step, &[(2, push), (99, push)]).unwrap();
    }
    let o = wait_with_output(ad, 120, "isph-iox2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("is not movable").count(), 1, "{err}");
    assert_eq!(err.matches("the case has").count(), 1, "{err}");
    assert!(
        refs.windows(2).all(|w| w[0] == w[1]),
        "the wall did not move"
    );
}

/// A bad motion from the consumer (NaN) is ignored and reported once, as the ROS 2
/// adapter does: the run goes on to its end with the last good motion.
#[test]
fn non_finite_motion_is_ignored_and_reported_once() {
    let prefix = prefix("nan");
    let out = out_dir("nan");
    let ad = adapter(
        "examples/iceoryx2_rigid_body/case.toml",
        &prefix,
        &out,
        &[
            "--lockstep",
            "--timeout",
            "30",
            "--coupling-dt",
            "0.01",
            "--set",
            "particles.d0=0.02",
            "--set",
            "time.end=0.1",
        ],
    );
    let mut c = Consumer::connect(&prefix, false, Duration::from_secs(30)).unwrap();
    let mut refs = Vec::new();
    while let Some(s) = c.next_step(Duration::from_secs(60)).unwrap() {
        let l = s.loads[3];
        refs.push(l.reference);
        if s.header.time >= 0.1 - 1e-9 {
            break;
        }
        let mut m = BodyCommandV1 {
            position: l.reference,
            orientation: l.orientation,
            ..Default::default()
        };
        if s.header.step >= 2 {
            m.velocity[0] = f64::NAN;
        }
        c.send(s.header.step, &[(3, m)]).unwrap();
    }
    let o = wait_with_output(ad, 120, "isph-iox2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("it is not finite").count(), 1, "{err}");
    let (_, rows) = read_csv(&out.join("probes.csv"));
    assert_eq!(rows.len(), 11, "the run went on to its end");
    assert!(
        refs.iter().all(|x| x.iter().all(|v| v.is_finite())),
        "{refs:?}"
    );
}

/// A flood of malformed commands (issue 33): in lockstep, before each step's good
/// command, 300 random ones answering past steps or steps not yet published (any body,
/// any flags, far motions), and 20 for this step not marked last (fixed and unknown
/// bodies, unknown flag bits, far motions of the plate). Only the good one lands (the
/// plate is where it says at every step), the run ends normally, and each fault is
/// logged once.
#[test]
fn a_flood_of_malformed_commands_changes_nothing_but_the_good_one() {
    let prefix = prefix("flood");
    let out = out_dir("flood");
    let ad = adapter(
        "examples/iceoryx2_rigid_body/case.toml",
        &prefix,
        &out,
        &[
            "--lockstep",
            "--timeout",
            "30",
            "--coupling-dt",
            "0.005",
            "--set",
            "particles.d0=0.02",
            "--set",
            "time.end=0.1",
        ],
    );
    let mut c = Consumer::connect(&prefix, false, Duration::from_secs(30)).unwrap();
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let mut wanted: Vec<(u64, [f64; 3])> = Vec::new();
    let mut seen: Vec<(u64, [f64; 3])> = Vec::new();
    let mut x0 = None;
    while let Some(s) = c.next_step(Duration::from_secs(60)).unwrap() {
        let plate = s.loads[3];
        seen.push((s.header.step, plate.reference));
        if s.header.time >= 0.1 - 1e-9 {
            break; // the last step: the adapter ends without waiting for a command
        }
        let x0 = *x0.get_or_insert(plate.reference);
        let step = s.header.step;
        let junk: Vec<BodyCommandV1> = (0..300)
            .map(|_| {
                let r = next();
                let far = [0.1 + (r % 7) as f64, 5.0 * ((r >> 8) % 3) as f64, 0.0];
                BodyCommandV1 {
                    // Answers to past steps or to steps not yet published (one for
                    // this step, marked last, would be a valid command).
                    step: match r % 3 {
                        0 if step > 0 => step - 1 - (r >> 20) % step,
                        0 | 1 => step + 1 + (r >> 20) % 1000,
                        _ => u64::MAX,
                    },
                    body: [0, 1, 2, 3, 4, 99, u32::MAX][(r >> 32) as usize % 7],
                    flags: (r >> 40) as u32 & 0xff,
                    position: far,
                    orientation: [1.0, 0.0, 0.0, 0.0],
                    velocity: [(r >> 48) as f64 / 65536.0, 0.0, 0.0],
                    angular_velocity: [0.0; 3],
                }
            })
            .collect();
        c.send_raw(&junk).unwrap();
        // And for this step, not marked last: motions for fixed and unknown bodies,
        // unknown flag bits, and far motions of the plate that the good one replaces.
        let now: Vec<BodyCommandV1> = (0..20)
            .map(|_| {
                let r = next();
                BodyCommandV1 {
                    step,
                    body: [0, 1, 2, 3, 99, u32::MAX][(r >> 32) as usize % 6],
                    flags: (COMMAND_MOTION | (r >> 40) as u32 & 0xfc) & !COMMAND_LAST,
                    position: [0.1 + (r % 7) as f64, 5.0, 0.0],
                    orientation: [1.0, 0.0, 0.0, 0.0],
                    ..Default::default()
                }
            })
            .collect();
        c.send_raw(&now).unwrap();
        // The good one: the plate at rest, a little further on each step.
        let x = [x0[0] + 0.001 * step as f64, x0[1], x0[2]];
        wanted.push((step + 1, x));
        let good = BodyCommandV1 {
            position: x,
            orientation: plate.orientation,
            ..Default::default()
        };
        c.send(step, &[(3, good)]).unwrap();
    }
    let o = wait_with_output(ad, 120, "isph-iox2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("not published yet").count(), 1, "{err}");
    for body in [
        "body 0 `tank.bottom`",
        "body 2 `tank.right`",
        "body 99:",
        "body 4294967295:",
    ] {
        assert_eq!(err.matches(body).count(), 1, "{body}: {err}");
    }
    assert!(seen.len() >= 20, "{} steps seen", seen.len());
    for (step, x) in &seen[1..] {
        let (_, want) = wanted.iter().find(|(k, _)| k == step).unwrap();
        assert_eq!(
            x, want,
            "step {step}: the plate is not where the good command put it"
        );
    }
}
