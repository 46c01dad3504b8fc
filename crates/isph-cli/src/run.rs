//! `isph run` and `isph check`.

use anyhow::Result;
use isph_case::LoadedCase;
use isph_core::Solver;

/// `isph check`: validate, build the particles, print counts and the memory estimate.
pub fn check<const D: usize>(case: &LoadedCase) -> Result<()> {
    let setup = case.build::<D>()?;
    let n = setup.particles.len();
    let solver = Solver::new(setup.params.clone(), setup.particles.clone())?;
    let mem = isph_case::estimate_memory_bytes(n, D, case.particles.h_over_d0);
    println!("case            {} ({}D)", case.name, D);
    println!("fluid particles {}", setup.particles.n_fluid());
    for b in &setup.bodies {
        println!(
            "body            {} ({} dummy particles)",
            b.name, b.n_particles
        );
    }
    println!("total particles {n}");
    println!("neighbour pairs {}", solver.n_pairs());
    println!("memory estimate {:.1} MiB", mem as f64 / (1024.0 * 1024.0));
    println!(
        "time            end {} s, dt {} s{}  ({} steps at dt)",
        case.time.end,
        case.time.dt,
        case.time
            .cfl
            .map(|c| format!(", CFL {c}"))
            .unwrap_or_default(),
        (case.time.end / case.time.dt).ceil()
    );
    println!(
        "ppe             alpha {}, tolerance {:.1e}, reference density {:.3} kg/m^3",
        case.ppe.alpha,
        case.ppe.tolerance,
        solver.reference_density()
    );
    println!("projection      {}", projection(&setup.params));
    for p in &setup.probes {
        println!(
            "probe           {} ({}, {}){}",
            p.name,
            p.kind.name(),
            p.kind.unit(),
            p.kind
                .position()
                .map(|x| format!(" at {:?}", x.as_slice()))
                .unwrap_or_default()
        );
    }
    Ok(())
}

/// One line naming the projection scheme a case runs (ARCHITECTURE.md, "Which scheme a
/// case uses"): the paper's, the still-water projection, or another mix of the
/// extensions.
fn projection<const D: usize>(p: &isph_core::Params<D>) -> String {
    let neumann = p.wall_rows == isph_core::WallRows::Neumann;
    if !p.air_ghosts && !neumann && !p.incremental && p.exact_projection.is_none() {
        return "the paper's (non-incremental, Morris wall rows, no air ghosts)".into();
    }
    let mut parts = Vec::new();
    if p.incremental {
        parts.push(format!(
            "incremental (memory fade {} s)",
            p.incremental_fade
        ));
    } else if let Some(eps) = p.exact_projection {
        parts.push(format!("exact (epsilon {eps})"));
    } else {
        parts.push("non-incremental".to_string());
    }
    parts.push(format!(
        "{} wall rows",
        if neumann { "Neumann" } else { "Morris" }
    ));
    parts.push(
        if p.air_ghosts {
            "air ghosts"
        } else {
            "no air ghosts"
        }
        .to_string(),
    );
    let name = if p.incremental && neumann && p.air_ghosts {
        "still-water: "
    } else {
        ""
    };
    format!("{name}{}", parts.join(", "))
}
