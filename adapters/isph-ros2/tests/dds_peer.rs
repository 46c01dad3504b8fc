//! The adapter against an independent DDS: the Cyclone DDS listener of
//! examples/ros2_python_listener (the DDS of rmw_cyclonedds). Runs only inside a
//! loopback-only network namespace (tests/common: `dds_allowed`).

mod common;
use common::*;
use isph_case::{PluginSpec, Ros2Settings};
use isph_component::{Component, Metadata, Outputs, ParticleView, Plugin, PluginError};
use isph_ros2::msgs::Time;
use isph_ros2::Ros2Factory;
use serde_json::Value;
use std::cell::RefCell;
use std::io::{BufRead, BufReader};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// What the component gave after each step: time, probes, loads, free-surface count.
#[derive(Default)]
struct Record {
    time: Vec<f64>,
    probes: Vec<Vec<f64>>,
    loads: Vec<Vec<([f64; 3], [f64; 3])>>,
    n_fs: Vec<usize>,
}

struct Recorder(Rc<RefCell<Record>>);

impl Plugin for Recorder {
    fn name(&self) -> &str {
        "recorder"
    }
    fn initialize(
        &mut self,
        m: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.after_step(m, o, p)
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let n_fs = match p {
            ParticleView::D2(p) => (0..p.len())
                .filter(|&i| p.kind[i] == isph_core::Kind::Fluid && p.free_surface[i])
                .count(),
            ParticleView::D3(p) => (0..p.len())
                .filter(|&i| p.kind[i] == isph_core::Kind::Fluid && p.free_surface[i])
                .count(),
        };
        let mut r = self.0.borrow_mut();
        r.time.push(o.time);
        r.probes.push(o.probes.clone());
        r.loads
            .push(o.mean_loads.iter().map(|l| (l.force, l.moment)).collect());
        r.n_fs.push(n_fs);
        Ok(())
    }
}

/// A component of `case` with the ROS 2 plugin on `domain` under `ns`, and a recorder.
fn component(case: &str, sets: &[&str], domain: u16, ns: &str) -> (Component, Rc<RefCell<Record>>) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let mut loaded = isph_case::load_file(&root().join(case), &sets).unwrap();
    loaded.case.plugins.clear();
    loaded.case.plugins.push(PluginSpec::Ros2(Ros2Settings {
        namespace: Some(ns.into()),
        domain_id: Some(domain),
        ..Default::default()
    }));
    let mut c = Component::from_case_with(loaded, None, &[&Ros2Factory]).unwrap();
    let rec = Rc::new(RefCell::new(Record::default()));
    c.add_plugin(Box::new(Recorder(rec.clone()))).unwrap();
    c.initialize().unwrap();
    (c, rec)
}

/// Start the listener and wait for its `matched` line (every topic discovered).
fn listener(
    py: &std::path::Path,
    domain: u16,
    ns: &str,
    extra: &[&str],
) -> (Child, BufReader<ChildStdout>) {
    let mut child = Command::new(py)
        .arg(root().join("examples/ros2_python_listener/listener.py"))
        .args([
            "--domain",
            &domain.to_string(),
            "--namespace",
            ns,
            "--duration",
            "60",
        ])
        .args(extra)
        .current_dir(root().join("examples/ros2_python_listener"))
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Cyclone DDS listener");
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    loop {
        line.clear();
        assert!(
            out.read_line(&mut line).unwrap() > 0,
            "the listener ended before matching"
        );
        if line.contains("\"matched\"") {
            break;
        }
    }
    (child, out)
}

fn time_of(v: &Value) -> Time {
    Time {
        sec: v[0].as_i64().unwrap() as i32,
        nanosec: v[1].as_u64().unwrap() as u32,
    }
}

fn as3(v: &Value) -> [f64; 3] {
    [
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    ]
}

#[test]
fn cyclone_dds_peer_decodes_the_component_outputs() {
    if !dds_allowed("cyclone_dds_peer_decodes_the_component_outputs") {
        return;
    }
    let Some(py) = python() else { return };
    let (domain, ns) = (41, "/isph_test/outputs");
    let (mut c, rec) = component(
        "cases/dam_break_2d.toml",
        &["particles.d0=0.02"],
        domain,
        ns,
    );
    let (mut child, out) = listener(&py, domain, ns, &["--until", "0.3"]);
    for _ in 0..30 {
        let t = c.time();
        c.do_step(t, 0.01).unwrap();
    }
    let lines: Vec<Value> = out
        .lines()
        .map(|l| serde_json::from_str(&l.unwrap()).unwrap())
        .collect();
    let st = child.wait().unwrap();
    assert!(st.success(), "listener failed");
    let r = rec.borrow();
    let meta = c.metadata();
    let step_of = |stamp: &Value| -> usize {
        let t = time_of(stamp);
        r.time
            .iter()
            .position(|&x| Time::from_seconds(x) == t)
            .unwrap_or_else(|| panic!("stamp {t:?} is not a step time"))
    };
    let (mut n_wrench, mut n_pressure, mut n_cloud, mut clocks) = (0, 0, 0, Vec::new());
    let mut scalars: Vec<Vec<f64>> = vec![Vec::new(); meta.probes.len()];
    for l in &lines {
        if let Some(name) = l.get("wrench").and_then(Value::as_str) {
            let k = step_of(&l["stamp"]);
            let b = meta.bodies.iter().position(|b| b.name == name).unwrap();
            assert_eq!(
                as3(&l["force"]),
                r.loads[k][b].0,
                "force of {name} at step {k}"
            );
            assert_eq!(
                as3(&l["torque"]),
                r.loads[k][b].1,
                "torque of {name} at step {k}"
            );
            n_wrench += 1;
        } else if let Some(name) = l.get("probe").and_then(Value::as_str) {
            let p = meta.probes.iter().position(|p| p.name == name).unwrap();
            let v = l["value"].as_f64().unwrap();
            if l.get("stamp").is_some() {
                let k = step_of(&l["stamp"]);
                assert_eq!(v, r.probes[k][p], "pressure {name} at step {k}");
                assert_eq!(l["frame_id"], "isph_world");
                n_pressure += 1;
            } else {
                scalars[p].push(v);
            }
        } else if let Some(w) = l.get("free_surface") {
            let k = step_of(&l["stamp"]);
            assert_eq!(
                w.as_u64().unwrap() as usize,
                r.n_fs[k],
                "points at step {k}"
            );
            assert_eq!(
                l["fields"],
                serde_json::json!(["x", "y", "z", "vx", "vy", "vz"])
            );
            n_cloud += 1;
        } else if let Some(ck) = l.get("clock") {
            clocks.push(time_of(ck));
        }
    }
    // Float64 probes carry no stamp: reliable, ordered delivery makes them a
    // subsequence of the component's values.
    for (p, got) in scalars.iter().enumerate() {
        if got.is_empty() {
            continue;
        }
        let series: Vec<f64> = r.probes.iter().map(|v| v[p]).collect();
        let mut it = series.iter();
        for v in got {
            assert!(
                it.any(|x| x == v),
                "probe {} value {v} out of sequence",
                meta.probes[p].name
            );
        }
    }
    let n_bodies = meta.bodies.len();
    println!(
        "cyclone peer: {n_wrench} wrenches ({n_bodies} bodies), {n_pressure} pressures, \
         {n_cloud} point clouds, {} clocks, all equal to the component",
        clocks.len()
    );
    assert!(n_wrench >= 20 * n_bodies, "too few wrenches: {n_wrench}");
    assert!(n_pressure >= 20 && n_cloud >= 1 && clocks.len() >= 20);
    assert!(clocks.windows(2).all(|w| w[0] < w[1]), "clock runs forward");
    assert_eq!(*clocks.last().unwrap(), Time::from_seconds(0.3));
}

#[test]
fn cmd_pose_from_the_peer_moves_the_body() {
    if !dds_allowed("cmd_pose_from_the_peer_moves_the_body") {
        return;
    }
    let Some(py) = python() else { return };
    let (domain, ns) = (42, "/isph_test/cmd");
    let (mut c, _) = component(
        "examples/iceoryx2_rigid_body/case.toml",
        &["particles.d0=0.02"],
        domain,
        ns,
    );
    let plate = c.body_index("plate").unwrap();
    let x0 = c.outputs().poses[plate].position;
    let (mut child, _out) = listener(
        &py,
        domain,
        ns,
        &["--quiet", "--cmd-pose", "plate", "0.5", "0.3", "0.0"],
    );
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut moved = false;
    while Instant::now() < deadline {
        let t = c.time();
        c.do_step(t, 0.001).unwrap();
        if c.outputs().poses[plate].position == [0.5, 0.3, 0.0] {
            moved = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        moved,
        "the plate did not reach the commanded pose (it was at {x0:?})"
    );
    // The peer is gone: the run goes on.
    for _ in 0..3 {
        let t = c.time();
        c.do_step(t, 0.001).unwrap();
    }
    println!("plate moved from {x0:?} to [0.5, 0.3, 0.0] by a PoseStamped from Cyclone DDS");
}

/// A hostile commander (tests/cmd_fuzz.py, Cyclone DDS) floods the plate's command
/// topics with 3 000 bad messages (NaN, infinite and huge numbers, non-unit quaternions,
/// out-of-plane motions, and another type under cmd_pose's name, whose bytes do not
/// decode), then commands a good pose: every step succeeds, no bad value reaches the
/// plate, and the good pose lands within 20 coupling steps of the flood's end
/// (issue 33).
#[test]
fn a_flood_of_bad_commands_is_ignored_and_a_good_one_still_lands() {
    if !dds_allowed("a_flood_of_bad_commands_is_ignored_and_a_good_one_still_lands") {
        return;
    }
    let Some(py) = python() else { return };
    let (domain, ns) = (43, "/isph_test/fuzz");
    let (mut c, _) = component(
        "examples/iceoryx2_rigid_body/case.toml",
        &["particles.d0=0.02"],
        domain,
        ns,
    );
    let plate = c.body_index("plate").unwrap();
    let x0 = c.outputs().poses[plate].position;
    let mut child = Command::new(&py)
        .arg(root().join("adapters/isph-ros2/tests/cmd_fuzz.py"))
        .args(["--domain", &domain.to_string(), "--namespace", ns])
        .args([
            "--body",
            "plate",
            "--pose",
            "0.5",
            "0.3",
            "--duration",
            "60",
        ])
        .current_dir(root().join("examples/ros2_python_listener"))
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start the Cyclone DDS commander");
    // The commander says when its flood is out; count the steps from then.
    let flooded = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stdout = child.stdout.take().unwrap();
    let seen = flooded.clone();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if line.contains("\"flooded\"") {
                seen.store(true, std::sync::atomic::Ordering::SeqCst);
            }
        }
    });
    let deadline = Instant::now() + Duration::from_secs(60);
    let (mut moved, mut steps, mut after) = (false, 0, 0);
    while Instant::now() < deadline {
        let t = c.time();
        c.do_step(t, 0.001)
            .unwrap_or_else(|e| panic!("step {steps} failed under the flood: {e}"));
        steps += 1;
        if flooded.load(std::sync::atomic::Ordering::SeqCst) {
            after += 1;
        }
        let p = c.outputs().poses[plate];
        assert!(
            p.position
                .iter()
                .chain(&p.orientation)
                .all(|v| v.is_finite()),
            "a bad command landed: {p:?}"
        );
        if p.position == [0.5, 0.3, 0.0] {
            moved = true;
            break;
        }
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the commander ended early: {st}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    reader.join().unwrap();
    assert!(
        flooded.load(std::sync::atomic::Ordering::SeqCst),
        "the commander did not flood"
    );
    assert!(
        moved,
        "the good pose did not land (plate at {x0:?}, {steps} steps)"
    );
    assert!(
        after <= 20,
        "the good pose landed {after} steps after the flood"
    );
    println!(
        "3000 bad commands ignored, the good pose landed {after} steps after the flood \
         ({steps} in all)"
    );
}
