//! `isph-validate report`: every report over a runs folder, and the still tank and
//! dam break against their references.

use super::*;
use isph_io::plot::RGBColor;

/// Every kind of run in `out`: each part reports the runs of its kind it finds (a
/// folder with only Zhou runs is fine); a folder with none of any kind is an error.
pub(crate) fn report_all(out: &Path, reference: &Path) -> Result<()> {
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
pub(crate) fn report(out: &Path, reference: &Path) -> Result<bool> {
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
