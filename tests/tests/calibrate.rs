//! `isph calibrate` (the hydrostatic preanalysis, Asai 2012 Sec. 4) at d0 = 0.02 m for
//! 0.5 s, α ∈ {0, 0.15}: the output files, the hydrostatic pressure of the stable α, and
//! the paper's claim that the density-invariance term holds the wall density. On the
//! paper's scheme (`ASAI2012`), for which the paper made the preanalysis.

use isph_runner::calibrate::{calibrate, CalibrateOptions};
use isph_tests::{case, scratch, ASAI2012};

#[test]
fn calibrate_still_tank_coarse() {
    let mut overrides = vec!["particles.d0=0.02"];
    overrides.extend_from_slice(&ASAI2012);
    let c = case("hydrostatic_2d.toml", &overrides);
    let o = CalibrateOptions {
        alphas: vec![0.0, 0.15],
        t_end: 0.5,
        parallel: 2,
        ..Default::default()
    };
    let cal = calibrate(&c.case, &o, &|r| {
        eprintln!("alpha {}: {:?}", r.alpha, r.error)
    })
    .unwrap();
    eprint!("{}", cal.table());
    let dir = scratch("calibrate");
    cal.write(&dir).unwrap();
    for f in [
        "calibrate.csv",
        "histories.csv",
        "calibrate.txt",
        "alpha.toml",
        "calibrate.png",
        "calibrate_scores.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} not written");
    }
    // ρ0 g (H − d0/2) for the 0.4 m deep block.
    assert!((cal.p_exact - 1000.0 * 9.81 * 0.39).abs() < 1e-9);
    let (a0, a15) = (&cal.runs[0], &cal.runs[1]);
    assert_eq!((a0.alpha, a15.alpha), (0.0, 0.15));
    assert!(a15.error.is_none() && a15.lost == 0, "{a15:?}");
    assert!(
        a15.p_error_percent.abs() < 2.0,
        "alpha 0.15: p_A error {:.2} %",
        a15.p_error_percent
    );
    assert!(a15.stable);
    assert!(
        a15.wall_density_error_percent < a0.wall_density_error_percent,
        "wall density error: alpha 0.15 {:.3} %, alpha 0 {:.3} %",
        a15.wall_density_error_percent,
        a0.wall_density_error_percent
    );
    let snippet = std::fs::read_to_string(dir.join("alpha.toml")).unwrap();
    let best = cal.best().expect("a stable alpha");
    let parsed: toml::Value = toml::from_str(&snippet).unwrap();
    assert_eq!(
        parsed["ppe"]["alpha"].as_float(),
        Some(cal.runs[best].alpha)
    );
}
