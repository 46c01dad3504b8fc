//! Does a DDS subscriber that vanishes slow the solver? The dam break
//! (`cases/dam_break_2d.toml`, d0 = 0.01, coupled every 5 ms to 0.3 s) stepped three
//! ways, interleaved and repeated: without the plugin, with it and a live Cyclone DDS
//! subscriber (examples/ros2_python_listener), and with that subscriber killed
//! (SIGKILL) once it had matched every topic, so that its reliable readers stop
//! acknowledging without saying goodbye. Prints the wall times and the ratios to the
//! run without the plugin; the goal is at most 1.05.
//!
//! Runs only inside a network namespace with only `lo` (as .ci/run sets up), so that
//! no discovery traffic leaves the machine:
//! `unshare -n sh -c 'ip link set lo up && ip link set lo multicast on &&
//! ip route add 224.0.0.0/4 dev lo && cargo bench -p isph-ros2 --bench vanished_subscriber'`

#[path = "../tests/common/mod.rs"]
mod common;

use common::{in_loopback_namespace, python, root};
use isph_case::{PluginSpec, Ros2Settings};
use isph_component::Component;
use isph_ros2::Ros2Factory;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Instant;

fn component(ns: Option<&str>) -> Component {
    let sets = ["time.end=0.3".to_string()];
    let mut case = isph_case::load_file(&root().join("cases/dam_break_2d.toml"), &sets).unwrap();
    case.case.plugins.clear();
    if let Some(ns) = ns {
        case.case.plugins.push(PluginSpec::Ros2(Ros2Settings {
            namespace: Some(ns.into()),
            domain_id: Some(44),
            ..Default::default()
        }));
    }
    let mut c = Component::from_case_with(case, None, &[&Ros2Factory]).unwrap();
    c.initialize().unwrap();
    c
}

/// The listener on `ns`, once it has matched every topic.
fn listener(py: &std::path::Path, ns: &str) -> Child {
    let mut child = Command::new(py)
        .arg(root().join("examples/ros2_python_listener/listener.py"))
        .args([
            "--domain",
            "44",
            "--namespace",
            ns,
            "--duration",
            "120",
            "--quiet",
        ])
        .current_dir(root().join("examples/ros2_python_listener"))
        .stdout(Stdio::piped())
        .spawn()
        .expect("start the Cyclone DDS listener");
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    while !line.contains("\"matched\"") {
        line.clear();
        assert!(
            out.read_line(&mut line).unwrap() > 0,
            "the listener ended before matching"
        );
    }
    child
}

/// Step `c` to 0.3 s in 5 ms coupling steps: (wall seconds, of which outside the
/// solver's phases: the plugins and the component around them).
fn run(mut c: Component) -> (f64, f64) {
    let p0 = c.phase_times();
    let t0 = Instant::now();
    while c.time() < 0.3 - 1e-9 {
        c.do_step(c.time(), 0.005).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    let p = c.phase_times();
    let solver = (p.neighbours - p0.neighbours)
        + (p.assembly - p0.assembly)
        + (p.cg - p0.cg)
        + (p.other - p0.other);
    (wall, wall - solver)
}

fn main() {
    if !in_loopback_namespace() {
        eprintln!("skipped: run inside a loopback-only network namespace (see the file's doc)");
        return;
    }
    let Some(py) = python() else {
        eprintln!("skipped: no Python with cyclonedds (.venv)");
        return;
    };
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let mut times: [Vec<(f64, f64)>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for r in 0..repeats {
        times[0].push(run(component(None)));
        let ns = format!("/isph_bench/live{r}");
        let c = component(Some(&ns));
        let mut l = listener(&py, &ns);
        times[1].push(run(c));
        l.kill().unwrap();
        l.wait().unwrap();
        let ns = format!("/isph_bench/gone{r}");
        let c = component(Some(&ns));
        let mut l = listener(&py, &ns);
        l.kill().unwrap();
        l.wait().unwrap();
        times[2].push(run(c));
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    // Host speed drifts by tens of percent between runs here; what a consumer can
    // cost shows outside the solver's phases, which is compared to the solver time.
    let wall: Vec<f64> = times
        .iter()
        .map(|v| median(&mut v.iter().map(|x| x.0).collect()))
        .collect();
    let out: Vec<f64> = times
        .iter()
        .map(|v| median(&mut v.iter().map(|x| x.1).collect()))
        .collect();
    let solver0 = wall[0] - out[0];
    println!("dam break d0 = 0.01 to 0.3 s, 60 coupling steps, median of {repeats}:");
    for (what, k) in [
        ("no plugin", 0),
        ("ROS 2, live subscriber", 1),
        ("ROS 2, subscriber killed", 2),
    ] {
        println!(
            "  {what:28} wall {:7.3} s, outside the solver {:7.2} ms a coupling step: \
             {:+.2} % of the solver's time against no plugin",
            wall[k],
            1e3 * out[k] / 60.0,
            100.0 * (out[k] - out[0]) / solver0
        );
    }
}
