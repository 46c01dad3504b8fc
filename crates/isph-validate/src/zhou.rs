//! `isph-validate report`, Zhou et al. (1999): the wall pressure P1 against the
//! experiment.

use super::*;
use isph_io::plot::RGBColor;

/// Zhou et al. (1999) P1: the runs `zhou_*.csv` in `out` against the digitised
/// experiment (Buchner 2002, via PySPH and TrixiParticles), non-dimensional with
/// H = 0.6 m: t√(g/H), p/(ρgH). Impact = first p/(ρgH) ≥ 0.3; first peak = max over
/// t√(g/H) ∈ [2.3, 3.3]; plateau = mean over [3.5, 5.0]; secondary peak = max over
/// [5.3, 6.5]. The simulated pressure is averaged over 0.01 s (5 samples) first.
pub(crate) fn report_zhou(out: &Path, reference: &Path) -> Result<bool> {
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
