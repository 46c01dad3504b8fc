//! Helpers of the FMU tests: bundle an FMU from a case with the crate's own bundler.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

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

/// The Python with FMPy: $ISPH_PYTHON, else the repository's `.venv`. `None` (skip)
/// when neither has it, except under CI, where it fails.
pub fn python() -> Option<PathBuf> {
    let cands: Vec<PathBuf> = std::env::var_os("ISPH_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([root().join(".venv/bin/python")])
        .collect();
    for p in cands {
        let ok = Command::new(&p)
            .args(["-c", "import fmpy"])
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
        panic!("no Python with fmpy: run .ci/run (it creates .venv) or set ISPH_PYTHON");
    }
    eprintln!("SKIPPED: no Python with the fmpy package (.venv/bin/python or $ISPH_PYTHON)");
    None
}
