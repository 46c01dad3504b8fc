//! Obstacles of any shape: the hydrostatic load on a polygon obstacle (a sloped floor,
//! 2D) and on an STL mesh (a stepped block, 3D) is ρ g times their wetted projections.

use isph_component::Component;
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// The mean load on `body` over the coupling steps after `from` (s) of a still-water run
/// to `end`, with `h` the coupling step.
fn mean_load(case: &str, body: &str, h: f64, from: f64, end: f64) -> [f64; 3] {
    let mut c = Component::from_file(
        &repo().join("cases").join(case),
        &[format!("time.end={end}")],
    )
    .unwrap();
    c.initialize().unwrap();
    let b = c.body_index(body).unwrap();
    let (mut sum, mut n) = ([0.0; 3], 0);
    while c.time() < end - 1e-9 {
        c.do_step(c.time(), h).unwrap();
        if c.time() > from {
            let f = c.outputs().mean_loads[b].force;
            (0..3).for_each(|k| sum[k] += f[k]);
            n += 1;
        }
    }
    sum.map(|s| s / n as f64)
}

/// The sloped floor (cases/sloped_floor_2d.toml, d0 = 0.01 m): a 0.1 m step at x = 0.3
/// m, then a slope of 3/7 to 0.4 m at the right wall, under H = 0.5 m.
#[test]
fn hydrostatic_load_on_a_polygon_obstacle_is_rho_g_times_its_projections() {
    let f = mean_load("sloped_floor_2d.toml", "slope", 0.01, 0.2, 0.5);
    let (rg, h) = (1000.0 * 9.81, 0.5);
    // Onto the vertical: the step and the slope from y = 0 to 0.4.
    let fx = rg * (0.4 * h - 0.4 * 0.4 / 2.0);
    // Onto the horizontal: the water above the slope from x = 0.3 to 1.0, downwards.
    let fy = -rg * (0.7 * h - 0.7 * (0.1 + 0.4) / 2.0);
    eprintln!(
        "slope: fx {:.1} N/m vs {fx:.1} ({:+.2} %), fy {:.1} N/m vs {fy:.1} ({:+.2} %)",
        f[0],
        100.0 * (f[0] / fx - 1.0),
        f[1],
        100.0 * (f[1] / fy - 1.0)
    );
    assert!((f[0] / fx - 1.0).abs() < 0.02, "fx {} vs {fx}", f[0]);
    assert!((f[1] / fy - 1.0).abs() < 0.02, "fy {} vs {fy}", f[1]);
}

/// The stepped block of cases/meshes/step_block.stl (d0 = 0.025 m) on the floor under
/// H = 0.3 m: downwards ρ g times the water above its two top faces (0.01 m² each, at
/// 0.1 and 0.2 m), and no horizontal force.
#[test]
fn hydrostatic_load_on_an_stl_obstacle_is_rho_g_times_its_projection() {
    let f = mean_load("stl_obstacle_3d.toml", "block", 0.01, 0.1, 0.3);
    let (rg, h) = (1000.0 * 9.81, 0.3);
    let fz = -rg * ((h - 0.1) + (h - 0.2)) * 0.01;
    eprintln!(
        "block: f = ({:.3}, {:.3}, {:.3}) N vs (0, 0, {fz:.3}) ({:+.2} %)",
        f[0],
        f[1],
        f[2],
        100.0 * (f[2] / fz - 1.0)
    );
    assert!((f[2] / fz - 1.0).abs() < 0.02, "fz {} vs {fz}", f[2]);
    assert!(
        f[0].abs() < 0.02 * fz.abs() && f[1].abs() < 0.02 * fz.abs(),
        "{f:?}"
    );
}

/// A box piercing the free surface, fixed with 5 cm of its 0.1 m below the still level
/// (examples/python_mujoco/floating_box.toml, d0 = 0.01 m): the water under it wets its
/// underside, which carries the buoyancy ρ g w d = 98.1 N/m (Archimedes).
#[test]
fn a_surface_piercing_box_carries_the_archimedes_buoyancy() {
    let path = repo().join("examples/python_mujoco/floating_box.toml");
    let set = [
        "time.end=0.6",
        "obstacles.0.min=[0.4, 0.35]",
        "obstacles.0.max=[0.6, 0.45]",
        "obstacles.0.movable=false",
    ]
    .map(String::from);
    let mut c = Component::from_file(&path, &set).unwrap();
    c.initialize().unwrap();
    let b = c.body_index("box").unwrap();
    let (mut fy, mut n) = (0.0, 0);
    while c.time() < 0.6 - 1e-9 {
        c.do_step(c.time(), 0.01).unwrap();
        if c.time() > 0.3 {
            fy += c.outputs().mean_loads[b].force[1];
            n += 1;
        }
    }
    let fy = fy / n as f64;
    let exact = 1000.0 * 9.81 * 0.2 * 0.05;
    eprintln!(
        "buoyancy {fy:.2} N/m against {exact:.2} ({:+.2} %)",
        100.0 * (fy / exact - 1.0)
    );
    assert!((fy / exact - 1.0).abs() < 0.02, "{fy} N/m against {exact}");
}
