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
        /// The case file (TOML).
        case: PathBuf,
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
    },
    /// Validate a case and print particle counts and the memory estimate, without running.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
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
        /// Instead: the standard case cases/bench_dam_break_2d.toml, baseline against
        /// the AMG preconditioner, with the SpMV bandwidth against memcpy.
        #[arg(long)]
        standard: bool,
        /// Instead: SPHERIC Test 2 (cases/spheric_test2.toml) at d0 = 0.02 m, baseline
        /// against AMG, with peak memory.
        #[arg(long)]
        spheric: bool,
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

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            set,
            threads,
            plugins,
        } => {
            let mut loaded = load(&case, &set)?;
            for flag in &plugins {
                loaded.case.plugins.push(plugin_flag(flag)?);
            }
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&loaded.name));
            let pool = pool(threads)?;
            let n_threads = pool.current_num_threads();
            pool.install(|| {
                isph_runner::run(&loaded, case.parent(), &out, n_threads, true, &factories())
            })?;
            Ok(())
        }
        Command::Check { case, set } => {
            let loaded = load(&case, &set)?;
            match loaded.dimension {
                2 => run::check::<2>(&loaded),
                _ => run::check::<3>(&loaded),
            }
        }
        Command::Bench {
            steps,
            threads,
            cases,
            standard,
            spheric,
        } => {
            let pool = pool(threads)?;
            let n = pool.current_num_threads();
            if spheric {
                pool.install(|| bench::spheric(&cases, steps, n))
            } else if standard {
                pool.install(|| bench::standard(&cases, steps, n))
            } else {
                pool.install(|| bench::bench(&cases, steps, n))
            }
        }
    }
}
