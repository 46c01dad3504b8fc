//! `isph`: run, check and benchmark stabilized-ISPH cases.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

mod bench;
mod run;

/// Stabilized incompressible SPH (Asai et al. 2012) for dam-break and sloshing loads.
#[derive(Parser, Debug)]
#[command(name = "isph", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case: writes probes.csv, summary.json and particle frames to --out.
    Run {
        /// The case file (TOML); not with --resume, which takes the case from the
        /// restart file.
        #[arg(required_unless_present = "resume", conflicts_with = "resume")]
        case: Option<PathBuf>,
        /// Output directory (created). Default: out/<case name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a case key by its dotted path, e.g. --set time.end=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Add a plugin, run after the case's own [[plugins]] (repeatable): a C plugin
        /// library as NAME=PATH or NAME=PATH,CONFIG (PATH relative to the current
        /// directory), `iceoryx2` for the shared-memory adapter or `ros2` for the ROS 2
        /// adapter (each needs a build with `--features iceoryx2` / `ros2`;
        /// `isph-iox2 run` / `isph-ros2 run` always have theirs).
        #[arg(long = "plugin", value_name = "iceoryx2|ros2|NAME=PATH[,CONFIG]")]
        plugins: Vec<String>,
        /// Write a restart file (OUT/restart.isph, replaced each time) every S seconds
        /// of simulated time, at the first output time from then on.
        #[arg(long, value_name = "S")]
        checkpoint_interval: Option<f64>,
        /// Continue the killed or stopped run whose output folder is DIR from its
        /// restart file: the same case, overrides and plugins; its files continue as a
        /// straight run's would have.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "set", "plugins"])]
        resume: Option<PathBuf>,
    },
    /// Validate a case and print particle counts and the memory estimate, without running.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Also write the initial particles (fluid, walls, obstacles) as a VTK PolyData
        /// frame for ParaView (binary; `kind` 1 marks the dummies).
        #[arg(long, value_name = "FILE.vtp")]
        frame: Option<PathBuf>,
    },
    /// The hydrostatic preanalysis (Asai 2012, Sec. 4): run the still tank matching the
    /// case's d0 and Δt for a sweep of α in parallel, score each α (bottom-pressure
    /// error, pressure RMS, wall density error), report the stable range and the best
    /// α; writes calibrate.txt/.csv/.png, histories.csv and alpha.toml to --out.
    Calibrate {
        /// The case file (TOML) whose numerics are calibrated.
        case: PathBuf,
        /// Override a case key (repeatable), e.g. --set particles.d0=0.005.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output directory (created). Default: out/<case name>_calibrate.
        #[arg(long)]
        out: Option<PathBuf>,
        /// α values, comma-separated. Default: 0, 1e-5, 3e-5, …, 0.3, 1.
        #[arg(long, value_delimiter = ',')]
        alphas: Option<Vec<f64>>,
        /// Simulated time per run (s); the scores use its second half.
        #[arg(long, default_value_t = 2.0)]
        t_end: f64,
        /// Width of the still-water block (m).
        #[arg(long, default_value_t = 0.2)]
        width: f64,
        /// Depth of the still-water block (m).
        #[arg(long, default_value_t = 0.4)]
        depth: f64,
        /// Runs at the same time, one thread each (default: all cores).
        #[arg(long)]
        parallel: Option<usize>,
        /// Largest |mean bottom-pressure error| of a stable α (%).
        #[arg(long, default_value_t = 2.0)]
        max_p_error: f64,
        /// Largest bottom-pressure RMS of a stable α (% of the hydrostatic value).
        #[arg(long, default_value_t = 5.0)]
        max_rms: f64,
    },
    /// Benchmark: particle-steps per second, CG iterations, phase split and peak memory.
    Bench {
        /// Steps per measurement (after warm-up).
        #[arg(long, default_value_t = 150)]
        steps: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Directory holding the shipped cases.
        #[arg(long, default_value = "cases")]
        cases: PathBuf,
        /// Instead: the standard case cases/bench_dam_break_2d.toml: the baseline,
        /// AMG, AMG with CG to 1e-6, and that at Δt × 1.25 (α × 1.5625), with the
        /// SpMV bandwidth against memcpy.
        #[arg(long)]
        standard: bool,
        /// Instead: SPHERIC Test 2 (cases/spheric_test2.toml) at d0 = 0.02 m, the same
        /// four configurations, with peak memory.
        #[arg(long)]
        spheric: bool,
        /// Instead: the shipped standard case over its whole simulated time, then the
        /// speed peer (SPlisHSPlasH DFSPH on the same flow) by `--peer-script`, and the
        /// ratio of their wall times per simulated second.
        #[arg(long)]
        versus_peer: bool,
        /// Instead: the cost against N as shipped (the standard case's layout at d0 from
        /// 0.02 to 0.0035 m, 6 800 to 174 000 particles, then SPHERIC Test 2 in 3D at
        /// d0 = 0.02 and 0.0125 m): µs per particle-step, CG iterations, phase split,
        /// peak memory, `--steps` steps after 5 warm-up steps each.
        #[arg(long)]
        scaling: bool,
        /// The peer script (`run_splishsplash.sh dfsph WORKDIR`).
        #[arg(long, default_value = "../shared/peers/run_splishsplash.sh")]
        peer_script: PathBuf,
        /// The peer's working folder (its virtual environment and output).
        #[arg(long, default_value = "target/peer")]
        peer_dir: PathBuf,
    },
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    Ok(isph_runner::thread_pool(threads)?)
}

/// `--plugin NAME=PATH[,CONFIG]` as a case plugin entry with an absolute path;
/// `--plugin iceoryx2` as the iceoryx2 adapter with its defaults.
fn plugin_flag(flag: &str) -> Result<isph_case::PluginSpec> {
    if flag == "iceoryx2" {
        return Ok(isph_case::PluginSpec::Iceoryx2(Default::default()));
    }
    if flag == "ros2" {
        return Ok(isph_case::PluginSpec::Ros2(Default::default()));
    }
    let Some((name, rest)) = flag.split_once('=') else {
        bail!("--plugin `{flag}`: expected iceoryx2, ros2, NAME=PATH or NAME=PATH,CONFIG");
    };
    let (path, config) = rest.split_once(',').unwrap_or((rest, ""));
    if name.trim().is_empty() || path.trim().is_empty() {
        bail!("--plugin `{flag}`: NAME and PATH must not be empty");
    }
    let path = std::env::current_dir()
        .context("cannot read the current directory")?
        .join(path);
    Ok(isph_case::PluginSpec::C {
        name: name.to_string(),
        path: path.display().to_string(),
        config: config.to_string(),
    })
}

/// The adapter plugin kinds built into this program.
fn factories() -> Vec<&'static dyn isph_component::PluginFactory> {
    vec![
        #[cfg(feature = "iceoryx2")]
        &isph_iox2::Iox2Factory,
        #[cfg(feature = "ros2")]
        &isph_ros2::Ros2Factory,
    ]
}

fn load(case: &Path, set: &[String]) -> Result<isph_case::LoadedCase> {
    isph_case::load_file(case, set).with_context(|| format!("case {}", case.display()))
}

fn main() -> std::process::ExitCode {
    match run_main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => isph_runner::report_error(e.as_ref()),
    }
}

fn run_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            set,
            threads,
            plugins,
            checkpoint_interval,
            resume,
        } => {
            let mut opts = isph_runner::RunOptions {
                checkpoint_interval,
                resume: None,
            };
            let (loaded, case_dir, out) = if let Some(dir) = resume {
                let c = isph_runner::checkpoint::Checkpoint::read(&dir)?;
                let loaded = isph_runner::resumed_case(&c, &dir)?;
                let case_dir = c.record.case_dir.clone();
                eprintln!(
                    "{}: resuming from {} at t = {} s",
                    loaded.name,
                    dir.join(isph_runner::checkpoint::FILE).display(),
                    c.record.time
                );
                opts.resume = Some(c);
                (loaded, case_dir, dir)
            } else {
                let case = case.expect("clap requires a case without --resume");
                let mut loaded = load(&case, &set)?;
                for flag in &plugins {
                    loaded.case.plugins.push(plugin_flag(flag)?);
                }
                let out = out.unwrap_or_else(|| PathBuf::from("out").join(&loaded.name));
                // Absolute, so that a resumed run finds the case's relative paths from
                // any working directory.
                let dir = match case.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
                (loaded, Some(dir), out)
            };
            let pool = pool(threads)?;
            let n_threads = pool.current_num_threads();
            let s = pool.install(|| {
                isph_runner::run_with(
                    &loaded,
                    case_dir.as_deref(),
                    &out,
                    n_threads,
                    true,
                    &factories(),
                    &opts,
                )
            })?;
            // One line at the end, with a terminal or without (the progress bar is
            // cleared; a log or a pipe gets this alone).
            println!(
                "{}: t = {} s in {} steps, {:.1} s wall on {} threads, {} lost; files in {}",
                s.case,
                s.t_end,
                s.steps,
                s.wall_time_s,
                s.threads,
                s.n_lost,
                out.display()
            );
            Ok(())
        }
        Command::Check { case, set, frame } => {
            let loaded = load(&case, &set)?;
            match loaded.dimension {
                2 => run::check::<2>(&loaded, frame.as_deref()),
                _ => run::check::<3>(&loaded, frame.as_deref()),
            }
        }
        Command::Calibrate {
            case,
            set,
            out,
            alphas,
            t_end,
            width,
            depth,
            parallel,
            max_p_error,
            max_rms,
        } => {
            use isph_runner::calibrate::{calibrate, CalibrateOptions};
            let loaded = load(&case, &set)?;
            let mut o = CalibrateOptions {
                t_end,
                width,
                depth,
                max_p_error_percent: max_p_error,
                max_rms_percent: max_rms,
                ..Default::default()
            };
            if let Some(a) = alphas {
                o.alphas = a;
            }
            if let Some(p) = parallel {
                o.parallel = p;
            }
            let out = out
                .unwrap_or_else(|| PathBuf::from("out").join(format!("{}_calibrate", loaded.name)));
            let started = std::time::Instant::now();
            eprintln!(
                "calibrate {}: {} values of alpha, {} s each, {} at a time",
                loaded.name,
                o.alphas.len(),
                o.t_end,
                o.parallel
            );
            let cal = calibrate(&loaded.case, &o, &|r| {
                eprintln!(
                    "  alpha {:.2e}: {} ({:.0} s wall so far)",
                    r.alpha,
                    match &r.error {
                        Some(e) => format!("stopped at t = {:.3} s: {e}", r.t_reached),
                        None => format!(
                            "p error {:+.2} %, RMS {:.2} %, lost {}",
                            r.p_error_percent, r.p_rms_percent, r.lost
                        ),
                    },
                    started.elapsed().as_secs_f64()
                )
            })?;
            cal.write(&out)?;
            print!("{}", cal.table());
            println!("\n{}", cal.snippet());
            println!("wrote {}", out.display());
            Ok(())
        }
        Command::Bench {
            steps,
            threads,
            cases,
            standard,
            spheric,
            versus_peer,
            scaling,
            peer_script,
            peer_dir,
        } => {
            let pool = pool(threads)?;
            let n = pool.current_num_threads();
            if versus_peer {
                pool.install(|| bench::versus_peer(&cases, n, &peer_script, &peer_dir))
            } else if scaling {
                pool.install(|| bench::scaling(&cases, steps, n))
            } else if spheric {
                pool.install(|| bench::spheric(&cases, steps, n))
            } else if standard {
                pool.install(|| bench::standard(&cases, steps, n))
            } else {
                pool.install(|| bench::bench(&cases, steps, n))
            }
        }
    }
}
