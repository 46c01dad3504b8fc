//! `isph-iox2`: run a case with the iceoryx2 adapter plugged in.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use isph_case::{Iceoryx2Settings, PluginSpec};
use std::path::PathBuf;

/// Run an isph case and publish its probes, body loads and free surface over iceoryx2
/// shared memory after every coupling step (docs/iceoryx2.md).
#[derive(Parser, Debug)]
#[command(name = "isph-iox2", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case: writes probes.csv, summary.json and frames to --out as `isph run`
    /// does, and publishes every coupling step.
    Run {
        /// The case file (TOML).
        case: PathBuf,
        /// Service-name prefix (default: the case's iceoryx2 plugin entry, else
        /// `isph/<case name>`).
        #[arg(long)]
        prefix: Option<String>,
        /// Coupling step (s): publish (and, in lockstep, wait) this often. Sets
        /// `output.probe_interval`, so probes.csv has one row per coupling step.
        #[arg(long, value_name = "S")]
        coupling_dt: Option<f64>,
        /// Wait for the consumer's command before each coupling step.
        #[arg(long)]
        lockstep: bool,
        /// Lockstep: seconds to wait for a command before stopping with an error.
        #[arg(long, value_name = "S")]
        timeout: Option<f64>,
        /// Do not publish the free-surface particles.
        #[arg(long)]
        no_free_surface: bool,
        /// Output directory (created). Default: out/<case name>.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a case key by its dotted path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
}

fn main() -> std::process::ExitCode {
    match run_main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => isph_runner::report_error(e.as_ref()),
    }
}

fn run_main() -> Result<()> {
    let Command::Run {
        case,
        prefix,
        coupling_dt,
        lockstep,
        timeout,
        no_free_surface,
        out,
        mut set,
        threads,
    } = Cli::parse().command;
    if let Some(dt) = coupling_dt {
        set.push(format!("output.probe_interval={dt}"));
    }
    let mut loaded =
        isph_case::load_file(&case, &set).with_context(|| format!("case {}", case.display()))?;
    // The case's own iceoryx2 entry, or a new one; flags override its settings.
    let s = loaded.case.plugin_or_insert(
        |p| match p {
            PluginSpec::Iceoryx2(s) => Some(s),
            _ => None,
        },
        || PluginSpec::Iceoryx2(Iceoryx2Settings::default()),
    );
    if let Some(p) = prefix {
        if p.trim().is_empty() {
            bail!("--prefix must not be empty");
        }
        s.prefix = Some(p);
    }
    if lockstep {
        s.lockstep = true;
    }
    if let Some(t) = timeout {
        if !(t.is_finite() && t > 0.0) {
            bail!("--timeout must be positive and finite (s), got {t}");
        }
        s.timeout = t;
    }
    if no_free_surface {
        s.free_surface = false;
    }
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&loaded.name));
    let factory = isph_iox2::Iox2Factory;
    isph_runner::run_in_pool(&loaded, case.parent(), &out, threads, true, &[&factory])?;
    Ok(())
}
