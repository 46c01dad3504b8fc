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
mod motion_table;
pub use motion_table::{is_rotation, motion_dofs, MotionTable};
mod shape;
mod validate;
pub use shape::Solid;
pub mod defaults;
pub mod schema;

pub use build::{estimate_memory_bytes, BodyInfo, Setup};
pub use schema::*;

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
    /// The tank motion's CSV table (`[tank.motion] csv`), read at load.
    pub motion_table: Option<MotionTable>,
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
        motion_table: None,
    };
    loaded.solids = loaded.read_solids()?;
    loaded.motion_table = loaded.read_motion_table()?;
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
