//! Figures and tables shared by the reports: columns of a run, means over windows,
//! the reference front, run comparisons, CSV reading.

use super::*;

/// Write a figures JSON file (pretty-printed).
pub(crate) fn write_figures(path: &Path, fig: &serde_json::Value) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(fig)?)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The `PREFIX*.csv` run files in `out`, sorted by name.
pub(crate) fn runs_with_prefix(out: &Path, prefix: &str) -> Result<Vec<PathBuf>> {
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

pub(crate) fn col(names: &[String], rows: &[Vec<f64>], name: &str) -> Result<Vec<(f64, f64)>> {
    let k = names
        .iter()
        .position(|n| n == name)
        .with_context(|| format!("no column {name}"))?;
    Ok(rows.iter().map(|r| (r[0], r[k])).collect())
}

pub(crate) fn mean_in(s: &[(f64, f64)], t0: f64, t1: f64) -> f64 {
    let v: Vec<f64> = s
        .iter()
        .filter(|p| p.0 >= t0 - 1e-9 && p.0 <= t1 + 1e-9)
        .map(|p| p.1)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// A CSV read back: header names and rows.
pub(crate) type Table = (Vec<String>, Vec<Vec<f64>>);

/// `isph-validate compare`: see [`Cmd::Compare`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn compare_runs(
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

pub(crate) fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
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
pub(crate) fn reference_front(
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

pub(crate) fn interp(s: &[(f64, f64)], x: f64) -> Option<f64> {
    s.windows(2).find(|w| w[0].0 <= x && x <= w[1].0).map(|w| {
        let a = (x - w[0].0) / (w[1].0 - w[0].0).max(1e-300);
        w[0].1 + a * (w[1].1 - w[0].1)
    })
}
