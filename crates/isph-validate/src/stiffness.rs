//! Linear stability of a 2D case's initial (still) particle lattice.
//!
//! The one-step response of the fluid velocities to a displacement of the fluid
//! positions, K = ∂(Δu/Δt)/∂x (1/s²), measured by central differences: every fluid
//! coordinate in turn is moved by ±δ, one solver step is taken from the initial state,
//! and the change of every fluid velocity is recorded. Near the lattice the particles
//! then move as ẍ = K x: an eigenvalue λ of K grows as e^{σt} with σ = |Re √λ|, so a
//! real λ > 0 is a static instability (the lattice buckles) and a complex λ is a flutter
//! driven by the non-conservative part of the pressure force (K − Kᵀ). This is the
//! analysis behind docs/research/2026-12-21-architecture-record.md, "Known problems":
//! the still tank's energy grows at the rate that the largest σ predicts.
//!
//! The case's α-term relaxes only compression next to the surface, a kink at the
//! lattice's own density, so K is a clean linearisation with `ppe.alpha = 0` only; with
//! α > 0 the central difference averages the two one-sided slopes.

use anyhow::{bail, Context, Result};
use isph_core::{Kind, Solver, State};
use nalgebra::{Complex, DMatrix, DVector};

/// The measured matrix and its spectrum.
pub struct Stiffness {
    /// K (1/s²), 2N × 2N for N fluid particles, ordered by particle id, (x, y) per
    /// particle.
    pub k: DMatrix<f64>,
    /// Initial positions of the fluid particles (m), in the same order.
    pub pos: Vec<[f64; 2]>,
    /// Eigenvalues of K, sorted by growth rate, largest first.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The time step of the measuring steps (s).
    pub dt: f64,
}

/// Growth rate σ = |Re √λ| (1/s) of the mode with eigenvalue λ of ẍ = K x.
pub fn growth_rate(lambda: Complex<f64>) -> f64 {
    lambda.sqrt().re.abs()
}

/// Fluid positions and velocities after one step from `state`, ordered by `ids`, and
/// the step's Δt.
type Response = (Vec<[f64; 2]>, Vec<[f64; 2]>, f64);

fn response(
    solver: &mut Solver<2>,
    state: &State<2>,
    ids: &[u32],
    slot: &mut [usize],
) -> Result<Response> {
    solver.set_state(state.clone())?;
    let rep = solver.step(f64::INFINITY)?;
    let p = solver.particles();
    for (i, &id) in p.id.iter().enumerate() {
        slot[id as usize] = i;
    }
    let pick = |v: &[nalgebra::SVector<f64, 2>]| -> Vec<[f64; 2]> {
        ids.iter()
            .map(|&id| {
                let u = v[slot[id as usize]];
                [u[0], u[1]]
            })
            .collect()
    };
    Ok((pick(&p.pos), pick(&p.vel), rep.dt))
}

/// The fluid particles of `state`, sorted by id, as the matrices order them.
struct FluidTable {
    /// (id, index into the particle arrays).
    fluid: Vec<(u32, usize)>,
    /// Their ids.
    ids: Vec<u32>,
    /// Their positions (m).
    pos: Vec<[f64; 2]>,
    /// Scratch: particle index by id, filled by `response`.
    slot: Vec<usize>,
}

fn fluid_of(state: &State<2>) -> Result<FluidTable> {
    let p0 = &state.particles;
    let mut fluid: Vec<(u32, usize)> = (0..p0.len())
        .filter(|&i| p0.kind[i] == Kind::Fluid)
        .map(|i| (p0.id[i], i))
        .collect();
    fluid.sort_unstable();
    if fluid.is_empty() {
        bail!("the case has no fluid particles");
    }
    let ids = fluid.iter().map(|f| f.0).collect();
    let pos = fluid
        .iter()
        .map(|&(_, i)| [p0.pos[i][0], p0.pos[i][1]])
        .collect();
    let n_ids = 1 + p0.id.iter().copied().max().unwrap_or(0) as usize;
    Ok(FluidTable {
        fluid,
        ids,
        pos,
        slot: vec![usize::MAX; n_ids],
    })
}

#[cfg(test)]
/// Fluid velocities after one step from `state` with the fluid positions displaced by
/// `dx` (2N values, in the order of `ids`).
pub fn displaced_response(
    solver: &mut Solver<2>,
    state: &State<2>,
    ids: &[u32],
    dx: &[f64],
) -> Result<Vec<[f64; 2]>> {
    let mut st = state.clone();
    let n_ids = 1 + st.particles.id.iter().copied().max().unwrap_or(0) as usize;
    let mut slot = vec![usize::MAX; n_ids];
    for (i, &id) in st.particles.id.iter().enumerate() {
        slot[id as usize] = i;
    }
    for (a, &id) in ids.iter().enumerate() {
        let i = slot[id as usize];
        st.particles.pos[i][0] += dx[2 * a];
        st.particles.pos[i][1] += dx[2 * a + 1];
    }
    Ok(response(solver, &st, ids, &mut slot)?.1)
}

/// Measure K for the initial state of `solver` with displacements ±`delta` (m), and its
/// eigenvalues. Costs 4N + 1 solver steps and an O((2N)³) eigenvalue solve.
pub fn measure(solver: &mut Solver<2>, delta: f64) -> Result<Stiffness> {
    if !(delta.is_finite() && delta > 0.0) {
        bail!("--delta must be a positive length in metres, got {delta}");
    }
    let state0 = solver.state().clone();
    let FluidTable {
        fluid,
        ids,
        pos,
        mut slot,
    } = fluid_of(&state0)?;
    let n = ids.len();
    let mut k = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut dt = 0.0;
    for (a, &(_, i)) in fluid.iter().enumerate() {
        for c in 0..2 {
            let mut plus = state0.clone();
            plus.particles.pos[i][c] += delta;
            let mut minus = state0.clone();
            minus.particles.pos[i][c] -= delta;
            let (_, up, dt_p) = response(solver, &plus, &ids, &mut slot)
                .with_context(|| format!("step with particle {} moved by +δ", ids[a]))?;
            let (_, um, _) = response(solver, &minus, &ids, &mut slot)
                .with_context(|| format!("step with particle {} moved by −δ", ids[a]))?;
            dt = dt_p;
            for b in 0..n {
                for e in 0..2 {
                    k[(2 * b + e, 2 * a + c)] = (up[b][e] - um[b][e]) / (2.0 * delta * dt_p);
                }
            }
        }
    }
    // Leave the solver as it was given.
    solver.set_state(state0)?;
    let mut eigenvalues: Vec<Complex<f64>> =
        k.clone().complex_eigenvalues().iter().copied().collect();
    eigenvalues.sort_by(|x, y| growth_rate(*y).total_cmp(&growth_rate(*x)));
    Ok(Stiffness {
        k,
        pos,
        eigenvalues,
        dt,
    })
}

/// The whole one-step map of the fluid state: J = ∂(x′, u′)/∂(x, u), 4N × 4N for N
/// fluid particles, ordered (x₁, y₁, …, x_N, y_N, u₁, v₁, …, u_N, v_N). K holds only
/// the position block of the velocity response with the velocities held; J adds what
/// one step does to a velocity disturbance (the projection −Δt∇p of the PPE source
/// ⟨∇·u*⟩, the viscous term). With the discrete Laplacian of the PPE not the product of
/// its divergence and gradient, the projection is not idempotent, and a velocity field
/// can grow by a factor per step that K does not see.
pub struct StepMap {
    /// J (dimensionless in the x–x and u–u blocks, s in x–u, 1/s in u–x).
    pub j: DMatrix<f64>,
    /// Positions of the fluid particles (m), ordered as J.
    pub pos: Vec<[f64; 2]>,
    /// Time step of the measuring steps (s).
    pub dt: f64,
    /// Eigenvalues ν of the generator (J − I)/Δt (1/s), sorted by growth rate, largest
    /// first: a disturbance along an eigenvector grows by |1 + Δt ν| per step.
    pub rates: Vec<Complex<f64>>,
}

/// Growth rate (1/s) of a mode of the one-step map with generator eigenvalue `nu`:
/// ln |1 + Δt ν| / Δt.
pub fn map_growth_rate(nu: Complex<f64>, dt: f64) -> f64 {
    (Complex::new(1.0, 0.0) + nu * dt).norm().ln() / dt
}

/// Measure J for the state of `solver` by central differences, ±`delta_x` (m) on every
/// fluid coordinate and ±`delta_u` (m/s) on every fluid velocity component. Costs
/// 8N + 1 solver steps and an O((4N)³) eigenvalue solve; the solver is left as given.
pub fn measure_map(solver: &mut Solver<2>, delta_x: f64, delta_u: f64) -> Result<StepMap> {
    for (name, d) in [("--delta", delta_x), ("--delta-u", delta_u)] {
        if !(d.is_finite() && d > 0.0) {
            bail!("{name} must be positive and finite, got {d}");
        }
    }
    let state0 = solver.state().clone();
    let FluidTable {
        fluid,
        ids,
        pos,
        mut slot,
    } = fluid_of(&state0)?;
    let n = ids.len();
    let mut j = DMatrix::<f64>::zeros(4 * n, 4 * n);
    let mut dt = f64::NAN;
    for (a, &(_, i)) in fluid.iter().enumerate() {
        for (block, delta) in [(0, delta_x), (1, delta_u)] {
            for c in 0..2 {
                let mut plus = state0.clone();
                let mut minus = state0.clone();
                let (vp, vm) = if block == 0 {
                    (
                        &mut plus.particles.pos[i][c],
                        &mut minus.particles.pos[i][c],
                    )
                } else {
                    (
                        &mut plus.particles.vel[i][c],
                        &mut minus.particles.vel[i][c],
                    )
                };
                *vp += delta;
                *vm -= delta;
                let what = if block == 0 { "moved" } else { "pushed" };
                let (xp, up, dt_p) = response(solver, &plus, &ids, &mut slot)
                    .with_context(|| format!("step with particle {} {what} by +δ", ids[a]))?;
                let (xm, um, dt_m) = response(solver, &minus, &ids, &mut slot)
                    .with_context(|| format!("step with particle {} {what} by −δ", ids[a]))?;
                if dt.is_nan() {
                    dt = dt_p;
                }
                if dt_p != dt || dt_m != dt {
                    bail!("the time step changed between the measuring steps ({dt_p} s, {dt_m} s, {dt} s): fix time.dt");
                }
                let col = 2 * n * block + 2 * a + c;
                for b in 0..n {
                    for e in 0..2 {
                        j[(2 * b + e, col)] = (xp[b][e] - xm[b][e]) / (2.0 * delta);
                        j[(2 * n + 2 * b + e, col)] = (up[b][e] - um[b][e]) / (2.0 * delta);
                    }
                }
            }
        }
    }
    solver.set_state(state0)?;
    let gen = (&j - DMatrix::<f64>::identity(4 * n, 4 * n)) / dt;
    let mut rates: Vec<Complex<f64>> = gen.complex_eigenvalues().iter().copied().collect();
    rates.sort_by(|x, y| map_growth_rate(*y, dt).total_cmp(&map_growth_rate(*x, dt)));
    Ok(StepMap { j, pos, dt, rates })
}

impl StepMap {
    /// Write J and the positions as `<stem>_j.npy` (4N × 4N, row-major float64) and
    /// `<stem>_pos.npy` (N × 2).
    pub fn write_npy(&self, stem: &std::path::Path) -> Result<()> {
        write_npy_pair(stem, "_j.npy", &self.j, &self.pos)
    }

    /// Where the mode of generator eigenvalue `nu` lives (as [`Stiffness::mode_extent`],
    /// by the displacement part of the eigenvector).
    pub fn mode_extent(&self, nu: Complex<f64>) -> Option<([f64; 4], usize)> {
        let gen = (&self.j - DMatrix::<f64>::identity(self.j.nrows(), self.j.nrows())) / self.dt;
        extent(&gen, &self.pos, nu)
    }
}

impl Stiffness {
    /// Write K and the particle positions as NumPy `.npy` files (`<stem>_k.npy`, 2N × 2N
    /// row-major float64; `<stem>_pos.npy`, N × 2), for analysis outside this tool.
    pub fn write_npy(&self, stem: &std::path::Path) -> Result<()> {
        write_npy_pair(stem, "_k.npy", &self.k, &self.pos)
    }

    /// ‖K − Kᵀ‖ / ‖K‖ (Frobenius): 0 for a conservative (potential) force.
    pub fn asymmetry(&self) -> f64 {
        (&self.k - self.k.transpose()).norm() / self.k.norm()
    }

    /// Where the mode of eigenvalue `lambda` lives: the bounding box (m) of the particles
    /// whose displacement is at least 30 % of the largest, and their number. The
    /// eigenvector comes from three steps of inverse iteration.
    pub fn mode_extent(&self, lambda: Complex<f64>) -> Option<([f64; 4], usize)> {
        extent(&self.k, &self.pos, lambda)
    }
}

/// Write `mat` (row-major) as `<stem><suffix>` and `pos` as `<stem>_pos.npy`.
fn write_npy_pair(
    stem: &std::path::Path,
    suffix: &str,
    mat: &DMatrix<f64>,
    pos: &[[f64; 2]],
) -> Result<()> {
    fn npy(path: &std::path::Path, rows: usize, cols: usize, data: &[f64]) -> Result<()> {
        let mut header =
            format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
        // Magic (6) + version (2) + length (2) + header, padded to 64 bytes with '\n'.
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut bytes = Vec::with_capacity(10 + header.len() + 8 * data.len());
        bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
        bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
        bytes.extend_from_slice(header.as_bytes());
        for v in data {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
    }
    let m = mat.nrows();
    // nalgebra stores column-major: the transpose's storage is K row-major.
    let kt = mat.transpose();
    let name = |suffix: &str| {
        let mut s = stem.as_os_str().to_owned();
        s.push(suffix);
        std::path::PathBuf::from(s)
    };
    npy(&name(suffix), m, m, kt.as_slice())?;
    let flat: Vec<f64> = pos.iter().flat_map(|p| [p[0], p[1]]).collect();
    npy(&name("_pos.npy"), pos.len(), 2, &flat)
}

/// The bounding box and count of the particles carrying at least 30 % of the peak
/// displacement in the eigenvector of `mat` for eigenvalue `lambda`; the displacement of
/// particle a is entries 2a, 2a + 1.
fn extent(mat: &DMatrix<f64>, pos: &[[f64; 2]], lambda: Complex<f64>) -> Option<([f64; 4], usize)> {
    let m = mat.nrows();
    let kc: DMatrix<Complex<f64>> = mat.map(|v| Complex::new(v, 0.0));
    // A shift just off λ keeps K − σI invertible.
    let sigma = lambda + Complex::new(1e-6 * (1.0 + lambda.norm()), 0.0);
    let lu = (kc - DMatrix::<Complex<f64>>::identity(m, m) * sigma).lu();
    let mut x =
        DVector::<Complex<f64>>::from_fn(m, |i, _| Complex::new(1.0 + (i % 7) as f64 * 0.1, 0.0));
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let nrm = x.norm();
        if !(nrm.is_finite() && nrm > 0.0) {
            return None;
        }
        x /= Complex::new(nrm, 0.0);
    }
    let amp: Vec<f64> = (0..pos.len())
        .map(|a| (x[2 * a].norm_sqr() + x[2 * a + 1].norm_sqr()).sqrt())
        .collect();
    let top = amp.iter().copied().fold(0.0, f64::max);
    let mut bbox = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut count = 0;
    for (a, &v) in amp.iter().enumerate() {
        if v >= 0.3 * top {
            count += 1;
            bbox[0] = bbox[0].min(pos[a][0]);
            bbox[1] = bbox[1].max(pos[a][0]);
            bbox[2] = bbox[2].min(pos[a][1]);
            bbox[3] = bbox[3].max(pos[a][1]);
        }
    }
    Some((bbox, count))
}
