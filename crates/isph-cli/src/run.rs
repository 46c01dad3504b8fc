//! `isph run` and `isph check`.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use isph_case::LoadedCase;
use isph_component::writers::{ProbeCsvWriter, VtpFrameWriter};
use isph_component::Component;
use isph_core::Solver;
use isph_io::{ProbeInfo, Summary};
use std::path::Path;
use std::time::Instant;

/// Run statistics accumulated over steps.
#[derive(Debug, Default, Clone, Copy)]
pub struct Stats {
    pub steps: u64,
    pub cg_total: u64,
    pub cg_max: usize,
}

/// Run a loaded case to its end time through the component, with the probe-CSV and
/// VTK-frame writers as plugins (plus the case's own `[[plugins]]`), writing to `out`.
pub fn run(
    case: &LoadedCase,
    case_dir: Option<&Path>,
    out: &Path,
    threads: usize,
    progress: bool,
) -> Result<Summary> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut comp = Component::from_case(case.clone(), case_dir.map(Path::to_path_buf))?;
    let probe_dt = case.output.probe_interval;
    let frame_dt = case.output.frame_interval;
    comp.add_plugin(Box::new(ProbeCsvWriter::new(
        out.join("probes.csv"),
        probe_dt,
    )))?;
    if let Some(f) = frame_dt {
        comp.add_plugin(Box::new(VtpFrameWriter::new(out.to_path_buf(), f)))?;
    }
    comp.initialize()?;
    let (n_fluid, n_wall) = comp.particle_counts();
    let end = case.time.end;
    let tol = 1e-9 * probe_dt.min(frame_dt.unwrap_or(f64::INFINITY));
    let bar = if progress {
        ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
            .expect("valid template"),
    );
    let mut stats = Stats::default();
    let started = Instant::now();
    let mut error: Option<isph_component::ComponentError> = None;
    let (mut k_probe, mut k_frame) = (1u64, 1u64);
    while comp.time() < end - tol {
        let t = comp.time();
        // Couple at the next output time: probe or frame, whichever comes first.
        while k_probe as f64 * probe_dt <= t + tol {
            k_probe += 1;
        }
        let mut target = end.min(k_probe as f64 * probe_dt);
        if let Some(f) = frame_dt {
            while k_frame as f64 * f <= t + tol {
                k_frame += 1;
            }
            target = target.min(k_frame as f64 * f);
        }
        match comp.do_step(t, target - t) {
            Ok(rep) => {
                stats.steps += rep.substeps as u64;
                stats.cg_total += rep.cg_iterations;
                stats.cg_max = stats.cg_max.max(rep.cg_iterations_max as usize);
            }
            Err(e) => {
                error = Some(e);
                break;
            }
        }
        let t = comp.time();
        let el = started.elapsed().as_secs_f64().max(1e-9);
        bar.set_position(((t / end) * 1000.0) as u64);
        bar.set_message(format!(
            "{t:.4} s, {:.0} steps/s, CG {:.0}",
            stats.steps as f64 / el,
            stats.cg_total as f64 / stats.steps.max(1) as f64
        ));
    }
    if error.is_none() {
        if let Err(e) = comp.terminate() {
            error = Some(e);
        }
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let pt = comp.phase_times();
    let dim = case.dimension as usize;
    let summary = Summary {
        case: case.name.clone(),
        dimension: dim,
        n_fluid,
        n_wall,
        steps: stats.steps,
        t_end: comp.time(),
        wall_time_s: wall,
        cg_iterations_mean: stats.cg_total as f64 / stats.steps.max(1) as f64,
        cg_iterations_max: stats.cg_max,
        particle_steps_per_second: (n_fluid + n_wall) as f64 * stats.steps as f64 / wall.max(1e-9),
        phase_seconds: [pt.neighbours, pt.assembly, pt.cg, pt.other],
        threads,
        n_lost: comp.lost_particles(),
        probes: comp
            .metadata()
            .probes
            .iter()
            .map(|p| ProbeInfo {
                name: p.name.clone(),
                kind: p.kind.into(),
                unit: p.unit.into(),
                position: p.position.map(|x| x[..dim].to_vec()),
            })
            .collect(),
        error: error.as_ref().map(|e| e.to_string()),
    };
    isph_io::write_summary(&out.join("summary.json"), &summary)?;
    if let Some(e) = error {
        return Err(e).with_context(|| {
            format!(
                "run stopped; probes up to t = {:.6} s are in {}",
                comp.time(),
                out.join("probes.csv").display()
            )
        });
    }
    Ok(summary)
}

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
