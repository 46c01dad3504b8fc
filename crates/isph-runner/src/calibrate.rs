//! The hydrostatic preanalysis of Asai et al. (2012), Sec. 4, automated (`isph calibrate`).
//!
//! For a case's particle spacing, smoothing length, walls, free-surface test and Δt, build
//! the matching still-water tank (spec §9.1: a block 0.2 m wide and 0.4 m deep at rest,
//! point A at the bottom centre, in the first fluid row), run it for a sweep of α in
//! parallel (one thread per run, so every run is the same for any thread count) and
//! score each α by
//! - the error of the mean pressure at A against ρ0 g (H − y_A),
//! - the RMS of the pressure fluctuation at A about its mean,
//! - the mean density error |ρ − ρ_ref|/ρ_ref of the first wall (dummy) layer under water,
//!
//! all over the second half of the run. An α is *stable* when its run finishes without
//! an error, loses no particle, and both pressure figures are within the limits
//! ([`CalibrateOptions::max_p_error_percent`], [`CalibrateOptions::max_rms_percent`]);
//! the best α is the stable one with the smallest |error| + RMS.

use isph_case::{BoxRegion, Case, ProbeSpec};
use isph_component::{Component, ComponentError, ParticleView};
use isph_core::Kind;
use isph_io::plot::{self, Series, PALETTE};
use std::fmt::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

mod output;

/// What to sweep and how to judge it.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// The α values to run (dimensionless, ≥ 0), in the order reported.
    pub alphas: Vec<f64>,
    /// Simulated time of each run (s); the scores use its second half.
    pub t_end: f64,
    /// Width of the water block (m); in 3D its footprint is width × width.
    pub width: f64,
    /// Still-water depth H (m).
    pub depth: f64,
    /// Interval at which the pressure at A and the wall densities are sampled (s).
    pub sample_interval: f64,
    /// Runs at the same time (each on one thread).
    pub parallel: usize,
    /// Largest |mean pressure error| of a stable α (% of ρ0 g (H − y_A)).
    pub max_p_error_percent: f64,
    /// Largest pressure RMS of a stable α (% of ρ0 g (H − y_A)).
    pub max_rms_percent: f64,
}

impl CalibrateOptions {
    /// The default sweep: 0, then 1e-5 … 1 at 1 and 3 per decade (12 values).
    pub fn default_alphas() -> Vec<f64> {
        let mut a = vec![0.0];
        for e in -5..=0 {
            // Parsed from decimal text, so that 3e-5 is the double nearest to 3e-5
            // (3.0 * 1e-5 is not).
            let d: f64 = format!("1e{e}").parse().unwrap_or(10f64.powi(e));
            a.push(d);
            if e < 0 {
                a.push(format!("3e{e}").parse().unwrap_or(3.0 * d));
            }
        }
        a
    }
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        Self {
            alphas: Self::default_alphas(),
            t_end: 2.0,
            width: 0.2,
            depth: 0.4,
            sample_interval: 0.005,
            parallel: std::thread::available_parallelism().map_or(1, |n| n.get()),
            max_p_error_percent: 2.0,
            max_rms_percent: 5.0,
        }
    }
}

/// Why a calibration could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// The options or the case do not allow a still-tank run.
    #[error("calibrate: {0}")]
    Invalid(String),
    /// The still-tank case could not be built from the source case.
    #[error("calibrate: the still-tank case is invalid: {0}")]
    Case(#[from] ComponentError),
    /// An output file could not be written.
    #[error("calibrate: cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

/// One α of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaRun {
    /// α (dimensionless).
    pub alpha: f64,
    /// The error that stopped the run early, if any.
    pub error: Option<String>,
    /// Simulated time reached (s).
    pub t_reached: f64,
    /// Fluid particles lost (left the tank).
    pub lost: u64,
    /// Mean pressure at A over the scoring window (Pa).
    pub p_mean: f64,
    /// (p_mean − p_exact)/p_exact (%).
    pub p_error_percent: f64,
    /// RMS of p − p_mean over the window, over p_exact (%).
    pub p_rms_percent: f64,
    /// Mean |ρ − ρ_ref|/ρ_ref of the submerged dummies over the window (%).
    pub wall_density_error_percent: f64,
    /// Mean fluid kinetic energy over the window (J, or J/m in 2D).
    pub kinetic_energy_mean: f64,
    /// Mean CG iterations per step.
    pub cg_iterations_mean: f64,
    /// Pressure history at A: (t s, p Pa).
    pub history: Vec<(f64, f64)>,
    /// Whether it meets the stability criteria.
    pub stable: bool,
}

impl AlphaRun {
    /// The ranking score of a stable α: |error| + RMS (%).
    pub fn score(&self) -> f64 {
        self.p_error_percent.abs() + self.p_rms_percent
    }
}

/// The smallest difference between two stable α's scores (|p error| + RMS) or wall
/// density errors, in percentage points, that the preanalysis takes as a difference
/// (its table prints two and three decimals). With the shipped scheme the still tank
/// holds still for any α, and the scores agree to this (ARCHITECTURE.md, "Known
/// problems").
pub const SCORE_RESOLUTION_PERCENT: f64 = 0.01;

/// The result of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The source case's name.
    pub case_name: String,
    /// Particle spacing (m).
    pub d0: f64,
    /// Time step (s) of the source case (its reference Δt with a CFL step).
    pub dt: f64,
    /// Spatial dimension.
    pub dimension: u8,
    /// ρ0 g (H − y_A) (Pa).
    pub p_exact: f64,
    /// Fluid and wall particles of the still tank.
    pub particles: (usize, usize),
    /// The runs, in the order of [`CalibrateOptions::alphas`].
    pub runs: Vec<AlphaRun>,
    /// The options used.
    pub options: CalibrateOptions,
}

impl Calibration {
    /// Index of the best stable α, if any.
    pub fn best(&self) -> Option<usize> {
        self.runs
            .iter()
            .enumerate()
            .filter(|(_, r)| r.stable)
            .min_by(|a, b| a.1.score().total_cmp(&b.1.score()))
            .map(|(i, _)| i)
    }

    /// Whether the stable α differ in their scores or wall density errors by at least
    /// `SCORE_RESOLUTION_PERCENT` (or fewer than two are stable): otherwise the still
    /// tank does not choose between them, and no α is suggested.
    pub fn discriminates(&self) -> bool {
        let stable: Vec<&AlphaRun> = self.runs.iter().filter(|r| r.stable).collect();
        let spread = |f: fn(&AlphaRun) -> f64| {
            let v = stable.iter().map(|r| f(r));
            v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
        };
        stable.len() < 2
            || spread(AlphaRun::score) >= SCORE_RESOLUTION_PERCENT
            || spread(|r| r.wall_density_error_percent) >= SCORE_RESOLUTION_PERCENT
    }

    /// Smallest and largest stable α.
    pub fn stable_range(&self) -> Option<(f64, f64)> {
        let s: Vec<f64> = self
            .runs
            .iter()
            .filter(|r| r.stable)
            .map(|r| r.alpha)
            .collect();
        let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (!s.is_empty()).then_some((lo, hi))
    }
}

/// The still-water tank matching `case`: its constants, particles, PPE, free-surface
/// test, turbulence, scheme and time step; a `width` × `depth` block at rest (3D:
/// width × width × depth) in a tank 1.5 × depth high, probe `p_a` at the bottom centre
/// in the first fluid row; no obstacles, plugins or frames.
pub fn still_tank(case: &Case, o: &CalibrateOptions) -> Result<Case, CalibrateError> {
    let d = case.dimension as usize;
    let g = case.constants.gravity.clone().unwrap_or_else(|| {
        (0..d)
            .map(|k| if k + 1 == d { -9.81 } else { 0.0 })
            .collect()
    });
    if g.len() != d || g[..d - 1].iter().any(|c| *c != 0.0) || g[d - 1] >= 0.0 {
        return Err(CalibrateError::Invalid(format!(
            "the still tank needs gravity along −{} only, the case has {g:?}",
            if d == 2 { "y" } else { "z" }
        )));
    }
    for (what, v) in [
        ("t_end", o.t_end),
        ("width", o.width),
        ("depth", o.depth),
        ("sample_interval", o.sample_interval),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CalibrateError::Invalid(format!(
                "{what} must be positive, got {v}"
            )));
        }
    }
    if o.alphas.is_empty() || o.alphas.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return Err(CalibrateError::Invalid(format!(
            "alphas must be a non-empty list of numbers ≥ 0, got {:?}",
            o.alphas
        )));
    }
    let mut c = case.clone();
    c.name = format!("{}_calibrate", case.name);
    let horiz = |v: f64| vec![v; d - 1];
    let mut tmax = horiz(o.width);
    tmax.push(1.5 * o.depth);
    let mut wmax = horiz(o.width);
    wmax.push(o.depth);
    c.tank.name = "tank".into();
    c.tank.min = vec![0.0; d];
    c.tank.max = tmax;
    c.tank.lid = false;
    c.tank.split_walls = false;
    c.tank.reference = None;
    c.water = vec![BoxRegion {
        min: vec![0.0; d],
        max: wmax,
    }];
    c.obstacles.clear();
    c.plugins.clear();
    let mut a = horiz(0.5 * o.width);
    a.push(0.5 * case.particles.d0);
    c.probes = vec![ProbeSpec::Pressure {
        moves_with: None,
        name: "p_a".into(),
        position: a,
    }];
    c.output.probe_interval = o.sample_interval;
    c.output.frame_interval = None;
    c.time.end = o.t_end;
    Ok(c)
}

fn run_one(text: &str, alpha: f64, o: &CalibrateOptions, p_exact: f64) -> AlphaRun {
    let mut run = not_run(alpha);
    let mut c = match Component::from_toml(text, &[format!("ppe.alpha={alpha}")]) {
        Ok(c) => c,
        Err(e) => {
            run.error = Some(e.to_string());
            return run;
        }
    };
    if let Err(e) = c.initialize() {
        run.error = Some(e.to_string());
        return run;
    }
    let m = c.case().constants.rho0 * c.case().particles.d0.powi(c.case().dimension as i32);
    let d0 = c.case().particles.d0;
    let h = c.case().particles.h_over_d0 * d0;
    // Scoring window: the second half.
    let t_from = 0.5 * o.t_end;
    let (mut wall_err, mut ke, mut n_win) = (0.0, 0.0, 0usize);
    let (mut cg, mut steps) = (0u64, 0u64);
    let mut t = 0.0;
    run.history.push((0.0, c.outputs().probes[0]));
    while t < o.t_end - 1e-9 {
        let dt = o.sample_interval.min(o.t_end - t);
        match c.do_step(t, dt) {
            Ok(rep) => {
                cg += rep.cg_iterations;
                steps += u64::from(rep.substeps);
            }
            Err(e) => {
                run.error = Some(e.to_string());
                break;
            }
        }
        t = c.time();
        let p = c.outputs().probes[0];
        run.history.push((t, p));
        if t >= t_from - 1e-9 {
            let (we, k) = match c.particles() {
                ParticleView::D2(p) => wall_and_ke(p, m, d0, o.width, o.depth - 3.0 * h),
                ParticleView::D3(p) => wall_and_ke(p, m, d0, o.width, o.depth - 3.0 * h),
            };
            wall_err += we;
            ke += k;
            n_win += 1;
        }
    }
    run.t_reached = t;
    run.lost = c.lost_particles();
    run.cg_iterations_mean = if steps > 0 {
        cg as f64 / steps as f64
    } else {
        0.0
    };
    let win: Vec<f64> = run
        .history
        .iter()
        .filter(|h| h.0 >= t_from - 1e-9)
        .map(|h| h.1)
        .collect();
    if !win.is_empty() && n_win > 0 {
        let mean = win.iter().sum::<f64>() / win.len() as f64;
        let var = win.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / win.len() as f64;
        run.p_mean = mean;
        run.p_error_percent = 100.0 * (mean - p_exact) / p_exact;
        run.p_rms_percent = 100.0 * var.sqrt() / p_exact;
        run.wall_density_error_percent = wall_err / n_win as f64;
        run.kinetic_energy_mean = ke / n_win as f64;
    }
    run.stable = run.error.is_none()
        && run.lost == 0
        && run.p_error_percent.abs() <= o.max_p_error_percent
        && run.p_rms_percent <= o.max_rms_percent;
    run
}

/// Mean |ρ − ρ_ref|/ρ_ref (%) of the first wall layer under water (dummies with one
/// coordinate less than d0 outside the water block and the rest inside it, below
/// `z_max`; their kernel support is full, so ρ_ref is the lattice density), and the
/// fluid kinetic energy.
fn wall_and_ke<const D: usize>(
    p: &isph_core::Particles<D>,
    m: f64,
    d0: f64,
    width: f64,
    z_max: f64,
) -> (f64, f64) {
    let (mut e, mut n, mut ke) = (0.0, 0usize, 0.0);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            ke += 0.5 * m * p.vel[i].norm_squared();
            continue;
        }
        let x = p.pos[i];
        if x[D - 1] >= z_max {
            continue;
        }
        let mut outside = 0;
        let mut near = true;
        for k in 0..D {
            let hi = if k + 1 == D { f64::INFINITY } else { width };
            let out = (0.0 - x[k]).max(x[k] - hi).max(0.0);
            if out > 0.0 {
                outside += 1;
                near &= out < d0;
            }
        }
        if outside == 1 && near {
            e += ((p.rho[i] - p.rho_ref[i]) / p.rho_ref[i]).abs();
            n += 1;
        }
    }
    (if n > 0 { 100.0 * e / n as f64 } else { 0.0 }, ke)
}

/// Run the sweep. `progress` is called as each α finishes (from worker threads).
pub fn calibrate(
    case: &Case,
    o: &CalibrateOptions,
    progress: &(dyn Fn(&AlphaRun) + Sync),
) -> Result<Calibration, CalibrateError> {
    let tank = still_tank(case, o)?;
    if o.parallel == 0 {
        return Err(CalibrateError::Invalid(
            "the number of parallel runs must be at least 1".into(),
        ));
    }
    let text = toml::to_string(&tank)
        .map_err(|e| CalibrateError::Invalid(format!("cannot write the still tank: {e}")))?;
    // Validate once (a bad source case fails here, before any thread starts).
    let probe = Component::from_toml(&text, &[])?;
    let particles = probe.particle_counts();
    drop(probe);
    let d0 = case.particles.d0;
    let rho0 = case.constants.rho0;
    let d = case.dimension as usize;
    let gz = case.constants.gravity.as_ref().map_or(9.81, |g| -g[d - 1]);
    let p_exact = rho0 * gz * (o.depth - 0.5 * d0);
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<AlphaRun>>> = Mutex::new(vec![None; o.alphas.len()]);
    let workers = o.parallel.min(o.alphas.len());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                // One rayon thread per run: runs are independent and each is the same
                // for any thread count.
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
                    Ok(p) => p,
                    Err(e) => {
                        let mut g = slots.lock().unwrap_or_else(|p| p.into_inner());
                        for (k, slot) in g.iter_mut().enumerate() {
                            if slot.is_none() {
                                *slot = Some(failed(o.alphas[k], &e.to_string()));
                            }
                        }
                        return;
                    }
                };
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    if k >= o.alphas.len() {
                        break;
                    }
                    let r = pool.install(|| run_one(&text, o.alphas[k], o, p_exact));
                    progress(&r);
                    slots.lock().unwrap_or_else(|p| p.into_inner())[k] = Some(r);
                }
            });
        }
    });
    let runs = slots
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .enumerate()
        .map(|(k, r)| r.unwrap_or_else(|| failed(o.alphas[k], "not run")))
        .collect();
    Ok(Calibration {
        case_name: case.name.clone(),
        d0,
        dt: case.dt(),
        dimension: case.dimension,
        p_exact,
        particles,
        runs,
        options: o.clone(),
    })
}

/// A run with no figures yet.
fn not_run(alpha: f64) -> AlphaRun {
    AlphaRun {
        alpha,
        error: None,
        t_reached: 0.0,
        lost: 0,
        p_mean: f64::NAN,
        p_error_percent: f64::NAN,
        p_rms_percent: f64::NAN,
        wall_density_error_percent: f64::NAN,
        kinetic_energy_mean: f64::NAN,
        cg_iterations_mean: f64::NAN,
        history: Vec::new(),
        stable: false,
    }
}

fn failed(alpha: f64, why: &str) -> AlphaRun {
    AlphaRun {
        error: Some(why.to_string()),
        ..not_run(alpha)
    }
}

#[cfg(test)]
mod tests;
