//! The FMU's variables, derived from its case: the same function gives the bundler its
//! modelDescription.xml and the binary its value-reference table, so the two agree.

use isph_case::LoadedCase;
use isph_component::Metadata;

/// A parameter of the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Particle spacing d0 (m): `particles.d0`.
    D0,
    /// PPE relaxation α: `ppe.alpha`.
    Alpha,
    /// Static Smagorinsky eddy viscosity on or off (`[turbulence]`).
    Smagorinsky,
    /// End time (s): `time.end`; a step reaching it asks the master to terminate.
    EndTime,
    /// Another case file (absolute, or relative to the FMU's resources); empty = the
    /// bundled `resources/case.toml`. It must have the same probes and bodies.
    CaseFile,
}

/// What a variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The independent variable `time`.
    Time,
    /// A parameter.
    Param(Param),
    /// Probe `k` (case order).
    Probe(usize),
    /// Component `c` of body `b`'s load: 0–2 force, 3–5 moment.
    Load {
        /// Body index.
        body: usize,
        /// 0 fx, 1 fy, 2 fz, 3 mx, 4 my, 5 mz.
        comp: usize,
    },
    /// Input: position (`vel = false`) or velocity of a movable body along `axis`.
    Input {
        /// Body index.
        body: usize,
        /// 0 x, 1 y, 2 z.
        axis: usize,
        /// Velocity rather than position.
        vel: bool,
    },
}

/// A start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// None (outputs, time).
    None,
    /// A Float64.
    F64(f64),
    /// A Boolean.
    Bool(bool),
    /// A String.
    Str(String),
}

/// One model variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Name in modelDescription.xml.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// What it is.
    pub kind: Kind,
    /// Unit name (defined in [`UNITS`]).
    pub unit: Option<&'static str>,
    /// Description.
    pub description: String,
    /// Start value.
    pub start: Start,
}

/// Units, their SI base-unit exponents (kg, m, s) and the Float64 type declared for
/// each (variables carry their unit through `declaredType`, which every importer
/// reads; the `fmi` crate's schema does not take `unit` on a variable).
pub const UNITS: &[(&str, i32, i32, i32, &str)] = &[
    ("s", 0, 0, 1, "Time"),
    ("m", 0, 1, 0, "Length"),
    ("m/s", 0, 1, -1, "Velocity"),
    ("Pa", 1, -1, -2, "Pressure"),
    ("kg/m3", 1, -3, 0, "Density"),
    ("N", 1, 1, -2, "Force"),
    ("N/m", 1, 0, -2, "ForcePerLength"),
    ("N.m", 1, 2, -2, "Moment"),
    ("N.m/m", 1, 1, -2, "MomentPerLength"),
];

fn declared_type(unit: &str) -> &'static str {
    UNITS
        .iter()
        .find(|u| u.0 == unit)
        .map(|u| u.4)
        .expect("every unit used is in UNITS")
}

fn probe_unit(u: &str) -> Option<&'static str> {
    match u {
        "Pa" => Some("Pa"),
        "m" => Some("m"),
        "kg/m^3" | "kg/m3" => Some("kg/m3"),
        _ => None,
    }
}

/// The variables of an FMU built from `case` (with metadata `meta`), in value-reference
/// order: time 0, the parameters, the outputs (probes, then 3 (2D) or 6 (3D) load
/// components per body), the inputs (position and velocity per movable body).
pub fn variables(case: &LoadedCase, meta: &Metadata) -> Vec<Var> {
    let d = meta.dimension;
    let mut v = Vec::new();
    let mut push = |name: String, kind, unit, description: String, start| {
        let vr = v.len() as u32;
        v.push(Var {
            name,
            vr,
            kind,
            unit,
            description,
            start,
        });
    };
    push(
        "time".into(),
        Kind::Time,
        Some("s"),
        "simulation time".into(),
        Start::None,
    );
    push(
        "d0".into(),
        Kind::Param(Param::D0),
        Some("m"),
        "particle spacing".into(),
        Start::F64(case.particles.d0),
    );
    push(
        "alpha".into(),
        Kind::Param(Param::Alpha),
        None,
        "PPE density-invariance relaxation (Asai 2012)".into(),
        Start::F64(case.ppe.alpha),
    );
    push(
        "smagorinsky".into(),
        Kind::Param(Param::Smagorinsky),
        None,
        "static Smagorinsky eddy viscosity".into(),
        Start::Bool(case.turbulence.is_some()),
    );
    push(
        "end_time".into(),
        Kind::Param(Param::EndTime),
        Some("s"),
        "end of the simulation".into(),
        Start::F64(case.time.end),
    );
    push(
        "case_file".into(),
        Kind::Param(Param::CaseFile),
        None,
        "another case file with the same probes and bodies (empty: resources/case.toml)".into(),
        Start::Str(String::new()),
    );
    for (k, p) in meta.probes.iter().enumerate() {
        push(
            format!("probe.{}", p.name),
            Kind::Probe(k),
            probe_unit(p.unit),
            format!("{} probe `{}` ({})", p.kind, p.name, p.unit),
            Start::None,
        );
    }
    let (fu, mu) = if d == 2 {
        ("N/m", "N.m/m")
    } else {
        ("N", "N.m")
    };
    let comps: &[usize] = if d == 2 {
        &[0, 1, 5]
    } else {
        &[0, 1, 2, 3, 4, 5]
    };
    const NAMES: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];
    for (b, body) in meta.bodies.iter().enumerate() {
        for &c in comps {
            push(
                format!("body.{}.{}", body.name, NAMES[c]),
                Kind::Load { body: b, comp: c },
                Some(if c < 3 { fu } else { mu }),
                if c < 3 {
                    format!("hydrodynamic force on `{}`, world axes", body.name)
                } else {
                    format!("moment on `{}` about its reference point", body.name)
                },
                Start::None,
            );
        }
    }
    const AX: [&str; 3] = ["x", "y", "z"];
    for (b, body) in meta.bodies.iter().enumerate() {
        if !body.movable {
            continue;
        }
        for vel in [false, true] {
            for (axis, ax) in AX.iter().enumerate().take(d) {
                push(
                    format!("body.{}.{}{}", body.name, if vel { "v" } else { "" }, ax),
                    Kind::Input { body: b, axis, vel },
                    Some(if vel { "m/s" } else { "m" }),
                    if vel {
                        format!("velocity of `{}` over the next step", body.name)
                    } else {
                        format!(
                            "reference point of `{}` at the start of the next step",
                            body.name
                        )
                    },
                    Start::F64(if vel { 0.0 } else { body.reference[axis] }),
                );
            }
        }
    }
    v
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The instantiation token: FNV-1a of the variable list, so an FMU binary refuses a
/// modelDescription that does not describe it.
pub fn token(vars: &[Var]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for v in vars {
        for b in format!("{}|{}|{:?};", v.name, v.vr, v.kind).bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    format!("{{isph-{h:016x}}}")
}

/// The identifier of the shared library in `binaries/<platform>/`.
pub const MODEL_IDENTIFIER: &str = "isph_fmu";

/// modelDescription.xml for the variables of `case`.
pub fn model_description(case: &LoadedCase, vars: &[Var]) -> String {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"isph {}\" instantiationToken=\"{}\" \
         description=\"Stabilized ISPH (Asai et al. 2012): {}\" generationTool=\"isph-fmu {}\" \
         version=\"{}\">\n",
        esc(&case.name),
        token(vars),
        esc(&case.name),
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
    ));
    // With CFL steps the internal step adapts, so there is no fixed one to declare.
    let fixed = match case.stepping() {
        isph_case::Stepping::Fixed => format!(" fixedInternalStepSize=\"{}\"", case.dt()),
        isph_case::Stepping::Cfl => String::new(),
    };
    x.push_str(&format!(
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" \
         canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\"{fixed}/>\n"
    ));
    x.push_str("  <UnitDefinitions>\n");
    for (u, kg, m, s, _) in UNITS {
        let mut a = String::new();
        for (n, e) in [("kg", kg), ("m", m), ("s", s)] {
            if *e != 0 {
                a.push_str(&format!(" {n}=\"{e}\""));
            }
        }
        x.push_str(&format!(
            "    <Unit name=\"{}\"><BaseUnit{a}/></Unit>\n",
            esc(u)
        ));
    }
    x.push_str("  </UnitDefinitions>\n  <TypeDefinitions>\n");
    for (u, _, _, _, t) in UNITS {
        x.push_str(&format!(
            "    <Float64Type name=\"{t}\" quantity=\"{t}\" unit=\"{}\"/>\n",
            esc(u)
        ));
    }
    x.push_str("  </TypeDefinitions>\n");
    x.push_str("  <LogCategories>\n    <Category name=\"logStatusError\" description=\"errors\"/>\n    <Category name=\"logEvents\" description=\"progress\"/>\n  </LogCategories>\n");
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"0\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
        case.time.end, case.output.probe_interval
    ));
    x.push_str("  <ModelVariables>\n");
    for v in vars {
        let unit = v
            .unit
            .map(|u| format!(" declaredType=\"{}\"", declared_type(u)))
            .unwrap_or_default();
        let common = format!(
            "name=\"{}\" valueReference=\"{}\" description=\"{}\"",
            esc(&v.name),
            v.vr,
            esc(&v.description)
        );
        let line = match (&v.kind, &v.start) {
            (Kind::Time, _) => format!(
                "<Float64 {common} causality=\"independent\" variability=\"continuous\"{unit}/>"
            ),
            (Kind::Param(_), Start::F64(s)) => format!(
                "<Float64 {common} causality=\"parameter\" variability=\"fixed\"{unit} start=\"{s:?}\"/>"
            ),
            (Kind::Param(_), Start::Bool(b)) => format!(
                "<Boolean {common} causality=\"parameter\" variability=\"fixed\" start=\"{b}\"/>"
            ),
            (Kind::Param(_), Start::Str(s)) => format!(
                "<String {common} causality=\"parameter\" variability=\"fixed\"><Start value=\"{}\"/></String>",
                esc(s)
            ),
            (Kind::Probe(_) | Kind::Load { .. }, _) => format!(
                "<Float64 {common} causality=\"output\" variability=\"continuous\"{unit}/>"
            ),
            (Kind::Input { .. }, Start::F64(s)) => format!(
                "<Float64 {common} causality=\"input\" variability=\"continuous\"{unit} start=\"{s:?}\"/>"
            ),
            _ => unreachable!("every variable kind has its start"),
        };
        x.push_str("    ");
        x.push_str(&line);
        x.push('\n');
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outs: Vec<&Var> = vars
        .iter()
        .filter(|v| matches!(v.kind, Kind::Probe(_) | Kind::Load { .. }))
        .collect();
    for v in &outs {
        x.push_str(&format!("    <Output valueReference=\"{}\"/>\n", v.vr));
    }
    for v in &outs {
        x.push_str(&format!(
            "    <InitialUnknown valueReference=\"{}\"/>\n",
            v.vr
        ));
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}
