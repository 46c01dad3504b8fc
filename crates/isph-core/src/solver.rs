//! The stabilized ISPH time step (Asai, Aly, Sonoda & Sakai 2012), spec §8.

use crate::error::SolverError;
use crate::kernel::QuinticSpline;
use crate::neighbours::{par_rows_mut_with, Grid, NeighbourList};
use crate::params::{Params, Projection, SurfaceCriterion, TimeStepping, WallGuard, WallRows};
use crate::particles::{Kind, Particles};
use crate::pcg::{self, CsrMatrix, PcgScratch};
use nalgebra::SVector;
use rayon::prelude::*;

mod density;
mod loads;
mod ppe;
mod predictor;
mod projection;
mod search;
mod viscosity;

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Δt used (s).
    pub dt: f64,
    /// Effective relaxation coefficient α·(Δt/Δt_ref)².
    pub alpha: f64,
    /// CG iterations of the PPE solve.
    pub cg_iterations: usize,
    /// Final relative residual of the PPE solve.
    pub cg_residual: f64,
    /// Number of PPE unknowns (interior fluid and wet dummies).
    pub n_unknowns: usize,
    /// Number of free-surface fluid particles.
    pub n_free_surface: usize,
    /// Largest fluid speed after the step (m/s).
    pub max_speed: f64,
}

/// Wall-clock time spent in each phase, accumulated over steps (s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseTimes {
    /// Sorting by cell and building the neighbour list.
    pub neighbours: f64,
    /// Density, flags, eddy viscosity, predictor and PPE assembly.
    pub assembly: f64,
    /// The PCG solve.
    pub cg: f64,
    /// Corrector, advection and checks.
    pub other: f64,
}

impl PhaseTimes {
    /// Shares (%) of neighbours, assembly, CG and other in the time spent since
    /// `earlier` (a reading of the same solver).
    pub fn shares_since(&self, earlier: &PhaseTimes) -> [f64; 4] {
        let ph = [
            self.neighbours - earlier.neighbours,
            self.assembly - earlier.assembly,
            self.cg - earlier.cg,
            self.other - earlier.other,
        ];
        let tot: f64 = ph.iter().sum::<f64>().max(1e-12);
        ph.map(|t| 100.0 * t / tot)
    }
}

/// The mutable state of a run: everything that save/restore must carry.
#[derive(Debug, Clone, PartialEq)]
pub struct State<const D: usize> {
    /// The particles.
    pub particles: Particles<D>,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Largest eddy viscosity of the last step (m²/s), for the CFL Δt of the next one.
    pub nu_t_max: f64,
    /// Hydrodynamic load on each solid body in the last step, indexed by body.
    pub loads: Vec<BodyLoad>,
    /// Fluid particles removed so far because they left the domain (splashes).
    pub n_lost: u64,
    /// Work the walls have done on the fluid so far (J; J/m in 2D): Σ over steps of
    /// −Σ_j f_j·u_j Δt with f_j the load on dummy j. For the energy limit.
    pub wall_work: f64,
}

/// Hydrodynamic load of the fluid on one solid body (N and N·m; per metre of span in 2D).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyLoad {
    /// Force (x, y, z); z = 0 in 2D.
    pub force: [f64; 3],
    /// Moment about the origin (x, y, z); only z in 2D.
    pub moment: [f64; 3],
}

impl BodyLoad {
    /// The moment about another point `c` (m): M_c = M_0 − c × F.
    pub fn moment_about(&self, c: [f64; 3]) -> [f64; 3] {
        let f = self.force;
        let cxf = [
            c[1] * f[2] - c[2] * f[1],
            c[2] * f[0] - c[0] * f[2],
            c[0] * f[1] - c[1] * f[0],
        ];
        [
            self.moment[0] - cxf[0],
            self.moment[1] - cxf[1],
            self.moment[2] - cxf[2],
        ]
    }
}

/// Scratch buffers of the pipeline; no physical meaning between steps.
#[derive(Debug, Clone, Default)]
struct Scratch<const D: usize> {
    cells: Vec<[usize; D]>,
    cell_id: Vec<u32>,
    cursor: Vec<u32>,
    perm: Vec<u32>,
    tmp_v: Vec<SVector<f64, D>>,
    tmp_f: Vec<f64>,
    tmp_u32: Vec<u32>,
    tmp_u16: Vec<u16>,
    tmp_kind: Vec<Kind>,
    tmp_bool: Vec<bool>,
    tmp_cells: Vec<[usize; D]>,
    nl: NeighbourList,
    u_star: Vec<SVector<f64, D>>,
    nu_t: Vec<f64>,
    active: Vec<bool>,
    excluded: Vec<bool>,
    rhs: Vec<f64>,
    diag: Vec<f64>,
    coef: Vec<f64>,
    /// Per row of the PPE assembly: its source, α source and diagonal.
    row_out: Vec<[f64; 3]>,
    x: Vec<f64>,
    vel_new: Vec<SVector<f64, D>>,
    pcg: PcgScratch,
    amg: crate::amg::Amg,
    agg_cell: Vec<Option<[i64; 3]>>,
    pcg_bench: Vec<f64>,
    air: crate::ghosts::AirGhosts<D>,
    ghost_grad: Vec<SVector<f64, D>>,
    rhs_alpha: Vec<f64>,
    x_alpha: Vec<f64>,
    air_owner: Vec<u32>,
    u_src: Vec<SVector<f64, D>>,
    p_prev: Vec<f64>,
    /// Per-particle strain rate |S| for the incremental memory's fade (1/s).
    strain: Vec<f64>,
    disp_alpha: Vec<SVector<f64, D>>,
    /// The wall guard's position shift of this step (`Solver::wall_guard`).
    guard_shift: Vec<SVector<f64, D>>,
    /// This step's body loads, committed with the step.
    loads: Vec<BodyLoad>,
}

/// Smallest fraction θ of a particle–air pair that lies in the fluid
/// (`Solver::assemble`): the Morris coefficient to an air neighbour is scaled by at
/// most 1/θ = 10 (Gibou et al. 2002 clamp small θ in the same way).
const THETA_MIN: f64 = 0.1;

/// How the gradient and the divergence close over the free surface with the air
/// ghosts: a ghost carries p = 0 and its parent's velocity, and its share of the
/// gradient goes to the parent, so that G = −Dᵀ holds (crate::ghosts).
#[derive(Clone, Copy)]
struct SurfaceClosure<'a, const D: usize> {
    half_d0: f64,
    air: &'a crate::ghosts::AirGhosts<D>,
}

impl<const D: usize> SurfaceClosure<'_, D> {
    /// Whether wall particle k is across the free surface from ghost g's parent
    /// (`AirGhosts::across_surface`): then k's row sees the ghost move with the wall
    /// and k's pressure is left out of the ghost's share, so G = −Dᵀ holds.
    fn wall_across(&self, pos: &[SVector<f64, D>], kind: &[Kind], g: usize, k: usize) -> bool {
        kind[k] == Kind::Wall && self.air.across_surface(g, pos, k, self.half_d0)
    }
}

/// With air ghosts, a free-surface fluid particle whose kernel-summed density is below
/// this fraction of the lattice density is spray, at p = 0 (`densities_and_flags`):
/// one particle alone has 0.18, two 0.29, three 0.39 (quintic spline, h = 1.3 d0); a
/// corner of a water block 0.51 and a flat surface row 0.69–0.73.
const SPRAY_DENSITY: f64 = 0.4;

/// Under-relaxation ω of the incremental correction's pressure increment
/// (`Solver::solve_ppe`): pⁿ⁺¹ = (1 − ω) pⁿ + ω (f pⁿ + δp), with f the memory fade.
/// Across steps the increment is a Richardson iteration on the projection's condition
/// D(u* − G p) = 0 preconditioned by the Morris Laplacian L, and an error e of the
/// carried pressure evolves as e ← (1 − ω + ω f (1 − λ)) e for each eigenvalue λ of
/// L⁻¹DG: with ω = 1 a mode with λ > 2 flips sign and grows every step. The dam
/// break's flow has such modes: its whole pressure field flipped by ±300 Pa step to
/// step (±3 kPa at the corner at d0 = 0.005), at Δt = 5e-4 and 2.5e-4 s alike;
/// ω = 0.75 halved that and ω = 1/2 (stable to λ = 4) removes it. The fixed point is
/// ω = 1's (docs/research/2026-12-22-volume-and-increment.md).
const INCREMENT_RELAXATION: f64 = 0.5;

/// A dummy with a fluid particle below it within this distance of its vertical (in
/// spacings d0) is wetted from below, whatever the level of the water beside it: the
/// underside of a floating body, or a lid. On the lattice a 3D dummy's nearest fluid
/// column is within √2/2 d0. (Fluid the wall guard lets within 0.56 d0 of a side wall's
/// dummy column, between two of its dummies, would wet the column's dummies above it:
/// not seen in the shipped cases, whose probes this rule left bit-identical.)
pub(crate) const UNDER_DUMMY: f64 = 0.72;

/// With the Neumann wall rows, a dummy whose support holds less fluid than this,
/// V Σ_fluid W (dimensionless, 1 for a full support), is dry: excluded from the PPE
/// as one with no fluid in reach. Its row couples to the fluid only, so its diagonal
/// is that sum's size, and the CG's residual bound leaves its pressure free by the
/// inverse: a floor dummy at the kernel's edge under a moving plate (3e-9 of a
/// support) took 6e24 Pa in one step and threw the water out of the tank. The
/// still lattice's third dummy layer holds 8e-4 and stays wet.
const WET_DUMMY_FLUID: f64 = 1e-4;

/// A stabilized-ISPH solver in `D` dimensions: parameters, state and scratch kept apart.
#[derive(Debug, Clone)]
pub struct Solver<const D: usize> {
    params: Params<D>,
    kernel: QuinticSpline,
    rho_ref: f64,
    state: State<D>,
    grid: Grid<D>,
    scratch: Scratch<D>,
    times: PhaseTimes,
    /// A site of the initial particle lattice (m): the first fluid particle's initial
    /// position. The air ghosts sit on this lattice (crate::ghosts).
    lattice_origin: SVector<f64, D>,
    /// The energy the fluid can have from its start (`Limits::energy_factor`), less
    /// the walls' work: E_k(0) + Σ m (φ(x_i(0)) − φ_floor) over the initial fluid, with
    /// φ = −g·x and φ_floor the lowest initial φ of any particle (the tank's bottom
    /// dummy layer) less |g| d0 (J; J/m in 2D).
    energy_start: f64,
}

/// The wall guard's distance to a dummy particle, in units of d0
/// (`WallGuard::QuarterSpacing`): a quarter spacing from the wall's surface line, on the
/// fluid's side; the surface line lies half a spacing before the first dummy row.
pub const WALL_GUARD_DISTANCE: f64 = 0.75;

/// Kernel-summed density of a full-support particle of the initial square/cubic lattice
/// (spec §4.3): the reference density of the α-term.
pub fn lattice_density<const D: usize>(kernel: &QuinticSpline, d0: f64, mass: f64) -> f64 {
    let n = (kernel.support() / d0).ceil() as i64 + 1;
    let side = (2 * n + 1) as usize;
    let total = side.pow(D as u32);
    let mut sum = 0.0;
    for idx in 0..total {
        let mut rem = idx;
        let mut r2 = 0.0;
        for _ in 0..D {
            let c = (rem % side) as i64 - n;
            rem /= side;
            r2 += (c as f64 * d0).powi(2);
        }
        sum += kernel.w(r2.sqrt());
    }
    mass * sum
}

fn pad3<const D: usize>(x: &SVector<f64, D>) -> [f64; 3] {
    let mut p = [0.0; 3];
    for k in 0..D.min(3) {
        p[k] = x[k];
    }
    p
}

fn permute<T: Copy + Send + Sync>(v: &mut Vec<T>, perm: &[u32], tmp: &mut Vec<T>) {
    tmp.clear();
    tmp.extend(perm.iter().map(|&k| v[k as usize]));
    std::mem::swap(v, tmp);
}

impl<const D: usize> Solver<D> {
    /// Build a solver from parameters and initial particles.
    pub fn new(params: Params<D>, particles: Particles<D>) -> Result<Self, SolverError> {
        if D != 2 && D != 3 {
            return Err(SolverError::InvalidSetup(format!(
                "only 2 and 3 dimensions are supported, not {D}"
            )));
        }
        params
            .validate()
            .map_err(|e| SolverError::InvalidSetup(e.to_string()))?;
        if !particles.is_consistent() {
            return Err(SolverError::InvalidSetup(
                "particle arrays have different lengths".into(),
            ));
        }
        if particles.n_fluid() == 0 {
            return Err(SolverError::InvalidSetup(
                "there are no fluid particles".into(),
            ));
        }
        for (i, x) in particles.pos.iter().enumerate() {
            if !params.domain.contains(x) {
                return Err(SolverError::InvalidSetup(format!(
                    "particle {i} at {:?} lies outside the domain",
                    pad3(x)
                )));
            }
        }
        let n_bodies = particles
            .body
            .iter()
            .filter(|b| **b != crate::particles::NO_BODY)
            .map(|b| *b as usize + 1)
            .max()
            .unwrap_or(0);
        let lattice_origin = particles
            .pos
            .iter()
            .zip(&particles.kind)
            .find(|(_, k)| **k == Kind::Fluid)
            .map(|(x, _)| *x)
            .unwrap_or_else(SVector::zeros);
        // The energy budget of the blow-up check (`Limits::energy_factor`).
        let phi = |x: &SVector<f64, D>| -params.gravity.dot(x);
        let fluid = || (0..particles.len()).filter(|&i| particles.kind[i] == Kind::Fluid);
        // The floor: the lowest particle of all (the tank's bottom wall layer), so that
        // water that starts above the floor may fall to it.
        let phi_floor = particles.pos.iter().map(phi).fold(f64::INFINITY, f64::min)
            - params.gravity.norm() * params.d0;
        let m = params.mass();
        let energy_start = fluid()
            .map(|i| {
                m * (0.5 * particles.vel[i].norm_squared() + phi(&particles.pos[i]) - phi_floor)
            })
            .sum::<f64>();
        let kernel = QuinticSpline::new(params.h, D);
        let rho_ref = lattice_density::<D>(&kernel, params.d0, params.mass());
        let cells = Grid::cells_for(&params.domain, kernel.support());
        if cells.is_nan() || cells > crate::neighbours::MAX_CELLS as f64 {
            return Err(SolverError::InvalidSetup(format!(
                "the neighbour grid would need {cells:.3e} cells (the domain over a kernel \
                 support of {:.3e} m), more than {}: h too small for the domain",
                kernel.support(),
                crate::neighbours::MAX_CELLS
            )));
        }
        let grid = Grid::new(&params.domain, kernel.support());
        let mut s = Self {
            params,
            kernel,
            rho_ref,
            state: State {
                loads: vec![BodyLoad::default(); n_bodies],
                particles,
                time: 0.0,
                step: 0,
                nu_t_max: 0.0,
                n_lost: 0,
                wall_work: 0.0,
            },
            grid,
            scratch: Scratch::default(),
            times: PhaseTimes::default(),
            lattice_origin,
            energy_start,
        };
        // Initial sort, neighbours and density, so that t = 0 outputs are meaningful.
        s.sort_and_search()?;
        s.densities_and_flags();
        let r = s.rho_ref;
        s.state.particles.rho_ref.iter_mut().for_each(|v| *v = r);
        Ok(s)
    }

    /// The parameters.
    pub fn params(&self) -> &Params<D> {
        &self.params
    }

    /// The kernel.
    pub fn kernel(&self) -> &QuinticSpline {
        &self.kernel
    }

    /// The reference (lattice) density of the α-term (kg/m³).
    pub fn reference_density(&self) -> f64 {
        self.rho_ref
    }

    /// The current state.
    pub fn state(&self) -> &State<D> {
        &self.state
    }

    /// The particles.
    pub fn particles(&self) -> &Particles<D> {
        &self.state.particles
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Accumulated wall time per phase.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// Number of stored neighbour pairs of the last step.
    pub fn n_pairs(&self) -> usize {
        self.scratch.nl.n_pairs()
    }

    /// Replace the state (for restoring a saved run). Its particles plus its lost ones
    /// must number as many as this run's.
    pub fn set_state(&mut self, state: State<D>) -> Result<(), SolverError> {
        let total = |s: &State<D>| s.particles.len() as u64 + s.n_lost;
        if total(&state) != total(&self.state)
            || !state.particles.is_consistent()
            || state.loads.len() != self.state.loads.len()
        {
            return Err(SolverError::InvalidSetup(
                "state has a different particle count".into(),
            ));
        }
        self.state = state;
        self.sort_and_search()?;
        self.densities_and_flags();
        Ok(())
    }

    /// The Δt the next step would take without an external limit (s).
    pub fn next_dt(&self) -> f64 {
        match self.params.time_stepping {
            TimeStepping::Fixed { dt } => dt,
            TimeStepping::Cfl { cfl, dt_max } => {
                let p = &self.state.particles;
                let umax = p
                    .vel
                    .iter()
                    .zip(&p.kind)
                    .filter(|(_, k)| **k == Kind::Fluid)
                    .map(|(v, _)| v.norm())
                    .fold(0.0, f64::max);
                let nu_max = self.params.nu + self.state.nu_t_max;
                let mut dt = dt_max;
                if umax > 0.0 {
                    dt = dt.min(cfl * self.params.h / umax);
                }
                if nu_max > 0.0 {
                    dt = dt.min(0.125 * self.params.h * self.params.h / nu_max);
                }
                // The body-force limit (Monaghan 1992): Δt ≤ 0.25 √(h/|g|).
                let g = self.params.gravity.norm();
                if g > 0.0 {
                    dt = dt.min(0.25 * (self.params.h / g).sqrt());
                }
                dt
            }
        }
    }

    /// Advance one step of at most `dt_limit` seconds (pass `f64::INFINITY` for none).
    ///
    /// On error the state is left as it was before the step (particles may be reordered,
    /// which changes nothing physical).
    pub fn step(&mut self, dt_limit: f64) -> Result<StepReport, SolverError> {
        let dt = self.next_dt().min(dt_limit);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::InvalidSetup(format!(
                "time step must be positive and finite, got {dt}"
            )));
        }
        let alpha = self.params.alpha * (dt / self.params.time_stepping.dt_ref()).powi(2);
        let t0 = std::time::Instant::now();
        self.sort_and_search()?;
        let t1 = std::time::Instant::now();
        let (mut n_unknowns, n_fs) = self.densities_and_flags();
        if self.params.scheme.air_ghosts() {
            self.build_air_ghosts();
            n_unknowns -= self.release_isolated();
        }
        self.eddy_viscosity();
        let nu_t_max = self.scratch.nu_t.iter().copied().fold(0.0, f64::max);
        self.predictor(dt);
        self.find_air_owners();
        if self.params.scheme.incremental() {
            self.incremental_source(dt);
        }
        self.assemble(dt, alpha);
        let t2 = std::time::Instant::now();
        let res = self.solve_ppe(dt)?;
        let t3 = std::time::Instant::now();
        let max_speed = self.correct_and_advect(dt)?;
        self.state.nu_t_max = nu_t_max;
        let t4 = std::time::Instant::now();
        self.times.neighbours += (t1 - t0).as_secs_f64();
        self.times.assembly += (t2 - t1).as_secs_f64();
        self.times.cg += (t3 - t2).as_secs_f64();
        self.times.other += (t4 - t3).as_secs_f64();
        Ok(StepReport {
            dt,
            alpha,
            cg_iterations: res.iterations,
            cg_residual: res.residual,
            n_unknowns,
            n_free_surface: n_fs,
            max_speed,
        })
    }

    /// Put back `committed`, a copy of this solver's state taken between two steps,
    /// after a failed step: as it was, its particle order, densities and flags
    /// included, so that the failure leaves no trace. The next step begins with its
    /// own neighbour search, so none is done here: until then the neighbour list is
    /// the failed step's (only [`Self::n_pairs`] reads it between steps; the probes
    /// scan the particles).
    pub fn rollback(&mut self, committed: &State<D>) {
        debug_assert!(
            committed.particles.len() as u64 + committed.n_lost
                == self.state.particles.len() as u64 + self.state.n_lost
                && committed.loads.len() == self.state.loads.len(),
            "a rollback to a state of another solver"
        );
        self.state.clone_from(committed);
    }

    /// Snap the simulated time to `t` when it differs only by round-off (a relative
    /// 1e-9), so that a coupling step lands exactly on t + h. Otherwise nothing changes
    /// and `false` is returned.
    pub fn align_time(&mut self, t: f64) -> bool {
        if (t - self.state.time).abs() <= 1e-9 * t.abs().max(1.0) {
            self.state.time = t;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests;
