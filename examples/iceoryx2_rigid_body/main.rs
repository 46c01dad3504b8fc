//! Two-way coupling over iceoryx2: this process integrates a spring-mounted plate from
//! the hydrodynamic force the solver publishes and sends its motion back, in lockstep.
//!
//! ```sh
//! cargo build --release -p isph-iox2 --bin isph-iox2 --example iceoryx2_rigid_body
//! target/release/isph-iox2 run examples/iceoryx2_rigid_body/case.toml --lockstep &
//! target/release/examples/iceoryx2_rigid_body --prefix isph/spring_plate_2d --csv plate.csv
//! ```
//!
//! Prints one line per coupling step; `--csv` writes t, x, v, fx.

mod plate;

use anyhow::{bail, Context, Result};
use isph_iox2::{BodyCommandV1, Consumer};
use plate::SpringPlate;
use std::io::Write;
use std::time::Duration;

fn main() -> Result<()> {
    let mut prefix = "isph/spring_plate_2d".to_string();
    let mut csv: Option<String> = None;
    let mut body = 3u32; // tank.bottom, tank.left, tank.right, then the plate
    let mut dt = 0.005; // the case's coupling step (output.probe_interval)
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--prefix" => prefix = args.next().context("--prefix needs a value")?,
            "--csv" => csv = Some(args.next().context("--csv needs a path")?),
            "--body" => body = args.next().context("--body needs an index")?.parse()?,
            "--dt" => dt = args.next().context("--dt needs seconds")?.parse()?,
            other => bail!("unknown argument `{other}` (--prefix P, --csv FILE, --body I, --dt S)"),
        }
    }
    let mut c = Consumer::connect(&prefix, false, Duration::from_secs(30))?;
    let mut out = match &csv {
        Some(p) => {
            let mut f = std::fs::File::create(p).with_context(|| format!("cannot create {p}"))?;
            writeln!(f, "t,x,v,fx")?;
            Some(f)
        }
        None => None,
    };
    let mut plate = SpringPlate::new(20.0, 2000.0, 40.0);
    // Until the run ends: no step for 5 s.
    while let Some(s) = c.next_step(Duration::from_secs(5))? {
        let l = s
            .loads
            .get(body as usize)
            .with_context(|| format!("the case has {} bodies, no body {body}", s.loads.len()))?;
        let (x, fx) = (l.reference[0], l.force[0]);
        if let Some(f) = &mut out {
            writeln!(f, "{:e},{:e},{:e},{:e}", s.header.time, x, plate.v, fx)?;
        }
        println!(
            "step {:4} t = {:.4} s  x = {:.5} m  v = {:+.4} m/s  Fx = {:8.2} N/m",
            s.header.step, s.header.time, x, plate.v, fx
        );
        // The adapter couples at the multiples of dt: the coming step ends at (k + 1) dt.
        let h = (s.header.step + 1) as f64 * dt - s.header.time;
        let v = plate.advance(x, fx, h);
        let mut m = BodyCommandV1 {
            position: l.reference,
            orientation: l.orientation,
            ..Default::default()
        };
        m.velocity[0] = v;
        c.send(s.header.step, &[(body, m)])?;
    }
    Ok(())
}
