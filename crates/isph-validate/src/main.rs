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

mod stiffness;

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

/// Records probes, kinetic energy and containment after every coupling step.
struct Recorder {
    rows: Rc<RefCell<Vec<Vec<f64>>>>,
    mass: f64,
    /// Tank box (lower and upper corner, up to 3 components).
    tank: (Vec<f64>, Vec<f64>),
}

impl Recorder {
    /// Kinetic energy of the fluid and the count of fluid particles outside the tank's
    /// sides and floor.
    fn measure<const D: usize>(&self, p: &isph_core::Particles<D>) -> (f64, f64) {
        let mut ke = 0.0;
        let mut outside = 0.0;
        let (lo, hi) = &self.tank;
        for i in 0..p.len() {
            if p.kind[i] != isph_core::Kind::Fluid {
                continue;
            }
            ke += 0.5 * self.mass * p.vel[i].norm_squared();
            let x = p.pos[i];
            let side = (0..D - 1).any(|k| x[k] < lo[k] || x[k] > hi[k]);
            if side || x[D - 1] < lo[D - 1] {
                outside += 1.0;
            }
        }
        (ke, outside)
    }
}

impl Plugin for Recorder {
    fn name(&self) -> &str {
        "validation_recorder"
    }
    fn initialize(
        &mut self,
        m: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.after_step(m, o, p)
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        o: &Outputs,
        p: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let (ke, outside) = match p {
            ParticleView::D2(p) => self.measure(p),
            ParticleView::D3(p) => self.measure(p),
        };
        let mut row = vec![o.time];
        row.extend_from_slice(&o.probes);
        row.push(ke);
        row.push(outside);
        // Body forces, averaged over the sample interval (impulse / interval).
        let dim = match p {
            ParticleView::D2(_) => 2,
            ParticleView::D3(_) => 3,
        };
        for l in &o.mean_loads {
            row.extend_from_slice(&l.force[..dim]);
        }
        self.rows.borrow_mut().push(row);
        Ok(())
    }
}

/// One CSV row of a run file.
fn csv_line(r: &[f64]) -> String {
    let s: Vec<String> = r.iter().map(|v| format!("{v:.10e}")).collect();
    s.join(",")
}

/// Column names, rows, the error that stopped the run (if any), lost particles.
type RunResult = (Vec<String>, Vec<Vec<f64>>, Option<String>, u64);

/// Restart options of a run (`--checkpoint-interval`, `--resume`).
#[derive(Debug, Clone, Copy, Default)]
struct Restart {
    /// Simulated seconds between restart files; `None`: none written.
    interval: Option<f64>,
    /// Continue from the restart file if there is one.
    resume: bool,
}

/// Restart file: magic, the component's state buffer, the recorded rows.
const CKPT_MAGIC: &[u8; 8] = b"ISPHVCK1";

fn write_checkpoint(path: &Path, state: &[u8], rows: &[Vec<f64>]) -> Result<()> {
    let ncols = rows.first().map_or(0, Vec::len);
    let mut b = Vec::with_capacity(state.len() + 8 * rows.len() * ncols + 32);
    b.extend_from_slice(CKPT_MAGIC);
    b.extend_from_slice(&(state.len() as u64).to_le_bytes());
    b.extend_from_slice(state);
    b.extend_from_slice(&(rows.len() as u64).to_le_bytes());
    b.extend_from_slice(&(ncols as u64).to_le_bytes());
    for r in rows {
        if r.len() != ncols {
            bail!("ragged rows, cannot write {}", path.display());
        }
        for v in r {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    // Written beside and renamed, so that an interruption leaves the previous file.
    let tmp = path.with_extension("ckpt.tmp");
    std::fs::write(&tmp, &b).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

type Checkpoint = (Vec<u8>, Vec<Vec<f64>>);

fn read_checkpoint(path: &Path) -> Result<Checkpoint> {
    let b = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let bad = || anyhow::anyhow!("{} is not an isph-validate restart file", path.display());
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8]> {
        let end = at.checked_add(n).ok_or_else(bad)?;
        let s = b.get(at..end).ok_or_else(bad)?;
        at = end;
        Ok(s)
    };
    if take(8)? != CKPT_MAGIC {
        return Err(bad());
    }
    let u64_of = |s: &[u8]| u64::from_le_bytes(s.try_into().expect("8 bytes")) as usize;
    let n_state = u64_of(take(8)?);
    let state = take(n_state)?.to_vec();
    let nrows = u64_of(take(8)?);
    let ncols = u64_of(take(8)?);
    // The sizes must account for the rest of the file exactly (a damaged header must
    // not ask for a huge allocation); every recorded row has at least its time.
    let rest = nrows
        .checked_mul(ncols)
        .and_then(|k| k.checked_mul(8))
        .ok_or_else(bad)?;
    if ncols == 0 && nrows > 0 {
        return Err(bad());
    }
    let body = take(rest)?;
    let rows: Vec<Vec<f64>> = if nrows == 0 {
        Vec::new()
    } else {
        body.chunks_exact(8 * ncols)
            .map(|r| {
                r.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                    .collect()
            })
            .collect()
    };
    if at != b.len() {
        return Err(bad());
    }
    Ok((state, rows))
}

fn run_case(
    text: &str,
    set: &[String],
    h: f64,
    out: &Path,
    name: &str,
    restart: Restart,
) -> Result<RunResult> {
    let mut c = Component::from_toml(text, set)?;
    let d0 = c.case().particles.d0;
    let rho0 = c.case().constants.rho0;
    let tank = (c.case().tank.min.clone(), c.case().tank.max.clone());
    let rows = Rc::new(RefCell::new(Vec::new()));
    c.add_plugin(Box::new(Recorder {
        rows: rows.clone(),
        mass: rho0 * d0.powi(i32::from(c.case().dimension)),
        tank,
    }))?;
    c.initialize()?;
    let ckpt = out.join(format!("{name}.ckpt"));
    if restart.resume && ckpt.exists() {
        let (state, saved) = read_checkpoint(&ckpt)?;
        c.restore_state(&state)
            .with_context(|| format!("cannot resume from {}", ckpt.display()))?;
        if saved.last().map(|r| r[0]) != Some(c.time()) {
            bail!(
                "{}: the recorded rows do not end at the saved time",
                ckpt.display()
            );
        }
        *rows.borrow_mut() = saved;
        eprintln!(
            "{name}: resumed from {} at t = {} s",
            ckpt.display(),
            c.time()
        );
    }
    let mut names: Vec<String> = vec!["t".into()];
    names.extend(c.metadata().probes.iter().map(|p| p.name.clone()));
    names.push("kinetic_energy".into());
    names.push("fluid_outside_tank".into());
    let dim = usize::from(c.case().dimension);
    for b in &c.metadata().bodies {
        for axis in ["fx", "fy", "fz"].iter().take(dim) {
            names.push(format!("{}.{axis}", b.name));
        }
    }
    let end = c.case().time.end;
    let started = std::time::Instant::now();
    // The rows go to disk as they come (flushed every 50 samples), so that a long run
    // stopped or failing half-way keeps what it computed; the header line records the
    // outcome only once known, so it is written last into a fresh file.
    std::fs::create_dir_all(out)?;
    let path = out.join(format!("{name}.csv"));
    let partial = out.join(format!("{name}.csv.partial"));
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&partial)
            .with_context(|| format!("cannot write {}", partial.display()))?,
    );
    writeln!(f, "# isph-validate {name}; overrides {set:?}; running")?;
    writeln!(f, "{}", names.join(","))?;
    let mut written = 0;
    let flush = |f: &mut std::io::BufWriter<std::fs::File>, written: &mut usize| -> Result<()> {
        let rows = rows.borrow();
        for r in &rows[*written..] {
            writeln!(f, "{}", csv_line(r))?;
        }
        *written = rows.len();
        f.flush()?;
        Ok(())
    };
    let mut error = None;
    // Restart files at whole sample counts, so that a resumed run couples (and averages
    // the loads) at the same times as a straight one.
    let every = restart.interval.map(|s| ((s / h).round() as u64).max(1));
    let save = |c: &Component| -> Result<()> {
        let state = c.save_state()?;
        write_checkpoint(&ckpt, &state, &rows.borrow())
    };
    while c.time() < end - 1e-9 {
        let t = c.time();
        if let Err(e) = c.do_step(t, h.min(end - t)) {
            error = Some(e.to_string());
            break;
        }
        let k = (c.time() / h).round() as u64;
        if every.is_some_and(|n| k.is_multiple_of(n)) {
            save(&c)?;
        }
        if k.is_multiple_of(50) {
            flush(&mut f, &mut written)?;
            eprintln!(
                "{name}: t = {:.2} s ({:.0} s wall)",
                c.time(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    flush(&mut f, &mut written)?;
    drop(f);
    // A finished run keeps its final state, so that it can be extended with --resume;
    // a failed one keeps the last periodic restart file from before the failure.
    if every.is_some() && error.is_none() {
        save(&c)?;
    }
    let lost = c.lost_particles();
    let rows = rows.borrow().clone();
    let mut f = std::fs::File::create(&path)?;
    writeln!(
        f,
        "# isph-validate {name}; overrides {set:?}; error: {error:?}; lost particles: {lost}"
    )?;
    writeln!(f, "{}", names.join(","))?;
    for r in &rows {
        writeln!(f, "{}", csv_line(r))?;
    }
    std::fs::remove_file(&partial)?;
    eprintln!(
        "{name}: done in {:.0} s, error {error:?}, lost {lost}",
        started.elapsed().as_secs_f64()
    );
    Ok((names, rows, error, lost))
}

/// Write a figures JSON file (pretty-printed).
fn write_figures(path: &Path, fig: &serde_json::Value) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(fig)?)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The `PREFIX*.csv` run files in `out`, sorted by name.
fn runs_with_prefix(out: &Path, prefix: &str) -> Result<Vec<PathBuf>> {
    let mut runs: Vec<PathBuf> = std::fs::read_dir(out)
        .with_context(|| format!("cannot read the run folder {}", out.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|x| x == "csv")
                && p.file_stem()
                    .is_some_and(|s| s.to_string_lossy().starts_with(prefix))
        })
        .collect();
    runs.sort();
    Ok(runs)
}

fn col(names: &[String], rows: &[Vec<f64>], name: &str) -> Result<Vec<(f64, f64)>> {
    let k = names
        .iter()
        .position(|n| n == name)
        .with_context(|| format!("no column {name}"))?;
    Ok(rows.iter().map(|r| (r[0], r[k])).collect())
}

fn mean_in(s: &[(f64, f64)], t0: f64, t1: f64) -> f64 {
    let v: Vec<f64> = s
        .iter()
        .filter(|p| p.0 >= t0 - 1e-9 && p.0 <= t1 + 1e-9)
        .map(|p| p.1)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// A CSV read back: header names and rows.
type Table = (Vec<String>, Vec<Vec<f64>>);

/// `isph-validate compare`: see [`Cmd::Compare`].
#[allow(clippy::too_many_arguments)]
fn compare_runs(
    base: &Path,
    runs: &[PathBuf],
    length: f64,
    t_max: f64,
    front: &str,
    t0: f64,
    t1: f64,
) -> Result<()> {
    let g = 9.81;
    let t_end_front = t_max / (2.0 * g / length).sqrt();
    let files = ["probes.csv", "loads.csv"];
    let load = |dir: &Path, f: &str| -> Result<Option<Table>> {
        let p = dir.join(f);
        if f == "loads.csv" && !p.exists() {
            return Ok(None);
        }
        read_csv(&p).map(Some)
    };
    let base_data: Vec<_> = files.iter().map(|f| load(base, f)).collect::<Result<_>>()?;
    println!(
        "baseline {}: front over T <= {t_max} (t <= {t_end_front:.3} s, L = {length} m), \
         means over [{t0}, {t1}] s",
        base.display()
    );
    for run in runs {
        println!("{}:", run.display());
        for (f, bd) in files.iter().zip(&base_data) {
            let (Some((bn, br)), Some((rn, rr))) = (bd, load(run, f)?) else {
                continue;
            };
            for name in bn.iter().skip(1) {
                let b = col(bn, br, name)?;
                let r = col(&rn, &rr, name)?;
                if name == front && *f == "probes.csv" {
                    let mut worst = (0.0f64, 0.0);
                    for &(t, xb) in b.iter().filter(|p| p.0 <= t_end_front + 1e-9) {
                        if let Some(xr) = interp(&r, t) {
                            let dz = (xr - xb).abs() / length;
                            if dz > worst.0 {
                                worst = (dz, t * (2.0 * g / length).sqrt());
                            }
                        }
                    }
                    println!(
                        "  {name:<22} max |dZ| = {:.3} (at T = {:.2})",
                        worst.0, worst.1
                    );
                    continue;
                }
                let (mb, mr) = (mean_in(&b, t0, t1), mean_in(&r, t0, t1));
                if mb.abs() < 1e-6 && mr.abs() < 1e-6 {
                    continue;
                }
                println!(
                    "  {name:<22} mean {mr:>12.4} vs {mb:>12.4}  ({:+.2} %)",
                    100.0 * (mr - mb) / mb.abs()
                );
            }
        }
    }
    Ok(())
}

fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let names: Vec<String> = lines
        .next()
        .context("empty csv")?
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((names, rows))
}

/// Reference CSV rows with `kind` (first column) and the (T, Z) columns.
fn reference_front(
    path: &Path,
    filter: &dyn Fn(&[&str]) -> bool,
    t: usize,
    z: usize,
) -> Result<Vec<(f64, f64)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| filter(f))
        .filter_map(|f| Some((f.get(t)?.parse().ok()?, f.get(z)?.parse().ok()?)))
        .collect())
}

fn interp(s: &[(f64, f64)], x: f64) -> Option<f64> {
    s.windows(2).find(|w| w[0].0 <= x && x <= w[1].0).map(|w| {
        let a = (x - w[0].0) / (w[1].0 - w[0].0).max(1e-300);
        w[0].1 + a * (w[1].1 - w[0].1)
    })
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

/// Every kind of run in `out`: each part reports the runs of its kind it finds (a
/// folder with only Zhou runs is fine); a folder with none of any kind is an error.
fn report_all(out: &Path, reference: &Path) -> Result<()> {
    // Once for all three parts (each registration leaks the font's bytes).
    plot::init_font()?;
    let found = [
        report(out, reference)?,
        report_zhou(out, reference)?,
        report_spheric(out, reference)?,
    ];
    if !found.contains(&true) {
        bail!("no runs in {}", out.display());
    }
    Ok(())
}

/// The still tank and the dam-break runs in `out`; whether there were any.
fn report(out: &Path, reference: &Path) -> Result<bool> {
    use plot::{Series, PALETTE};
    let entries = runs_with_prefix(out, "dam_break_alpha_")?;
    if !out.join("hydrostatic.csv").exists() && entries.is_empty() {
        return Ok(false);
    }
    let mut figures = serde_json::Map::new();
    // Hydrostatic pressure and energy.
    if let Ok((names, rows)) = read_csv(&out.join("hydrostatic.csv")) {
        let p = col(&names, &rows, "p_bottom")?;
        let exact = 1000.0 * 9.81 * (0.4 - 0.005);
        let t_end = p.last().map(|x| x.0).unwrap_or(2.0);
        plot::plot(
            &out.join("hydrostatic_pressure.png"),
            "Still tank: pressure at (0.4, 0.005) m",
            "t (s)",
            "p_bottom (Pa)",
            &[
                Series {
                    name: "isph, d0 = 0.01 m".into(),
                    points: p,
                    markers: false,
                    color: PALETTE[0],
                },
                Series {
                    name: "ρ g (H − y)".into(),
                    points: vec![(0.0, exact), (t_end, exact)],
                    markers: false,
                    color: PALETTE[5],
                },
            ],
        )?;
        let ke = col(&names, &rows, "kinetic_energy")?;
        plot::plot(
            &out.join("hydrostatic_energy.png"),
            "Still tank: kinetic energy",
            "t (s)",
            "E_k (J/m)",
            &[Series {
                name: "isph".into(),
                points: ke,
                markers: false,
                color: PALETTE[1],
            }],
        )?;
    }
    // Dam-break front against Martin & Moyce and Koshizuka & Oka.
    let mm = reference_front(
        &reference.join("martin_moyce_1952_surge_front.csv"),
        &|f| f[0] == "2",
        5,
        6,
    )?;
    let ko = reference_front(
        &reference.join("koshizuka_oka_1996_surge_front.csv"),
        &|f| f[0] == "experiment",
        2,
        3,
    )?;
    let ko_mps = reference_front(
        &reference.join("koshizuka_oka_1996_surge_front.csv"),
        &|f| f[0] == "MPS_simulation",
        2,
        3,
    )?;
    let (l, g): (f64, f64) = (0.2, 9.81);
    let mut fronts = Vec::new();
    let mut levels = Vec::new();
    let mut sweep = Vec::new();
    for (k, path) in entries.iter().enumerate() {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let alpha = stem.trim_start_matches("dam_break_alpha_").to_string();
        let (names, rows) = read_csv(path)?;
        let front: Vec<(f64, f64)> = col(&names, &rows, "front")?
            .into_iter()
            .map(|(t, x)| (t * (2.0 * g / l).sqrt(), x / l))
            .collect();
        let worst = mm
            .iter()
            .chain(&ko)
            .filter(|r| r.0 <= 2.5)
            .filter_map(|r| interp(&front, r.0).map(|z| (z - r.1).abs()))
            .fold(0.0, f64::max);
        let worst_mm = mm
            .iter()
            .filter(|r| r.0 <= 2.5)
            .filter_map(|r| interp(&front, r.0).map(|z| (z - r.1).abs()))
            .fold(0.0, f64::max);
        let worst_ko = ko
            .iter()
            .filter(|r| r.0 <= 2.5)
            .filter_map(|r| interp(&front, r.0).map(|z| (z - r.1).abs()))
            .fold(0.0, f64::max);
        let mut lv: Vec<(f64, f64)> = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let mut s = 0.0;
            for x in ["level_0.1", "level_0.3", "level_0.5", "level_0.7"] {
                s += r[names.iter().position(|n| n == x).context("level column")?];
            }
            lv.push((rows[i][0], s / 4.0));
        }
        let t_last = lv.last().map(|p| p.0).unwrap_or(0.0);
        let settled = if t_last >= 4.0 {
            Some(mean_in(&lv, 4.0, t_last))
        } else {
            None
        };
        let rho = col(&names, &rows, "rho_a")?;
        figures.insert(
            stem.clone(),
            serde_json::json!({
                "alpha": alpha,
                "t_end": t_last,
                "max_abs_dZ_T_le_2p5_vs_MM": worst_mm,
                "max_abs_dZ_T_le_2p5_vs_KO_experiment": worst_ko,
                "max_abs_dZ_T_le_2p5": worst,
                "settled_level_mean_t_ge_4": settled,
                "initial_volume_depth": 0.2 * 0.4 / 0.8,
            }),
        );
        let c = PALETTE[k % 5];
        fronts.push(Series {
            name: format!("isph α = {alpha}"),
            points: front.into_iter().filter(|p| p.0 <= 3.5).collect(),
            markers: false,
            color: c,
        });
        levels.push(Series {
            name: format!("isph α = {alpha}"),
            points: lv,
            markers: false,
            color: c,
        });
        sweep.push(Series {
            name: format!("α = {alpha}"),
            points: rho.into_iter().filter(|p| p.0 <= 1.0).collect(),
            markers: false,
            color: c,
        });
    }
    if !fronts.is_empty() {
        fronts.push(Series {
            name: "Martin & Moyce 1952 (n² = 2)".into(),
            points: mm.into_iter().filter(|p| p.0 <= 3.5).collect(),
            markers: true,
            color: PALETTE[5],
        });
        fronts.push(Series {
            name: "Koshizuka & Oka 1996, experiment".into(),
            points: ko,
            markers: true,
            color: RGBColor(150, 150, 150),
        });
        fronts.push(Series {
            name: "Koshizuka & Oka 1996, MPS".into(),
            points: ko_mps.into_iter().filter(|p| p.0 <= 3.5).collect(),
            markers: true,
            color: RGBColor(230, 180, 0),
        });
        plot::plot(
            &out.join("dam_break_front.png"),
            "Dam break: surge front",
            "T = t √(2g/L)",
            "Z = x/L",
            &fronts,
        )?;
        levels.push(Series {
            name: "initial volume / tank width".into(),
            points: vec![
                (0.0, 0.1),
                (levels[0].points.last().map(|p| p.0).unwrap_or(1.0), 0.1),
            ],
            markers: false,
            color: PALETTE[5],
        });
        plot::plot(
            &out.join("dam_break_level.png"),
            "Dam break: mean water level (x = 0.1, 0.3, 0.5, 0.7 m)",
            "t (s)",
            "level (m)",
            &levels,
        )?;
        plot::plot(
            &out.join("alpha_sweep_density.png"),
            "Density of the floor dummy under the column (0.05, −0.005) m",
            "t (s)",
            "ρ_A (kg/m³)",
            &sweep,
        )?;
    }
    let fig = serde_json::Value::Object(figures);
    write_figures(&out.join("dam_break.json"), &fig)?;
    println!("{fig:#}");
    Ok(true)
}

use isph_io::plot::RGBColor;

/// Zhou et al. (1999) P1: the runs `zhou_*.csv` in `out` against the digitised
/// experiment (Buchner 2002, via PySPH and TrixiParticles), non-dimensional with
/// H = 0.6 m: t√(g/H), p/(ρgH). Impact = first p/(ρgH) ≥ 0.3; first peak = max over
/// t√(g/H) ∈ [2.3, 3.3]; plateau = mean over [3.5, 5.0]; secondary peak = max over
/// [5.3, 6.5]. The simulated pressure is averaged over 0.01 s (5 samples) first.
fn report_zhou(out: &Path, reference: &Path) -> Result<bool> {
    use plot::{Series, PALETTE};
    let (hh, g, rho): (f64, f64, f64) = (0.6, 9.81, 1000.0);
    let ts = (g / hh).sqrt();
    let pn = rho * g * hh;
    let entries = runs_with_prefix(out, "zhou_")?;
    if entries.is_empty() {
        return Ok(false);
    }
    let text =
        std::fs::read_to_string(reference.join("zhou1999_buchner2002_dambreak_pressure.csv"))
            .context("Zhou reference")?;
    let mut refs: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for src in ["trixi", "pysph"] {
        let mut pts: Vec<(f64, f64)> = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("source"))
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f.len() >= 4 && f[0] == src && f[1] == "P1")
            .filter_map(|f| Some((f[2].parse::<f64>().ok()?, f[3].parse::<f64>().ok()?)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        refs.push((src.to_string(), pts));
    }
    let metrics = |s: &[(f64, f64)]| {
        let impact = s.iter().find(|p| p.1 >= 0.3).map(|p| p.0);
        let max_in = |a: f64, b: f64| {
            s.iter()
                .filter(|p| p.0 >= a && p.0 <= b)
                .map(|p| p.1)
                .fold(f64::NAN, f64::max)
        };
        let plateau = {
            let v: Vec<f64> = s
                .iter()
                .filter(|p| p.0 >= 3.5 && p.0 <= 5.0)
                .map(|p| p.1)
                .collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        (impact, max_in(2.3, 3.3), plateau, max_in(5.3, 6.5))
    };
    let mut figures = serde_json::Map::new();
    let mut ref_figs = serde_json::Map::new();
    for (name, pts) in &refs {
        let (i, p1, pl, p2) = metrics(pts);
        ref_figs.insert(
            name.clone(),
            serde_json::json!({"impact_t_nd": i, "first_peak_p_nd": p1, "plateau_p_nd": pl, "second_peak_p_nd": p2}),
        );
    }
    figures.insert("reference".into(), serde_json::Value::Object(ref_figs));
    let (ri, rp1, rpl, rp2) = metrics(&refs[0].1);
    let mut series = Vec::new();
    for (k, path) in entries.iter().enumerate() {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let (names, rows) = read_csv(path)?;
        let raw = col(&names, &rows, "p1")?;
        // Centred 5-sample (0.01 s) moving average.
        let sm: Vec<(f64, f64)> = (0..raw.len())
            .map(|i| {
                let (a, b) = (i.saturating_sub(2), (i + 3).min(raw.len()));
                let v = raw[a..b].iter().map(|p| p.1).sum::<f64>() / (b - a) as f64;
                (raw[i].0 * ts, v / pn)
            })
            .collect();
        let (i, p1, pl, p2) = metrics(&sm);
        let mut lv: Vec<(f64, f64)> = Vec::new();
        for r in &rows {
            let mut s = 0.0;
            for x in ["level_0p5", "level_1p61", "level_2p7"] {
                s += r[names.iter().position(|n| n == x).context("level column")?];
            }
            lv.push((r[0], s / 3.0));
        }
        let t_last = lv.last().map(|p| p.0).unwrap_or(0.0);
        // When the surge front reaches the right wall (within 1 cm).
        let front_at_wall = col(&names, &rows, "front")?
            .into_iter()
            .find(|p| p.1 >= 3.21)
            .map(|p| p.0 * ts);
        let pct = |a: f64, b: f64| 100.0 * (a - b) / b;
        figures.insert(
            stem.clone(),
            serde_json::json!({
                "t_end": t_last,
                "front_at_wall_t_nd": front_at_wall,
                "impact_t_nd": i,
                "impact_error_t_nd": i.zip(ri).map(|(a, b)| a - b),
                "impact_error_s": i.zip(ri).map(|(a, b)| (a - b) / ts),
                "first_peak_p_nd": p1,
                "first_peak_error_percent": pct(p1, rp1),
                "plateau_p_nd": pl,
                "plateau_error_percent": pct(pl, rpl),
                "second_peak_p_nd": p2,
                "second_peak_error_percent": pct(p2, rp2),
                "raw_max_p_nd": raw.iter().map(|p| p.1 / pn).fold(f64::NAN, f64::max),
                "mean_level_last_0p2_s": mean_in(&lv, t_last - 0.2, t_last),
                // The settled depth of a long run: the mean over the last period of the
                // tank's first sloshing mode, 2L/√(g h) = 4.35 s (shallow water,
                // h = 0.2236 m), which that mode averages out of.
                "mean_level_last_sloshing_period": (t_last >= 6.0)
                    .then(|| mean_in(&lv, t_last - 4.35, t_last)),
                "volume_depth": 1.2 * 0.6 / 3.22,
            }),
        );
        series.push(Series {
            name: stem.trim_start_matches("zhou_").to_string(),
            points: sm,
            markers: false,
            color: PALETTE[k % 5],
        });
    }
    for (k, (name, pts)) in refs.into_iter().enumerate() {
        series.push(Series {
            name: format!("experiment P1 ({name} digitisation)"),
            points: pts,
            markers: true,
            color: if k == 0 {
                PALETTE[5]
            } else {
                RGBColor(150, 150, 150)
            },
        });
    }
    plot::plot(
        &out.join("zhou_pressure.png"),
        "Zhou et al. 1999: pressure on the right wall, 0.16 m above the bottom",
        "t √(g/H)",
        "p / (ρ g H)",
        &series,
    )?;
    let fig = serde_json::Value::Object(figures);
    write_figures(&out.join("zhou.json"), &fig)?;
    println!("{fig:#}");
    Ok(true)
}

/// SPHERIC Test 2: the runs `spheric_*.csv` in `out` against Kleefsman et al. (2005).
/// Impact = first p ≥ 1 kPa (front sensors P1, P3) or ≥ 500 Pa (top sensors P5, P7);
/// peak = max over the run (simulated: averaged over 0.01 s first, 2 samples at 5 ms);
/// gauges: RMS of h_sim − h_exp over the run and the time the gauge first reads
/// ≥ 0.02 m.
fn report_spheric(out: &Path, reference: &Path) -> Result<bool> {
    use plot::{Series, PALETTE};
    let entries = runs_with_prefix(out, "spheric_d0_")?;
    if entries.is_empty() {
        return Ok(false);
    }
    let (en, er) = read_csv(&reference.join("spheric_test2_kleefsman2005_exp.csv"))
        .context("SPHERIC Test 2 reference")?;
    let exp = |name: &str| col(&en, &er, name);
    let first_at = |s: &[(f64, f64)], thr: f64| s.iter().find(|p| p.1 >= thr).map(|p| p.0);
    let smooth = |s: &[(f64, f64)]| -> Vec<(f64, f64)> {
        (0..s.len())
            .map(|i| {
                let a = i.saturating_sub(1);
                (s[i].0, 0.5 * (s[a].1 + s[i].1))
            })
            .collect()
    };
    let mut figures = serde_json::Map::new();
    for path in &entries {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let (names, rows) = read_csv(path)?;
        let t_end = rows.last().map(|r| r[0]).unwrap_or(0.0);
        let mut fig = serde_json::Map::new();
        fig.insert("t_end".into(), t_end.into());
        for (p, thr) in [("P1", 1000.0), ("P3", 1000.0), ("P5", 500.0), ("P7", 500.0)] {
            let sim = smooth(&col(&names, &rows, p)?);
            let e = exp(&format!("{p}_Pa"))?;
            let e_win: Vec<(f64, f64)> = e.iter().copied().filter(|x| x.0 <= t_end).collect();
            let (ti_s, ti_e) = (first_at(&sim, thr), first_at(&e_win, thr));
            let pk = |s: &[(f64, f64)]| {
                s.iter()
                    .copied()
                    .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
            };
            let (ps, pe) = (pk(&sim), pk(&e_win));
            // The first impact's peak: the largest value within 50 ms of the impact.
            let first = |s: &[(f64, f64)], t0: Option<f64>| {
                t0.map(|t0| {
                    let w: Vec<(f64, f64)> = s
                        .iter()
                        .copied()
                        .filter(|p| p.0 >= t0 && p.0 <= t0 + 0.05)
                        .collect();
                    pk(&w).1
                })
            };
            let (fs, fe) = (first(&sim, ti_s), first(&e_win, ti_e));
            // The level after the impact: medians over [impact + 0.15 s, t_end] of the
            // run and of the experiment (a median, so that the run's single-sample
            // spikes of later impacts do not stand for the level).
            let plateau = ti_e.filter(|t| t + 0.15 < t_end).map(|t| {
                let m = |s: &[(f64, f64)]| {
                    let mut v: Vec<f64> = s
                        .iter()
                        .filter(|p| p.0 >= t + 0.15 && p.0 <= t_end)
                        .map(|p| p.1)
                        .collect();
                    v.sort_by(f64::total_cmp);
                    v.get(v.len() / 2).copied().unwrap_or(0.0)
                };
                (t + 0.15, m(&sim), m(&e_win))
            });
            fig.insert(
                p.into(),
                serde_json::json!({
                    "impact_threshold_Pa": thr,
                    "impact_s": ti_s, "impact_exp_s": ti_e,
                    "impact_error_s": ti_s.zip(ti_e).map(|(a, b)| a - b),
                    "peak_Pa": ps.1, "peak_t_s": ps.0, "peak_exp_Pa": pe.1, "peak_exp_t_s": pe.0,
                    "peak_error_percent": 100.0 * (ps.1 - pe.1) / pe.1,
                    "first_peak_Pa": fs, "first_peak_exp_Pa": fe,
                    "first_peak_error_percent": fs.zip(fe).map(|(a, b)| 100.0 * (a - b) / b),
                    "plateau_from_s": plateau.map(|p| p.0),
                    "plateau_Pa": plateau.map(|p| p.1),
                    "plateau_exp_Pa": plateau.map(|p| p.2),
                    "plateau_error_percent": plateau.map(|p| 100.0 * (p.1 - p.2) / p.2),
                }),
            );
        }
        for hname in ["H1", "H2", "H3", "H4"] {
            let sim = col(&names, &rows, hname)?;
            let e = exp(&format!("{hname}_m"))?;
            let diffs: Vec<f64> = e
                .iter()
                .filter(|x| x.0 <= t_end)
                .filter_map(|x| interp(&sim, x.0).map(|h| h - x.1))
                .collect();
            let rms = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len().max(1) as f64).sqrt();
            let e_win: Vec<(f64, f64)> = e.iter().copied().filter(|x| x.0 <= t_end).collect();
            fig.insert(
                hname.into(),
                serde_json::json!({
                    "rms_error_m": rms,
                    "wet_s": first_at(&sim, 0.02), "wet_exp_s": first_at(&e_win, 0.02),
                }),
            );
        }
        figures.insert(stem.clone(), serde_json::Value::Object(fig));
        for (file, title, probes, unit, scale) in [
            ("front", "front face", ["P1", "P3"], "p (kPa)", 1e-3),
            ("top", "top", ["P5", "P7"], "p (kPa)", 1e-3),
        ] {
            let mut series = Vec::new();
            for (k, p) in probes.iter().enumerate() {
                series.push(Series {
                    name: format!("{p} isph"),
                    points: smooth(&col(&names, &rows, p)?)
                        .into_iter()
                        .map(|(t, v)| (t, v * scale))
                        .collect(),
                    markers: false,
                    color: PALETTE[2 * k],
                });
                series.push(Series {
                    name: format!("{p} experiment"),
                    points: exp(&format!("{p}_Pa"))?
                        .into_iter()
                        .filter(|x| x.0 <= t_end)
                        .step_by(5)
                        .map(|(t, v)| (t, v * scale))
                        .collect(),
                    markers: true,
                    color: PALETTE[2 * k + 1],
                });
            }
            plot::plot(
                &out.join(format!("{stem}_pressure_{file}.png")),
                &format!("SPHERIC Test 2 ({stem}): pressure on the box {title}"),
                "t (s)",
                unit,
                &series,
            )?;
        }
        let mut series = Vec::new();
        for (k, h) in ["H1", "H2", "H3", "H4"].iter().enumerate() {
            series.push(Series {
                name: format!("{h} isph"),
                points: col(&names, &rows, h)?,
                markers: false,
                color: PALETTE[k],
            });
            series.push(Series {
                name: format!("{h} experiment"),
                points: exp(&format!("{h}_m"))?
                    .into_iter()
                    .filter(|x| x.0 <= t_end)
                    .step_by(20)
                    .collect(),
                markers: true,
                color: PALETTE[k],
            });
        }
        plot::plot(
            &out.join(format!("{stem}_heights.png")),
            &format!("SPHERIC Test 2 ({stem}): water gauges"),
            "t (s)",
            "h (m)",
            &series,
        )?;
    }
    let fig = serde_json::Value::Object(figures);
    write_figures(&out.join("spheric.json"), &fig)?;
    println!("{fig:#}");
    Ok(true)
}

/// Build the solver of a 2D case with overrides.
fn solver_2d(text: &str, set: &[String]) -> Result<isph_core::Solver<2>> {
    let case = isph_case::load_str(text, set)?;
    if case.dimension != 2 {
        bail!(
            "the stiffness analysis is for 2D cases; this one is {}D",
            case.dimension
        );
    }
    let setup = case.build::<2>()?;
    Ok(isph_core::Solver::new(setup.params, setup.particles)?)
}

/// Options of `isph-validate stiffness`.
struct StiffnessOpts {
    /// Position disturbance (m).
    delta: f64,
    /// Velocity disturbance (m/s): `Some` measures the whole one-step map.
    delta_u: Option<f64>,
    /// Modes to print.
    modes: usize,
    /// Write the matrix as .npy.
    npy: bool,
    /// Restart file to linearise about.
    from: Option<PathBuf>,
}

/// The solver of a 2D case at the state saved in an `isph-validate` restart file.
fn solver_from_checkpoint(text: &str, set: &[String], ckpt: &Path) -> Result<isph_core::Solver<2>> {
    let mut solver = solver_2d(text, set)?;
    let mut c = Component::from_toml(text, set)?;
    c.initialize()?;
    let (state, _) = read_checkpoint(ckpt)?;
    c.restore_state(&state).with_context(|| {
        format!(
            "cannot linearise about {}: it must come from the same case and overrides",
            ckpt.display()
        )
    })?;
    let ParticleView::D2(p) = c.particles() else {
        bail!("{} holds a 3D state", ckpt.display());
    };
    let mut st = solver.state().clone();
    st.particles = p.clone();
    st.time = c.time();
    solver.set_state(st)?;
    Ok(solver)
}

/// `isph-validate stiffness`: measure K (or the one-step map J), print and write the
/// fastest-growing modes.
fn stiffness_report(case: &Path, set: &[String], o: &StiffnessOpts, out: &Path) -> Result<()> {
    let text = std::fs::read_to_string(case)
        .with_context(|| format!("cannot read the case {}", case.display()))?;
    let mut solver = match &o.from {
        Some(ck) => solver_from_checkpoint(&text, set, ck)?,
        None => solver_2d(&text, set)?,
    };
    let n = solver.state().particles.n_fluid();
    let per = if o.delta_u.is_some() { 4 } else { 2 };
    if per * n > 4000 {
        bail!(
            "{n} fluid particles: the matrix would be {m} × {m}; use a coarser lattice \
             (e.g. --set particles.d0=0.02)",
            m = per * n
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let t = std::time::Instant::now();
    let t_state = solver.state().time;
    let speed = {
        let p = &solver.state().particles;
        (0..p.len())
            .filter(|&i| p.kind[i] == isph_core::Kind::Fluid)
            .map(|i| p.vel[i].norm())
            .fold(0.0, f64::max)
    };
    // Eigenvalues, their growth rates, the mode extents, the measuring Δt, asymmetry.
    type ModeFn<T> = Box<dyn Fn(nalgebra::Complex<f64>) -> T>;
    type Extent = Option<([f64; 4], usize)>;
    let (eig, rate, extent, dt, asym): (_, ModeFn<f64>, ModeFn<Extent>, f64, Option<f64>) =
        match o.delta_u {
            None => {
                let st = stiffness::measure(&mut solver, o.delta)?;
                if o.npy {
                    st.write_npy(&out.join("stiffness"))?;
                }
                let (eig, dt, asym) = (st.eigenvalues.clone(), st.dt, st.asymmetry());
                (
                    eig,
                    Box::new(stiffness::growth_rate),
                    Box::new(move |l| st.mode_extent(l)),
                    dt,
                    Some(asym),
                )
            }
            Some(du) => {
                let map = stiffness::measure_map(&mut solver, o.delta, du)?;
                if o.npy {
                    map.write_npy(&out.join("stiffness"))?;
                }
                let (eig, dt) = (map.rates.clone(), map.dt);
                (
                    eig,
                    Box::new(move |nu| stiffness::map_growth_rate(nu, dt)),
                    Box::new(move |nu| map.mode_extent(nu)),
                    dt,
                    None,
                )
            }
        };
    let what = if o.delta_u.is_some() {
        "one-step map J"
    } else {
        "stiffness K"
    };
    println!(
        "{}: {what} at t = {t_state} s (largest fluid speed {speed:.3e} m/s), {n} fluid particles, Δt = {dt} s, δ = {} m{} ({:.1} s)",
        case.display(),
        o.delta,
        asym.map_or(String::new(), |a| format!(", ‖K − Kᵀ‖/‖K‖ = {a:.3}")),
        t.elapsed().as_secs_f64()
    );
    let mut list = Vec::new();
    let mut shown: Vec<nalgebra::Complex<f64>> = Vec::new();
    for &l in &eig {
        if shown.len() >= o.modes {
            break;
        }
        // A complex pair is one mode.
        if shown
            .iter()
            .any(|s| (*s - l.conj()).norm() <= 1e-9 * (1.0 + l.norm()))
        {
            continue;
        }
        shown.push(l);
        let sigma = rate(l);
        let ext = extent(l);
        let sym = if o.delta_u.is_some() { "ν" } else { "λ" };
        let unit = if o.delta_u.is_some() { "1/s" } else { "1/s²" };
        match ext {
            Some((b, c)) => println!(
                "  σ = {sigma:.3} 1/s  {sym} = {:+.2} {:+.2}i {unit}  ({c} particles ≥ 30 % of the peak, x {:.3}…{:.3} m, y {:.3}…{:.3} m)",
                l.re, l.im, b[0], b[1], b[2], b[3]
            ),
            None => println!("  σ = {sigma:.3} 1/s  {sym} = {:+.2} {:+.2}i {unit}", l.re, l.im),
        }
        list.push(serde_json::json!({
            "growth_rate": sigma,
            "eigenvalue_re": l.re,
            "eigenvalue_im": l.im,
            "extent_m": ext.map(|e| e.0.to_vec()),
            "particles": ext.map(|e| e.1),
        }));
    }
    let fig = serde_json::json!({
        "case": case.display().to_string(),
        "overrides": set,
        "from": o.from.as_ref().map(|p| p.display().to_string()),
        "time": t_state,
        "matrix": if o.delta_u.is_some() { "J = d(x', u')/d(x, u), eigenvalues of (J - I)/dt in 1/s" } else { "K = d(du/dt)/dx, eigenvalues in 1/s^2" },
        "n_fluid": n,
        "dt": dt,
        "delta": o.delta,
        "delta_u": o.delta_u,
        "asymmetry": asym,
        "modes": list,
    });
    write_figures(&out.join("stiffness.json"), &fig)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case() -> String {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        std::fs::read_to_string(root.join("cases/hydrostatic_2d.toml")).expect("case")
    }

    /// The measured stiffness is the linearisation of the solver step: for a random
    /// displacement r of every fluid coordinate, one step's velocity change is K r.
    /// Coarse still tank (d0 = 0.04 m, 200 fluid particles) on the shipped scheme from
    /// rest (no pressure memory yet: the step is the projection with air ghosts and
    /// Neumann wall rows), α = 0 (no kink in the α-term).
    #[test]
    fn stiffness_is_the_linear_one_step_response() {
        let set: Vec<String> = ["particles.d0=0.04", "ppe.alpha=0"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut solver = solver_2d(&case(), &set).unwrap();
        let state0 = solver.state().clone();
        let st = stiffness::measure(&mut solver, 1e-5).unwrap();
        let n = st.pos.len();
        assert_eq!(n, 200);
        assert_eq!(st.eigenvalues.len(), 2 * n);
        // The solver is left at its initial state.
        assert_eq!(solver.state(), &state0);
        let p = &state0.particles;
        let mut ids: Vec<u32> = (0..p.len())
            .filter(|&i| p.kind[i] == isph_core::Kind::Fluid)
            .map(|i| p.id[i])
            .collect();
        ids.sort_unstable();
        // A deterministic pseudo-random displacement of 1e-5 m per coordinate.
        let mut seed = 12345u64;
        let r: Vec<f64> = (0..2 * n)
            .map(|_| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                1e-5 * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
            })
            .collect();
        let zero = vec![0.0; 2 * n];
        let u0 = stiffness::displaced_response(&mut solver, &state0, &ids, &zero).unwrap();
        let u1 = stiffness::displaced_response(&mut solver, &state0, &ids, &r).unwrap();
        let kr = &st.k * nalgebra::DVector::from_column_slice(&r);
        let mut err = 0.0;
        let mut nrm = 0.0;
        for b in 0..n {
            for e in 0..2 {
                let a = (u1[b][e] - u0[b][e]) / st.dt;
                err += (a - kr[2 * b + e]).powi(2);
                nrm += kr[2 * b + e].powi(2);
            }
        }
        let rel = (err / nrm).sqrt();
        println!(
            "‖Δu/Δt − K r‖/‖K r‖ = {rel:.2e}, ‖K r‖ = {:.3e} m/s², largest σ = {:.3} 1/s",
            nrm.sqrt(),
            stiffness::growth_rate(st.eigenvalues[0])
        );
        assert!(rel < 0.02, "the one-step response is not K r: {rel:.3e}");
    }

    /// The one-step map J = ∂(x′, u′)/∂(x, u) is the linearisation of the solver step
    /// (a random disturbance of every fluid coordinate and velocity component moves the
    /// next state by J r), and on the coarse still lattice (d0 = 0.04, the shipped
    /// scheme from rest, whose first step has no pressure memory, α = 0) it has no
    /// growing mode: what K alone predicts (the bulk
    /// flutter, σ = 1.95 1/s) is damped by the projection of the velocity. Measured
    /// 2026-12-17: fastest σ = 0.008 1/s.
    #[test]
    fn the_still_lattice_one_step_map_is_stable() {
        let set: Vec<String> = ["particles.d0=0.04", "ppe.alpha=0"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut solver = solver_2d(&case(), &set).unwrap();
        let state0 = solver.state().clone();
        let map = stiffness::measure_map(&mut solver, 1e-5, 1e-5).unwrap();
        let n = map.pos.len();
        assert_eq!(n, 200);
        assert_eq!(map.rates.len(), 4 * n);
        assert_eq!(solver.state(), &state0);
        let p = &state0.particles;
        let mut fluid: Vec<(u32, usize)> = (0..p.len())
            .filter(|&i| p.kind[i] == isph_core::Kind::Fluid)
            .map(|i| (p.id[i], i))
            .collect();
        fluid.sort_unstable();
        let mut seed = 777u64;
        let mut rnd = |scale: f64| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            scale * (((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0)
        };
        let r: Vec<f64> = (0..4 * n).map(|_| rnd(1e-5)).collect();
        let mut disturbed = state0.clone();
        for (a, &(_, i)) in fluid.iter().enumerate() {
            for c in 0..2 {
                disturbed.particles.pos[i][c] += r[2 * a + c];
                disturbed.particles.vel[i][c] += r[2 * n + 2 * a + c];
            }
        }
        let next = |solver: &mut isph_core::Solver<2>, st: &isph_core::State<2>| {
            solver.set_state(st.clone()).unwrap();
            solver.step(f64::INFINITY).unwrap();
            let q = solver.particles();
            let mut by_id: Vec<(u32, [f64; 4])> = (0..q.len())
                .filter(|&i| q.kind[i] == isph_core::Kind::Fluid)
                .map(|i| {
                    (
                        q.id[i],
                        [q.pos[i][0], q.pos[i][1], q.vel[i][0], q.vel[i][1]],
                    )
                })
                .collect();
            by_id.sort_unstable_by_key(|e| e.0);
            let mut v = vec![0.0; 4 * n];
            for (a, (_, s)) in by_id.iter().enumerate() {
                v[2 * a] = s[0];
                v[2 * a + 1] = s[1];
                v[2 * n + 2 * a] = s[2];
                v[2 * n + 2 * a + 1] = s[3];
            }
            v
        };
        let s0 = next(&mut solver, &state0);
        let s1 = next(&mut solver, &disturbed);
        let jr = &map.j * nalgebra::DVector::from_column_slice(&r);
        // Compare the parts of the response that J adds to the identity: the position
        // change is dominated by r itself.
        let (mut err, mut nrm) = (0.0, 0.0);
        for k in 0..4 * n {
            let (d, l) = if k < 2 * n {
                (s1[k] - s0[k] - r[k], jr[k] - r[k])
            } else {
                (s1[k] - s0[k], jr[k])
            };
            err += (d - l).powi(2);
            nrm += l.powi(2);
        }
        let rel = (err / nrm).sqrt();
        let fastest = stiffness::map_growth_rate(map.rates[0], map.dt);
        println!("‖Δs − J r‖/‖(J − I) r‖ = {rel:.2e}; fastest σ = {fastest:.4} 1/s");
        assert!(rel < 0.02, "the one-step response is not J r: {rel:.3e}");
        assert!(
            fastest < 0.1,
            "the still lattice has a growing mode: σ = {fastest:.3} 1/s, ν = {}",
            map.rates[0]
        );
    }

    /// `report` on a folder that does not exist names it.
    #[test]
    fn report_of_a_missing_folder_names_it() {
        let dir = std::env::temp_dir().join(format!("isph-validate-none-{}", std::process::id()));
        let err = report_all(&dir, &dir).unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains(&dir.display().to_string()), "{msg}");
    }

    /// `report` on a folder with only a Zhou run reports it (it used to stop at the
    /// missing dam-break runs) and writes no empty dam-break figures; on an empty folder
    /// it is an error naming the folder.
    #[test]
    fn report_of_a_zhou_only_folder() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        // Only the Zhou reference: the dam-break references are not needed.
        let reference =
            std::env::temp_dir().join(format!("isph-validate-ref-{}", std::process::id()));
        std::fs::create_dir_all(&reference).unwrap();
        std::fs::copy(
            root.join("tests/reference/zhou1999_buchner2002_dambreak_pressure.csv"),
            reference.join("zhou1999_buchner2002_dambreak_pressure.csv"),
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("isph-validate-report-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let err = report_all(&dir, &reference).expect_err("empty folder");
        assert!(err.to_string().contains("no runs"), "{err}");
        std::fs::copy(
            root.join("docs/validation/zhou_d0_0.01_alpha_0.01.csv"),
            dir.join("zhou_d0_0.01_alpha_0.01.csv"),
        )
        .unwrap();
        report_all(&dir, &reference).expect("Zhou-only report");
        assert!(!dir.join("dam_break.json").exists());
        assert!(dir.join("zhou_pressure.png").exists());
        let fig: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("zhou.json")).unwrap()).unwrap();
        let run = &fig["zhou_d0_0.01_alpha_0.01"];
        // The run's P1 first reaches 0.3 ρgH at t√(g/H) ≈ 2.90 (docs/validation.md);
        // the digitised experiment at 2.62.
        let impact = run["impact_t_nd"].as_f64().expect("impact");
        assert!((impact - 2.90).abs() < 0.01, "impact {impact}");
        let exp = fig["reference"]["trixi"]["impact_t_nd"].as_f64().unwrap();
        assert!((exp - 2.6155).abs() < 1e-3, "experiment impact {exp}");
        assert!(
            run["mean_level_last_sloshing_period"].is_null(),
            "1.5 s run"
        );
        // A long run whose level sloshes in the first mode about 0.22 m: the settled
        // depth averages the sloshing out, the last 0.2 s do not.
        let mut csv = String::from("t,p1,front,level_0p5,level_1p61,level_2p7\n");
        for k in 0..=1600 {
            let t = k as f64 * 0.005;
            let h = 0.22 + 0.03 * (std::f64::consts::TAU * t / 4.35 + 2.5).sin();
            csv += &format!("{t},0,3.22,{h},{h},{h}\n");
        }
        std::fs::write(dir.join("zhou_long.csv"), csv).unwrap();
        report_all(&dir, &reference).expect("long run");
        let fig: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("zhou.json")).unwrap()).unwrap();
        let settled = fig["zhou_long"]["mean_level_last_sloshing_period"]
            .as_f64()
            .expect("settled depth");
        let last = fig["zhou_long"]["mean_level_last_0p2_s"].as_f64().unwrap();
        assert!((settled - 0.22).abs() < 5e-4, "settled {settled}");
        assert!((last - 0.22).abs() > 0.02, "last 0.2 s {last}");
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_dir_all(&reference).ok();
    }

    /// A run stopped at a restart file and continued with `--resume` to a later end
    /// time records bitwise the rows of the straight run.
    #[test]
    fn resumed_run_equals_straight_run() {
        let dir = std::env::temp_dir().join(format!("isph-validate-resume-{}", std::process::id()));
        let (a, b) = (dir.join("a"), dir.join("b"));
        let set = |end: f64| {
            vec![
                "particles.d0=0.04".to_string(),
                "ppe.tolerance=1e-7".to_string(),
                format!("time.end={end}"),
            ]
        };
        let text = case();
        let every = Restart {
            interval: Some(0.02),
            resume: true,
        };
        let (_, straight, e1, _) =
            run_case(&text, &set(0.1), 0.01, &a, "h", Restart::default()).expect("straight");
        run_case(&text, &set(0.05), 0.01, &b, "h", every).expect("first part");
        // Mark a recorded row in the restart file: the resumed run must carry it over
        // rather than recompute from the start.
        let (state, mut rows) = read_checkpoint(&b.join("h.ckpt")).expect("restart file");
        assert_eq!(rows.len(), 6);
        rows[2][1] = -1.0;
        write_checkpoint(&b.join("h.ckpt"), &state, &rows).expect("rewrite");
        let (_, mut resumed, e2, _) =
            run_case(&text, &set(0.1), 0.01, &b, "h", every).expect("resumed");
        assert_eq!(resumed[2][1], -1.0, "rows not taken from the restart file");
        resumed[2][1] = straight[2][1];
        assert!(e1.is_none() && e2.is_none(), "{e1:?} {e2:?}");
        assert_eq!(straight.len(), 11);
        assert!(
            straight.iter().any(|r| r[1] != 0.0),
            "pressure probe never moved"
        );
        let bits = |r: &[Vec<f64>]| -> Vec<Vec<u64>> {
            r.iter()
                .map(|r| r.iter().map(|v| v.to_bits()).collect())
                .collect()
        };
        assert_eq!(bits(&straight), bits(&resumed));
        // A damaged restart file is an error naming it, not a panic.
        std::fs::write(b.join("h.ckpt"), b"ISPHVCK1\x05").expect("write");
        let err = run_case(&text, &set(0.1), 0.01, &b, "h", every).unwrap_err();
        assert!(err.to_string().contains("h.ckpt"), "{err}");
        // A header asking for more rows than the file holds.
        let mut big = CKPT_MAGIC.to_vec();
        big.extend_from_slice(&0u64.to_le_bytes());
        big.extend_from_slice(&u64::MAX.to_le_bytes());
        big.extend_from_slice(&3u64.to_le_bytes());
        std::fs::write(b.join("h.ckpt"), &big).expect("write");
        let err = run_case(&text, &set(0.1), 0.01, &b, "h", every).unwrap_err();
        assert!(err.to_string().contains("h.ckpt"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
