//! Two-way coupling across processes: the consumer of examples/iceoryx2_rigid_body
//! integrates a spring-mounted plate from the force `isph-iox2 --lockstep` publishes and
//! sends the plate's motion back before every step. Its trajectory must equal, bit for
//! bit, the same plate coupled in-process through the plugin API.

mod common;
use common::*;
use isph_component::{Component, Inputs, Metadata, Outputs, ParticleView, Plugin, PluginError};
use isph_iox2::{BodyCommandV1, Consumer};
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Duration;

#[path = "../../../examples/iceoryx2_rigid_body/plate.rs"]
mod plate;
use plate::SpringPlate;

const CASE: &str = "examples/iceoryx2_rigid_body/case.toml";
const SETS: [&str; 2] = ["particles.d0=0.02", "time.end=0.3"];
const DT: f64 = 0.005;

/// (t, x, fx) of the plate after each coupling step, t = 0 first.
type Trajectory = Vec<(f64, f64, f64)>;

/// The plate as an in-process plugin, recording what it sees.
struct InProcess {
    body: usize,
    plate: SpringPlate,
    rec: Rc<RefCell<Trajectory>>,
}

impl Plugin for InProcess {
    fn name(&self) -> &str {
        "in_process_plate"
    }
    fn initialize(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.rec.borrow_mut().push((
            out.time,
            out.poses[self.body].position[0],
            out.mean_loads[self.body].force[0],
        ));
        Ok(())
    }
    fn before_step(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        _t: f64,
        h: f64,
        inputs: &mut Inputs<'_>,
    ) -> Result<(), PluginError> {
        let mut m = out.poses[self.body];
        m.velocity[0] = self
            .plate
            .advance(m.position[0], out.mean_loads[self.body].force[0], h);
        inputs.set_body_motion(self.body, m);
        Ok(())
    }
    fn after_step(
        &mut self,
        m: &Metadata,
        out: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.initialize(m, out, p)
    }
}

fn in_process() -> Trajectory {
    let sets: Vec<String> = SETS.iter().map(|s| s.to_string()).collect();
    let mut case = isph_case::load_file(&root().join(CASE), &sets).unwrap();
    case.case.plugins.clear(); // the iceoryx2 entry: not needed in-process
    let mut c = Component::from_case(case, None).unwrap();
    let body = c.body_index("plate").unwrap();
    let rec = Rc::new(RefCell::new(Vec::new()));
    c.add_plugin(Box::new(InProcess {
        body,
        plate: SpringPlate::new(20.0, 2000.0, 40.0),
        rec: rec.clone(),
    }))
    .unwrap();
    c.initialize().unwrap();
    let end = c.metadata().end_time;
    let mut k = 1u64;
    while c.time() < end - 1e-12 {
        // The coupling times of isph-iox2 (isph-runner): the multiples of the interval.
        let t = c.time();
        let target = end.min(k as f64 * DT);
        c.do_step(t, target - t).unwrap();
        k += 1;
    }
    c.terminate().unwrap();
    let r = rec.borrow().clone();
    r
}

#[test]
fn spring_plate_over_shared_memory_equals_in_process_coupling() {
    let prefix = prefix("plate");
    let out = out_dir("plate");
    let mut extra = vec!["--lockstep", "--timeout", "60"];
    for s in SETS {
        extra.extend(["--set", s]);
    }
    let ad = adapter(CASE, &prefix, &out, &extra);
    let mut consumer = Consumer::connect(&prefix, false, Duration::from_secs(30)).unwrap();
    let body = 3u32; // tank.bottom, tank.left, tank.right, plate
    let mut plate = SpringPlate::new(20.0, 2000.0, 40.0);
    let mut got: Trajectory = Vec::new();
    let n = (0.3 / DT).round() as u64;
    loop {
        let s = consumer
            .next_step(Duration::from_secs(60))
            .unwrap()
            .expect("a step within 60 s");
        let l = s.loads[body as usize];
        got.push((s.header.time, l.reference[0], l.force[0]));
        if s.header.step == n {
            break;
        }
        let h = (s.header.step + 1) as f64 * DT - s.header.time;
        let v = plate.advance(l.reference[0], l.force[0], h);
        let mut m = BodyCommandV1 {
            position: l.reference,
            orientation: l.orientation,
            ..Default::default()
        };
        m.velocity[0] = v;
        consumer.send(s.header.step, &[(body, m)]).unwrap();
    }
    let ao = wait_with_output(ad, 300, "isph-iox2");
    assert!(
        ao.status.success(),
        "isph-iox2 failed: {}",
        String::from_utf8_lossy(&ao.stderr)
    );
    let reference = in_process();
    assert_eq!(got.len(), reference.len(), "one sample per coupling step");
    for (a, b) in got.iter().zip(&reference) {
        assert_eq!(
            a, b,
            "shared-memory coupling differs from in-process at t = {}",
            b.0
        );
    }
    let x0 = got[0].1;
    let (xmax, fmax) = got
        .iter()
        .fold((f64::MIN, f64::MIN), |(x, f), r| (x.max(r.1), f.max(r.2)));
    println!(
        "plate: x0 = {x0:.5} m, max x = {xmax:.5} m, final x = {:.5} m, peak Fx = {fmax:.1} N/m over {} steps",
        got.last().unwrap().1,
        got.len() - 1
    );
    assert!(
        xmax - x0 > 1e-3,
        "the surge must push the plate (moved {} m)",
        xmax - x0
    );
}
