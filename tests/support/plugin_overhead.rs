//! What the adapter benches that measure a peer's cost to the solver share
//! (adapters/isph-iox2/benches/stalled_consumer.rs,
//! adapters/isph-ros2/benches/vanished_subscriber.rs): the dam break
//! (`cases/dam_break_2d.toml`, d0 = 0.01) coupled every 5 ms to 0.3 s, the time spent
//! outside the solver's phases, and the table of medians.

use isph_case::PluginSpec;
use isph_component::{Component, PluginFactory};
use std::path::Path;
use std::time::Instant;

/// The coupling steps of a run: 0.3 s in 5 ms steps.
const STEPS: f64 = 60.0;

/// The dam break with `plugin` (if any) as its only plugin, initialized.
pub fn dam_break(plugin: Option<PluginSpec>, factory: &dyn PluginFactory) -> Component {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sets = ["time.end=0.3".to_string()];
    let mut case = isph_case::load_file(&root.join("cases/dam_break_2d.toml"), &sets).unwrap();
    case.case.plugins.clear();
    case.case.plugins.extend(plugin);
    let mut c = Component::from_case_with(case, None, &[factory]).unwrap();
    c.initialize().unwrap();
    c
}

/// Step `c` to 0.3 s in 5 ms coupling steps: (wall seconds, of which outside the
/// solver's phases: the plugins and the component around them).
pub fn run(mut c: Component) -> (f64, f64) {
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

/// Print the medians of `times` (from [`run`]) under `labels`, the first the run
/// without the plugin. Host speed drifts by tens of percent between runs, so what a
/// peer can cost is read outside the solver's phases and compared to the solver time.
pub fn report(labels: [&str; 3], times: &[Vec<(f64, f64)>; 3]) {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let wall: Vec<f64> = times
        .iter()
        .map(|v| median(v.iter().map(|x| x.0).collect()))
        .collect();
    let out: Vec<f64> = times
        .iter()
        .map(|v| median(v.iter().map(|x| x.1).collect()))
        .collect();
    let solver0 = wall[0] - out[0];
    println!(
        "dam break d0 = 0.01 to 0.3 s, {STEPS} coupling steps, median of {}:",
        times[0].len()
    );
    for (k, what) in labels.iter().enumerate() {
        println!(
            "  {what:28} wall {:7.3} s, outside the solver {:7.2} ms a coupling step: \
             {:+.2} % of the solver's time against no plugin",
            wall[k],
            1e3 * out[k] / STEPS,
            100.0 * (out[k] - out[0]) / solver0
        );
    }
}

/// The repeat count from the bench's arguments (default 3).
pub fn repeats() -> usize {
    std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3)
}
