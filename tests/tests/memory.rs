//! A long run's memory stays flat (issue 33): the coarse still tank stepped for 10 s
//! through the component, its resident set sampled every 0.5 s of simulated time.

use isph_component::Component;
use std::path::Path;

/// This process's resident set (KiB), from /proc/self/status.
fn rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn ten_second_still_tank_keeps_its_memory_flat() {
    if rss_kib().is_none() {
        eprintln!("SKIPPED: no /proc/self/status here");
        return;
    }
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/hydrostatic_2d.toml");
    let sets = ["particles.d0=0.02".to_string(), "time.end=10".to_string()];
    let mut c = Component::from_file(&case, &sets).unwrap();
    c.initialize().unwrap();
    let mut samples = Vec::new();
    for k in 1..=1000 {
        c.do_step(c.time(), 0.01).unwrap();
        if k % 50 == 0 {
            samples.push((c.time(), rss_kib().unwrap()));
        }
    }
    let text: Vec<String> = samples
        .iter()
        .map(|(t, r)| format!("{t:.1} s {r}"))
        .collect();
    eprintln!("resident set (KiB): {}", text.join(", "));
    // Warm-up: the buffers grow in the first steps; from 1 s on nothing may grow.
    let (_, base) = samples[1];
    let peak = samples[1..].iter().map(|s| s.1).max().unwrap();
    assert!(
        peak <= base + 1024,
        "the resident set grew by {} KiB after warm-up ({})",
        peak - base,
        text.join(", ")
    );
}
