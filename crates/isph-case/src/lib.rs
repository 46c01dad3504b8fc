//! `isph-case`: typed, validated TOML case files and the particle set they describe.
//!
//! ```no_run
//! let case = isph_case::load_file("cases/dam_break_2d.toml".as_ref(), &[]).unwrap();
//! let setup = case.build::<2>().unwrap();
//! println!("{} fluid particles", setup.particles.n_fluid());
//! ```
#![warn(missing_docs)]
// Loops over the D coordinate axes read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

mod build;
mod shape;
pub use shape::Solid;
pub mod defaults;
pub mod schema;

pub use build::{estimate_memory_bytes, BodyInfo, Setup};
pub use schema::*;

use isph_core::Param;
use std::path::Path;
use thiserror::Error;

/// A problem with a case file. Messages name the key and, where known, the line.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CaseError {
    /// The file could not be read.
    #[error("cannot read case file {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
    /// The text is not valid TOML, or does not match the schema (unknown key, wrong type).
    #[error("{0}")]
    Parse(String),
    /// A value is out of range or inconsistent with the rest of the case.
    #[error("invalid `{key}`{}: {message}", line.map(|l| format!(" (line {l})")).unwrap_or_default())]
    Invalid {
        /// Dotted key path, e.g. `particles.d0` or `probes.1.position`.
        key: String,
        /// 1-based line of the key in the case text, where it appears there.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A `--set KEY=VALUE` override that cannot be applied.
    #[error("cannot apply override `{0}`: {1}")]
    Override(String, String),
}

/// A case with the (override-applied) text it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedCase {
    /// The typed case.
    pub case: Case,
    /// The TOML text after overrides (for line numbers and provenance).
    pub source: String,
    /// The folder relative paths in the case start from (the case file's; `None`: the
    /// working directory).
    pub base_dir: Option<std::path::PathBuf>,
    /// Per obstacle, its shape when it is not a box (`polygon`, `stl`), read at load.
    pub solids: Vec<Option<Solid>>,
}

impl std::ops::Deref for LoadedCase {
    type Target = Case;
    fn deref(&self) -> &Case {
        &self.case
    }
}

/// Read a case file, apply `KEY=VALUE` overrides, parse and validate it.
pub fn load_file(path: &Path, overrides: &[String]) -> Result<LoadedCase, CaseError> {
    let src = std::fs::read_to_string(path).map_err(|e| CaseError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    load_in(&src, overrides, path.parent().map(Path::to_path_buf))
}

/// Parse and validate case text, after applying `KEY=VALUE` overrides.
pub fn load_str(src: &str, overrides: &[String]) -> Result<LoadedCase, CaseError> {
    load_in(src, overrides, None)
}

/// [`load_str`] with relative paths (meshes) taken from `base_dir`.
pub fn load_in(
    src: &str,
    overrides: &[String],
    base_dir: Option<std::path::PathBuf>,
) -> Result<LoadedCase, CaseError> {
    let source = apply_overrides(src, overrides)?;
    let case: Case = toml::from_str(&source).map_err(|e| CaseError::Parse(e.to_string()))?;
    let mut loaded = LoadedCase {
        case,
        source,
        base_dir,
        solids: vec![],
    };
    loaded.solids = loaded.read_solids()?;
    loaded.validate()?;
    Ok(loaded)
}

/// Apply `--set` overrides (`dotted.key=value`) to TOML text. The value is parsed as a
/// TOML value, or taken as a string when it is not one. Keys not yet in the text are
/// created; whether they exist in the schema is checked when the result is parsed.
pub fn apply_overrides(src: &str, overrides: &[String]) -> Result<String, CaseError> {
    if overrides.is_empty() {
        return Ok(src.to_string());
    }
    let mut doc: toml_edit::DocumentMut = src
        .parse()
        .map_err(|e: toml_edit::TomlError| CaseError::Parse(e.to_string()))?;
    for ov in overrides {
        let (key, value) = ov
            .split_once('=')
            .ok_or_else(|| CaseError::Override(ov.clone(), "expected KEY=VALUE".into()))?;
        let key = key.trim();
        let value = value.trim();
        let parsed: toml_edit::Value = value
            .parse()
            .unwrap_or_else(|_| toml_edit::Value::from(value));
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(CaseError::Override(ov.clone(), "empty key segment".into()));
        }
        set_path(doc.as_item_mut(), &parts, parsed)
            .map_err(|m| CaseError::Override(ov.clone(), m))?;
    }
    Ok(doc.to_string())
}

fn set_path(item: &mut toml_edit::Item, parts: &[&str], v: toml_edit::Value) -> Result<(), String> {
    let (head, rest) = (parts[0], &parts[1..]);
    if let Some(aot) = item.as_array_of_tables_mut() {
        let idx: usize = head
            .parse()
            .map_err(|_| format!("`{head}` must be an index into an array of tables"))?;
        let len = aot.len();
        let t = aot
            .get_mut(idx)
            .ok_or_else(|| format!("index {idx} out of range (array has {len} entries)"))?;
        if rest.is_empty() {
            return Err("cannot replace a whole table entry".into());
        }
        let mut it = toml_edit::Item::Table(t.clone());
        set_path(&mut it, rest, v)?;
        *t = it
            .into_table()
            .map_err(|_| "internal: not a table".to_string())?;
        return Ok(());
    }
    let table = item
        .as_table_like_mut()
        .ok_or_else(|| format!("`{head}` is inside a value that is not a table"))?;
    if rest.is_empty() {
        table.insert(head, toml_edit::Item::Value(v));
        return Ok(());
    }
    if table.get(head).is_none() {
        table.insert(head, toml_edit::Item::Table(toml_edit::Table::new()));
    }
    set_path(table.get_mut(head).expect("inserted"), rest, v)
}

/// 1-based line where the dotted `key` is written in `src` (its value, or the nearest
/// enclosing table that is written).
pub fn line_of(src: &str, key: &str) -> Option<usize> {
    enum Cur<'a> {
        Item(&'a toml_edit::Item),
        Table(&'a toml_edit::Table),
    }
    let doc = toml_edit::ImDocument::parse(src).ok()?;
    let mut cur = Cur::Item(doc.as_item());
    let mut span: Option<std::ops::Range<usize>> = None;
    for part in key.split('.') {
        let next = match cur {
            Cur::Table(t) => t.get(part).map(Cur::Item),
            Cur::Item(it) => {
                if let Some(aot) = it.as_array_of_tables() {
                    part.parse()
                        .ok()
                        .and_then(|i: usize| aot.get(i))
                        .map(Cur::Table)
                } else if let Some(t) = it.as_table_like() {
                    t.get(part).map(Cur::Item)
                } else {
                    None
                }
            }
        };
        let Some(n) = next else { break };
        let s = match &n {
            Cur::Table(t) => t.span(),
            Cur::Item(it) => it.span().or_else(|| it.as_value().and_then(|v| v.span())),
        };
        if s.is_some() {
            span = s;
        }
        cur = n;
    }
    span.map(|s| src[..s.start].matches('\n').count() + 1)
}

impl LoadedCase {
    fn invalid(&self, key: &str, message: impl Into<String>) -> CaseError {
        CaseError::Invalid {
            key: key.to_string(),
            line: line_of(&self.source, key),
            message: message.into(),
        }
    }

    /// Check every value and their consistency (water and probes inside the tank, ...).
    pub fn validate(&self) -> Result<(), CaseError> {
        let c = &self.case;
        let dim = c.dimension as usize;
        if dim != 2 && dim != 3 {
            return Err(self.invalid("dimension", format!("must be 2 or 3, got {dim}")));
        }
        if c.name.trim().is_empty() {
            return Err(self.invalid("name", "must not be empty"));
        }
        let positive = |key: &str, v: f64| -> Result<(), CaseError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(self.invalid(key, format!("must be positive and finite, got {v}")))
            }
        };
        let vec_len = |key: &str, v: &[f64]| -> Result<(), CaseError> {
            if v.len() != dim {
                return Err(self.invalid(
                    key,
                    format!(
                        "needs {dim} components (dimension = {dim}), got {}",
                        v.len()
                    ),
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(self.invalid(key, "components must be finite"));
            }
            Ok(())
        };
        if let Some(g) = &c.constants.gravity {
            vec_len("constants.gravity", g)?;
        }
        vec_len("tank.min", &c.tank.min)?;
        vec_len("tank.max", &c.tank.max)?;
        let h_ratio = c.particles.h_over_d0;
        if !(MIN_H_OVER_D0..=MAX_H_OVER_D0).contains(&h_ratio) {
            return Err(self.invalid(
                "particles.h_over_d0",
                format!(
                    "must lie in [{MIN_H_OVER_D0}, {MAX_H_OVER_D0}] (the spec's 1.3; the \
                     kernel's support 3h must span the lattice), got {h_ratio}"
                ),
            ));
        }
        if c.particles.wall_layers == 0 {
            return Err(self.invalid("particles.wall_layers", "at least one layer is needed"));
        }
        // The solver's parameters: their ranges are the core's rules
        // (`isph_core::Params::validate`), named here by their keys.
        let checked = if dim == 2 {
            self.params::<2>().validate()
        } else {
            self.params::<3>().validate()
        };
        if let Err(e) = checked {
            return Err(self.invalid(param_key(e.param), e.message));
        }
        // What the case file alone can get wrong: keys that the scheme or the stepping
        // it names has no use for.
        if c.ppe.memory_fade.is_some() && c.scheme != SchemeKind::Isph {
            return Err(self.invalid(
                "ppe.memory_fade",
                "only applies to scheme = \"isph\" (the paper's scheme has no pressure memory)",
            ));
        }
        if c.time.cfl.is_some() && c.stepping() != Stepping::Cfl {
            return Err(self.invalid(
                "time.cfl",
                "only applies to CFL steps: remove it or set time.stepping = \"cfl\"",
            ));
        }
        positive("time.end", c.time.end)?;
        if let Some(g) = c.time.grid {
            // A grid far finer than the step would only cut every step into slivers.
            if !(g.is_finite() && g >= 1e-3 * c.dt()) {
                return Err(self.invalid(
                    "time.grid",
                    format!(
                        "must be finite and at least time.dt / 1000 = {:e} s, got {g}",
                        1e-3 * c.dt()
                    ),
                ));
            }
            // Fixed steps stay fixed (and the FMU's fixedInternalStepSize true) only on
            // a grid of whole steps.
            let k = (g / c.dt()).round();
            if c.stepping() == Stepping::Fixed && !(k >= 1.0 && (g - k * c.dt()).abs() <= 1e-9 * g)
            {
                return Err(self.invalid(
                    "time.grid",
                    format!(
                        "with fixed steps must be a whole number of steps of time.dt = {} s, \
                         got {g}",
                        c.dt()
                    ),
                ));
            }
        }
        positive("output.probe_interval", c.output.probe_interval)?;
        if let Some(f) = c.output.frame_interval {
            positive("output.frame_interval", f)?;
        }
        for k in 0..dim {
            if c.tank.max[k] <= c.tank.min[k] {
                return Err(self.invalid("tank.max", "every component must exceed tank.min"));
            }
            if c.tank.max[k] - c.tank.min[k] < 2.0 * c.particles.d0 {
                return Err(self.invalid("tank.max", "the tank must be at least two spacings wide"));
            }
        }
        let eps = 1e-9 * (1.0 + c.particles.d0);
        let inside_tank = |x: &[f64]| {
            (0..dim).all(|k| x[k] >= c.tank.min[k] - eps && x[k] <= c.tank.max[k] + eps)
        };
        if c.water.is_empty() {
            return Err(self.invalid("water", "the case needs at least one [[water]] block"));
        }
        for (i, w) in c.water.iter().enumerate() {
            vec_len(&format!("water.{i}.min"), &w.min)?;
            vec_len(&format!("water.{i}.max"), &w.max)?;
            if (0..dim).any(|k| w.max[k] <= w.min[k]) {
                return Err(
                    self.invalid(&format!("water.{i}.max"), "every component must exceed min")
                );
            }
            if !inside_tank(&w.min) || !inside_tank(&w.max) {
                return Err(self.invalid(&format!("water.{i}"), "water lies outside the tank"));
            }
        }
        if let Some(r) = &c.tank.reference {
            vec_len("tank.reference", r)?;
        }
        let mut names = if c.tank.split_walls {
            ["bottom", "left", "right", "front", "back", "lid"]
                .iter()
                .map(|w| format!("{}.{w}", c.tank.name))
                .collect()
        } else {
            vec![c.tank.name.clone()]
        };
        for (i, o) in c.obstacles.iter().enumerate() {
            if let Some(r) = &o.reference {
                vec_len(&format!("obstacles.{i}.reference"), r)?;
            }
            let (lo, hi) = match self.solids.get(i).and_then(Option::as_ref) {
                Some(s) => {
                    let (lo, hi) = s.bbox();
                    (lo[..dim].to_vec(), hi[..dim].to_vec())
                }
                None => {
                    vec_len(&format!("obstacles.{i}.min"), &o.min)?;
                    vec_len(&format!("obstacles.{i}.max"), &o.max)?;
                    if (0..dim).any(|k| o.max[k] <= o.min[k]) {
                        return Err(self.invalid(
                            &format!("obstacles.{i}.max"),
                            "every component must exceed min",
                        ));
                    }
                    (o.min.clone(), o.max.clone())
                }
            };
            if !inside_tank(&lo) || !inside_tank(&hi) {
                return Err(
                    self.invalid(&format!("obstacles.{i}"), "obstacle lies outside the tank")
                );
            }
            if names.contains(&o.name) {
                return Err(self.invalid(
                    &format!("obstacles.{i}.name"),
                    format!("body name `{}` is used twice", o.name),
                ));
            }
            names.push(o.name.clone());
        }
        for (i, p) in c.plugins.iter().enumerate() {
            if p.name().trim().is_empty() {
                return Err(self.invalid(&format!("plugins.{i}.name"), "must not be empty"));
            }
            if let PluginSpec::Ros2(x) = p {
                if let Some(ns) = &x.namespace {
                    if let Err(why) = ros_namespace_ok(&ros_namespace_absolute(ns)) {
                        return Err(self.invalid(&format!("plugins.{i}.namespace"), why));
                    }
                }
                if x.frame_id.trim().is_empty() {
                    return Err(self.invalid(&format!("plugins.{i}.frame_id"), "must not be empty"));
                }
            }
            if let PluginSpec::Iceoryx2(x) = p {
                if !(x.timeout.is_finite() && x.timeout > 0.0) {
                    return Err(self.invalid(
                        &format!("plugins.{i}.timeout"),
                        format!("must be positive and finite (s), got {}", x.timeout),
                    ));
                }
                if let Some(pre) = &x.prefix {
                    if pre.trim().is_empty() || pre.len() > 200 {
                        return Err(self.invalid(
                            &format!("plugins.{i}.prefix"),
                            "must be 1 to 200 characters",
                        ));
                    }
                }
            }
        }
        self.validate_tank_motion()?;
        let mut pnames: Vec<&str> = vec![];
        for (i, p) in c.probes.iter().enumerate() {
            let name = p.name();
            if name.is_empty() || name.contains([',', '"', '\n', '\r']) || name == "t" {
                return Err(self.invalid(
                    &format!("probes.{i}.name"),
                    format!("`{name}` is not a usable column name (non-empty, no commas, quotes or newlines, not `t`)"),
                ));
            }
            if pnames.contains(&name) {
                return Err(self.invalid(
                    &format!("probes.{i}.name"),
                    format!("probe name `{name}` is used twice"),
                ));
            }
            pnames.push(name);
            if let Some(b) = p.moves_with() {
                if !names.iter().any(|n| n == b) {
                    return Err(self.invalid(
                        &format!("probes.{i}.moves_with"),
                        format!("no body is named `{b}` (the bodies: {})", names.join(", ")),
                    ));
                }
            }
            match p {
                ProbeSpec::Pressure { position, .. }
                | ProbeSpec::Density { position, .. }
                | ProbeSpec::Height { position, .. } => {
                    let key = format!("probes.{i}.position");
                    vec_len(&key, position)?;
                    // Density probes may sit in the wall layers (to watch a dummy).
                    let layers = c.particles.wall_layers as f64 * c.particles.d0;
                    let in_walls = (0..dim).all(|k| {
                        position[k] >= c.tank.min[k] - layers - eps
                            && position[k] <= c.tank.max[k] + layers + eps
                    });
                    let ok = if matches!(p, ProbeSpec::Density { .. }) {
                        in_walls
                    } else {
                        inside_tank(position)
                    };
                    if !ok {
                        return Err(self.invalid(
                            &key,
                            format!(
                                "probe `{name}` at {position:?} lies outside the tank {:?}–{:?}",
                                c.tank.min, c.tank.max
                            ),
                        ));
                    }
                }
                ProbeSpec::Front { .. } => {}
            }
        }
        // The lattice the case asks for, before anything is allocated: the tank with
        // its wall layers, at d0 (an upper bound of fluid plus dummies).
        let d0 = c.particles.d0;
        let layers = f64::from(c.particles.wall_layers);
        let n = (0..dim)
            .map(|k| (c.tank.max[k] - c.tank.min[k]) / d0 + 2.0 * layers + 1.0)
            .product::<f64>();
        if n.is_nan() || n > MAX_PARTICLES as f64 {
            return Err(self.invalid(
                "particles.d0",
                format!(
                    "d0 = {d0} m asks for up to {n:.3e} particles in the tank, more than the \
                     {MAX_PARTICLES} one run may hold"
                ),
            ));
        }
        Ok(())
    }
}

impl LoadedCase {
    /// Read the obstacles' shapes: a polygon (2D, at least 3 finite vertices, of
    /// non-zero area) or an STL surface (3D, closed); a box has neither, and no
    /// obstacle both a shape and `min`/`max`.
    fn read_solids(&self) -> Result<Vec<Option<Solid>>, CaseError> {
        let dim = self.case.dimension;
        self.case
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let boxed = !o.min.is_empty() || !o.max.is_empty();
                match (&o.polygon, &o.stl) {
                    (Some(_), Some(_)) => Err(self.invalid(
                        &format!("obstacles.{i}.stl"),
                        "an obstacle is a polygon, a mesh or a box: not both `polygon` and `stl`",
                    )),
                    (Some(_), _) | (_, Some(_)) if boxed => Err(self.invalid(
                        &format!("obstacles.{i}.min"),
                        "a shaped obstacle (`polygon`, `stl`) takes no `min`/`max`",
                    )),
                    (Some(v), None) => {
                        let key = format!("obstacles.{i}.polygon");
                        if dim != 2 {
                            return Err(self
                                .invalid(&key, "polygons are 2D obstacles; a 3D one is an `stl`"));
                        }
                        if v.len() < 3 || v.iter().flatten().any(|x| !x.is_finite()) {
                            return Err(self.invalid(&key, "needs at least 3 finite vertices"));
                        }
                        let s = Solid::Polygon(v.clone());
                        if s.measure() <= 0.0 {
                            return Err(self.invalid(&key, "encloses no area"));
                        }
                        Ok(Some(s))
                    }
                    (None, Some(file)) => {
                        let key = format!("obstacles.{i}.stl");
                        if dim != 3 {
                            return Err(self.invalid(
                                &key,
                                "STL meshes are 3D obstacles; a 2D one is a `polygon`",
                            ));
                        }
                        let path = match &self.base_dir {
                            Some(d) => d.join(file),
                            None => std::path::PathBuf::from(file),
                        };
                        Solid::read_stl(&path).map(Some).map_err(|why| {
                            self.invalid(&key, format!("`{}`: {why}", path.display()))
                        })
                    }
                    (None, None) => Ok(None),
                }
            })
            .collect()
    }

    /// The moving tank's keys: `movable` or `motion`, a travel ≥ 0, sines with positive
    /// periods and finite amplitudes and phases, the degrees of freedom of the case's
    /// dimension, a ramp that fits before `stop`, sines or a CSV file.
    fn validate_tank_motion(&self) -> Result<(), CaseError> {
        let t = &self.case.tank;
        if let Some(v) = t.travel {
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.invalid("tank.travel", format!("must be finite and ≥ 0, got {v}")));
            }
            if !t.movable && t.motion.is_none() {
                return Err(self.invalid(
                    "tank.travel",
                    "only applies to a moving tank (`movable` or `[tank.motion]`)",
                ));
            }
        }
        let Some(m) = &t.motion else {
            return Ok(());
        };
        if t.movable {
            return Err(self.invalid(
                "tank.movable",
                "a tank moves either by its input (`movable = true`) or by `[tank.motion]`, not both",
            ));
        }
        if !(m.ramp.is_finite() && m.ramp >= 0.0) {
            return Err(self.invalid(
                "tank.motion.ramp",
                format!("must be finite and ≥ 0, got {}", m.ramp),
            ));
        }
        if let Some(stop) = m.stop {
            if !(stop.is_finite() && stop > 0.0 && stop >= 2.0 * m.ramp) {
                return Err(self.invalid(
                    "tank.motion.stop",
                    format!(
                        "must be positive and at least twice the ramp ({} s), got {stop}",
                        m.ramp
                    ),
                ));
            }
        }
        let dofs = [
            ("surge", &m.surge),
            ("sway", &m.sway),
            ("heave", &m.heave),
            ("roll", &m.roll),
            ("pitch", &m.pitch),
            ("yaw", &m.yaw),
        ];
        let three_d_only = ["surge", "pitch", "yaw"];
        let mut any = false;
        for (name, sine) in dofs {
            let Some(s) = sine else { continue };
            any = true;
            let key = format!("tank.motion.{name}");
            if self.case.dimension == 2 && three_d_only.contains(&name) {
                return Err(self.invalid(
                    &key,
                    "a 2D tank moves by sway (x), heave (y) and roll (about z) only",
                ));
            }
            if !(s.amplitude.is_finite() && s.phase.is_finite()) {
                return Err(self.invalid(&key, "amplitude and phase must be finite"));
            }
            if !(s.period.is_finite() && s.period > 0.0) {
                return Err(self.invalid(
                    &key,
                    format!("period must be positive and finite, got {}", s.period),
                ));
            }
        }
        match (&m.csv, any) {
            (Some(_), true) => Err(self.invalid(
                "tank.motion.csv",
                "a motion is either sines or a CSV file, not both",
            )),
            (Some(p), false) if p.trim().is_empty() => {
                Err(self.invalid("tank.motion.csv", "must name a file"))
            }
            (None, false) => {
                Err(self.invalid("tank.motion", "names no degree of freedom and no `csv`"))
            }
            _ => Ok(()),
        }
    }
}

/// The case key of a solver parameter.
fn param_key(p: Param) -> &'static str {
    match p {
        Param::D0 => "particles.d0",
        Param::H | Param::Eta2OverH2 => "particles.h_over_d0",
        Param::Rho0 => "constants.rho0",
        Param::Nu => "constants.nu",
        Param::Gravity => "constants.gravity",
        Param::Alpha => "ppe.alpha",
        Param::Tolerance => "ppe.tolerance",
        Param::AlphaTolerance => "ppe.alpha_tolerance",
        Param::DivergenceError => "ppe.divergence_error",
        Param::MaxIterations => "ppe.max_iterations",
        Param::Dt => "time.dt",
        Param::Cfl => "time.cfl",
        Param::SmagorinskyCs => "turbulence.cs",
        Param::SmagorinskyDelta => "turbulence.delta_over_h",
        Param::MemoryFade => "ppe.memory_fade",
        Param::SurfaceThreshold => "free_surface.threshold",
        Param::SurfaceDensityRatio => "free_surface.density_ratio",
        Param::MaxSpeed => "limits.max_speed",
        Param::EnergyFactor => "limits.energy_factor",
    }
}

/// The smallest `particles.h_over_d0` a case may set (support 3h = 1.5 d0).
pub const MIN_H_OVER_D0: f64 = 0.5;
/// The largest `particles.h_over_d0` a case may set (support 3h = 12 d0: about 450
/// neighbours in 2D, 7 000 in 3D).
pub const MAX_H_OVER_D0: f64 = 4.0;

/// The most particles (fluid and dummies, by the tank's lattice) a case may ask for:
/// checked before anything is allocated, so that a mistyped d0 is an error rather than
/// an out-of-memory abort. 2 × 10⁸ particles need about 400 GiB
/// ([`estimate_memory_bytes`]).
pub const MAX_PARTICLES: u64 = 200_000_000;

/// A ROS namespace made absolute as rclcpp and rclpy make a node's: `bar` is `/bar`;
/// an absolute one is returned as it is. Check the result with [`ros_namespace_ok`].
pub fn ros_namespace_absolute(ns: &str) -> String {
    if ns.starts_with('/') {
        ns.to_string()
    } else {
        format!("/{ns}")
    }
}

/// Check an absolute ROS 2 namespace: `/` or `/a/b_c` with segments of letters, digits
/// and single underscores, not starting with a digit.
pub fn ros_namespace_ok(ns: &str) -> Result<(), String> {
    if ns == "/" {
        return Ok(());
    }
    let Some(rest) = ns.strip_prefix('/') else {
        return Err(format!("`{ns}` must be absolute (start with /)"));
    };
    for seg in rest.split('/') {
        let ok = !seg.is_empty()
            && !seg.starts_with(|c: char| c.is_ascii_digit())
            && !seg.contains("__")
            && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ok {
            return Err(format!(
                "`{ns}` is not a ROS namespace: segment `{seg}` must be letters, digits and \
                 single underscores, not start with a digit, and not be empty"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
