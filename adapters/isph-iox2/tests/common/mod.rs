//! Shared helpers of the adapter tests: each test runs the real `isph-iox2` binary
//! under its own service prefix, so tests run in parallel without crosstalk.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A service prefix no other test or run uses.
pub fn prefix(test: &str) -> String {
    format!("isph-test/{}-{test}", std::process::id())
}

/// A fresh output folder under the target dir.
pub fn out_dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("iox2-{test}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Start `isph-iox2 run CASE` with these extra arguments; stdout/stderr piped.
pub fn adapter(case: &str, prefix: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_isph-iox2"))
        .arg("run")
        .arg(root().join(case))
        .args(["--prefix", prefix, "--threads", "1", "--out"])
        .arg(out)
        .args(extra)
        .env("IOX2_LOG_LEVEL", "Error")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start isph-iox2")
}

#[path = "../../../../tests/support/peer_python.rs"]
mod peer_python;

/// The Python with the PyPI `iceoryx2` package (see `peer_python::python_with`).
pub fn python() -> Option<PathBuf> {
    peer_python::python_with(&root(), "iceoryx2")
}

/// Read a probes CSV: header and rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    isph_io::read_probe_csv(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Wait for a child with a deadline, reading its output meanwhile; kill it and panic
/// when it overruns.
pub fn wait_with_output(mut child: Child, secs: u64, what: &str) -> std::process::Output {
    use std::io::Read;
    let mut so = child.stdout.take();
    let mut se = child.stderr.take();
    let t_out = std::thread::spawn(move || {
        let mut b = Vec::new();
        if let Some(s) = so.as_mut() {
            let _ = s.read_to_end(&mut b);
        }
        b
    });
    let t_err = std::thread::spawn(move || {
        let mut b = Vec::new();
        if let Some(s) = se.as_mut() {
            let _ = s.read_to_end(&mut b);
        }
        b
    });
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    let status = loop {
        if let Some(st) = child.try_wait().expect("poll child") {
            break st;
        }
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            let err = t_err.join().unwrap_or_default();
            panic!(
                "{what} did not finish within {secs} s; stderr:\n{}",
                String::from_utf8_lossy(&err)
            );
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: t_out.join().unwrap_or_default(),
        stderr: t_err.join().unwrap_or_default(),
    }
}
