//! A tank motion's CSV time series (`[tank.motion] csv`), read and checked at load.

use std::path::Path;

/// The degree-of-freedom names of a tank motion in a case of dimension `dim`.
pub fn motion_dofs(dim: u8) -> &'static [&'static str] {
    if dim == 2 {
        &["sway", "heave", "roll"]
    } else {
        &["surge", "sway", "heave", "roll", "pitch", "yaw"]
    }
}

/// Whether a degree of freedom is a rotation (rad) rather than a translation (m).
pub fn is_rotation(dof: &str) -> bool {
    matches!(dof, "roll" | "pitch" | "yaw")
}

/// A time series of tank degrees of freedom: times (s, increasing) and per column its
/// values (m or rad), starting at rest (every value 0 in the first row).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTable {
    /// The degree-of-freedom name of each column.
    pub columns: Vec<String>,
    /// The times (s).
    pub t: Vec<f64>,
    /// Per column, its values at the times.
    pub values: Vec<Vec<f64>>,
}

impl MotionTable {
    /// Read a table: a header `t,` then degree-of-freedom names, then rows of numbers;
    /// lines starting with `#` and blank lines are skipped.
    pub fn read(path: &Path, dim: u8) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
        let header: Vec<String> = lines
            .next()
            .ok_or("it is empty")?
            .1
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        if header.first().map(String::as_str) != Some("t") || header.len() < 2 {
            return Err("its header must be `t,` then degree-of-freedom names".into());
        }
        let dofs = motion_dofs(dim);
        for (k, name) in header[1..].iter().enumerate() {
            if !dofs.contains(&name.as_str()) {
                return Err(format!(
                    "column `{name}` is not a degree of freedom of a {dim}D tank ({})",
                    dofs.join(", ")
                ));
            }
            if header[1..k + 1].contains(name) {
                return Err(format!("column `{name}` appears twice"));
            }
        }
        let (mut t, mut values) = (Vec::new(), vec![Vec::new(); header.len() - 1]);
        for (n, line) in lines {
            let v: Vec<f64> = line
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("line {} is not numbers: `{line}`", n + 1))?;
            if v.len() != header.len() || v.iter().any(|x| !x.is_finite()) {
                return Err(format!(
                    "line {} needs {} finite values: `{line}`",
                    n + 1,
                    header.len()
                ));
            }
            if t.last().is_some_and(|&last| v[0] <= last) {
                return Err(format!("line {}: times must increase", n + 1));
            }
            if t.is_empty() && v[1..].iter().any(|x| *x != 0.0) {
                return Err(format!(
                    "line {}: the first row must be at rest (all values 0): the tank starts where \
                     the case builds it",
                    n + 1
                ));
            }
            t.push(v[0]);
            for (col, x) in values.iter_mut().zip(&v[1..]) {
                col.push(*x);
            }
        }
        if t.is_empty() {
            return Err("it has no rows".into());
        }
        Ok(Self {
            columns: header[1..].to_vec(),
            t,
            values,
        })
    }

    /// The largest |value| of the translations (m) and of the rotations (rad), summed.
    pub fn amplitudes(&self) -> (f64, f64) {
        let (mut tr, mut rot) = (0.0, 0.0);
        for (name, v) in self.columns.iter().zip(&self.values) {
            let a = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if is_rotation(name) {
                rot += a;
            } else {
                tr += a;
            }
        }
        (tr, rot)
    }
}
