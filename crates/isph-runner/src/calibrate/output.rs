//! What a calibration writes: the table, the `[ppe]` snippet, the CSV files and the
//! plot (`Calibration::write`).

use super::*;

impl Calibration {
    /// The table printed by `isph calibrate` (also `calibrate.txt`).
    pub fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "still tank {} m wide, {} m deep, d0 = {} m, dt = {} s, {} fluid + {} wall particles, {} s per run; p_exact = {:.1} Pa",
            self.options.width,
            self.options.depth,
            self.d0,
            self.dt,
            self.particles.0,
            self.particles.1,
            self.options.t_end,
            self.p_exact
        );
        let _ = writeln!(
            s,
            "{:>9} {:>8} {:>5} {:>9} {:>8} {:>9} {:>10} {:>7}  status",
            "alpha", "t_end", "lost", "p_err_%", "rms_%", "wall_rho%", "E_k", "CG_it"
        );
        for r in &self.runs {
            let status = match (&r.error, r.stable) {
                (Some(e), _) => format!("failed: {e}"),
                (None, true) => "stable".to_string(),
                (None, false) => "outside the limits".to_string(),
            };
            let _ = writeln!(
                s,
                "{:>9.2e} {:>8.3} {:>5} {:>+9.2} {:>8.2} {:>9.3} {:>10.3e} {:>7.1}  {status}",
                r.alpha,
                r.t_reached,
                r.lost,
                r.p_error_percent,
                r.p_rms_percent,
                r.wall_density_error_percent,
                r.kinetic_energy_mean,
                r.cg_iterations_mean
            );
        }
        match (self.stable_range(), self.best()) {
            (Some((lo, hi)), Some(b)) => {
                let _ = writeln!(
                    s,
                    "stable range: {lo:.2e} … {hi:.2e} (|p error| ≤ {} %, RMS ≤ {} %, no particle lost); best alpha = {:.2e}",
                    self.options.max_p_error_percent,
                    self.options.max_rms_percent,
                    self.runs[b].alpha
                );
                if !self.discriminates() {
                    let _ = writeln!(
                        s,
                        "the stable alphas score alike (within {SCORE_RESOLUTION_PERCENT} %): this still tank does not choose between them; keep the case's alpha"
                    );
                }
            }
            _ => {
                let _ = writeln!(
                    s,
                    "no alpha of the sweep is stable (|p error| ≤ {} %, RMS ≤ {} %, no particle lost)",
                    self.options.max_p_error_percent, self.options.max_rms_percent
                );
            }
        }
        s
    }

    /// The `[ppe]` snippet to paste into the case (`alpha.toml`).
    pub fn snippet(&self) -> String {
        match self.best() {
            Some(_) if !self.discriminates() => {
                let (lo, hi) = self.stable_range().unwrap_or((0.0, 0.0));
                format!(
                    "# isph calibrate {}: still tank, d0 = {} m, dt = {} s; every stable alpha ({lo:.2e} … {hi:.2e})\n# scores alike (within {SCORE_RESOLUTION_PERCENT} %): the still tank does not choose. No [ppe] alpha is suggested;\n# keep the case's.\n",
                    self.case_name, self.d0, self.dt
                )
            }
            Some(b) => {
                let r = &self.runs[b];
                let (lo, hi) = self.stable_range().unwrap_or((r.alpha, r.alpha));
                format!(
                    "# isph calibrate {}: still tank, d0 = {} m, dt = {} s; stable alpha {lo:.2e} … {hi:.2e};\n# at the best alpha p_A error {:+.2} %, RMS {:.2} %, wall density error {:.3} %.\n[ppe]\nalpha = {}\n",
                    self.case_name,
                    self.d0,
                    self.dt,
                    r.p_error_percent,
                    r.p_rms_percent,
                    r.wall_density_error_percent,
                    r.alpha
                )
            }
            None => format!(
                "# isph calibrate {}: no alpha of the sweep met the criteria at d0 = {} m, dt = {} s;\n# see calibrate.txt. No [ppe] alpha is suggested.\n",
                self.case_name, self.d0, self.dt
            ),
        }
    }

    /// Write `calibrate.csv` (scores), `histories.csv` (p_A(t) per α), `calibrate.txt`
    /// (the table), `alpha.toml` (the snippet), `calibrate.png` (pressure histories) and
    /// `calibrate_scores.png` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), CalibrateError> {
        let io = |path: &Path, e: &dyn std::fmt::Display| CalibrateError::Write {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, &e))?;
        let mut csv = String::from(
            "alpha,stable,error,t_reached_s,lost,p_mean_Pa,p_error_percent,p_rms_percent,wall_density_error_percent,kinetic_energy_mean,cg_iterations_mean\n",
        );
        for r in &self.runs {
            let _ = writeln!(
                csv,
                "{:e},{},{},{},{},{},{},{},{},{},{}",
                r.alpha,
                r.stable,
                r.error.as_deref().unwrap_or("").replace([',', '\n'], ";"),
                r.t_reached,
                r.lost,
                r.p_mean,
                r.p_error_percent,
                r.p_rms_percent,
                r.wall_density_error_percent,
                r.kinetic_energy_mean,
                r.cg_iterations_mean
            );
        }
        let mut hist = String::from("t");
        for r in &self.runs {
            let _ = write!(hist, ",p_alpha_{:e}", r.alpha);
        }
        hist.push('\n');
        let n = self.runs.iter().map(|r| r.history.len()).max().unwrap_or(0);
        for k in 0..n {
            let t = self
                .runs
                .iter()
                .find_map(|r| r.history.get(k).map(|h| h.0))
                .unwrap_or(f64::NAN);
            let _ = write!(hist, "{t:.6}");
            for r in &self.runs {
                match r.history.get(k) {
                    Some(h) => {
                        let _ = write!(hist, ",{:.6e}", h.1);
                    }
                    None => hist.push(','),
                }
            }
            hist.push('\n');
        }
        for (name, text) in [
            ("calibrate.csv", csv),
            ("histories.csv", hist),
            ("calibrate.txt", self.table()),
            ("alpha.toml", self.snippet()),
        ] {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| io(&p, &e))?;
        }
        let png = dir.join("calibrate.png");
        self.plot(&png).map_err(|e| io(&png, &e))
    }

    /// `calibrate.png`: p_A(t) of α = 0, the stable α and the first unstable α on each
    /// side of the stable range (all runs are in histories.csv), and
    /// `calibrate_scores.png`: the three scores against log10 α.
    fn plot(&self, path: &Path) -> Result<(), plot::PlotError> {
        plot::init_font()?;
        // Clipped to [0, 2] p_exact so that a run that blew up does not flatten the rest.
        let clip = |p: f64| (p / self.p_exact).clamp(0.0, 2.0);
        let stable: Vec<usize> = (0..self.runs.len())
            .filter(|&k| self.runs[k].stable)
            .collect();
        let mut shown: Vec<usize> = vec![0];
        if let (Some(&lo), Some(&hi)) = (stable.first(), stable.last()) {
            shown.extend(lo.checked_sub(1));
            shown.extend(stable.iter().copied());
            shown.extend((hi + 1 < self.runs.len()).then_some(hi + 1));
        } else {
            shown.extend(1..self.runs.len());
        }
        shown.sort_unstable();
        shown.dedup();
        let mut series = vec![Series {
            name: "ρ0 g (H − y_A)".into(),
            points: vec![(0.0, 1.0), (self.options.t_end, 1.0)],
            markers: false,
            color: PALETTE[5],
        }];
        for (c, &k) in shown.iter().enumerate() {
            let r = &self.runs[k];
            series.push(Series {
                name: format!(
                    "α = {:.0e}{}",
                    r.alpha,
                    if r.stable { " (stable)" } else { "" }
                ),
                points: r.history.iter().map(|&(t, p)| (t, clip(p))).collect(),
                markers: false,
                color: PALETTE[c % 5],
            });
        }
        plot::plot(
            path,
            &format!(
                "Hydrostatic preanalysis, d0 = {} m, dt = {} s: pressure at A",
                self.d0, self.dt
            ),
            "t (s)",
            "p_A / ρ0 g (H − y_A)  (clipped to [0, 2])",
            &series,
        )?;
        let pts = |f: &dyn Fn(&AlphaRun) -> f64| -> Vec<(f64, f64)> {
            self.runs
                .iter()
                .filter(|r| r.alpha > 0.0 && f(r).is_finite())
                .map(|r| (r.alpha.log10(), f(r).min(100.0)))
                .collect()
        };
        plot::plot(
            &path.with_file_name("calibrate_scores.png"),
            &format!(
                "Hydrostatic preanalysis, d0 = {} m, dt = {} s: scores (capped at 100 %)",
                self.d0, self.dt
            ),
            "log10 α",
            "%",
            &[
                Series {
                    name: "|p_A error|".into(),
                    points: pts(&|r| r.p_error_percent.abs()),
                    markers: true,
                    color: PALETTE[0],
                },
                Series {
                    name: "p_A RMS".into(),
                    points: pts(&|r| r.p_rms_percent),
                    markers: true,
                    color: PALETTE[1],
                },
                Series {
                    name: "wall density error".into(),
                    points: pts(&|r| r.wall_density_error_percent),
                    markers: true,
                    color: PALETTE[2],
                },
            ],
        )
    }
}
