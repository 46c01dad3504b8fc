//! Runs the Python package's pytest suite (`tests/test_component.py`) against the
//! extension module this build made: the module and the package's Python files are
//! put together in a scratch folder on `PYTHONPATH`, so the suite tests these sources
//! whatever `pip install` left in the environment. Needs a Python with pytest and
//! NumPy (.ci/run installs them into .venv); skips with a message elsewhere.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/support/peer_python.rs"]
mod peer_python;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// target/<profile>, from this test binary's path (target/<profile>/deps/pytest-…).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

#[test]
fn python_package_tests_pass() {
    let Some(py) = peer_python::python_with(&repo(), "pytest, numpy") else {
        return;
    };
    let module = profile_dir().join("lib_isph.so");
    assert!(
        module.exists(),
        "{} missing: the crate's cdylib",
        module.display()
    );
    let pkg_root = profile_dir().join("pytest-isph");
    let pkg = pkg_root.join("isph");
    let _ = std::fs::remove_dir_all(&pkg_root);
    std::fs::create_dir_all(&pkg).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/isph");
    for f in ["__init__.py", "__init__.pyi", "py.typed"] {
        std::fs::copy(src.join(f), pkg.join(f)).unwrap();
    }
    std::fs::copy(&module, pkg.join("_isph.abi3.so")).unwrap();
    let o = Command::new(py)
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests"))
        .env("PYTHONPATH", &pkg_root)
        .current_dir(repo())
        .output()
        .unwrap();
    let out = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("{out}");
    assert!(o.status.success(), "pytest failed:\n{out}");
    assert!(out.contains(" passed"), "{out}");
}
