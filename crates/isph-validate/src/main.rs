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

mod plot;

#[derive(Parser)]
#[command(
    name = "isph-validate",
    about = "Validation runs and plots for docs/validation.md"
)]
struct Cli {
    /// Output folder for CSV, JSON and PNG files.
    #[arg(long, default_value = "docs/validation", global = true)]
    out: PathBuf,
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
    tank: ([f64; 2], [f64; 2]),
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
        let ParticleView::D2(p) = p else {
            return Err("2D cases only".into());
        };
        let mut ke = 0.0;
        let mut outside = 0.0;
        for i in 0..p.len() {
            if p.kind[i] != isph_core::Kind::Fluid {
                continue;
            }
            ke += 0.5 * self.mass * p.vel[i].norm_squared();
            let x = p.pos[i];
            let (lo, hi) = self.tank;
            if x[0] < lo[0] || x[0] > hi[0] || x[1] < lo[1] {
                outside += 1.0;
            }
        }
        let mut row = vec![o.time];
        row.extend_from_slice(&o.probes);
        row.push(ke);
        row.push(outside);
        self.rows.borrow_mut().push(row);
        Ok(())
    }
}

/// Column names, rows, the error that stopped the run (if any), lost particles.
type RunResult = (Vec<String>, Vec<Vec<f64>>, Option<String>, u64);

fn run_case(text: &str, set: &[String], h: f64, out: &Path, name: &str) -> Result<RunResult> {
    let mut c = Component::from_toml(text, set)?;
    let d0 = c.case().particles.d0;
    let rho0 = c.case().constants.rho0;
    let tank = (
        [c.case().tank.min[0], c.case().tank.min[1]],
        [c.case().tank.max[0], c.case().tank.max[1]],
    );
    let rows = Rc::new(RefCell::new(Vec::new()));
    c.add_plugin(Box::new(Recorder {
        rows: rows.clone(),
        mass: rho0 * d0 * d0,
        tank,
    }))?;
    c.initialize()?;
    let mut names: Vec<String> = vec!["t".into()];
    names.extend(c.metadata().probes.iter().map(|p| p.name.clone()));
    names.push("kinetic_energy".into());
    names.push("fluid_outside_tank".into());
    let end = c.case().time.end;
    let started = std::time::Instant::now();
    let mut error = None;
    while c.time() < end - 1e-9 {
        let t = c.time();
        if let Err(e) = c.do_step(t, h.min(end - t)) {
            error = Some(e.to_string());
            break;
        }
        let k = (c.time() / h).round() as u64;
        if k.is_multiple_of(50) {
            eprintln!(
                "{name}: t = {:.2} s ({:.0} s wall)",
                c.time(),
                started.elapsed().as_secs_f64()
            );
        }
    }
    let lost = c.lost_particles();
    let rows = rows.borrow().clone();
    std::fs::create_dir_all(out)?;
    let mut f = std::fs::File::create(out.join(format!("{name}.csv")))?;
    writeln!(
        f,
        "# isph-validate {name}; overrides {set:?}; error: {error:?}; lost particles: {lost}"
    )?;
    writeln!(f, "{}", names.join(","))?;
    for r in &rows {
        let s: Vec<String> = r.iter().map(|v| format!("{v:.10e}")).collect();
        writeln!(f, "{}", s.join(","))?;
    }
    eprintln!(
        "{name}: done in {:.0} s, error {error:?}, lost {lost}",
        started.elapsed().as_secs_f64()
    );
    Ok((names, rows, error, lost))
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
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    match cli.cmd {
        Cmd::Hydrostatic { set } => {
            let text = std::fs::read_to_string(root.join("cases/hydrostatic_2d.toml"))?;
            let (names, rows, error, lost) = run_case(&text, &set, 0.01, &cli.out, "hydrostatic")?;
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
            std::fs::write(
                cli.out.join("hydrostatic.json"),
                serde_json::to_string_pretty(&fig)?,
            )?;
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
            let (_, _, error, lost) = run_case(&text, &set, 0.005, &cli.out, &name)?;
            println!("{name}: error {error:?}, lost {lost}");
        }
        Cmd::Report { reference } => report(&cli.out, &reference)?,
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

fn report(out: &Path, reference: &Path) -> Result<()> {
    use plot::{Series, PALETTE};
    plot::init_font()?;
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
    let mut entries: Vec<_> = std::fs::read_dir(out)?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.extension().is_some_and(|x| x == "csv")
                && p.file_stem()
                    .is_some_and(|s| s.to_string_lossy().starts_with("dam_break_alpha_"))
        })
        .collect();
    entries.sort();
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
    std::fs::write(
        out.join("dam_break.json"),
        serde_json::to_string_pretty(&fig)?,
    )?;
    println!("{fig:#}");
    if !out.join("hydrostatic.csv").exists() && entries.is_empty() {
        bail!("no runs in {}", out.display());
    }
    Ok(())
}

use plotters::style::RGBColor;
