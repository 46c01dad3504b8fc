//! `isph-validate stiffness`: the one-step response of the PPE around a still tank
//! (see `stiffness`).

use super::*;

/// Build the solver of a 2D case with overrides.
pub(crate) fn solver_2d(text: &str, set: &[String]) -> Result<isph_core::Solver<2>> {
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
pub(crate) struct StiffnessOpts {
    /// Position disturbance (m).
    pub(crate) delta: f64,
    /// Velocity disturbance (m/s): `Some` measures the whole one-step map.
    pub(crate) delta_u: Option<f64>,
    /// Modes to print.
    pub(crate) modes: usize,
    /// Write the matrix as .npy.
    pub(crate) npy: bool,
    /// Restart file to linearise about.
    pub(crate) from: Option<PathBuf>,
}

/// The solver of a 2D case at the state saved in an `isph-validate` restart file.
pub(crate) fn solver_from_checkpoint(
    text: &str,
    set: &[String],
    ckpt: &Path,
) -> Result<isph_core::Solver<2>> {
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
pub(crate) fn stiffness_report(
    case: &Path,
    set: &[String],
    o: &StiffnessOpts,
    out: &Path,
) -> Result<()> {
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
