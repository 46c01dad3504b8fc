//! `isph-validate`: the full-resolution validation runs of docs/validation.md.
//!
//! Each run writes `<out>/<name>.csv` (time series) and `<out>/<name>.json` (figures);
//! `report` draws the PNG plots from them against ../shared/reference.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use isph_component::{Component, Metadata, Outputs, ParticleView, Plugin, PluginError};
use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use isph_io::plot;

mod figures;
mod report;
mod run;
mod spheric;
mod stiffness;
mod stiffness_report;
mod zhou;

use figures::*;
use report::*;
use run::*;
use spheric::*;
use stiffness_report::*;
use zhou::*;

#[derive(Parser)]
#[command(
    name = "isph-validate",
    about = "Validation runs and plots for docs/validation.md"
)]
struct Cli {
    /// Output folder for CSV, JSON and PNG files.
    #[arg(long, default_value = "docs/validation", global = true)]
    out: PathBuf,
    /// Write a restart file `<out>/<name>.ckpt` every this many seconds of simulated
    /// time (rounded to the run's sample interval) and at the end of the run.
    #[arg(long, global = true, value_name = "SECONDS")]
    checkpoint_interval: Option<f64>,
    /// Continue from `<out>/<name>.ckpt` if it exists (the same case and overrides;
    /// `--t-end` may be larger, to extend a finished run). The continued run is
    /// bitwise the run that was not interrupted.
    #[arg(long, global = true)]
    resume: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Still tank (cases/hydrostatic_2d.toml) to 2 s: p_bottom, level, kinetic energy.
    Hydrostatic {
        /// Extra case overrides.
        #[arg(long = "set")]
        set: Vec<String>,
    },
    /// 2D dam break (cases/dam_break_2d.toml): front, corner pressure, water level.
    DamBreak {
        /// α of the PPE.
        #[arg(long, default_value_t = 0.15)]
        alpha: f64,
        /// End time (s).
        #[arg(long, default_value_t = 4.5)]
        t_end: f64,
        /// Run name (file stem).
        #[arg(long)]
        tag: Option<String>,
        /// Extra case overrides.
        #[arg(long = "set")]
        set: Vec<String>,
    },
    /// Zhou et al. (1999) dam break (cases/zhou_1999.toml): wall pressure P1, front,
    /// water levels. `report` compares P1 with the experiment.
    Zhou {
        /// α of the PPE (default: the case's, the calibrated one).
        #[arg(long)]
        alpha: Option<f64>,
        /// Add the static Smagorinsky eddy viscosity (C_s = 0.17, Δ = h).
        #[arg(long)]
        eddy_viscosity: bool,
        /// End time (s).
        #[arg(long, default_value_t = 2.0)]
        t_end: f64,
        /// Run name (file stem after `zhou_`).
        #[arg(long)]
        tag: Option<String>,
        /// Extra case overrides.
        #[arg(long = "set")]
        set: Vec<String>,
    },
    /// SPHERIC Test 2 (cases/spheric_test2.toml, 3D): P1–P8, H1–H4, the box load.
    /// `report` compares them with Kleefsman et al. (2005).
    Spheric {
        /// Particle spacing (m).
        #[arg(long, default_value_t = 0.05)]
        d0: f64,
        /// Time step (s).
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// α of the PPE, calibrated for d0 and dt.
        #[arg(long)]
        alpha: f64,
        /// End time (s).
        #[arg(long, default_value_t = 2.0)]
        t_end: f64,
        /// Extra case overrides.
        #[arg(long = "set")]
        set: Vec<String>,
    },
    /// Plot columns of any CSV with a header line (e.g. a coupling example's output)
    /// against its first column, into a PNG.
    Plot {
        /// The CSV file.
        csv: PathBuf,
        /// Columns to plot (comma-separated names).
        #[arg(long)]
        columns: String,
        /// The PNG to write.
        #[arg(long)]
        png: PathBuf,
        /// Title.
        #[arg(long, default_value = "")]
        title: String,
        /// Label of the y axis.
        #[arg(long, default_value = "")]
        ylabel: String,
    },
    /// Compare `isph run` output folders with a baseline folder (issue 4's check that a
    /// faster configuration keeps the physics): the largest front difference
    /// |ΔZ| = |Δx_front|/L for T = t √(2g/L) ≤ --t-max, and the time means over
    /// [--t0, --t1] of the other probes and of every body-load column of loads.csv, as
    /// the relative difference from the baseline's mean.
    Compare {
        /// Baseline run folder (probes.csv, loads.csv).
        base: PathBuf,
        /// Run folders to compare with it.
        runs: Vec<PathBuf>,
        /// Reference length L of the front (m): the column width.
        #[arg(long, default_value_t = 0.2)]
        length: f64,
        /// Largest T = t √(2g/L) of the front comparison.
        #[arg(long, default_value_t = 2.5)]
        t_max: f64,
        /// Name of the front probe.
        #[arg(long, default_value = "front")]
        front: String,
        /// Start of the averaging window (s).
        #[arg(long, default_value_t = 0.3)]
        t0: f64,
        /// End of the averaging window (s).
        #[arg(long, default_value_t = 1.0)]
        t1: f64,
    },
    /// Linear stability of a 2D case's initial still lattice (see the `stiffness`
    /// module): measure the one-step stiffness K = ∂(Δu/Δt)/∂x of the fluid positions
    /// by central differences (4N + 1 solver steps for N fluid particles) and print its
    /// fastest-growing modes, σ = |Re √λ|; writes `<out>/stiffness.json`. Meant for
    /// coarse lattices (2N ≤ 4000), e.g. `--set particles.d0=0.02 --set ppe.alpha=0`.
    Stiffness {
        /// The case file [default: the repository's cases/hydrostatic_2d.toml].
        #[arg(long)]
        case: Option<PathBuf>,
        /// Displacement of the central differences (m).
        #[arg(long, default_value_t = 1e-5)]
        delta: f64,
        /// Number of modes to print.
        #[arg(long, default_value_t = 6)]
        modes: usize,
        /// Also write K and the positions as `<out>/stiffness_k.npy` and
        /// `<out>/stiffness_pos.npy` (with --velocity, J as `<out>/stiffness_j.npy`).
        #[arg(long)]
        npy: bool,
        /// Linearise about the state in this restart file (written by
        /// `--checkpoint-interval` for the same case and overrides) instead of the
        /// initial lattice.
        #[arg(long)]
        from: Option<PathBuf>,
        /// Measure the whole one-step map J = ∂(x′, u′)/∂(x, u) (8N + 1 steps, a
        /// 4N × 4N eigenvalue solve) instead of K: it adds the response to velocity
        /// disturbances (the projection, viscosity).
        #[arg(long)]
        velocity: bool,
        /// Velocity disturbance of the central differences with --velocity (m/s).
        #[arg(long, default_value_t = 1e-5)]
        delta_u: f64,
        /// Case overrides.
        #[arg(long = "set")]
        set: Vec<String>,
    },
    /// Draw the plots from the CSV files in --out and print the figures.
    Report {
        /// Folder of ../shared/reference.
        #[arg(long, default_value = "../shared/reference")]
        reference: PathBuf,
    },
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(s) = cli.checkpoint_interval {
        if !(s.is_finite() && s > 0.0) {
            bail!("--checkpoint-interval must be a positive number of seconds, got {s}");
        }
    }
    let restart = Restart {
        interval: cli.checkpoint_interval,
        resume: cli.resume,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    match cli.cmd {
        Cmd::Hydrostatic { set } => {
            let text = std::fs::read_to_string(root.join("cases/hydrostatic_2d.toml"))?;
            let (names, rows, error, lost) =
                run_case(&text, &set, 0.01, &cli.out, "hydrostatic", restart)?;
            let p = col(&names, &rows, "p_bottom")?;
            let ke = col(&names, &rows, "kinetic_energy")?;
            let out = col(&names, &rows, "fluid_outside_tank")?;
            let exact = 1000.0 * 9.81 * (0.4 - 0.005);
            let fig = serde_json::json!({
                "p_bottom_mean_1p5_2": mean_in(&p, 1.5, 2.0),
                "p_exact": exact,
                "p_error_percent": 100.0 * (mean_in(&p, 1.5, 2.0) - exact) / exact,
                "kinetic_energy_mean_0p1_0p5": mean_in(&ke, 0.1, 0.5),
                "kinetic_energy_mean_1p5_2": mean_in(&ke, 1.5, 2.0),
                "max_fluid_outside_tank": out.iter().map(|p| p.1).fold(0.0, f64::max),
                "lost": lost,
                "error": error,
            });
            write_figures(&cli.out.join("hydrostatic.json"), &fig)?;
            println!("{fig:#}");
        }
        Cmd::DamBreak {
            alpha,
            t_end,
            tag,
            set,
        } => {
            let mut text = std::fs::read_to_string(root.join("cases/dam_break_2d.toml"))?;
            for x in [0.1, 0.3, 0.5, 0.7] {
                text.push_str(&format!(
                    "\n[[probes]]\nname = \"level_{x}\"\nkind = \"height\"\nposition = [{x}, 0.0]\n"
                ));
            }
            let mut set = set;
            set.push(format!("ppe.alpha={alpha}"));
            set.push(format!("time.end={t_end}"));
            let name = tag.unwrap_or_else(|| format!("dam_break_alpha_{alpha}"));
            let (_, _, error, lost) = run_case(&text, &set, 0.005, &cli.out, &name, restart)?;
            println!("{name}: error {error:?}, lost {lost}");
        }
        Cmd::Zhou {
            alpha,
            eddy_viscosity,
            t_end,
            tag,
            set,
        } => {
            let mut text = std::fs::read_to_string(root.join("cases/zhou_1999.toml"))?;
            if eddy_viscosity {
                text.push_str("\n[turbulence]\nmodel = \"smagorinsky\"\n");
            }
            let mut set = set;
            if let Some(a) = alpha {
                set.push(format!("ppe.alpha={a}"));
            }
            set.push(format!("time.end={t_end}"));
            let a = match alpha {
                Some(a) => a.to_string(),
                None => "case".into(),
            };
            let name = format!(
                "zhou_{}",
                tag.unwrap_or_else(|| format!(
                    "alpha_{a}{}",
                    if eddy_viscosity { "_sps" } else { "" }
                ))
            );
            let (_, _, error, lost) = run_case(&text, &set, 0.002, &cli.out, &name, restart)?;
            println!("{name}: error {error:?}, lost {lost}");
        }
        Cmd::Spheric {
            d0,
            dt,
            alpha,
            t_end,
            set,
        } => {
            let text = std::fs::read_to_string(root.join("cases/spheric_test2.toml"))?;
            let mut set = set;
            set.extend([
                format!("particles.d0={d0}"),
                format!("time.dt={dt}"),
                format!("ppe.alpha={alpha}"),
                format!("time.end={t_end}"),
                "ppe.preconditioner=\"amg\"".to_string(),
            ]);
            let name = format!("spheric_d0_{d0}");
            let (_, _, error, lost) = run_case(&text, &set, 0.005, &cli.out, &name, restart)?;
            println!("{name}: error {error:?}, lost {lost}");
        }
        Cmd::Compare {
            base,
            runs,
            length,
            t_max,
            front,
            t0,
            t1,
        } => compare_runs(&base, &runs, length, t_max, &front, t0, t1)?,
        Cmd::Report { reference } => report_all(&cli.out, &reference)?,
        Cmd::Stiffness {
            case,
            delta,
            modes,
            npy,
            from,
            velocity,
            delta_u,
            set,
        } => {
            let case = case.unwrap_or_else(|| root.join("cases/hydrostatic_2d.toml"));
            let opts = StiffnessOpts {
                delta,
                delta_u: velocity.then_some(delta_u),
                modes,
                npy,
                from,
            };
            stiffness_report(&case, &set, &opts, &cli.out)?
        }
        Cmd::Plot {
            csv,
            columns,
            png,
            title,
            ylabel,
        } => {
            plot::init_font()?;
            let (names, rows) = read_csv(&csv)?;
            let mut series = Vec::new();
            for (k, c) in columns.split(',').enumerate() {
                series.push(plot::Series {
                    name: c.to_string(),
                    points: col(&names, &rows, c)?,
                    markers: false,
                    color: plot::PALETTE[k % plot::PALETTE.len()],
                });
            }
            plot::plot(&png, &title, &names[0], &ylabel, &series)?;
            println!("wrote {}", png.display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
