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
    let stepping = match setup.params.time_stepping {
        isph_core::TimeStepping::Cfl { cfl, dt_max } => {
            format!("CFL {cfl}, dt at most {dt_max} s")
        }
        isph_core::TimeStepping::Fixed { dt } => format!("fixed dt {dt} s"),
    };
    println!(
        "time            end {} s, {stepping}  ({} steps at the largest dt)",
        case.time.end,
        (case.time.end / case.dt()).ceil()
    );
    println!(
        "ppe             alpha {}, tolerance {:.1e} (alpha part {:.1e}), reference density {:.3} kg/m^3",
        case.ppe.alpha,
        case.tolerance(),
        case.ppe.alpha_tolerance,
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

/// One line naming the projection scheme a case runs (ARCHITECTURE.md, "The scheme").
fn projection<const D: usize>(p: &isph_core::Params<D>) -> String {
    match p.scheme {
        isph_core::Scheme::Isph { memory_fade } => format!(
            "isph: incremental (memory fade {memory_fade} s), Neumann wall rows, air ghosts, wall guard"
        ),
        isph_core::Scheme::Asai2012 => {
            "asai2012: the paper's (pressure projection, coupled wall rows, no air ghosts)".into()
        }
    }
}
