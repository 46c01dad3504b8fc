//! `isph-runner`: runs a case to its end through the component with the standard
//! writers (probe CSV, VTK frames, summary JSON). It is the loop behind `isph run` and
//! behind the adapters' own binaries (`isph-iox2 run`), which add their plugin kinds.
#![warn(missing_docs)]

pub mod calibrate;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use isph_case::LoadedCase;
use isph_component::writers::{LoadsCsvWriter, ProbeCsvWriter, VtpFrameWriter};
use isph_component::{Component, ComponentError, PluginFactory};
use isph_io::{ProbeInfo, Summary};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output folder could not be created.
    #[error("cannot create the output folder {path}: {source}")]
    Output {
        /// The folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The component could not be built or initialized (bad case, plugin not loaded).
    #[error(transparent)]
    Setup(#[from] ComponentError),
    /// The summary could not be written.
    #[error(transparent)]
    Summary(#[from] isph_io::IoError),
    /// The worker threads could not be started (or `--threads 0`).
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
    /// The run stopped early; what was computed up to `time` is on disk.
    #[error("run stopped at t = {time:.6} s (probes up to then are in {}): {source}", probes.display())]
    Stopped {
        /// Simulated time reached (s).
        time: f64,
        /// The probe CSV.
        probes: PathBuf,
        /// Why.
        source: ComponentError,
    },
}

/// Print a binary's error for a user and return the failure exit code: the message and
/// its causes, one per line, and no stack backtrace, whatever `RUST_BACKTRACE` says
/// (a malformed case is the user's error, not the program's). For `fn main() ->
/// ExitCode` in place of returning the error from `main`, which prints anyhow's debug
/// form with a backtrace.
pub fn report_error(e: &(dyn std::error::Error + 'static)) -> std::process::ExitCode {
    eprintln!("Error: {e}");
    let mut cause = e.source();
    while let Some(c) = cause {
        eprintln!("  caused by: {c}");
        cause = c.source();
    }
    std::process::ExitCode::FAILURE
}

/// The rayon pool of a run: `threads` workers, or one per core when `None`. Results do
/// not depend on the count.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, RunError> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(RunError::Threads("--threads must be at least 1".into()));
        }
        b = b.num_threads(n);
    }
    b.build().map_err(|e| RunError::Threads(e.to_string()))
}

/// [`run`] inside a [`thread_pool`] of `threads` workers.
pub fn run_in_pool(
    case: &LoadedCase,
    case_dir: Option<&Path>,
    out: &Path,
    threads: Option<usize>,
    progress: bool,
    factories: &[&dyn PluginFactory],
) -> Result<Summary, RunError> {
    let pool = thread_pool(threads)?;
    let n = pool.current_num_threads();
    pool.install(|| run(case, case_dir, out, n, progress, factories))
}

/// Run statistics accumulated over steps.
#[derive(Debug, Default, Clone, Copy)]
pub struct Stats {
    /// Solver steps.
    pub steps: u64,
    /// CG iterations, summed.
    pub cg_total: u64,
    /// Largest CG iteration count of a step.
    pub cg_max: usize,
}

/// Run a loaded case to its end time through the component, with the probe-CSV and
/// VTK-frame writers as plugins after the case's own `[[plugins]]` (those of a kind
/// the component does not build itself come from `factories`), writing
/// `out/probes.csv`, `out/loads.csv` (when the case has bodies), `out/summary.json` and
/// the frames. The component couples at every
/// probe and frame time. `threads` is only recorded in the summary: the caller
/// installs the thread pool.
///
/// A run that stops early still writes its summary (with the error) and keeps the
/// probes written so far.
pub fn run(
    case: &LoadedCase,
    case_dir: Option<&Path>,
    out: &Path,
    threads: usize,
    progress: bool,
    factories: &[&dyn PluginFactory],
) -> Result<Summary, RunError> {
    std::fs::create_dir_all(out).map_err(|source| RunError::Output {
        path: out.to_path_buf(),
        source,
    })?;
    let mut comp =
        Component::from_case_with(case.clone(), case_dir.map(Path::to_path_buf), factories)?;
    let probe_dt = case.output.probe_interval;
    let frame_dt = case.output.frame_interval;
    comp.add_plugin(Box::new(ProbeCsvWriter::new(
        out.join("probes.csv"),
        probe_dt,
    )))?;
    if !comp.metadata().bodies.is_empty() {
        comp.add_plugin(Box::new(LoadsCsvWriter::new(
            out.join("loads.csv"),
            probe_dt,
        )))?;
    }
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
    if let Some(source) = error {
        return Err(RunError::Stopped {
            time: comp.time(),
            probes: out.join("probes.csv"),
            source,
        });
    }
    Ok(summary)
}
