//! Does a DDS subscriber that vanishes slow the solver? The dam break
//! (`cases/dam_break_2d.toml`, d0 = 0.01, coupled every 5 ms to 0.3 s) stepped three
//! ways, interleaved and repeated: without the plugin, with it and a live Cyclone DDS
//! subscriber (examples/ros2_python_listener), and with that subscriber killed
//! (SIGKILL) once it had matched every topic, so that its reliable readers stop
//! acknowledging without saying goodbye. Prints the time spent outside the solver's
//! phases against the solver's own; the goal is at most 5 %.
//!
//! Runs only inside a network namespace with only `lo` (as .ci/run sets up), so that
//! no discovery traffic leaves the machine:
//! `unshare -n sh -c 'ip link set lo up && ip link set lo multicast on &&
//! ip route add 224.0.0.0/4 dev lo && cargo bench -p isph-ros2 --bench vanished_subscriber'`

#[path = "../tests/common/mod.rs"]
mod common;
#[path = "../../../tests/support/plugin_overhead.rs"]
mod plugin_overhead;

use common::{in_loopback_namespace, python, root};
use isph_case::{PluginSpec, Ros2Settings};
use isph_component::Component;
use isph_ros2::Ros2Factory;
use plugin_overhead::{dam_break, repeats, report, run};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};

fn component(ns: Option<&str>) -> Component {
    let plugin = ns.map(|ns| {
        PluginSpec::Ros2(Ros2Settings {
            namespace: Some(ns.into()),
            domain_id: Some(44),
            ..Default::default()
        })
    });
    dam_break(plugin, &Ros2Factory)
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

fn main() {
    if !in_loopback_namespace() {
        eprintln!("skipped: run inside a loopback-only network namespace (see the file's doc)");
        return;
    }
    let Some(py) = python() else {
        eprintln!("skipped: no Python with cyclonedds (.venv)");
        return;
    };
    let repeats = repeats();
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
    report(
        [
            "no plugin",
            "ROS 2, live subscriber",
            "ROS 2, subscriber killed",
        ],
        &times,
    );
}
