//! Helpers shared by the end-to-end tests.

use std::path::PathBuf;

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Load a shipped case with overrides.
pub fn case(name: &str, overrides: &[&str]) -> isph_case::LoadedCase {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    isph_case::load_file(&repo().join("cases").join(name), &ov).expect("case loads")
}

/// A fresh, empty scratch directory under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let d = repo().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// Build a 2D solver, its probes and a probe buffer from a shipped case.
pub fn solver2(
    name: &str,
    overrides: &[&str],
) -> (isph_core::Solver<2>, Vec<isph_core::Probe<2>>, Vec<f64>) {
    let s = case(name, overrides).build::<2>().expect("case builds");
    let v = vec![0.0; s.probes.len()];
    let solver = isph_core::Solver::new(s.params.clone(), s.particles).expect("solver builds");
    (solver, s.probes, v)
}

/// Overrides that give the paper's scheme (Asai 2012) as the shipped cases ran it
/// before they shipped the project's: `scheme = "asai2012"` at the fixed Δt = 1e-4 s
/// the cases' α was calibrated for, with the density surface test the cases set then.
pub const ASAI2012: [&str; 3] = [
    "scheme=asai2012",
    "time.dt=1e-4",
    "free_surface.criterion=density",
];
