//! `isph-validate report`, SPHERIC Test 2: the pressure sensors and water gauges
//! against the experiment.

use super::*;

/// SPHERIC Test 2: the runs `spheric_*.csv` in `out` against Kleefsman et al. (2005).
/// Impact = first p ≥ 1 kPa (front sensors P1, P3) or ≥ 500 Pa (top sensors P5, P7);
/// peak = max over the run (simulated: averaged over 0.01 s first, 2 samples at 5 ms);
/// gauges: RMS of h_sim − h_exp over the run and the time the gauge first reads
/// ≥ 0.02 m.
pub(crate) fn report_spheric(out: &Path, reference: &Path) -> Result<bool> {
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
