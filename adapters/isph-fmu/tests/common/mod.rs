//! Helpers of the FMU tests: bundle an FMU from a case with the crate's own bundler.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The FMU library cargo built next to the test executables (target/<profile>/).
pub fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap();
    let lib = dir.join("libisph_fmu.so");
    assert!(lib.exists(), "{} not built", lib.display());
    lib
}

/// Bundle `case` into `<tmp>/<name>.fmu`.
pub fn bundle(case: &str, name: &str) -> PathBuf {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.fmu"));
    let o = Command::new(env!("CARGO_BIN_EXE_isph-fmu-bundle"))
        .arg("--case")
        .arg(root().join(case))
        .arg("--out")
        .arg(&out)
        .arg("--library")
        .arg(library())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "bundling failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[path = "../../../../tests/support/peer_python.rs"]
mod peer_python;

/// The Python with the PyPI `fmpy` package (see `peer_python::python_with`).
pub fn python() -> Option<PathBuf> {
    peer_python::python_with(&root(), "fmpy")
}
