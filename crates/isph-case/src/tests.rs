use super::*;

const HYDRO: &str = include_str!("../../../cases/hydrostatic_2d.toml");

/// Every shipped case, with its text.
const SHIPPED: [&str; 7] = [
    HYDRO,
    include_str!("../../../cases/dam_break_2d.toml"),
    include_str!("../../../cases/hydrostatic_3d.toml"),
    include_str!("../../../cases/bench_dam_break_2d.toml"),
    include_str!("../../../cases/spheric_test2.toml"),
    include_str!("../../../cases/zhou_1999.toml"),
    include_str!("../../../examples/c_plugin_rigid_body/case.toml"),
];

#[test]
fn shipped_cases_load_and_build() {
    for src in SHIPPED {
        let c = load_str(src, &[]).expect("shipped case is valid");
        if c.dimension == 2 {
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

#[test]
fn a_relative_ros_namespace_is_made_absolute() {
    assert_eq!(crate::ros_namespace_absolute("bar"), "/bar");
    assert_eq!(crate::ros_namespace_absolute("a/b"), "/a/b");
    assert_eq!(crate::ros_namespace_absolute("/isph"), "/isph");
    // A case entry may name it relative too; a bad segment is still refused.
    let set = |ns: &str| format!("plugins=[{{kind=\"ros2\", namespace=\"{ns}\"}}]");
    assert!(load_str(HYDRO, &[set("bar")]).is_ok());
    let e = load_str(HYDRO, &[set("bar/2d")]).unwrap_err().to_string();
    assert!(e.contains("plugins.0.namespace"), "{e}");
}

/// A small deterministic generator (xorshift64*) for the mutation fuzzer.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Values and lines a mutation puts into a case.
const POOL: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "1e-300",
    "\"text\"",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0, 4.0]",
    "[0.0, 0.0]",
    "[0.0, 0.0, 0.0]",
    "true",
    "{}",
    "99999999999",
    "0.5",
    "\"amg\"",
    "\"nope\"",
    "2",
    "3",
    "1e-3",
    "1e-9",
    "0.02",
    "-0.0",
    "\"\"",
];
const LINES: &[&str] = &[
    "unknown = 1",
    "[weird]",
    "[[water]]",
    "[[probes]]",
    "[[obstacles]]",
    "[[plugins]]",
    "[limits]",
    "d0 = -1",
    "name = \"\"",
    "kind = \"pressure\"",
    "position = [1e9, 0.0]",
    "min = [0.0, 0.0]",
    "max = [0.0, 0.0]",
    "= 3",
    "\"",
    "x = [1,",
];

/// One random mutation of `src`: delete, duplicate or swap lines, give a `key = value`
/// line another value, insert a line, truncate, or change one character.
fn mutate(src: &str, r: &mut Rng) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    let n = lines.len();
    if n == 0 {
        return LINES[r.below(LINES.len())].to_string();
    }
    match r.below(7) {
        0 => {
            lines.remove(r.below(n));
        }
        1 => {
            let k = r.below(n);
            lines.insert(k, lines[k].clone());
        }
        2 => {
            let (a, b) = (r.below(n), r.below(n));
            lines.swap(a, b);
        }
        3 => {
            let with_value: Vec<usize> = (0..n).filter(|&k| lines[k].contains('=')).collect();
            if !with_value.is_empty() {
                let k = with_value[r.below(with_value.len())];
                let key = lines[k].split('=').next().unwrap_or("").to_string();
                lines[k] = format!("{key}= {}", POOL[r.below(POOL.len())]);
            }
        }
        4 => {
            let k = r.below(n + 1);
            lines.insert(k, LINES[r.below(LINES.len())].to_string());
        }
        5 => {
            let mut cut = r.below(src.len());
            while !src.is_char_boundary(cut) {
                cut -= 1;
            }
            return src[..cut].to_string();
        }
        _ => {
            let k = r.below(n);
            let chars: Vec<char> = lines[k].chars().collect();
            if !chars.is_empty() {
                let at = r.below(chars.len());
                let c = b" =[]{}\",.0123456789-e#xn"[r.below(24)] as char;
                lines[k] = chars[..at]
                    .iter()
                    .chain(std::iter::once(&c))
                    .chain(&chars[at + 1..])
                    .collect();
            }
        }
    }
    lines.join("\n")
}

/// Mutated shipped cases (issue 33's fuzzing): loading and validating never panics and
/// every refusal says what is wrong; a case that loads and asks for at most 20 000
/// particles also builds its particles and its solver without a panic (an error is
/// fine). Each mutated text gets up to three mutations. `ISPH_FUZZ_CASES` sets the
/// count per shipped case (300 in CI; docs/reliability.md records longer runs).
#[test]
fn mutated_cases_never_panic() {
    let per_case: usize = std::env::var("ISPH_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut loaded, mut built, mut refused) = (0, 0, 0);
    for src in SHIPPED {
        for _ in 0..per_case {
            let mut text = mutate(src, &mut r);
            for _ in 0..r.below(3) {
                text = mutate(&text, &mut r);
            }
            let outcome = std::panic::catch_unwind(|| -> Result<bool, String> {
                let c = load_str(&text, &[]).map_err(|e| e.to_string())?;
                let dim = usize::from(c.dimension);
                let d0 = c.particles.d0;
                let n: f64 = (0..dim)
                    .map(|k| (c.tank.max[k] - c.tank.min[k]) / d0 + 9.0)
                    .product();
                if n > 20_000.0 {
                    return Ok(false);
                }
                if dim == 2 {
                    let s = c.build::<2>().map_err(|e| e.to_string())?;
                    isph_core::Solver::new(s.params, s.particles).map_err(|e| e.to_string())?;
                } else {
                    let s = c.build::<3>().map_err(|e| e.to_string())?;
                    isph_core::Solver::new(s.params, s.particles).map_err(|e| e.to_string())?;
                }
                Ok(true)
            });
            match outcome {
                Err(_) => panic!("a mutated case panicked:\n{text}"),
                Ok(Err(msg)) => {
                    refused += 1;
                    assert!(msg.trim().len() > 10, "an empty refusal for:\n{text}");
                }
                Ok(Ok(b)) => {
                    loaded += 1;
                    built += usize::from(b);
                }
            }
        }
    }
    eprintln!("mutated cases: {loaded} loaded ({built} built), {refused} refused");
    assert!(refused > 0 && loaded > 0);
}

/// What the mutation fuzzer found, kept: a tiny h/d0 made the solver allocate a
/// neighbour grid of ~10¹⁸ cells (a hang in page faults), and a tiny d0 asks for more
/// particles than memory holds; both are refused when the case loads, naming the key,
/// and the solver refuses such a grid itself.
#[test]
fn fuzz_findings_are_refused_with_their_key() {
    for (set, key) in [
        ("particles.h_over_d0=1e-9", "particles.h_over_d0"),
        ("particles.h_over_d0=40", "particles.h_over_d0"),
        ("particles.d0=1e-7", "particles.d0"),
        ("limits.max_speed=0", "limits.max_speed"),
    ] {
        let e = load_str(HYDRO, &[set.to_string()]).unwrap_err().to_string();
        assert!(e.contains(key), "{set}: {e}");
    }
    let c = load_str(HYDRO, &["particles.d0=0.02".to_string()]).unwrap();
    let mut s = c.build::<2>().unwrap();
    s.params.h = 1e-9;
    let Err(e) = isph_core::Solver::new(s.params, s.particles) else {
        panic!("a grid of 1e18 cells was accepted");
    };
    assert!(e.to_string().contains("neighbour grid"), "{e}");
}

mod params;

/// The moving tank's keys: `movable` or `motion`, sines with positive periods, the
/// degrees of freedom of the dimension, sines or a CSV file, sensors on named bodies.
#[test]
fn tank_motion_is_typed_and_validated() {
    const SLOSH: &str = include_str!("../../../cases/sloshing_2d.toml");
    let c = load_str(SLOSH, &[]).unwrap();
    let s = c.build::<2>().unwrap();
    assert!(s
        .bodies
        .iter()
        .all(|b| b.moving && !b.movable && b.group == 0));
    assert_eq!(s.probe_bodies[0], Some(1)); // p_left_0.1 on tank.left
                                            // The domain is widened by the roll's sweep: 0.05 rad × the walls' corner radius.
    assert!(
        c.tank_travel(None) > 0.05 * 1.0 && c.tank_travel(None) < 0.05 * 1.2,
        "{}",
        c.tank_travel(None)
    );
    for (set, key) in [
        (vec!["tank.movable=true"], "tank.movable"),
        (vec!["tank.motion.roll.period=0"], "tank.motion.roll"),
        (vec!["tank.motion.roll.amplitude=nan"], "tank.motion.roll"),
        (vec!["tank.motion.ramp=-1"], "tank.motion.ramp"),
        (vec!["tank.motion.stop=1.5"], "tank.motion.stop"),
        (
            vec!["tank.motion.yaw={amplitude=0.1, period=1}"],
            "tank.motion.yaw",
        ),
        (vec!["tank.motion.csv=\"m.csv\""], "tank.motion.csv"),
        (vec!["tank.travel=-1"], "tank.travel"),
        (vec!["probes.0.moves_with=\"hull\""], "probes.0.moves_with"),
    ] {
        let set: Vec<String> = set.into_iter().map(String::from).collect();
        let e = load_str(SLOSH, &set).unwrap_err().to_string();
        assert!(e.contains(&format!("`{key}`")), "{set:?}: {e}");
    }
    // A fixed tank has no travel, and `travel` alone is refused.
    let fixed = load_str(HYDRO, &[]).unwrap();
    assert_eq!(fixed.tank_travel(None), 0.0);
    let e = load_str(HYDRO, &["tank.travel=0.1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("moving tank"), "{e}");
    // A movable tank is commanded through its first body.
    let m = load_str(HYDRO, &["tank.movable=true".into()]).unwrap();
    let b = m.build::<2>().unwrap().bodies;
    assert!(b[0].movable && b[0].moving);
}

/// Shaped obstacles: a polygon in 2D, an STL mesh in 3D (read relative to the case
/// file), never both, never with `min`/`max`; bad shapes are errors naming the key.
#[test]
fn shaped_obstacles_are_read_and_validated() {
    let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../cases"));
    let slope = load_file(&root.join("sloped_floor_2d.toml"), &[]).unwrap();
    assert!(matches!(slope.solids[0], Some(Solid::Polygon(_))));
    let s = slope.build::<2>().unwrap();
    // The trapezoid's 4-layer shell on the tank's lattice, and no fluid inside it.
    assert!(s.bodies[1].n_particles > 300, "{:?}", s.bodies[1]);
    let block = load_file(&root.join("stl_obstacle_3d.toml"), &[]).unwrap();
    let b = block.build::<3>().unwrap();
    assert_eq!(b.bodies[1].n_particles, 192);
    assert_eq!(b.particles.n_fluid(), 16 * 16 * 12 - 192);
    for (file, set, key) in [
        (
            "sloped_floor_2d.toml",
            "obstacles.0.polygon=[[0.3, 0.0], [1.0, 0.0]]",
            "obstacles.0.polygon",
        ),
        (
            "sloped_floor_2d.toml",
            "obstacles.0.polygon=[[0.3, 0.0], [0.5, 0.0], [0.7, 0.0]]",
            "obstacles.0.polygon",
        ),
        (
            "sloped_floor_2d.toml",
            "obstacles.0.polygon=[[0.3, 0.0], [1.5, 0.0], [1.0, 0.4]]",
            "obstacles.0",
        ),
        (
            "sloped_floor_2d.toml",
            "obstacles.0.min=[0.1, 0.1]",
            "obstacles.0.min",
        ),
        (
            "sloped_floor_2d.toml",
            "obstacles.0.stl=\"meshes/step_block.stl\"",
            "obstacles.0.stl",
        ),
        (
            "stl_obstacle_3d.toml",
            "obstacles.0.stl=\"meshes/missing.stl\"",
            "obstacles.0.stl",
        ),
        (
            "stl_obstacle_3d.toml",
            "obstacles.0.stl=\"make_step_block.py\"",
            "obstacles.0.stl",
        ),
    ] {
        let e = load_file(&root.join(file), &[set.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("`{key}`")), "{set}: {e}");
    }
}

/// The review's cases: names that 2D split walls do not have, motions that would jump,
/// fixed obstacles in a moving tank, free-surface keys the test does not use, and a
/// motion CSV read (and checked) at load, its amplitudes setting the travel.
#[test]
fn moving_tank_edge_cases_are_refused_and_tables_read_at_load() {
    const SLOSH: &str = include_str!("../../../cases/sloshing_2d.toml");
    for (set, key) in [
        (
            vec!["probes.0.moves_with=\"tank.front\""],
            "probes.0.moves_with",
        ),
        (
            vec!["probes.0.moves_with=\"tank.lid\""],
            "probes.0.moves_with",
        ),
        (
            vec!["tank.motion.ramp=0", "tank.motion.stop=3"],
            "tank.motion.stop",
        ),
        (
            vec!["tank.motion.ramp=0", "tank.motion.roll.phase=0.5"],
            "tank.motion.roll",
        ),
        (
            vec!["obstacles=[{name = \"post\", min = [0.4, 0.0], max = [0.5, 0.1]}]"],
            "obstacles.0.movable",
        ),
        (vec!["free_surface.threshold=20"], "free_surface.threshold"),
    ] {
        let set: Vec<String> = set.into_iter().map(String::from).collect();
        let e = load_str(SLOSH, &set).unwrap_err().to_string();
        assert!(e.contains(&format!("`{key}`")), "{set:?}: {e}");
    }
    let e = load_str(
        HYDRO,
        &[
            "free_surface.criterion=\"neighbour_count\"".into(),
            "free_surface.density_ratio=0.9".into(),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`free_surface.density_ratio`"), "{e}");
    let dir = std::env::temp_dir().join(format!("isph-motion-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = SLOSH.replace(
        "roll = { amplitude = 0.05, period = 1.2 }",
        "csv = \"m.csv\"",
    );
    std::fs::write(
        dir.join("m.csv"),
        "t,sway,roll\n0,0,0\n1,0.02,0.01\n2,-0.03,0\n",
    )
    .unwrap();
    let c = load_in(&table, &[], Some(dir.clone())).unwrap();
    let tab = c.motion_table.as_ref().unwrap();
    assert_eq!(tab.columns, ["sway", "roll"]);
    assert_eq!(tab.amplitudes(), (0.03, 0.01));
    let travel = c.tank_travel(c.motion_table.as_ref());
    assert!(
        travel > 0.03 + 0.01 && travel < 0.03 + 0.01 * 1.2,
        "{travel}"
    );
    for (csv, why) in [
        ("t,sway\n0,0.01\n1,0\n", "at rest"),
        ("t,yaw\n0,0\n", "degree of freedom"),
        ("t,sway\n0,0\n0,0.1\n", "increase"),
        ("t,sway\n", "no rows"),
    ] {
        std::fs::write(dir.join("m.csv"), csv).unwrap();
        let e = load_in(&table, &[], Some(dir.clone()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`tank.motion.csv`") && e.contains(why),
            "{csv}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
