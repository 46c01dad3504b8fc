use super::*;

const HYDRO: &str = include_str!("../../../cases/hydrostatic_2d.toml");

#[test]
fn shipped_cases_load_and_build() {
    for (src, dim) in [
        (HYDRO, 2),
        (include_str!("../../../cases/dam_break_2d.toml"), 2),
        (include_str!("../../../cases/hydrostatic_3d.toml"), 3),
        (include_str!("../../../cases/bench_dam_break_2d.toml"), 2),
        (include_str!("../../../cases/spheric_test2.toml"), 3),
    ] {
        let c = load_str(src, &[]).expect("shipped case is valid");
        assert_eq!(c.dimension as usize, dim);
        if dim == 2 {
            let s = c.build::<2>().unwrap();
            assert!(s.particles.n_fluid() > 0 && s.particles.n_wall() > 0);
        } else {
            let s = c.build::<3>().unwrap();
            assert!(s.particles.n_fluid() > 0);
        }
    }
}

#[test]
fn hydrostatic_counts() {
    let c = load_str(HYDRO, &[]).unwrap();
    let s = c.build::<2>().unwrap();
    // 0.8 × 0.4 m at d0 = 0.01: 80 × 40 fluid particles.
    assert_eq!(s.particles.n_fluid(), 3200);
    // Open tank: (80 + 8) × 4 floor + 2 × 4 × 60 side walls.
    assert_eq!(s.particles.n_wall(), 88 * 4 + 2 * 4 * 60);
    assert_eq!(s.probes.len(), 2);
    assert_eq!(s.bodies[0].name, "tank");
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let src = HYDRO.replace("wall_layers = 4", "wall_layers = 4\nspacing = 2");
    let e = load_str(&src, &[]).unwrap_err().to_string();
    assert!(e.contains("spacing"), "{e}");
    assert!(e.contains("line"), "{e}");
}

#[test]
fn negative_spacing_is_rejected_with_key_and_line() {
    let src = HYDRO.replace("d0 = 0.01 ", "d0 = -0.01 ");
    match load_str(&src, &[]).unwrap_err() {
        CaseError::Invalid { key, line, .. } => {
            assert_eq!(key, "particles.d0");
            let expected = src.lines().position(|l| l.starts_with("d0 =")).unwrap() + 1;
            assert_eq!(line, Some(expected));
        }
        e => panic!("unexpected {e}"),
    }
}

#[test]
fn water_outside_tank_is_rejected() {
    let src = HYDRO.replace("max = [0.8, 0.4]", "max = [0.9, 0.4]");
    let e = load_str(&src, &[]).unwrap_err().to_string();
    assert!(
        e.contains("water.0") && e.contains("outside the tank"),
        "{e}"
    );
}

#[test]
fn probe_outside_domain_is_rejected() {
    let e = load_str(HYDRO, &["probes.0.position=[1.5, 0.1]".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("probes.0.position") && e.contains("outside"),
        "{e}"
    );
}

#[test]
fn overrides_apply_and_are_validated() {
    let c = load_str(
        HYDRO,
        &[
            "time.end=0.5".into(),
            "particles.d0=0.02".into(),
            "ppe.alpha=0".into(),
        ],
    )
    .unwrap();
    assert_eq!(c.time.end, 0.5);
    assert_eq!(c.particles.d0, 0.02);
    assert_eq!(c.ppe.alpha, 0.0);
    // A key the schema does not know is rejected.
    let e = load_str(HYDRO, &["time.ende=1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("ende"), "{e}");
    // A key that is absent from the file but in the schema can be set.
    let c = load_str(HYDRO, &["time.cfl=0.2".into()]).unwrap();
    assert_eq!(c.time.cfl, Some(0.2));
    // Malformed override.
    assert!(matches!(
        load_str(HYDRO, &["time.end".into()]),
        Err(CaseError::Override(..))
    ));
}

#[test]
fn not_toml_is_a_parse_error() {
    assert!(matches!(
        load_str("this is = = not toml", &[]),
        Err(CaseError::Parse(_))
    ));
}

#[test]
fn wrong_vector_length_is_named() {
    let src = HYDRO.replace("position = [0.4, 0.005]", "position = [0.4, 0.005, 0.1]");
    let e = load_str(&src, &[]).unwrap_err().to_string();
    assert!(
        e.contains("probes.0.position") && e.contains("2 components"),
        "{e}"
    );
}

#[test]
fn duplicate_probe_names_are_rejected() {
    let src = HYDRO.replace("name = \"level\"", "name = \"p_bottom\"");
    let e = load_str(&src, &[]).unwrap_err().to_string();
    assert!(e.contains("used twice"), "{e}");
}

#[test]
fn memory_estimate_grows_with_particles() {
    let a = estimate_memory_bytes(1000, 2, 1.3);
    let b = estimate_memory_bytes(2000, 2, 1.3);
    assert!(b > a && a > 0);
    assert!(estimate_memory_bytes(1000, 3, 1.3) > a);
}

#[test]
fn surface_criterion_is_chosen_by_name() {
    let c = load_str(HYDRO, &["free_surface.criterion=neighbour_count".into()]).unwrap();
    let s = c.build::<2>().unwrap();
    assert_eq!(
        s.params.surface_criterion,
        isph_core::SurfaceCriterion::NeighbourCount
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

#[test]
fn iceoryx2_plugin_entry_is_typed_and_validated() {
    let ok = format!(
        "{HYDRO}\n[[plugins]]\nkind = \"iceoryx2\"\nprefix = \"lab/tank\"\nlockstep = true\n"
    );
    let c = load_str(&ok, &[]).unwrap();
    match &c.case.plugins[0] {
        PluginSpec::Iceoryx2(s) => {
            assert_eq!(s.prefix.as_deref(), Some("lab/tank"));
            assert!(s.lockstep && s.free_surface);
            assert_eq!(s.timeout, 10.0);
            assert_eq!(s.name, "iceoryx2");
        }
        other => panic!("parsed as {other:?}"),
    }
    let typo = format!("{HYDRO}\n[[plugins]]\nkind = \"iceoryx2\"\nlock_step = true\n");
    let e = load_str(&typo, &[]).unwrap_err().to_string();
    assert!(e.contains("lock_step"), "{e}");
    let bad = format!("{HYDRO}\n[[plugins]]\nkind = \"iceoryx2\"\ntimeout = -1.0\n");
    let e = load_str(&bad, &[]).unwrap_err().to_string();
    assert!(e.contains("plugins.0.timeout"), "{e}");
    let unknown = format!("{HYDRO}\n[[plugins]]\nkind = \"zenoh\"\n");
    let e = load_str(&unknown, &[]).unwrap_err().to_string();
    assert!(e.contains("zenoh"), "{e}");
}

#[test]
fn plugin_or_insert_finds_the_case_entry_or_appends_one() {
    fn pick(p: &mut PluginSpec) -> Option<&mut Iceoryx2Settings> {
        match p {
            PluginSpec::Iceoryx2(s) => Some(s),
            _ => None,
        }
    }
    let make = || PluginSpec::Iceoryx2(Iceoryx2Settings::default());
    let with = format!("{HYDRO}\n[[plugins]]\nkind = \"iceoryx2\"\nprefix = \"lab\"\n");
    let mut c = load_str(&with, &[]).unwrap();
    assert_eq!(
        c.case.plugin_or_insert(pick, make).prefix.as_deref(),
        Some("lab")
    );
    assert_eq!(c.case.plugins.len(), 1, "the case's entry is reused");
    let mut c = load_str(HYDRO, &[]).unwrap();
    c.case.plugin_or_insert(pick, make).lockstep = true;
    assert!(matches!(&c.case.plugins[..], [PluginSpec::Iceoryx2(s)] if s.lockstep));
}

/// Overrides that give the paper's scheme on the shipped 2D case (no air ghosts, the
/// Morris wall rows, the non-incremental projection), then `extra`.
fn paper(extra: &[String]) -> Vec<String> {
    let mut o: Vec<String> = [
        "free_surface.air_ghosts=false",
        "ppe.wall_rows=morris",
        "ppe.incremental=false",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    o.extend_from_slice(extra);
    o
}

/// The still tank ships the still-water projection, the dam break the paper's
/// (ARCHITECTURE.md, "Which scheme a case uses").
#[test]
fn the_still_tank_ships_the_incremental_correction_and_the_dam_break_the_papers_projection() {
    let c = load_str(HYDRO, &[]).unwrap();
    assert!(c.ppe.incremental && c.free_surface.air_ghosts == Some(true));
    let p = c.build::<2>().unwrap().params;
    assert_eq!(p.wall_rows, isph_core::WallRows::Neumann);
    assert_eq!(p.incremental_fade, crate::schema::DEFAULT_INCREMENTAL_FADE);
    let dam = include_str!("../../../cases/dam_break_2d.toml");
    let c = load_str(dam, &[]).unwrap();
    assert!(!c.ppe.incremental && c.free_surface.air_ghosts != Some(true));
    let p = c.build::<2>().unwrap().params;
    assert_eq!(p.wall_rows, isph_core::WallRows::Morris);
}

#[test]
fn exact_projection_needs_the_air_ghosts_and_a_positive_weight() {
    let e = load_str(HYDRO, &paper(&["ppe.exact_projection=1e-2".into()]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ppe.exact_projection") && e.contains("air_ghosts"),
        "{e}"
    );
    let ghosts = "free_surface.air_ghosts=true".to_string();
    let e = load_str(
        HYDRO,
        &paper(&[ghosts.clone(), "ppe.exact_projection=0".into()]),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("ppe.exact_projection"), "{e}");
    let c = load_str(HYDRO, &paper(&[ghosts, "ppe.exact_projection=1e-2".into()])).unwrap();
    assert_eq!(c.ppe.exact_projection, Some(1e-2));
}

#[test]
fn incremental_correction_needs_the_air_ghosts_and_no_exact_projection() {
    let e = load_str(HYDRO, &paper(&["ppe.incremental=true".into()]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ppe.incremental") && e.contains("air_ghosts"),
        "{e}"
    );
    let ghosts = "free_surface.air_ghosts=true".to_string();
    let inc = "ppe.incremental=true".to_string();
    let e = load_str(
        HYDRO,
        &[
            ghosts.clone(),
            inc.clone(),
            "ppe.exact_projection=1e-2".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("ppe.incremental") && e.contains("exact_projection"),
        "{e}"
    );
    let c = load_str(HYDRO, &paper(&[ghosts.clone(), inc.clone()])).unwrap();
    assert!(c.ppe.incremental);
    assert_eq!(c.ppe.incremental_fade, None);
    assert!(!load_str(HYDRO, &paper(&[])).unwrap().ppe.incremental);
    // The memory fade: only with the increment, finite and non-negative.
    let e = load_str(HYDRO, &paper(&["ppe.incremental_fade=10".into()]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ppe.incremental_fade") && e.contains("ppe.incremental = true"),
        "{e}"
    );
    let e = load_str(
        HYDRO,
        &[
            ghosts.clone(),
            inc.clone(),
            "ppe.incremental_fade=-1".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("ppe.incremental_fade") && e.contains("non-negative"),
        "{e}"
    );
    let c = load_str(
        HYDRO,
        &paper(&[ghosts, inc, "ppe.incremental_fade=0".into()]),
    )
    .unwrap();
    assert_eq!(c.ppe.incremental_fade, Some(0.0));
}

#[test]
fn linear_ghost_pressure_needs_the_air_ghosts() {
    let e = load_str(
        HYDRO,
        &paper(&["free_surface.ghost_pressure=linear".into()]),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("free_surface.ghost_pressure") && e.contains("air_ghosts"),
        "{e}"
    );
    let c = load_str(
        HYDRO,
        &[
            "free_surface.air_ghosts=true".into(),
            "free_surface.ghost_pressure=linear".into(),
        ],
    )
    .unwrap();
    assert_eq!(
        c.build::<2>().unwrap().params.ghost_pressure,
        isph_core::GhostPressure::Linear
    );
    assert_eq!(
        load_str(HYDRO, &paper(&[]))
            .unwrap()
            .build::<2>()
            .unwrap()
            .params
            .ghost_pressure,
        isph_core::GhostPressure::Zero
    );
}

#[test]
fn wall_rows_are_chosen_by_name() {
    let c = load_str(HYDRO, &paper(&[])).unwrap();
    assert_eq!(
        c.build::<2>().unwrap().params.wall_rows,
        isph_core::WallRows::Morris
    );
    let c = load_str(HYDRO, &paper(&["ppe.wall_rows=neumann".into()])).unwrap();
    assert_eq!(
        c.build::<2>().unwrap().params.wall_rows,
        isph_core::WallRows::Neumann
    );
    let e = load_str(HYDRO, &paper(&["ppe.wall_rows=mirror".into()]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("mirror") || e.contains("unknown variant"), "{e}");
}
