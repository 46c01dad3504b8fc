//! Does an iceoryx2 consumer that stops reading slow the solver? The dam break
//! (`cases/dam_break_2d.toml`, d0 = 0.01, coupled every 5 ms to 0.3 s) stepped three
//! ways, interleaved and repeated: without the plugin, with it and no consumer, and
//! with a consumer that takes the first step and then never reads again (its buffers
//! fill; the publishers overwrite the oldest samples). Prints the wall times and the
//! ratios to the run without the plugin; the goal is at most 1.05.
//!
//! `cargo bench -p isph-iox2 --bench stalled_consumer [-- REPEATS]`

use isph_case::{Iceoryx2Settings, PluginSpec};
use isph_component::Component;
use isph_iox2::{Consumer, Iox2Factory};
use std::path::Path;
use std::time::{Duration, Instant};

fn component(prefix: Option<&str>) -> Component {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sets = ["time.end=0.3".to_string()];
    let mut case = isph_case::load_file(&root.join("cases/dam_break_2d.toml"), &sets).unwrap();
    case.case.plugins.clear();
    if let Some(p) = prefix {
        case.case
            .plugins
            .push(PluginSpec::Iceoryx2(Iceoryx2Settings {
                prefix: Some(p.into()),
                ..Default::default()
            }));
    }
    let mut c = Component::from_case_with(case, None, &[&Iox2Factory]).unwrap();
    c.initialize().unwrap();
    c
}

/// Wall seconds to step `c` to 0.3 s in 5 ms coupling steps.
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
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let mut times: [Vec<(f64, f64)>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for r in 0..repeats {
        times[0].push(run(component(None)));
        let prefix = format!("isph/bench-free-{}-{r}", std::process::id());
        times[1].push(run(component(Some(&prefix))));
        let prefix = format!("isph/bench-stalled-{}-{r}", std::process::id());
        let c = component(Some(&prefix));
        let mut consumer = Consumer::connect(&prefix, true, Duration::from_secs(10)).unwrap();
        // Take the state after initialization, then stop reading.
        consumer.next_step(Duration::from_secs(10)).unwrap();
        times[2].push(run(c));
        drop(consumer);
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
        ("iceoryx2, no consumer", 1),
        ("iceoryx2, stalled consumer", 2),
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
