//! The FMU imported with the Rust `fmi` crate: instantiated twice in one process and
//! stepped; its outputs equal the component's, bit for bit.

mod common;
use common::*;
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
use fmi::traits::FmiImport;
use isph_component::Component;

#[test]
fn fmi_crate_imports_and_steps_two_instances() {
    let fmu = bundle("cases/dam_break_2d.toml", "import_dam");
    let imp: Fmi3Import = fmi::import::from_path(&fmu).unwrap();
    let md = imp.model_description();
    let vr = |name: &str| {
        md.model_variables
            .iter_abstract()
            .find(|v| v.name() == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference()
    };
    let (d0, p_corner, fx) = (vr("d0"), vr("probe.p_corner"), vr("body.tank.right.fx"));
    let mut insts: Vec<_> = ["a", "b"]
        .iter()
        .map(|n| {
            let mut c = imp
                .instantiate_cs(n, false, false, false, false, &[])
                .unwrap();
            c.set_float64(&[d0], &[0.04]).unwrap();
            c.enter_initialization_mode(None, 0.0, None).unwrap();
            c.exit_initialization_mode().unwrap();
            c
        })
        .collect();
    // The component itself, for reference.
    let mut comp = Component::from_file(
        &root().join("cases/dam_break_2d.toml"),
        &["particles.d0=0.04".into()],
    )
    .unwrap();
    comp.initialize().unwrap();
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    let h = 0.02;
    for k in 0..20 {
        let t = k as f64 * h;
        for c in insts.iter_mut() {
            c.do_step(t, h, true, &mut ev, &mut term, &mut early, &mut last)
                .unwrap();
        }
        comp.do_step(comp.time(), h).unwrap();
        assert!((last - (t + h)).abs() < 1e-12);
    }
    let want = [
        comp.probe("p_corner").unwrap(),
        comp.outputs().mean_loads[comp.body_index("tank.right").unwrap()].force[0],
    ];
    for c in insts.iter_mut() {
        let mut got = [0.0; 2];
        c.get_float64(&[p_corner, fx], &mut got).unwrap();
        assert_eq!(got, want, "FMU outputs equal the component's");
    }
    println!(
        "fmi crate: 2 instances × 20 steps to 0.4 s, p_corner = {} Pa, right wall fx = {} N/m",
        want[0], want[1]
    );
    assert!(
        want[1] > 0.0,
        "the surge has reached the right wall by 0.4 s at d0 = 0.04"
    );
}
