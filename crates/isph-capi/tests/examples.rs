//! The embedding examples, built and run against the static and shared libraries, give
//! exactly the numbers of the Rust component: C (gcc, static and shared), C++ (header
//! compile check), Python (ctypes) and Fortran (gfortran, iso_c_binding).
//!
//! A missing compiler or interpreter skips its part with a message, except under CI
//! (`CI` set), where `.ci/run` installs them and a missing one is a failure.

mod common;
use common::*;
use isph_component::Component;
use std::path::Path;
use std::process::{Child, Command, Stdio};

/// (t, p_corner, fx_right, substeps) per coupling step, from `k=v` tokens.
fn parse(stdout: &str) -> Vec<[f64; 4]> {
    stdout
        .lines()
        .filter(|l| l.starts_with("t="))
        .map(|l| {
            let mut v = [0.0; 4];
            for (k, tok) in l.split_whitespace().enumerate().take(4) {
                let val = tok.split_once('=').expect("k=v").1;
                v[k] = val
                    .parse()
                    .unwrap_or_else(|_| panic!("bad number in `{l}`"));
            }
            v
        })
        .collect()
}

fn finish(child: Child, what: &str) -> Vec<[f64; 4]> {
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{what} failed:\n{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    parse(&stdout)
}

/// The same loop through the Rust API.
fn reference(case: &Path, t_end: f64, h: f64) -> Vec<[f64; 4]> {
    let mut c = Component::from_file(case, &[]).unwrap();
    c.initialize().unwrap();
    let corner = c.probe_index("p_corner").unwrap();
    let right = c.body_index("tank.right").unwrap();
    let n = (t_end / h + 0.5) as usize;
    let mut rows = Vec::new();
    for _ in 0..n {
        let r = c.do_step(c.time(), h).unwrap();
        let o = c.outputs();
        rows.push([
            o.time,
            o.probes[corner],
            o.loads[right].force[0],
            r.substeps as f64,
        ]);
    }
    rows
}

fn assert_same(what: &str, got: &[[f64; 4]], want: &[[f64; 4]]) {
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: {} rows, expected {}",
        got.len(),
        want.len()
    );
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g == w, "{what}, step {k}: {g:?} != Rust component {w:?}");
    }
}

#[test]
fn examples_match_the_rust_component() {
    let root = root();
    let lib = lib_dir();
    let tmp = scratch();
    let case = root.join("cases/dam_break_2d.toml");
    let case_s = case.to_str().unwrap().to_string();
    let mut children: Vec<(&str, Child, f64)> = Vec::new();
    if tool("gcc") {
        let main = root.join("examples/c_embed/main.c");
        let inc = root.join("include");
        let stat = tmp.join("c_static");
        run_ok(
            Command::new("gcc")
                .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-I"])
                .arg(&inc)
                .arg(&main)
                .arg(lib.join("libisph.a"))
                .args(["-lpthread", "-ldl", "-lm", "-o"])
                .arg(&stat),
        );
        let dynm = tmp.join("c_shared");
        run_ok(
            Command::new("gcc")
                .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-I"])
                .arg(&inc)
                .arg(&main)
                .arg("-L")
                .arg(&lib)
                .arg("-lisph")
                .arg(format!("-Wl,-rpath,{}", lib.display()))
                .arg("-o")
                .arg(&dynm),
        );
        // The full 0.5 s of the issue (the water reaches the right wall at ~0.3 s).
        let c1 = Command::new(&stat)
            .args([&case_s, "0.5", "0.01"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        children.push(("C (static)", c1, 0.5));
        // cargo's LD_LIBRARY_PATH (its target folder) would take precedence over the
        // rpath and could load an older libisph.so than `lib`'s.
        let c2 = Command::new(&dynm)
            .env_remove("LD_LIBRARY_PATH")
            .args([&case_s, "0.5", "0.01"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        children.push(("C (shared)", c2, 0.5));
    }
    if tool("python3") {
        let c = Command::new("python3")
            .arg(root.join("examples/python_ctypes/dam_break.py"))
            .arg("--lib")
            .arg(lib.join("libisph.so"))
            .args(["--case", &case_s, "--t-end", "0.5", "--h", "0.01"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        children.push(("Python (ctypes)", c, 0.5));
    }
    if tool("gfortran") {
        let exe = tmp.join("fortran");
        run_ok(
            Command::new("gfortran")
                .args(["-std=f2008", "-Wall", "-Wextra", "-Werror"])
                .arg(root.join("examples/fortran_embed/dam_break.f90"))
                .arg("-L")
                .arg(&lib)
                .arg("-lisph")
                .arg(format!("-Wl,-rpath,{}", lib.display()))
                .arg("-o")
                .arg(&exe),
        );
        let c = Command::new(&exe)
            .env_remove("LD_LIBRARY_PATH")
            .args([&case_s, "0.5", "0.01"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        children.push(("Fortran", c, 0.5));
    }
    let want = reference(&case, 0.5, 0.01);
    for (what, child, t_end) in children {
        let got = finish(child, what);
        let n = (t_end / 0.01 + 0.5) as usize;
        assert_same(what, &got, &want[..n]);
        eprintln!(
            "{what}: {} steps identical; last t = {}, p_corner = {} Pa, fx_right = {} N/m",
            got.len(),
            got[n - 1][0],
            got[n - 1][1],
            got[n - 1][2]
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn header_compiles_as_cxx() {
    if !tool("g++") {
        return;
    }
    let root = root();
    run_ok(
        Command::new("g++")
            .args([
                "-x",
                "c++",
                "-std=c++17",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-fsyntax-only",
                "-I",
            ])
            .arg(root.join("include"))
            .arg(root.join("examples/c_embed/main.c")),
    );
}
