//! The solver's parameters a case builds: the scheme and its defaults, the time
//! stepping, the PPE settings, and their range checks.

use super::*;

#[test]
fn surface_criterion_is_chosen_by_name() {
    let c = load_str(HYDRO, &["free_surface.criterion=neighbour_count".into()]).unwrap();
    let s = c.build::<2>().unwrap();
    assert_eq!(
        s.params.surface_criterion,
        isph_core::SurfaceCriterion::NeighbourCount { threshold: 28 }
    );
    let c = load_str(
        HYDRO,
        &[
            "free_surface.criterion=density".into(),
            "free_surface.density_ratio=0.9".into(),
        ],
    )
    .unwrap();
    let s = c.build::<2>().unwrap();
    assert_eq!(
        s.params.surface_criterion,
        isph_core::SurfaceCriterion::Density { ratio: 0.9 }
    );
    let e = load_str(HYDRO, &["free_surface.criterion=magic".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("magic") || e.contains("unknown variant"), "{e}");
}

/// Every shipped case runs the shipped scheme at CFL steps, with no scheme key in it
/// (ARCHITECTURE.md, "The scheme").
#[test]
fn every_shipped_case_runs_the_shipped_scheme_at_cfl_steps() {
    for src in SHIPPED {
        let c = load_str(src, &[]).unwrap();
        assert_eq!(c.scheme, SchemeKind::Isph, "{}", c.name);
        assert!(!src.contains("scheme ="), "{}: a scheme key", c.name);
        let p = if c.dimension == 2 {
            let p = c.build::<2>().unwrap().params;
            (p.scheme, p.time_stepping, p.surface_criterion)
        } else {
            let p = c.build::<3>().unwrap().params;
            (p.scheme, p.time_stepping, p.surface_criterion)
        };
        assert_eq!(
            p.0,
            isph_core::Scheme::isph(crate::defaults::MEMORY_FADE),
            "{}",
            c.name
        );
        assert!(
            matches!(p.1, isph_core::TimeStepping::Cfl { cfl, .. } if cfl == crate::defaults::CFL),
            "{}: {:?}",
            c.name,
            p.1
        );
        assert_eq!(
            p.2,
            isph_core::SurfaceCriterion::Density { ratio: 0.95 },
            "{}",
            c.name
        );
    }
}

/// The paper's scheme is one key, with its own defaults: fixed steps of 1e-4 s and the
/// neighbour-count surface test.
#[test]
fn the_papers_scheme_is_one_key() {
    let src = HYDRO
        .replace("dt = 1.0e-3", "")
        .replace("criterion = \"density\"", "");
    let c = load_str(&src, &["scheme=asai2012".into()]).unwrap();
    let p = c.build::<2>().unwrap().params;
    assert_eq!(p.scheme, isph_core::Scheme::ASAI_2012);
    assert_eq!(p.time_stepping, isph_core::TimeStepping::Fixed { dt: 1e-4 });
    assert_eq!(
        p.surface_criterion,
        isph_core::SurfaceCriterion::NeighbourCount { threshold: 28 }
    );
    // The shipped scheme's defaults, on the same text.
    let p = load_str(&src, &[]).unwrap().build::<2>().unwrap().params;
    assert_eq!(
        p.time_stepping,
        isph_core::TimeStepping::Cfl {
            cfl: crate::defaults::CFL,
            dt_max: 1e-3
        }
    );
    let e = load_str(HYDRO, &["scheme=sph".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("sph") && e.contains("unknown variant"), "{e}");
}

#[test]
fn memory_fade_applies_to_the_shipped_scheme_only_and_is_checked() {
    let c = load_str(HYDRO, &["ppe.memory_fade=0".into()]).unwrap();
    assert_eq!(
        c.build::<2>().unwrap().params.scheme,
        isph_core::Scheme::isph(0.0)
    );
    let e = load_str(HYDRO, &["ppe.memory_fade=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ppe.memory_fade") && e.contains("non-negative"),
        "{e}"
    );
    let e = load_str(
        HYDRO,
        &["scheme=asai2012".into(), "ppe.memory_fade=0.1".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ppe.memory_fade") && e.contains("isph"), "{e}");
}

#[test]
fn courant_numbers_are_bounded_and_only_with_cfl_steps() {
    let c = load_str(HYDRO, &["time.cfl=0.5".into()]).unwrap();
    assert!(matches!(
        c.build::<2>().unwrap().params.time_stepping,
        isph_core::TimeStepping::Cfl { cfl, .. } if cfl == 0.5
    ));
    let e = load_str(HYDRO, &["time.cfl=0.6".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("time.cfl") && e.contains("0.5"), "{e}");
    let e = load_str(
        HYDRO,
        &["time.stepping=fixed".into(), "time.cfl=0.2".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("time.cfl") && e.contains("CFL steps"), "{e}");
    let c = load_str(HYDRO, &["time.stepping=fixed".into()]).unwrap();
    assert_eq!(
        c.build::<2>().unwrap().params.time_stepping,
        isph_core::TimeStepping::Fixed { dt: 1e-3 }
    );
}

/// The solver's parameter ranges are checked once, by `isph_core::Params::validate`;
/// the case names the key (and its line) that set the value.
#[test]
fn parameter_ranges_are_reported_by_their_keys() {
    for (key, bad) in [
        ("particles.d0", "0"),
        ("constants.rho0", "-1"),
        ("constants.nu", "-1e-6"),
        ("ppe.alpha", "-0.1"),
        ("ppe.tolerance", "1"),
        ("ppe.alpha_tolerance", "0"),
        ("ppe.divergence_error", "-1"),
        ("ppe.max_iterations", "0"),
        ("time.dt", "0"),
        ("time.cfl", "0"),
        ("free_surface.density_ratio", "1.5"),
        ("limits.max_speed", "0"),
        ("limits.energy_factor", "-2"),
    ] {
        let e = load_str(HYDRO, &[format!("{key}={bad}")])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("`{key}`")) && e.contains("line"),
            "{key}={bad}: {e}"
        );
    }
    let e = load_str(
        HYDRO,
        &[
            "free_surface.criterion=\"neighbour_count\"".into(),
            "free_surface.threshold=0".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`free_surface.threshold`"), "{e}");
    let e = load_str(
        HYDRO,
        &[
            "turbulence.model=\"smagorinsky\"".into(),
            "turbulence.cs=0".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`turbulence.cs`"), "{e}");
}

#[test]
fn cg_tolerances_default_by_scheme_and_are_checked() {
    let c = load_str(HYDRO, &[]).unwrap();
    assert_eq!(c.ppe.alpha_tolerance, 1e-3);
    let p = c.build::<2>().unwrap().params;
    assert_eq!(p.cg.alpha_tolerance, 1e-3);
    // The increment's tolerance, and the paper's whole-pressure solve's.
    assert_eq!(p.cg.tolerance, 1e-6);
    let paper = load_str(HYDRO, &["scheme=\"asai2012\"".into()]).unwrap();
    assert_eq!(paper.build::<2>().unwrap().params.cg.tolerance, 1e-9);
    let set = load_str(HYDRO, &["ppe.tolerance=1e-8".into()]).unwrap();
    assert_eq!(set.build::<2>().unwrap().params.cg.tolerance, 1e-8);
    assert!(load_str(HYDRO, &["ppe.tolerance=2".into()])
        .unwrap_err()
        .to_string()
        .contains("ppe.tolerance"));
    for bad in ["0", "1", "-1e-3", "nan"] {
        let e = load_str(HYDRO, &[format!("ppe.alpha_tolerance={bad}")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("ppe.alpha_tolerance"), "{bad}: {e}");
    }
}

#[test]
fn a_time_grid_is_positive_and_whole_steps_with_fixed_steps() {
    assert_eq!(
        load_str(HYDRO, &["time.grid=0.01".into()]).unwrap().grid(),
        0.01
    );
    assert_eq!(load_str(HYDRO, &[]).unwrap().grid(), 1e-3);
    for (bad, why) in [
        ("time.grid=0", "time.grid"),
        ("time.grid=1e-9", "time.dt / 1000"),
        ("time.grid=inf", "finite"),
    ] {
        let e = load_str(HYDRO, &[bad.into()]).unwrap_err().to_string();
        assert!(e.contains("time.grid") && e.contains(why), "{bad}: {e}");
    }
    let fixed = |g: &str| {
        load_str(
            HYDRO,
            &[
                "time.stepping=\"fixed\"".into(),
                "time.dt=1e-3".into(),
                format!("time.grid={g}"),
            ],
        )
    };
    assert!(fixed("0.005").is_ok());
    let e = fixed("0.0015").unwrap_err().to_string();
    assert!(e.contains("whole number of steps"), "{e}");
}
