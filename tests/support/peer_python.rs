//! Finding the Python that carries a test's peer package; shared by the adapters'
//! tests (`#[path]`-included, so it needs no crate of its own).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The Python that can `import module`: $ISPH_PYTHON, else `<root>/.venv/bin/python`
/// (what .ci/run installs). `None` (the test skips with a message) when neither can,
/// except under CI, where the missing peer is a failure.
pub fn python_with(root: &Path, module: &str) -> Option<PathBuf> {
    let cands: Vec<PathBuf> = std::env::var_os("ISPH_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([root.join(".venv/bin/python")])
        .collect();
    for p in cands {
        let ok = Command::new(&p)
            .args(["-c", &format!("import {module}")])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        if ok {
            return Some(p);
        }
    }
    if std::env::var_os("CI").is_some() {
        panic!("no Python with {module}: run .ci/run (it creates .venv) or set ISPH_PYTHON");
    }
    eprintln!("SKIPPED: no Python with the {module} package (.venv/bin/python or $ISPH_PYTHON)");
    None
}
