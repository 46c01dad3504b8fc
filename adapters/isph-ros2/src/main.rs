//! `isph-ros2`: run a case with the ROS 2 adapter plugged in.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use isph_case::{PluginSpec, Ros2Settings};
use isph_runner::adapter::AdapterRunArgs;

/// Run an isph case and publish its probes, body wrenches, free surface and clock as
/// ROS 2 topics after every coupling step (docs/ros2.md).
#[derive(Parser, Debug)]
#[command(name = "isph-ros2", version, about)]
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
        /// ROS namespace of the topics (default: the case's ros2 plugin entry, else
        /// /isph).
        #[arg(long)]
        namespace: Option<String>,
        /// DDS domain id (default: the case's entry, else ROS_DOMAIN_ID, else 0).
        #[arg(long)]
        domain_id: Option<u16>,
        /// `header.frame_id` of the messages (default isph_world).
        #[arg(long)]
        frame_id: Option<String>,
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
        namespace,
        domain_id,
        frame_id,
    } = Cli::parse().command;
    let mut loaded = common
        .load()
        .with_context(|| format!("case {}", common.case.display()))?;
    // The case's own ros2 entry, or a new one; flags override its settings.
    let s = loaded.case.plugin_or_insert(
        |p| match p {
            PluginSpec::Ros2(s) => Some(s),
            _ => None,
        },
        || PluginSpec::Ros2(Ros2Settings::default()),
    );
    if let Some(ns) = namespace {
        // Relative as rclcpp and rclpy take it: `bar` is `/bar`.
        let ns = isph_case::ros_namespace_absolute(&ns);
        isph_case::ros_namespace_ok(&ns).map_err(|why| anyhow::anyhow!("--namespace: {why}"))?;
        s.namespace = Some(ns);
    }
    if let Some(d) = domain_id {
        if d > 232 {
            bail!("--domain-id must be 0 to 232, got {d}");
        }
        s.domain_id = Some(d);
    }
    if let Some(f) = frame_id {
        if f.trim().is_empty() {
            bail!("--frame-id must not be empty");
        }
        s.frame_id = f;
    }
    common.run(&loaded, &isph_ros2::Ros2Factory)?;
    Ok(())
}
