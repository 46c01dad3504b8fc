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

/// Overrides that turn the still tank's extensions off and give the paper's scheme
/// (Asai 2012; the dam break ships it): no air ghosts (its gradient forms), the Morris
/// wall rows, the non-incremental projection.
pub const PAPER_FORMS: [&str; 3] = [
    "free_surface.air_ghosts=false",
    "ppe.wall_rows=morris",
    "ppe.incremental=false",
];

/// Overrides that keep the still tank's air ghosts and Neumann wall rows but turn the
/// incremental correction off (for the extensions' tests that predate it or exclude it).
pub const NOT_INCREMENTAL: [&str; 1] = ["ppe.incremental=false"];

/// Overrides that give the still-water projection that cases/hydrostatic_2d.toml ships
/// (air ghosts, Neumann wall rows, the incremental correction with its default memory
/// fade) on a case that does not set it, such as the dam break. The first two alone
/// give the ghosts with the Neumann rows and no increment.
pub const STILL_WATER: [&str; 3] = [
    "free_surface.air_ghosts=true",
    "ppe.wall_rows=neumann",
    "ppe.incremental=true",
];
