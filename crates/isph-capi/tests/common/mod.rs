//! What the tests that build C programs against the libraries share.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The newest modification time of the sources the C libraries are built from (the
/// crates' `.rs` files and manifests, outside their `tests/` folders).
fn newest_source(dir: &Path) -> std::time::SystemTime {
    let mut newest = std::time::SystemTime::UNIX_EPOCH;
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if path.is_dir() {
            if name != "tests" && name != "target" {
                newest = newest.max(newest_source(&path));
            }
        } else if path.extension().is_some_and(|e| e == "rs") || name == "Cargo.toml" {
            newest = newest.max(entry.metadata().unwrap().modified().unwrap());
        }
    }
    newest
}

/// The folder holding libisph.a and libisph.so of this profile. `cargo test` builds
/// only the rlib, so when the libraries are not next to the test's deps/ (from an
/// earlier `cargo build`), or are older than a source they are built from, build them
/// here in a separate target folder (like trybuild; the outer cargo keeps its own
/// target folder locked). Same sources, compiler and profile, so the same machine code
/// as the Rust reference of the test.
pub fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().parent().unwrap().to_path_buf();
    let have = |d: &Path| d.join("libisph.a").exists() && d.join("libisph.so").exists();
    let fresh = |d: &Path| {
        let built = |f: &str| std::fs::metadata(d.join(f)).and_then(|m| m.modified()).ok();
        let newest = newest_source(&root().join("crates"));
        matches!((built("libisph.a"), built("libisph.so")), (Some(a), Some(s)) if a >= newest && s >= newest)
    };
    if fresh(&dir) {
        return dir;
    }
    let target = root().join("target/capi-examples");
    let release = !cfg!(debug_assertions);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args(["build", "-p", "isph-capi", "--lib", "--target-dir"])
        .arg(&target)
        .current_dir(root());
    if release {
        cmd.arg("--release");
    }
    run_ok(&mut cmd);
    let dir = target.join(if release { "release" } else { "debug" });
    assert!(have(&dir), "no libisph.a/.so in {}", dir.display());
    dir
}

pub fn tool(name: &str) -> bool {
    let ok = Command::new(name)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "`{name}` is required under CI"
        );
        eprintln!("SKIPPED: `{name}` is not installed");
    }
    ok
}

pub fn scratch() -> PathBuf {
    let d = std::env::temp_dir().join(format!("isph-capi-examples-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn run_ok(cmd: &mut Command) {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
