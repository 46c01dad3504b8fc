//! The C ABI under random call sequences (tests/abi_fuzz.c): built with gcc against
//! libisph.so and run under AddressSanitizer + UndefinedBehaviorSanitizer (with leak
//! detection) and under valgrind memcheck. Every status checked, no memory error, no
//! leak, and a refused call changes nothing.
//!
//! `ISPH_ABI_FUZZ_CALLS` sets the calls per seed (default 1 500; four seeds under the
//! sanitizers, one of half that under valgrind).

mod common;
use common::*;
use std::process::Command;

fn calls() -> u64 {
    std::env::var("ISPH_ABI_FUZZ_CALLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500)
}

/// gcc the fuzzer with `flags`; the executable's path.
fn build(flags: &[&str], name: &str) -> std::path::PathBuf {
    let lib = lib_dir();
    let exe = scratch().join(name);
    run_ok(
        Command::new("gcc")
            .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
            .args(flags)
            .arg("-I")
            .arg(root().join("include"))
            .arg(root().join("crates/isph-capi/tests/abi_fuzz.c"))
            .arg("-L")
            .arg(&lib)
            .arg("-lisph")
            .arg(format!("-Wl,-rpath,{}", lib.display()))
            .args(["-lm", "-o"])
            .arg(&exe),
    );
    exe
}

/// Run and require exit 0, printing the fuzzer's own summary line.
fn run_fuzz(cmd: &mut Command, what: &str) {
    // cargo's LD_LIBRARY_PATH could load another libisph.so than the rpath's.
    let out = cmd.env_remove("LD_LIBRARY_PATH").output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{what}: {:?}\n{stdout}\n{}",
        out.status,
        &stderr[stderr.len().saturating_sub(20_000)..]
    );
    eprintln!("{what}: {}", stdout.trim());
}

#[test]
fn random_call_sequences_under_address_sanitizer() {
    if !tool("gcc") {
        return;
    }
    let exe = build(
        &[
            "-fsanitize=address,undefined",
            "-fno-omit-frame-pointer",
            "-fno-sanitize-recover=all",
        ],
        "abi_fuzz_asan",
    );
    for seed in 1..=4 {
        run_fuzz(
            Command::new(&exe)
                .args([seed.to_string(), calls().to_string()])
                .env("ASAN_OPTIONS", "detect_leaks=1:halt_on_error=1")
                .env("RAYON_NUM_THREADS", "2"),
            &format!("asan, seed {seed}"),
        );
    }
}

#[test]
fn random_call_sequences_under_valgrind() {
    if !tool("gcc") || !tool("valgrind") {
        return;
    }
    let exe = build(&[], "abi_fuzz_plain");
    run_fuzz(
        Command::new("valgrind")
            .args([
                "--error-exitcode=99",
                "--leak-check=full",
                "--errors-for-leak-kinds=definite,indirect",
                "--show-leak-kinds=definite,indirect",
                "-q",
            ])
            .arg(&exe)
            .args(["5".to_string(), (calls() / 2).max(50).to_string()])
            .env("RAYON_NUM_THREADS", "2"),
        "valgrind, seed 5",
    );
}
