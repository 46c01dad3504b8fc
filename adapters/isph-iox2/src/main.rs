//! `isph-iox2`: run a case with the iceoryx2 adapter plugged in.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use isph_case::{Iceoryx2Settings, PluginSpec};
use isph_runner::adapter::AdapterRunArgs;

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
        #[command(flatten)]
        common: AdapterRunArgs,
        /// Service-name prefix (default: the case's iceoryx2 plugin entry, else
        /// `isph/<case name>`).
        #[arg(long)]
        prefix: Option<String>,
        /// Wait for the consumer's command before each coupling step.
        #[arg(long)]
        lockstep: bool,
        /// Lockstep: seconds to wait for a command before stopping with an error.
        #[arg(long, value_name = "S")]
        timeout: Option<f64>,
        /// Do not publish the free-surface particles.
        #[arg(long)]
        no_free_surface: bool,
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
        common,
        prefix,
        lockstep,
        timeout,
        no_free_surface,
    } = Cli::parse().command;
    let mut loaded = common
        .load()
        .with_context(|| format!("case {}", common.case.display()))?;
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
    common.run(&loaded, &isph_iox2::Iox2Factory)?;
    Ok(())
}
