//! `isph-runner`: runs a case to its end through the component with the standard
//! writers (probe CSV, VTK frames, summary JSON). It is the loop behind `isph run` and
//! behind the adapters' own binaries (`isph-iox2 run`), which add their plugin kinds.
#![warn(missing_docs)]

pub mod adapter;
pub mod calibrate;
pub mod checkpoint;

use checkpoint::{Checkpoint, Record, RestartError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use isph_case::LoadedCase;
use isph_component::writers::{
    next_after, LoadsCsvWriter, ProbeCsvWriter, ResumeAt, VtpEncoding, VtpFrameWriter,
};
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
    /// A run option is out of range.
    #[error("{0}")]
    Options(String),
    /// The restart file to resume from cannot be used.
    #[error(transparent)]
    Restart(#[from] RestartError),
    /// A restart file could not be written; the run stopped there, with its summary and
    /// every row computed so far on disk.
    #[error("run stopped at t = {time:.6} s: the restart file could not be written")]
    Checkpoint {
        /// Simulated time reached (s).
        time: f64,
        /// Why.
        source: isph_io::IoError,
    },
    /// The run stopped early; what was computed up to `time` is on disk.
    #[error("run stopped at t = {time:.6} s (probes up to then are in {})", probes.display())]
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

/// Restart options of [`run_with`].
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Simulated seconds between restart files (`out/restart.isph`, written at the
    /// first coupling point at or after each multiple, so that the run's own coupling
    /// points, and so its results, stay those of a run without them); `None`: none.
    pub checkpoint_interval: Option<f64>,
    /// Continue the run of this restart point (its output folder is `out`): the probe
    /// and load files are cut back to the point, the frames after it written again, and
    /// the steps, CG counts and wall time carried on.
    pub resume: Option<Checkpoint>,
}

/// [`run_with`] without restart files.
pub fn run(
    case: &LoadedCase,
    case_dir: Option<&Path>,
    out: &Path,
    threads: usize,
    progress: bool,
    factories: &[&dyn PluginFactory],
) -> Result<Summary, RunError> {
    run_with(
        case,
        case_dir,
        out,
        threads,
        progress,
        factories,
        &RunOptions::default(),
    )
}

/// The case and case folder of a restart point, for [`run_with`]'s `case` and
/// `case_dir`.
pub fn resumed_case(c: &Checkpoint, dir: &Path) -> Result<LoadedCase, RestartError> {
    // Relative paths (meshes, a motion CSV) from the case's folder, as at the start.
    isph_case::load_in(&c.record.case, &[], c.record.case_dir.clone()).map_err(|e| RestartError {
        path: dir.join(checkpoint::FILE),
        why: format!("its case does not load: {e}"),
    })
}

/// Run a loaded case to its end time through the component, with the probe-CSV and
/// VTK-frame writers as plugins after the case's own `[[plugins]]` (those of a kind
/// the component does not build itself come from `factories`), writing
/// `out/probes.csv`, `out/loads.csv` (when the case has bodies), `out/summary.json` and
/// the frames. The component couples at every probe and frame time. `threads` is only
/// recorded in the summary: the caller installs the thread pool.
///
/// A run that stops early still writes its summary (with the error) and keeps the
/// probes written so far.
///
/// Restart files are written and read as `opts` says (`isph run --checkpoint-interval
/// S`, `isph run --resume DIR`). A resumed run continues bit for bit as the straight
/// run would have (`Component::restore_state`), so its probes.csv, loads.csv, frames
/// and summary (but its wall times) equal a straight run's.
pub fn run_with(
    case: &LoadedCase,
    case_dir: Option<&Path>,
    out: &Path,
    threads: usize,
    progress: bool,
    factories: &[&dyn PluginFactory],
    opts: &RunOptions,
) -> Result<Summary, RunError> {
    let ckpt_dt = opts
        .checkpoint_interval
        .or(opts.resume.as_ref().map(|c| c.record.checkpoint_interval));
    if let Some(ci) = ckpt_dt {
        if !(ci.is_finite() && ci > 0.0) {
            return Err(RunError::Options(format!(
                "--checkpoint-interval must be a positive number of seconds, not {ci}"
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(|source| RunError::Output {
        path: out.to_path_buf(),
        source,
    })?;
    let mut comp =
        Component::from_case_with(case.clone(), case_dir.map(Path::to_path_buf), factories)?;
    let probe_dt = case.output.probe_interval;
    let frame_dt = case.output.frame_interval;
    let encoding = match case.output.frame_format {
        isph_case::FrameFormat::Vtp => VtpEncoding::Binary,
        isph_case::FrameFormat::VtpAscii => VtpEncoding::Ascii,
    };
    let has_bodies = !comp.metadata().bodies.is_empty();
    let resume = opts.resume.as_ref();
    let restart_file = out.join(checkpoint::FILE);
    let refused = |why: &str| RestartError {
        path: restart_file.clone(),
        why: why.to_string(),
    };
    if resume.is_none() && restart_file.exists() {
        // A fresh run into a folder that holds another run's restart file: it no
        // longer describes the folder's files.
        std::fs::remove_file(&restart_file).map_err(|source| RunError::Output {
            path: restart_file.clone(),
            source,
        })?;
    }
    if let Some(c) = resume {
        let r = &c.record;
        let at = |file| ResumeAt { time: r.time, file };
        comp.add_plugin(Box::new(ProbeCsvWriter::resuming(
            out.join("probes.csv"),
            probe_dt,
            at(r.probes_len),
        )))?;
        if has_bodies {
            let len = r
                .loads_len
                .ok_or_else(|| refused("it records no loads.csv"))?;
            comp.add_plugin(Box::new(LoadsCsvWriter::resuming(
                out.join("loads.csv"),
                probe_dt,
                at(len),
            )))?;
        }
        if let Some(f) = frame_dt {
            let pvd = r
                .frames_pvd
                .clone()
                .ok_or_else(|| refused("it records no frames.pvd"))?;
            comp.add_plugin(Box::new(
                VtpFrameWriter::resuming(
                    out.to_path_buf(),
                    f,
                    ResumeAt {
                        time: r.time,
                        file: pvd,
                    },
                )
                .with_encoding(encoding),
            ))?;
        }
    } else {
        comp.add_plugin(Box::new(ProbeCsvWriter::new(
            out.join("probes.csv"),
            probe_dt,
        )))?;
        if has_bodies {
            comp.add_plugin(Box::new(LoadsCsvWriter::new(
                out.join("loads.csv"),
                probe_dt,
            )))?;
        }
        if let Some(f) = frame_dt {
            comp.add_plugin(Box::new(
                VtpFrameWriter::new(out.to_path_buf(), f).with_encoding(encoding),
            ))?;
        }
    }
    let mut stats = Stats::default();
    let (mut wall_before, mut phase_before) = (0.0, [0.0; 4]);
    if let Some(c) = resume {
        // Restored before the writers' initialize cuts their files back, so that a
        // state that does not restore leaves the folder as it was.
        comp.restore_state(&c.state)
            .map_err(|e| refused(&format!("its state does not restore: {e}")))?;
        let r = &c.record;
        if comp.time() != r.time {
            return Err(refused(&format!(
                "its record is at t = {} s, its state at t = {} s",
                r.time,
                comp.time()
            ))
            .into());
        }
        stats = Stats {
            steps: r.steps,
            cg_total: r.cg_total,
            cg_max: r.cg_max,
        };
        wall_before = r.wall_time_s;
        phase_before = r.phase_seconds;
    }
    comp.initialize()?;
    let mut next_ckpt = ckpt_dt.map(|ci| next_after(ci, comp.time()));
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
    let started = Instant::now();
    let mut error: Option<isph_component::ComponentError> = None;
    let mut ckpt_error: Option<isph_io::IoError> = None;
    let (mut k_probe, mut k_frame) = (1u64, 1u64);
    // The end is reached within the component's time resolution (a relative 1e-9,
    // Component::do_step), so that a time.end a hair off its grid ends the run.
    let end_tol = tol.max(1e-9 * end.abs().max(1.0));
    while comp.time() < end - end_tol {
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
        if let (Some(ci), Some(k)) = (ckpt_dt, next_ckpt) {
            if t >= k as f64 * ci - 1e-9 * ci {
                // The CSVs are synced before the restart file that records their
                // lengths is, so that the lengths hold after a power cut too.
                let len = |name: &str| {
                    let f = std::fs::File::open(out.join(name))?;
                    f.sync_all()?;
                    f.metadata().map(|m| m.len())
                };
                let checkpoint = (|| -> std::io::Result<Checkpoint> {
                    let record = Record {
                        case: toml::to_string(&case.case).map_err(std::io::Error::other)?,
                        case_dir: case_dir.map(Path::to_path_buf),
                        checkpoint_interval: ci,
                        time: t,
                        steps: stats.steps,
                        cg_total: stats.cg_total,
                        cg_max: stats.cg_max,
                        wall_time_s: wall_before + started.elapsed().as_secs_f64(),
                        phase_seconds: add_phases(phase_before, &comp.phase_times()),
                        probes_len: len("probes.csv")?,
                        loads_len: has_bodies.then(|| len("loads.csv")).transpose()?,
                        frames_pvd: frame_dt
                            .map(|_| std::fs::read_to_string(out.join("frames.pvd")))
                            .transpose()?,
                    };
                    let state = comp.save_state().map_err(std::io::Error::other)?;
                    Ok(Checkpoint { record, state })
                })();
                let written = checkpoint
                    .map_err(|source| isph_io::IoError {
                        path: restart_file.clone(),
                        source,
                    })
                    .and_then(|c| c.write(out));
                if let Err(e) = written {
                    ckpt_error = Some(e);
                    break;
                }
                next_ckpt = Some(next_after(ci, t));
            }
        }
        let el = started.elapsed().as_secs_f64().max(1e-9);
        bar.set_position(((t / end) * 1000.0) as u64);
        bar.set_message(format!(
            "{t:.4} s, {:.0} steps/s, CG {:.0}",
            stats.steps as f64 / el,
            stats.cg_total as f64 / stats.steps.max(1) as f64
        ));
    }
    if error.is_none() && ckpt_error.is_none() {
        if let Err(e) = comp.terminate() {
            error = Some(e);
        }
    }
    bar.finish_and_clear();
    let wall = wall_before + started.elapsed().as_secs_f64();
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
        phase_seconds: add_phases(phase_before, &pt),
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
        error: error.as_ref().map(|e| e.to_string()).or(ckpt_error
            .as_ref()
            .map(|e| format!("the restart file could not be written: {e}"))),
    };
    isph_io::write_summary(&out.join("summary.json"), &summary)?;
    if let Some(source) = ckpt_error {
        return Err(RunError::Checkpoint {
            time: comp.time(),
            source,
        });
    }
    if let Some(source) = error {
        return Err(RunError::Stopped {
            time: comp.time(),
            probes: out.join("probes.csv"),
            source,
        });
    }
    Ok(summary)
}

/// `before` (s per phase: neighbours, assembly, CG, other) plus the phase times `pt`.
fn add_phases(before: [f64; 4], pt: &isph_core::PhaseTimes) -> [f64; 4] {
    let now = [pt.neighbours, pt.assembly, pt.cg, pt.other];
    std::array::from_fn(|k| before[k] + now[k])
}
