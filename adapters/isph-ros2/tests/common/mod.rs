//! Helpers of the ROS 2 adapter tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// True only inside a private network namespace whose one interface is `lo`, up, with
/// multicast on and 224.0.0.0/4 routed to it (what .ci/run sets up with `unshare -n`).
/// DDS discovery multicasts on every interface: a DDS test anywhere else could leak
/// traffic, so it must skip. `/proc/net/dev` is per namespace (unlike /sys/class/net).
pub fn in_loopback_namespace() -> bool {
    let Ok(dev) = std::fs::read_to_string("/proc/net/dev") else {
        return false;
    };
    let ifaces: Vec<&str> = dev
        .lines()
        .skip(2)
        .filter_map(|l| l.split(':').next())
        .map(str::trim)
        .collect();
    if ifaces != ["lo"] {
        return false;
    }
    let out = |args: &[&str]| {
        Command::new("ip")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).to_string())
            .unwrap_or_default()
    };
    let link = out(&["link", "show", "lo"]);
    let route = out(&["route", "show", "224.0.0.0/4"]);
    link.contains("MULTICAST") && link.contains("UP") && route.contains("dev lo")
}

/// Skip (return false with a message) outside the loopback-only namespace.
pub fn dds_allowed(test: &str) -> bool {
    if in_loopback_namespace() {
        return true;
    }
    eprintln!(
        "SKIPPED {test}: DDS tests run only inside a network namespace with only `lo` \
         (unshare -n; ip link set lo up; ip link set lo multicast on; \
         ip route add 224.0.0.0/4 dev lo), as .ci/run does"
    );
    false
}

#[path = "../../../../tests/support/peer_python.rs"]
mod peer_python;

/// The Python with the PyPI `cyclonedds` package (see `peer_python::python_with`).
pub fn python() -> Option<PathBuf> {
    peer_python::python_with(&root(), "cyclonedds")
}
