//! What the adapter binaries (`isph-iox2 run`, `isph-ros2 run`) share: their common
//! command-line arguments, loading the case with them, and running it as `isph run`
//! does with the adapter's plugin factory. Each binary adds only its own flags, which
//! set its plugin entry in the loaded case.

use crate::{run_in_pool, RunError, Summary};
use isph_case::{CaseError, LoadedCase};
use isph_component::PluginFactory;
use std::path::PathBuf;

/// The arguments of every adapter's `run` subcommand (flatten into its own).
#[derive(clap::Args, Debug, Clone)]
pub struct AdapterRunArgs {
    /// The case file (TOML).
    pub case: PathBuf,
    /// Coupling step (s): publish (and, in lockstep, wait) this often. Sets
    /// `output.probe_interval`, so probes.csv has one row per coupling step.
    #[arg(long, value_name = "S")]
    pub coupling_dt: Option<f64>,
    /// Output directory (created). Default: out/<case name>.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a case key by its dotted path (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

impl AdapterRunArgs {
    /// The case with the `--set` overrides and `--coupling-dt` applied.
    pub fn load(&self) -> Result<LoadedCase, CaseError> {
        let mut set = self.set.clone();
        if let Some(dt) = self.coupling_dt {
            set.push(format!("output.probe_interval={dt}"));
        }
        isph_case::load_file(&self.case, &set)
    }

    /// Run `case` (from [`Self::load`], its plugin entry set) into `--out` with
    /// `factory`, with a progress bar, as `isph run` does.
    pub fn run(&self, case: &LoadedCase, factory: &dyn PluginFactory) -> Result<Summary, RunError> {
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(&case.name));
        run_in_pool(
            case,
            self.case.parent(),
            &out,
            self.threads,
            true,
            &[factory],
        )
    }
}
