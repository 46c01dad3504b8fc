//! `isph run` and `isph check`.

use anyhow::Result;
use isph_case::LoadedCase;
use isph_core::Solver;

/// `isph check`: validate, build the particles, print counts and the memory estimate;
/// with `frame`, write the initial particles there as a VTP frame.
pub fn check<const D: usize>(case: &LoadedCase, frame: Option<&std::path::Path>) -> Result<()> {
    let setup = case.build::<D>()?;
    if let Some(path) = frame {
        isph_io::write_vtp(path, &setup.particles, isph_io::VtpEncoding::Binary)?;
        println!(
            "frame           {} ({} particles)",
            path.display(),
            setup.particles.len()
        );
    }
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

/// One line naming the scheme a case runs, choice by choice (ARCHITECTURE.md, "The
/// scheme").
fn projection<const D: usize>(p: &isph_core::Params<D>) -> String {
    use isph_core::{Projection, Scheme, SurfaceModel, WallGuard, WallRows};
    let s = p.scheme;
    let projection = match s.projection {
        Projection::Pressure => "pressure projection".to_string(),
        Projection::Incremental { memory_fade } => {
            format!("incremental (memory fade {memory_fade} s)")
        }
    };
    let surface = match s.surface {
        SurfaceModel::Dirichlet => "p = 0 at the surface particles",
        SurfaceModel::AirGhosts => "air ghosts",
    };
    let rows = match s.wall_rows {
        WallRows::Coupled => "coupled wall rows",
        WallRows::Neumann => "Neumann wall rows",
    };
    let guard = match s.wall_guard {
        WallGuard::Off => "no wall guard",
        WallGuard::QuarterSpacing => "wall guard",
    };
    let choices = format!("{projection}, {surface}, {rows}, {guard}");
    if s == Scheme::ASAI_2012 {
        format!("asai2012: the paper's ({choices})")
    } else if matches!(s.projection, Projection::Incremental { memory_fade }
        if s == Scheme::isph(memory_fade))
    {
        format!("isph: {choices}")
    } else {
        format!("custom: {choices}")
    }
}
