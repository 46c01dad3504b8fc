//! `examples/c_plugin_rigid_body`: a spring-mounted plate integrated in a C plugin,
//! loaded from the case into the component, moves exactly as the same coupling done
//! through the Rust plugin API.

use isph_component::{Component, Inputs, Metadata, Outputs, ParticleView, Plugin, PluginError};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::rc::Rc;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The same model and arithmetic as plate.c.
struct SpringPlate {
    body: usize,
    mass: f64,
    stiffness: f64,
    damping: f64,
    x0: Option<f64>,
    v: f64,
}

impl Plugin for SpringPlate {
    fn name(&self) -> &str {
        "rust_spring_plate"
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
        let x0 = *self.x0.get_or_insert(m.position[0]);
        let fx = out.loads[self.body].force[0];
        let x = m.position[0];
        let a = (fx - self.stiffness * (x - x0) - self.damping * self.v) / self.mass;
        self.v += h * a;
        m.velocity[0] = self.v;
        inputs.set_body_motion(self.body, m);
        Ok(())
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        _: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        Ok(())
    }
}

/// Records the plate's position and force after every step.
struct Recorder(usize, Rc<RefCell<Vec<(f64, f64)>>>);
impl Plugin for Recorder {
    fn name(&self) -> &str {
        "recorder"
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.1
            .borrow_mut()
            .push((out.poses[self.0].position[0], out.loads[self.0].force[0]));
        Ok(())
    }
}

fn run(mut c: Component, extra: Option<Box<dyn Plugin>>) -> Vec<(f64, f64)> {
    let b = c.body_index("plate").unwrap();
    let rec = Rc::new(RefCell::new(Vec::new()));
    if let Some(p) = extra {
        c.add_plugin(p).unwrap();
    }
    c.add_plugin(Box::new(Recorder(b, rec.clone()))).unwrap();
    c.initialize().unwrap();
    for _ in 0..40 {
        c.do_step(c.time(), 0.005).unwrap();
    }
    c.terminate().unwrap();
    let v = rec.borrow().clone();
    v
}

#[test]
fn c_plugin_matches_rust_coupling() {
    if Command::new("gcc").arg("--version").output().is_err() {
        assert!(std::env::var_os("CI").is_none(), "gcc is required under CI");
        eprintln!("SKIPPED: gcc is not installed");
        return;
    }
    let root = root();
    let tmp = std::env::temp_dir().join(format!("isph-c-plugin-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let so = tmp.join("libplate.so");
    let out = Command::new("gcc")
        .args([
            "-std=c11", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", "-I",
        ])
        .arg(root.join("include"))
        .arg(root.join("examples/c_plugin_rigid_body/plate.c"))
        .arg("-o")
        .arg(&so)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let case = root.join("examples/c_plugin_rigid_body/case.toml");
    let c_run =
        Component::from_file(&case, &[format!("plugins.0.path=\"{}\"", so.display())]).unwrap();
    assert_eq!(c_run.plugin_names(), ["spring_plate"]);
    let c_traj = run(c_run, None);
    // The same case without the C plugin, coupled through the Rust API.
    let text = std::fs::read_to_string(&case).unwrap();
    let text = &text[..text.find("[[plugins]]").unwrap()];
    let r = Component::from_toml(text, &[]).unwrap();
    let b = r.body_index("plate").unwrap();
    let plugin = SpringPlate {
        body: b,
        mass: 20.0,
        stiffness: 2000.0,
        damping: 40.0,
        x0: None,
        v: 0.0,
    };
    let r_traj = run(r, Some(Box::new(plugin)));
    assert_eq!(c_traj, r_traj, "C plugin and Rust coupling differ");
    // The surge reaches the plate and pushes it downstream.
    let (x_end, f_max) = (
        c_traj.last().unwrap().0,
        c_traj.iter().map(|p| p.1).fold(0.0, f64::max),
    );
    eprintln!("plate moved to x = {x_end:.6} m (from 0.38), peak force {f_max:.1} N/m");
    assert!(f_max > 10.0, "no load on the plate: {f_max}");
    assert!(x_end > 0.38 + 1e-4, "plate did not move: {x_end}");
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn missing_or_bad_plugin_library_is_a_clear_error() {
    let case = root().join("examples/c_plugin_rigid_body/case.toml");
    let e = Component::from_file(&case, &["plugins.0.path=\"/nonexistent/libx.so\"".into()])
        .err()
        .expect("must fail")
        .to_string();
    assert!(
        e.contains("spring_plate") && e.contains("cannot load"),
        "{e}"
    );
}
