//! Does an iceoryx2 consumer that stops reading slow the solver? The dam break
//! (`cases/dam_break_2d.toml`, d0 = 0.01, coupled every 5 ms to 0.3 s) stepped three
//! ways, interleaved and repeated: without the plugin, with it and no consumer, and
//! with a consumer that takes the first step and then never reads again (its buffers
//! fill; the publishers overwrite the oldest samples). Prints the time spent outside the
//! solver's phases against the solver's own; the goal is at most 5 %.
//!
//! `cargo bench -p isph-iox2 --bench stalled_consumer [-- REPEATS]`

#[path = "../../../tests/support/plugin_overhead.rs"]
mod plugin_overhead;

use isph_case::{Iceoryx2Settings, PluginSpec};
use isph_component::Component;
use isph_iox2::{Consumer, Iox2Factory};
use plugin_overhead::{dam_break, repeats, report, run};
use std::time::Duration;

fn component(prefix: Option<&str>) -> Component {
    let plugin = prefix.map(|p| {
        PluginSpec::Iceoryx2(Iceoryx2Settings {
            prefix: Some(p.into()),
            ..Default::default()
        })
    });
    dam_break(plugin, &Iox2Factory)
}

fn main() {
    let repeats = repeats();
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
    report(
        [
            "no plugin",
            "iceoryx2, no consumer",
            "iceoryx2, stalled consumer",
        ],
        &times,
    );
}
