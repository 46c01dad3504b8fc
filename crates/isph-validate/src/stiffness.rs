//! Linear stability of a 2D case's initial (still) particle lattice.
//!
//! The one-step response of the fluid velocities to a displacement of the fluid
//! positions, K = ∂(Δu/Δt)/∂x (1/s²), measured by central differences: every fluid
//! coordinate in turn is moved by ±δ, one solver step is taken from the initial state,
//! and the change of every fluid velocity is recorded. Near the lattice the particles
//! then move as ẍ = K x: an eigenvalue λ of K grows as e^{σt} with σ = |Re √λ|, so a
//! real λ > 0 is a static instability (the lattice buckles) and a complex λ is a flutter
//! driven by the non-conservative part of the pressure force (K − Kᵀ). This is the
//! analysis behind ARCHITECTURE.md, "Known problems": the still tank's energy grows at
//! the rate that the largest σ predicts.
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

/// Fluid velocities after one step from `state`, ordered by `ids`.
fn response(
    solver: &mut Solver<2>,
    state: &State<2>,
    ids: &[u32],
    slot: &mut [usize],
) -> Result<(Vec<[f64; 2]>, f64)> {
    solver.set_state(state.clone())?;
    let rep = solver.step(f64::INFINITY)?;
    let p = solver.particles();
    for (i, &id) in p.id.iter().enumerate() {
        slot[id as usize] = i;
    }
    Ok((
        ids.iter()
            .map(|&id| {
                let u = p.vel[slot[id as usize]];
                [u[0], u[1]]
            })
            .collect(),
        rep.dt,
    ))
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
    Ok(response(solver, &st, ids, &mut slot)?.0)
}

/// Measure K for the initial state of `solver` with displacements ±`delta` (m), and its
/// eigenvalues. Costs 4N + 1 solver steps and an O((2N)³) eigenvalue solve.
pub fn measure(solver: &mut Solver<2>, delta: f64) -> Result<Stiffness> {
    if !(delta.is_finite() && delta > 0.0) {
        bail!("--delta must be a positive length in metres, got {delta}");
    }
    let state0 = solver.state().clone();
    let p0 = &state0.particles;
    let mut fluid: Vec<(u32, usize)> = (0..p0.len())
        .filter(|&i| p0.kind[i] == Kind::Fluid)
        .map(|i| (p0.id[i], i))
        .collect();
    fluid.sort_unstable();
    let ids: Vec<u32> = fluid.iter().map(|f| f.0).collect();
    let n = ids.len();
    if n == 0 {
        bail!("the case has no fluid particles");
    }
    let pos: Vec<[f64; 2]> = fluid
        .iter()
        .map(|&(_, i)| [p0.pos[i][0], p0.pos[i][1]])
        .collect();
    let n_ids = 1 + p0.id.iter().copied().max().unwrap_or(0) as usize;
    let mut slot = vec![usize::MAX; n_ids];
    let mut k = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut dt = 0.0;
    for (a, &(_, i)) in fluid.iter().enumerate() {
        for c in 0..2 {
            let mut plus = state0.clone();
            plus.particles.pos[i][c] += delta;
            let mut minus = state0.clone();
            minus.particles.pos[i][c] -= delta;
            let (up, dt_p) = response(solver, &plus, &ids, &mut slot)
                .with_context(|| format!("step with particle {} moved by +δ", ids[a]))?;
            let (um, _) = response(solver, &minus, &ids, &mut slot)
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

impl Stiffness {
    /// Write K and the particle positions as NumPy `.npy` files (`<stem>_k.npy`, 2N × 2N
    /// row-major float64; `<stem>_pos.npy`, N × 2), for analysis outside this tool.
    pub fn write_npy(&self, stem: &std::path::Path) -> Result<()> {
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
        let m = self.k.nrows();
        // nalgebra stores column-major: the transpose's storage is K row-major.
        let kt = self.k.transpose();
        let name = |suffix: &str| {
            let mut s = stem.as_os_str().to_owned();
            s.push(suffix);
            std::path::PathBuf::from(s)
        };
        npy(&name("_k.npy"), m, m, kt.as_slice())?;
        let pos: Vec<f64> = self.pos.iter().flat_map(|p| [p[0], p[1]]).collect();
        npy(&name("_pos.npy"), self.pos.len(), 2, &pos)
    }

    /// ‖K − Kᵀ‖ / ‖K‖ (Frobenius): 0 for a conservative (potential) force.
    pub fn asymmetry(&self) -> f64 {
        (&self.k - self.k.transpose()).norm() / self.k.norm()
    }

    /// Where the mode of eigenvalue `lambda` lives: the bounding box (m) of the particles
    /// whose displacement is at least 30 % of the largest, and their number. The
    /// eigenvector comes from three steps of inverse iteration.
    pub fn mode_extent(&self, lambda: Complex<f64>) -> Option<([f64; 4], usize)> {
        let m = self.k.nrows();
        let kc: DMatrix<Complex<f64>> = self.k.map(|v| Complex::new(v, 0.0));
        // A shift just off λ keeps K − σI invertible.
        let sigma = lambda + Complex::new(1e-6 * (1.0 + lambda.norm()), 0.0);
        let lu = (kc - DMatrix::<Complex<f64>>::identity(m, m) * sigma).lu();
        let mut x = DVector::<Complex<f64>>::from_fn(m, |i, _| {
            Complex::new(1.0 + (i % 7) as f64 * 0.1, 0.0)
        });
        for _ in 0..3 {
            x = lu.solve(&x)?;
            let nrm = x.norm();
            if !(nrm.is_finite() && nrm > 0.0) {
                return None;
            }
            x /= Complex::new(nrm, 0.0);
        }
        let amp: Vec<f64> = (0..m / 2)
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
                bbox[0] = bbox[0].min(self.pos[a][0]);
                bbox[1] = bbox[1].max(self.pos[a][0]);
                bbox[2] = bbox[2].min(self.pos[a][1]);
                bbox[3] = bbox[3].max(self.pos[a][1]);
            }
        }
        Some((bbox, count))
    }
}
