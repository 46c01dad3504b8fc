//! The stabilized ISPH time step (Asai, Aly, Sonoda & Sakai 2012), spec §8.

use crate::error::SolverError;
use crate::kernel::QuinticSpline;
use crate::neighbours::{par_rows_mut_with, Grid, NeighbourList};
use crate::params::{Params, SurfaceCriterion, TimeStepping};
use crate::particles::{Kind, Particles};
use crate::pcg::{self, CsrMatrix, PcgScratch};
use nalgebra::SVector;
use rayon::prelude::*;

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
/// (`Scheme::wall_guard`): a quarter spacing from the wall's surface line, on the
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
        params.validate().map_err(SolverError::InvalidSetup)?;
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

    /// Step 1 (spec §8): sort the particles by cell and rebuild the neighbour list.
    fn sort_and_search(&mut self) -> Result<(), SolverError> {
        let st = &mut self.state;
        let p = &mut st.particles;
        let sc = &mut self.scratch;
        let grid = &mut self.grid;
        let n = p.len();
        sc.cells.resize(n, [0; D]);
        // Cell coordinates. A fluid particle that has left the domain (a splash thrown
        // out of an open tank) is removed below and counted in `State::n_lost`; a
        // non-finite position, or a wall particle outside, is an error.
        const OUT: usize = usize::MAX;
        let bad = sc
            .cells
            .par_iter_mut()
            .zip(p.pos.par_iter())
            .enumerate()
            .filter_map(|(i, (c, x))| match grid.coords(x) {
                Some(cc) => {
                    *c = cc;
                    None
                }
                None => {
                    *c = [OUT; D];
                    let finite = x.iter().all(|v| v.is_finite());
                    (!finite || p.kind[i] != Kind::Fluid).then_some(i)
                }
            })
            .min();
        if let Some(i) = bad {
            let x = p.pos[i];
            let quantity_bad = x.iter().any(|v| !v.is_finite());
            return Err(if quantity_bad {
                SolverError::NonFinite {
                    step: st.step,
                    time: st.time,
                    particle: p.id[i],
                    quantity: "position",
                }
            } else {
                SolverError::LeftDomain {
                    step: st.step,
                    time: st.time,
                    particle: p.id[i],
                    position: pad3(&x),
                }
            });
        }
        // Stable counting sort by linear cell index; lost particles go to an extra
        // bucket at the end and are cut off.
        let nc = grid.n_cells();
        sc.cell_id.resize(n, 0);
        let mut live_fluid = 0usize;
        for i in 0..n {
            sc.cell_id[i] = if sc.cells[i][0] == OUT {
                nc as u32
            } else {
                live_fluid += usize::from(p.kind[i] == Kind::Fluid);
                grid.linear(&sc.cells[i]) as u32
            };
        }
        // With no fluid left in the domain there is nothing to step: an error, raised
        // before the grid or the particles are touched, so the state stays the last
        // committed one.
        if live_fluid == 0 {
            return Err(SolverError::FluidLost {
                step: st.step,
                time: st.time,
                remaining: p.kind.iter().filter(|k| **k == Kind::Fluid).count(),
                lost: st.n_lost,
            });
        }
        sc.cursor.clear();
        sc.cursor.resize(nc + 2, 0);
        for &c in &sc.cell_id {
            sc.cursor[c as usize + 1] += 1;
        }
        for c in 0..=nc {
            sc.cursor[c + 1] += sc.cursor[c];
        }
        let cs = &mut grid.cell_start;
        cs.copy_from_slice(&sc.cursor[..=nc]);
        let n_live = cs[nc] as usize;
        sc.perm.resize(n, 0);
        for i in 0..n {
            let c = sc.cell_id[i] as usize;
            sc.perm[sc.cursor[c] as usize] = i as u32;
            sc.cursor[c] += 1;
        }
        let already_sorted = sc.perm.iter().enumerate().all(|(k, &i)| k == i as usize);
        if !already_sorted {
            permute(&mut p.pos, &sc.perm, &mut sc.tmp_v);
            permute(&mut p.vel, &sc.perm, &mut sc.tmp_v);
            permute(&mut p.rho, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.p, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.p_alpha, &sc.perm, &mut sc.tmp_f);
            permute(&mut p.kind, &sc.perm, &mut sc.tmp_kind);
            permute(&mut p.body, &sc.perm, &mut sc.tmp_u16);
            permute(&mut p.id, &sc.perm, &mut sc.tmp_u32);
            permute(&mut p.free_surface, &sc.perm, &mut sc.tmp_bool);
            permute(&mut p.rho_ref, &sc.perm, &mut sc.tmp_f);
            permute(&mut sc.cells, &sc.perm, &mut sc.tmp_cells);
            if sc.nu_t.len() == n {
                permute(&mut sc.nu_t, &sc.perm, &mut sc.tmp_f);
            }
        }
        if n_live < n {
            st.n_lost += (n - n_live) as u64;
            p.truncate(n_live);
            sc.cells.truncate(n_live);
            sc.nu_t.truncate(n_live);
        }
        sc.nl.build(grid, &p.pos, &sc.cells, &self.kernel);
        Ok(())
    }

    /// Steps 2–3: kernel-summed density (Asai 2012, Eq. (3.2)), free-surface flags by
    /// neighbour count (Sec. 3.5), wet/dry dummies (spec §5.2). Returns the number of
    /// PPE unknowns and of free-surface particles.
    fn densities_and_flags(&mut self) -> (usize, usize) {
        let p = &mut self.state.particles;
        let sc = &mut self.scratch;
        let nl = &sc.nl;
        let n = p.len();
        let m = self.params.mass();
        let w0 = self.kernel.w(0.0);
        let th = self.params.surface_threshold;
        let kind = &p.kind;
        let pos = &p.pos;
        let gn = self.params.gravity.norm();
        // Unit vector against gravity; with no gravity nothing is "above".
        let (up, half_d0) = if gn > 0.0 {
            (-self.params.gravity / gn, 0.5 * self.params.d0)
        } else {
            (SVector::<f64, D>::zeros(), f64::INFINITY)
        };
        p.rho.par_iter_mut().enumerate().for_each(|(i, rho)| {
            let s: f64 = nl.w[nl.start[i]..nl.start[i + 1]].iter().sum();
            *rho = m * (w0 + s);
        });
        sc.active.resize(n, false);
        sc.excluded.resize(n, false);
        // Free surface (Asai 2012, Sec. 3.5): a particle with fewer than N_th neighbours
        // (fluid and dummy, self included) within 3h has p = 0. The test is applied to
        // the dummies that fluid can reach as well as to fluid, as in MPS (Koshizuka &
        // Oka 1996): a wall under air or above the waterline then has p = 0 instead of
        // a floating pressure (ARCHITECTURE.md, "walls and the free surface").
        // Dummies with no fluid within 3h ("dry") are excluded from the PPE (spec §5.2 (b)).
        let criterion = self.params.surface_criterion;
        let ghosts = self.params.scheme.air_ghosts();
        let rho = &p.rho;
        let rref = self.rho_ref;
        let neumann = self.params.scheme.neumann_walls();
        let v = self.params.volume();
        sc.active
            .par_iter_mut()
            .zip(sc.excluded.par_iter_mut())
            .zip(p.free_surface.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((act, exc), fs))| {
                let row = &nl.j[nl.start[i]..nl.start[i + 1]];
                let touched = kind[i] == Kind::Fluid
                    || if neumann {
                        let fluid: f64 = (nl.start[i]..nl.start[i + 1])
                            .filter(|&k| kind[nl.j[k] as usize] == Kind::Fluid)
                            .map(|k| nl.w[k])
                            .sum();
                        v * fluid >= WET_DUMMY_FLUID
                    } else {
                        row.iter().any(|&j| kind[j as usize] == Kind::Fluid)
                    };
                // Fluid with no fluid above it (by more than d0/2): a wall particle
                // higher than i does not confine it and is not counted, or the wall
                // above the waterline would hide the free surface where it meets the
                // wall (ARCHITECTURE.md, "walls and the free surface").
                let count = || {
                    if kind[i] != Kind::Fluid {
                        return nl.count[i];
                    }
                    let submerged = row.iter().any(|&j| {
                        let j = j as usize;
                        kind[j] == Kind::Fluid && (pos[j] - pos[i]).dot(&up) > half_d0
                    });
                    if submerged {
                        return nl.count[i];
                    }
                    1 + row
                        .iter()
                        .filter(|&&j| {
                            let j = j as usize;
                            kind[j] == Kind::Fluid || (pos[j] - pos[i]).dot(&up) <= half_d0
                        })
                        .count() as u32
                };
                let surface = touched
                    && if ghosts && kind[i] == Kind::Wall {
                        // With air ghosts a dummy is air (p = 0) only where no fluid
                        // within 3h reaches its level (to within d0/2): the wall above
                        // the waterline. Elsewhere it is a PPE unknown, as the fluid
                        // next to it (ARCHITECTURE.md, "Air ghosts").
                        !row.iter().any(|&j| {
                            let j = j as usize;
                            kind[j] == Kind::Fluid && (pos[j] - pos[i]).dot(&up) > -half_d0
                        })
                    } else {
                        match criterion {
                            SurfaceCriterion::NeighbourCount => count() < th,
                            SurfaceCriterion::Density { ratio } => rho[i] < ratio * rref,
                        }
                    };
                *fs = surface;
                // With air ghosts the free surface is where the ghosts are: the surface
                // fluid keeps its flag (it lays the ghosts) but is a PPE unknown.
                // Spray, a surface particle with at most two others in its support
                // (ρ < SPRAY_DENSITY ρ_ref), is not a continuum but a drop in the air:
                // p = 0, as the paper's free surface. As an unknown its row coupled to
                // ghosts only, and the α-term's density deficit of a lone particle
                // (82 %) drove it to −1e3 … −1e10 ρgH (ARCHITECTURE.md, "Air ghosts").
                let spray = rho[i] < SPRAY_DENSITY * rref;
                *act = touched && (!surface || (ghosts && kind[i] == Kind::Fluid && !spray));
                *exc = !touched;
            });
        let n_unknowns = sc.active.iter().filter(|a| **a).count();
        let n_fs = p.free_surface.iter().filter(|a| **a).count();
        (n_unknowns, n_fs)
    }

    /// Step 3b (with air ghosts): lay this step's ghosts (crate::ghosts).
    fn build_air_ghosts(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        sc.air.build(&crate::ghosts::GhostInput {
            grid: &self.grid,
            pos: &p.pos,
            kind: &p.kind,
            free_surface: &p.free_surface,
            active: &sc.active,
            nl: &sc.nl,
            kernel: &self.kernel,
            d0: self.params.d0,
            origin: self.lattice_origin,
            volume: self.params.volume(),
            mass: self.params.mass(),
            rho_ref: self.rho_ref,
        });
    }

    /// With air ghosts the surface fluid is a PPE unknown; a particle with neither a
    /// particle nor a ghost within 3h (a lone drop the ghost lattice missed) has no
    /// coupling in the PPE (a zero row, which stopped the CG with a 0/0 in the
    /// preconditioner), so it is made air: p = 0. Returns how many were released.
    fn release_isolated(&mut self) -> usize {
        let sc = &mut self.scratch;
        let (nl, air) = (&sc.nl, &sc.air);
        let mut released = 0;
        for (i, a) in sc.active.iter_mut().enumerate() {
            if *a && nl.start[i + 1] == nl.start[i] && air.r_start[i + 1] == air.r_start[i] {
                *a = false;
                released += 1;
            }
        }
        released
    }

    /// Step 4: static Smagorinsky eddy viscosity ν_T = (C_s Δ)² |S| (Asai 2012,
    /// Sec. 2.5) with the Violeau & Issa (2007) scalar strain-rate estimator (spec §7):
    /// |S|² ≈ −(d+2) Σ_j V_j (u_ij·r_ij)²/r_ij⁴ (r_ij·∇_iW_ij).
    fn eddy_viscosity(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        sc.nu_t.resize(n, 0.0);
        let Some(sps) = self.params.sps else {
            sc.nu_t.iter_mut().for_each(|v| *v = 0.0);
            return;
        };
        let nl = &sc.nl;
        let v = self.params.volume();
        let c2 = (sps.cs * sps.delta).powi(2);
        sc.nu_t.par_iter_mut().enumerate().for_each(|(i, nt)| {
            *nt = if p.kind[i] == Kind::Fluid {
                c2 * Self::strain_rate(i, v, nl, p)
            } else {
                0.0
            };
        });
    }

    /// The scalar strain rate |S| at particle i (1/s) from the velocities of the last
    /// step, by the Violeau & Issa (2007) estimator (spec §7):
    /// |S|² ≈ −(d+2) Σ_j V_j (u_ij·r_ij)²/r_ij⁴ (r_ij·∇_iW_ij).
    fn strain_rate(i: usize, v: f64, nl: &NeighbourList, p: &Particles<D>) -> f64 {
        let dp2 = (D + 2) as f64;
        let mut s2 = 0.0;
        for k in nl.start[i]..nl.start[i + 1] {
            let j = nl.j[k] as usize;
            let x = p.pos[i] - p.pos[j];
            let r2 = x.norm_squared();
            let uij = p.vel[i] - p.vel[j];
            // r·∇W = F r², so (u·r)²/r⁴ · r·∇W = (u·r)² F / r².
            s2 -= dp2 * v * uij.dot(&x).powi(2) * nl.grad[k] / r2;
        }
        s2.max(0.0).sqrt()
    }

    /// Step 5: predictor without pressure (Asai 2012, Eq. (2.5)), with the Morris
    /// viscous term (Eq. (2.19)) and ν_e = ν + ν_T. Wall particles keep their velocity.
    fn predictor(&mut self, dt: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        sc.u_star.resize(n, SVector::zeros());
        let nl = &sc.nl;
        let nu_t = &sc.nu_t;
        let v = self.params.volume();
        let nu = self.params.nu;
        let eta2 = self.params.eta2_over_h2 * self.params.h * self.params.h;
        let g = self.params.gravity;
        sc.u_star.par_iter_mut().enumerate().for_each(|(i, us)| {
            if p.kind[i] != Kind::Fluid {
                *us = p.vel[i];
                return;
            }
            let nui = nu + nu_t[i];
            let mut visc = SVector::<f64, D>::zeros();
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let f = nl.grad[k] * r2 / (r2 + eta2);
                let nuj = nu + nu_t[j];
                visc += (v * (nui + nuj) * f) * (p.vel[i] - p.vel[j]);
            }
            *us = p.vel[i] + dt * (visc + g);
        });
    }

    /// With air ghosts, the free-surface fluid particle nearest to each dummy above
    /// the waterline (an air dummy: inactive, flagged as surface), or u32::MAX.
    /// Without ghosts it stays all u32::MAX (`ghosts` is a fixed parameter).
    fn find_air_owners(&mut self) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let nl = &sc.nl;
        let active = &sc.active;
        let free_surface = &p.free_surface;
        let ghosts = self.params.scheme.air_ghosts();
        sc.air_owner.resize(n, u32::MAX);
        if ghosts {
            sc.air_owner.par_iter_mut().enumerate().for_each(|(j, o)| {
                *o = u32::MAX;
                if p.kind[j] != Kind::Wall || active[j] || !free_surface[j] {
                    return;
                }
                let mut best = f64::INFINITY;
                let mut nearest = usize::MAX;
                for &k in &nl.j[nl.start[j]..nl.start[j + 1]] {
                    let k = k as usize;
                    let d = (p.pos[k] - p.pos[j]).norm_squared();
                    if p.kind[k] == Kind::Fluid && d < best {
                        (best, nearest) = (d, k);
                    }
                }
                if nearest != usize::MAX && free_surface[nearest] {
                    *o = nearest as u32;
                }
            });
        }
    }

    /// The incremental pressure correction (Goda 1979; van Kan 1986): the last step's
    /// pressure p^n on this step's unknowns (zero at the free surface, the dry dummies
    /// and the ghosts), and the velocity u** = u* − (Δt/ρ0) G p^n whose divergence is
    /// the PPE's source; the PPE then solves for the increment δp and the corrector
    /// applies p^{n+1} = p^n + δp to u*. A state with G p = ρ0 (g + viscous) has
    /// u** with no divergence, δp = 0, and is the scheme's fixed point, whatever the
    /// Morris Laplacian's error on it. Each step the memory p^n fades by exp(−τ_f S̄)
    /// with the fluid's mean strain rate S̄ (`Params::incremental_fade`), which is 1
    /// at rest.
    fn incremental_source(&mut self, dt: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let v = self.params.volume();
        // The memory's fade, exp(−τ_f S̄) with S̄ the fluid's mean strain rate
        // (`Params::incremental_fade`). It is uniform: a fade varying from particle to
        // particle puts a rough field into G p^n, which the Morris PPE corrects least
        // (the coarse dam break then bursts again). The sum runs in particle order, so
        // that the result does not depend on the thread count.
        let fade = if self.params.scheme.memory_fade() > 0.0 {
            let nl = &sc.nl;
            sc.strain.resize(n, 0.0);
            sc.strain.par_iter_mut().enumerate().for_each(|(i, s)| {
                *s = if p.kind[i] == Kind::Fluid {
                    Self::strain_rate(i, v, nl, p)
                } else {
                    0.0
                };
            });
            let n_fluid = p.kind.iter().filter(|k| **k == Kind::Fluid).count();
            let s_mean = sc.strain.iter().sum::<f64>() / n_fluid.max(1) as f64;
            (-self.params.scheme.memory_fade() * s_mean).exp()
        } else {
            1.0
        };
        sc.p_prev.resize(n, 0.0);
        let active = &sc.active;
        sc.p_prev
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, pp)| *pp = if active[i] { fade * p.p[i] } else { 0.0 });
        let closure = SurfaceClosure {
            half_d0: 0.5 * self.params.d0,
            air: &sc.air,
        };
        sc.u_src.resize(n, SVector::zeros());
        let pr = &sc.p_prev;
        let pk = |k: usize| pr[k].max(0.0);
        Self::fill_ghost_grad(v, p, &closure, &pk, &mut sc.ghost_grad);
        let gg = &*sc.ghost_grad;
        let nl = &sc.nl;
        let u_star = &sc.u_star;
        let dt_over_rho = dt / self.params.rho0;
        sc.u_src.par_iter_mut().enumerate().for_each(|(i, un)| {
            *un = if p.kind[i] == Kind::Fluid {
                u_star[i] - dt_over_rho * Self::adjoint_gradient_at(i, v, nl, p, &closure, gg, &pk)
            } else {
                u_star[i]
            };
        });
    }

    /// Steps 6–7: source term and Morris-Laplacian matrix of the stabilized PPE,
    /// Asai 2012, Eq. (3.9):
    /// ⟨∇²p⟩_i = (ρ0/Δt)⟨∇·u*⟩_i + α(ρ_ref − ⟨ρ⟩_i)/Δt², solved as −L p = −b.
    fn assemble(&mut self, dt: f64, alpha: f64) {
        let p = &self.state.particles;
        let sc = &mut self.scratch;
        let n = p.len();
        let nl = &sc.nl;
        let v = self.params.volume();
        let rho0 = self.params.rho0;
        let eta2 = self.params.eta2_over_h2 * self.params.h * self.params.h;
        let active = &sc.active;
        let excluded = &sc.excluded;
        // The incremental correction's source is the divergence of u* less the last
        // pressure's push (`incremental_source`).
        let u_star = if self.params.scheme.incremental() {
            &sc.u_src
        } else {
            &sc.u_star
        };
        let free_surface = &p.free_surface;
        let ghosts = self.params.scheme.air_ghosts();
        let air = &sc.air;
        let split = self.params.scheme.incremental();
        let neumann = self.params.scheme.neumann_walls();
        let half_d0 = 0.5 * self.params.d0;
        let air_owner = &sc.air_owner;
        let closure = SurfaceClosure { half_d0, air };
        // Dirichlet p = 0 at the free surface, not at the air point (Gibou et al. 2002,
        // the ghost-fluid method): with the surface half a spacing outside its owner
        // (a surface particle a, outward normal n̂), the pair from row i to the air point
        // y crosses it at the fraction θ = (n̂·x_a + d0/2 − n̂·x_i)/(n̂·(y − x_i)), and
        // the linear pressure through p = 0 there puts −p_i (1 − θ)/θ at y: in the row
        // of i only the coefficient changes, by 1/θ (the matrix stays symmetric).
        let air_scale = |i: usize, y: &SVector<f64, D>, a: usize| -> f64 {
            let nh = air.normal[a];
            let den = nh.dot(&(y - p.pos[i]));
            if den <= 0.0 {
                return 1.0;
            }
            let theta = (nh.dot(&p.pos[a]) + half_d0 - nh.dot(&p.pos[i])) / den;
            1.0 / theta.clamp(THETA_MIN, 1.0)
        };
        // Weight of the pair (i, j) in the Morris Laplacian (`Scheme::neumann_walls`).
        let pair_scale = |i: usize, j: usize| -> f64 {
            let mut s = match (neumann, p.kind[i], p.kind[j]) {
                (true, Kind::Wall, Kind::Wall) => 0.0,
                (true, Kind::Wall, Kind::Fluid) | (true, Kind::Fluid, Kind::Wall) => 0.5,
                _ => 1.0,
            };
            if air_owner[j] != u32::MAX && s > 0.0 {
                s *= air_scale(i, &p.pos[j], air_owner[j] as usize);
            }
            s
        };
        // One pass over the pairs: each row's coefficients (stored), its diagonal, and
        // its source (the row's three scalars in `row_out`, copied out below).
        sc.coef.resize(nl.n_pairs(), 0.0);
        sc.row_out.resize(n, [0.0; 3]);
        par_rows_mut_with(&nl.start, &mut sc.coef, &mut sc.row_out, &|i, row, out| {
            let [b, ba, d] = out;
            *ba = 0.0;
            if !active[i] {
                *b = 0.0;
                *d = 1.0;
                row.iter_mut().for_each(|c| *c = 0.0);
                return;
            }
            let mut div = 0.0;
            let mut diag = 0.0;
            let s = nl.start[i];
            for (kk, c) in row.iter_mut().enumerate() {
                let k = s + kk;
                let j = nl.j[k] as usize;
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let g = nl.grad[k];
                // Asai 2012, Eq. (2.18): ⟨∇·u⟩_i = Σ V_j (u_j − u_i)·∇_iW_ij.
                div += v * (u_star[j] - u_star[i]).dot(&x) * g;
                *c = 0.0;
                if !excluded[j] {
                    // Eq. (2.21): coefficient of (p_i − p_j) is 2 V_j (r·∇W)/(r²+η²);
                    // the matrix holds it off the diagonal where j is an unknown.
                    let cij = -pair_scale(i, j) * 2.0 * v * g * r2 / (r2 + eta2);
                    diag += cij;
                    if active[j] {
                        *c = cij;
                    }
                }
            }
            if ghosts {
                // Air ghosts (crate::ghosts) carry their parent's velocity in the
                // divergence and sit at p = 0 in the Morris Laplacian. They are not
                // counted in the α-term's density: their sites stay on the initial
                // lattice while a moving face leaves it, and the ghost-completed
                // density then errs both ways (ARCHITECTURE.md, "Air ghosts").
                for &(g, f) in &air.r_pairs[air.r_start[i]..air.r_start[i + 1]] {
                    let g = g as usize;
                    let x = p.pos[i] - air.pos[g];
                    let r2 = x.norm_squared();
                    // A dummy across the surface from the ghost's parent sees the
                    // ghost move with the wall (`SurfaceClosure::wall_across`).
                    let uj = match air.parent[g] {
                        _ if closure.wall_across(&p.pos, &p.kind, g, i) => u_star[i],
                        u32::MAX => SVector::zeros(),
                        par => u_star[par as usize],
                    };
                    div += v * (uj - u_star[i]).dot(&x) * f;
                    let mut scale = match (neumann, p.kind[i]) {
                        (true, Kind::Wall) => 0.5,
                        _ => 1.0,
                    };
                    if air.parent[g] != u32::MAX {
                        scale *= air_scale(i, &air.pos[g], air.parent[g] as usize);
                    }
                    diag -= scale * 2.0 * v * f * r2 / (r2 + eta2);
                }
            }
            let deficit = p.rho_ref[i] - p.rho[i];
            // Dummies, and fluid particles with a free-surface neighbour, relax only
            // compression: there the density deficit is kernel truncation (a wall's
            // outer layers, partial wetting, the surface rows), not a density error,
            // and relaxing it creates suction (ARCHITECTURE.md, "α-term").
            let truncated = p.kind[i] == Kind::Wall
                || nl.j[nl.start[i]..nl.start[i + 1]]
                    .iter()
                    .any(|&j| free_surface[j as usize]);
            let deficit = if truncated { deficit.min(0.0) } else { deficit };
            let relax = alpha * deficit / (dt * dt);
            if split {
                // The incremental correction solves the α part whole and the
                // divergence part as an increment (`solve_ppe`).
                *b = -rho0 / dt * div;
                *ba = -relax;
            } else {
                *b = -(rho0 / dt * div + relax);
            }
            *d = diag;
        });
        let ro = &sc.row_out;
        sc.rhs.resize(n, 0.0);
        sc.rhs_alpha.resize(n, 0.0);
        sc.diag.resize(n, 0.0);
        sc.rhs
            .par_iter_mut()
            .zip(sc.rhs_alpha.par_iter_mut())
            .zip(sc.diag.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((b, ba), d))| [*b, *ba, *d] = ro[i]);
    }

    /// Benchmark the sparse matrix–vector product of the last step's PPE matrix:
    /// `reps` products q = A x; returns (seconds per product, bytes it moves). The byte
    /// count is the streaming minimum: per row the offset, diagonal, x_i and q_i
    /// (4 × 8 bytes), per stored coefficient its column index and value (4 + 8 bytes);
    /// the gathered x_j are taken as cache hits (neighbours are cell-sorted).
    pub fn spmv_benchmark(&mut self, reps: usize) -> (f64, f64) {
        let sc = &mut self.scratch;
        let n = sc.diag.len();
        if n == 0 || sc.coef.len() != sc.nl.n_pairs() {
            return (0.0, 0.0);
        }
        let a = CsrMatrix {
            start: &sc.nl.start,
            col: &sc.nl.j,
            coef: &sc.coef,
            diag: &sc.diag,
        };
        sc.pcg_bench.resize(n, 1.0);
        sc.tmp_f.resize(n, 0.0);
        a.apply(&sc.pcg_bench, &mut sc.tmp_f);
        let t = std::time::Instant::now();
        for _ in 0..reps.max(1) {
            a.apply(&sc.pcg_bench, &mut sc.tmp_f);
            std::hint::black_box(&sc.tmp_f);
        }
        let per = t.elapsed().as_secs_f64() / reps.max(1) as f64;
        let bytes = 32.0 * n as f64 + 12.0 * sc.coef.len() as f64;
        (per, bytes)
    }

    /// Step 7: PCG (Jacobi or AMG). The paper's scheme starts from the last pressure
    /// (spec §4.6); the shipped one solves its α part from the last p_α and its
    /// increment from (1 − f) pⁿ, the two in lock step (`pcg::solve_pair`).
    fn solve_ppe(&mut self, dt: f64) -> Result<pcg::PcgResult, SolverError> {
        let sc = &mut self.scratch;
        let p = &self.state.particles;
        let n = p.len();
        sc.x.resize(n, 0.0);
        let incremental = self.params.scheme.incremental();
        let pp = &sc.p_prev;
        sc.x.par_iter_mut().enumerate().for_each(|(i, x)| {
            // The paper's scheme starts from the last pressure. The increment starts
            // from (1 − f) pⁿ = pⁿ − p_prev, its value where the pressure has settled
            // (the fixed point of pⁿ⁺¹ = (1 − ω) pⁿ + ω (f pⁿ + δp) is δp = (1 − f) p):
            // the same solution to the tolerance, with fewer iterations (the standard
            // case's first 0.1 s 16.4 -> 15.4 per step, docs/performance.md).
            *x = match (sc.active[i], incremental) {
                (false, _) => 0.0,
                (true, false) => p.p[i],
                (true, true) => p.p[i] - pp[i],
            };
        });
        let a = CsrMatrix {
            start: &sc.nl.start,
            col: &sc.nl.j,
            coef: &sc.coef,
            diag: &sc.diag,
        };
        let amg = match self.params.cg.preconditioner {
            crate::Preconditioner::Jacobi => None,
            crate::Preconditioner::Amg => {
                // Aggregates: the cells of a 2 d0 grid (crate::amg).
                let s0 = 2.0 * self.params.d0;
                sc.agg_cell.clear();
                sc.agg_cell.extend((0..n).map(|i| {
                    sc.active[i].then(|| {
                        let mut c = [0i64; 3];
                        for (k, ck) in c.iter_mut().enumerate().take(D) {
                            *ck = (p.pos[i][k] / s0).floor() as i64;
                        }
                        c
                    })
                }));
                sc.amg.setup(&a, &sc.agg_cell);
                Some(&mut sc.amg)
            }
        };
        let (step, time, tolerance) = (self.state.step, self.state.time, self.params.cg.tolerance);
        // The relative tolerance that leaves at most the case's divergence error
        // (`CgParams::divergence_error`): RMS(r) Δt/ρ0 ≤ η, i.e. ‖r‖ ≤ η ρ0 √N / Δt.
        // The paper's scheme solves the whole pressure each step, not an increment whose
        // leftover the next step's source takes up: it keeps the relative tolerance.
        let eta = if self.params.scheme.incremental() {
            self.params.cg.divergence_error
        } else {
            0.0
        };
        let eta_abs = if eta > 0.0 {
            let n_unknowns = sc.active.iter().filter(|a| **a).count();
            eta * self.params.rho0 * (n_unknowns as f64).sqrt() / dt
        } else {
            0.0
        };
        let tol_for = |b: &[f64]| -> f64 {
            if eta_abs == 0.0 {
                return tolerance;
            }
            let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
            if bnorm > 0.0 {
                tolerance.max((eta_abs / bnorm).min(0.5))
            } else {
                tolerance
            }
        };
        let tol_alpha = tol_for(&sc.rhs_alpha).max(self.params.cg.alpha_tolerance);
        let tol_div = tol_for(&sc.rhs);
        let cg_failed = |r: &pcg::PcgResult, tolerance: f64| SolverError::CgNotConverged {
            step,
            time,
            iterations: r.iterations,
            residual: r.residual,
            tolerance,
        };
        // The α part of the incremental scheme, on the Morris Laplacian, solved whole
        // each step, warm-started from the last one: its source is a density error, not
        // a divergence, and carried from step to step it would integrate that error (an
        // integral controller on the density). (A zero source returns x = 0 at once.)
        // The two solves of the incremental scheme run together (`pcg::solve_pair`:
        // one pass over the matrices for both while both iterate, each the result of
        // its own solve bit for bit).
        let mut alpha_iterations = 0;
        let mut res = if incremental {
            sc.x_alpha.resize(n, 0.0);
            sc.x_alpha.par_iter_mut().enumerate().for_each(|(i, x)| {
                *x = if sc.active[i] { p.p_alpha[i] } else { 0.0 };
            });
            let [ra, rd] = pcg::solve_pair(
                &a,
                [&sc.rhs_alpha, &sc.rhs],
                [&mut sc.x_alpha, &mut sc.x],
                [tol_alpha, tol_div],
                self.params.cg.max_iterations,
                &mut sc.pcg,
                amg,
            );
            if !ra.converged {
                return Err(cg_failed(&ra, tol_alpha));
            }
            alpha_iterations = ra.iterations;
            rd
        } else {
            pcg::solve(
                &a,
                &sc.rhs,
                &mut sc.x,
                tol_div,
                self.params.cg.max_iterations,
                &mut sc.pcg,
                amg,
            )
        };
        if incremental {
            // p^{n+1} = (1 − ω) p^n + ω (f p^n + δp) for the divergence part, plus this
            // step's α part (`INCREMENT_RELAXATION`; p_prev holds f p^n).
            let w = INCREMENT_RELAXATION;
            let active = &sc.active;
            sc.x.par_iter_mut()
                .zip(sc.x_alpha.par_iter())
                .zip(sc.p_prev.par_iter())
                .enumerate()
                .for_each(|(i, ((x, xa), pp))| {
                    let pn = if active[i] { p.p[i] } else { 0.0 };
                    *x = (1.0 - w) * pn + w * (pp + *x) + xa;
                });
            res.iterations += alpha_iterations;
        }
        if !res.converged {
            return Err(cg_failed(&res, tol_div));
        }
        if let Some(i) = sc.x.iter().position(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite {
                step: self.state.step,
                time: self.state.time,
                particle: p.id[i],
                quantity: "pressure",
            });
        }
        Ok(res)
    }

    /// Hydrodynamic loads on the solid bodies from the fluid–dummy pairs of this step:
    /// the pair pressure force of the momentum-conserving form (Asai 2012, Eq. (2.17)),
    /// f_j = V_i V_j (p_i + p_j) ∇_iW_ij on dummy j from fluid i, plus the reaction of
    /// the Morris viscous term (Eq. (2.19)), −ρ0 V_i V_j (ν_i + ν_j) F_ij (u_i − u_j).
    /// The pressures are those the corrector applies: with the air ghosts the adjoint
    /// gradient's no-tension clamp max(p, 0) and its dry-dummy closure (`closure`), so
    /// that the load on the walls is the reaction of the force the fluid feels from
    /// them; the paper forms apply p unclamped. Summed in particle order, so the result
    /// does not depend on the thread count.
    #[allow(clippy::too_many_arguments)]
    fn body_loads(
        params: &Params<D>,
        nl: &NeighbourList,
        p: &Particles<D>,
        pr: &[f64],
        closure: Option<&SurfaceClosure<'_, D>>,
        nu_t: &[f64],
        loads: &mut [BodyLoad],
    ) -> f64 {
        let mut power = 0.0;
        let v = params.volume();
        let rho0 = params.rho0;
        let nu = params.nu;
        let eta2 = params.eta2_over_h2 * params.h * params.h;
        let pk = |k: usize| match closure {
            Some(_) => pr[k].max(0.0),
            None => pr[k],
        };
        loads.iter_mut().for_each(|l| *l = BodyLoad::default());
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let pi = pk(i);
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                if p.kind[j] != Kind::Wall {
                    continue;
                }
                let pj = pk(j);
                let x = p.pos[i] - p.pos[j];
                let r2 = x.norm_squared();
                let g = nl.grad[k];
                let fp = (v * v * (pi + pj) * g) * x;
                let f = g * r2 / (r2 + eta2);
                let fv =
                    (-rho0 * v * v * (2.0 * nu + nu_t[i] + nu_t[j]) * f) * (p.vel[i] - p.vel[j]);
                let fj = pad3(&(fp + fv));
                let xj = pad3(&p.pos[j]);
                let l = &mut loads[p.body[j] as usize];
                for a in 0..3 {
                    l.force[a] += fj[a];
                }
                l.moment[0] += xj[1] * fj[2] - xj[2] * fj[1];
                l.moment[1] += xj[2] * fj[0] - xj[0] * fj[2];
                l.moment[2] += xj[0] * fj[1] - xj[1] * fj[0];
                // The wall's power on the fluid: the reaction −f_j at u_j.
                power -= (fp + fv).dot(&p.vel[j]);
            }
        }
        power
    }

    /// Prescribe the rigid motion of one body: `f(id, position)` returns the new position
    /// and velocity (m, m/s) of each of its dummy particles. Takes effect in the next step.
    /// Fails, changing nothing, when a particle would leave the domain or is not finite.
    pub fn set_body_kinematics(
        &mut self,
        body: u16,
        f: impl Fn(u32) -> (SVector<f64, D>, SVector<f64, D>) + Sync,
    ) -> Result<(), SolverError> {
        let p = &self.state.particles;
        let domain = self.params.domain;
        let bad = (0..p.len()).find(|&i| {
            if p.body[i] != body {
                return false;
            }
            let (x, u) = f(p.id[i]);
            !(domain.contains(&x) && u.iter().all(|c| c.is_finite()))
        });
        if let Some(i) = bad {
            let (x, _) = f(p.id[i]);
            return Err(SolverError::LeftDomain {
                step: self.state.step,
                time: self.state.time,
                particle: p.id[i],
                position: pad3(&x),
            });
        }
        let p = &mut self.state.particles;
        let (body_of, id) = (&p.body, &p.id);
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter_mut())
            .enumerate()
            .for_each(|(i, (x, u))| {
                if body_of[i] == body {
                    (*x, *u) = f(id[i]);
                }
            });
        Ok(())
    }

    /// Put back `committed`, a copy of this solver's state taken between two steps,
    /// after a failed step: as it was, its particle order, densities and flags
    /// included, so that the failure leaves no trace. Nothing between steps reads the
    /// neighbour lists (the probes scan the particles), and the next step begins with
    /// its own search, so none is done here.
    pub fn rollback(&mut self, committed: &State<D>) {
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

    /// Corrector u = u* − (Δt/ρ0)⟨∇p⟩ with the paper's gradient forms: Asai 2012,
    /// Eq. (2.14) next to the free surface, Eq. (2.15) with the kernel correction
    /// elsewhere.
    fn paper_gradient_correct(
        v: f64,
        dt_over_rho: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        pr: &[f64],
        u_star: &[SVector<f64, D>],
        vel_new: &mut [SVector<f64, D>],
    ) {
        vel_new.par_iter_mut().enumerate().for_each(|(i, un)| {
            if p.kind[i] != Kind::Fluid {
                *un = p.vel[i];
                return;
            }
            let row = nl.start[i]..nl.start[i + 1];
            let near_surface = p.free_surface[i]
                || nl.j[row.clone()]
                    .iter()
                    .any(|&j| p.free_surface[j as usize]);
            let mut grad = SVector::<f64, D>::zeros();
            if near_surface {
                // Next to the free surface the kernel support is cut by the air, which
                // is at the ambient pressure p = 0 (Nair & Tomar 2014): summing the
                // missing air neighbours as p = 0 turns the difference form into
                // Asai 2012, Eq. (2.14), ⟨∇p⟩_i = Σ_j V_j p_j ∇_iW_ij. The difference
                // form would keep the self term −p_i Σ_j V_j ∇_iW_ij, which pushes a
                // particle with excess pressure into the bulk and feeds an odd–even
                // pressure mode under the surface (ARCHITECTURE.md, "pressure gradient").
                for k in row {
                    let j = nl.j[k] as usize;
                    grad += (v * pr[j] * nl.grad[k]) * (p.pos[i] - p.pos[j]);
                }
            } else {
                // Asai 2012, Eq. (2.15) difference form with the kernel-gradient
                // correction of Bonet & Lok (1999) / Khayyer et al. (2008, CISPH; the
                // paper's ref. [14]): ∇p_i = L_i Σ_j V_j (p_j − p_i) ∇_iW_ij,
                // L_i = [Σ_j V_j (x_j − x_i) ⊗ ∇_iW_ij]⁻¹, exact for linear pressure.
                let mut m = nalgebra::SMatrix::<f64, D, D>::zeros();
                for k in row {
                    let j = nl.j[k] as usize;
                    let x = p.pos[i] - p.pos[j];
                    let g = nl.grad[k];
                    grad += (v * (pr[j] - pr[i]) * g) * x;
                    m -= (v * g) * (x * x.transpose());
                }
                grad = match m.try_inverse() {
                    Some(l) if l.norm() < 10.0 * (D as f64).sqrt() => l * grad,
                    _ => grad,
                };
            }
            *un = u_star[i] - dt_over_rho * grad;
        });
    }

    /// Corrector with the exact adjoint of the PPE's difference divergence including
    /// the air ghosts (crate::ghosts), G = −Dᵀ in the volume-weighted inner product:
    /// ⟨∇p⟩_i = Σ_j V (p_i + p_j) ∇_iW_ij + p_i Σ_g V ∇_iW_ig + Σ_{g of i} Σ_k V p_k ∇_gW_gk,
    /// with p = 0 off the PPE unknowns (free surface, dry dummies, ghosts). In the bulk
    /// it is the symmetric form (Asai 2012, Eq. (2.17)); next to the surface the ghosts
    /// complete its support, and each ghost's share goes to its parent.
    #[allow(clippy::too_many_arguments)]
    fn adjoint_gradient_correct(
        v: f64,
        dt_over_rho: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        pr: &[f64],
        u_star: &[SVector<f64, D>],
        ghost_grad: &mut Vec<SVector<f64, D>>,
        vel_new: &mut [SVector<f64, D>],
    ) {
        // No tension: with p_i + p_j < 0 the symmetric form attracts the pair and the
        // surface particles clump (the tensile instability).
        let pk = |k: usize| pr[k].max(0.0);
        Self::fill_ghost_grad(v, p, closure, &pk, ghost_grad);
        let gg = &*ghost_grad;
        vel_new.par_iter_mut().enumerate().for_each(|(i, un)| {
            *un = if p.kind[i] == Kind::Fluid {
                u_star[i] - dt_over_rho * Self::adjoint_gradient_at(i, v, nl, p, closure, gg, &pk)
            } else {
                p.vel[i]
            };
        });
    }

    /// Each ghost's share of the adjoint gradient, Σ_k V p_k ∇_gW_gk, with the pressure
    /// of particle k given by `pk` (crate::ghosts).
    fn fill_ghost_grad(
        v: f64,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        pk: &(impl Fn(usize) -> f64 + Sync),
        ghost_grad: &mut Vec<SVector<f64, D>>,
    ) {
        let air = closure.air;
        crate::ghosts::resize_slack(ghost_grad, air.len(), SVector::zeros());
        ghost_grad.par_iter_mut().enumerate().for_each(|(g, gg)| {
            let mut s = SVector::<f64, D>::zeros();
            for &(k, f) in &air.g_pairs[air.g_start[g]..air.g_start[g + 1]] {
                let k = k as usize;
                // The adjoint of the dummy rows' ghost velocity (`assemble`).
                if closure.wall_across(&p.pos, &p.kind, g, k) {
                    continue;
                }
                s += (v * pk(k) * f) * (air.pos[g] - p.pos[k]);
            }
            *gg = s;
        });
    }

    /// The adjoint gradient G = −Dᵀ at fluid particle i (`adjoint_gradient_correct`):
    /// Σ_j V (p_i + p_j) ∇_iW_ij + p_i Σ_g V ∇_iW_ig + Σ_{g of i} (ghost share), with the
    /// pressures given by `pk` and the ghost shares by `fill_ghost_grad`.
    #[allow(clippy::too_many_arguments)]
    fn adjoint_gradient_at(
        i: usize,
        v: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        closure: &SurfaceClosure<'_, D>,
        gg: &[SVector<f64, D>],
        pk: &impl Fn(usize) -> f64,
    ) -> SVector<f64, D> {
        let air = closure.air;
        let pi = pk(i);
        let mut grad = SVector::<f64, D>::zeros();
        for k in nl.start[i]..nl.start[i + 1] {
            let j = nl.j[k] as usize;
            grad += (v * (pi + pk(j)) * nl.grad[k]) * (p.pos[i] - p.pos[j]);
        }
        for &(g, f) in &air.r_pairs[air.r_start[i]..air.r_start[i + 1]] {
            grad += (v * pi * f) * (p.pos[i] - air.pos[g as usize]);
        }
        for &g in &air.own[air.own_start[i]..air.own_start[i + 1]] {
            grad += gg[g as usize];
        }
        grad
    }

    /// Number of solid bodies (largest body index + 1).
    pub fn n_bodies(&self) -> usize {
        self.state.loads.len()
    }

    /// The wall guard (`Scheme::wall_guard`): no fluid particle ends a step closer
    /// than `WALL_GUARD_DISTANCE`·d0 to a dummy particle it approaches. For each dummy
    /// j in reach, the particle's displacement towards it relative to the wall,
    /// (Δt (u_i − u_j) + δx_α,i + s_i)·e_ij, is cut to what leaves that distance by the
    /// shift s_i along −e_ij, which the advection adds to the position. The velocity is
    /// left as it is, so the next step's PPE sees the approach and builds the pressure
    /// that stops it (an impact's load is the pressure's, not the guard's). A wet
    /// lattice's nearest row sits d0 from the first dummy row, so the guard acts only
    /// where the pressure has let a particle within a quarter spacing of the wall's
    /// surface line. (The Manchester GPU ISPH removes the velocity into the nearest
    /// wall, Chow et al. 2018.)
    fn wall_guard(
        d0: f64,
        dt: f64,
        nl: &NeighbourList,
        p: &Particles<D>,
        vel: &[SVector<f64, D>],
        disp: Option<&[SVector<f64, D>]>,
        shift: &mut [SVector<f64, D>],
    ) {
        let r_min = WALL_GUARD_DISTANCE * d0;
        shift.par_iter_mut().enumerate().for_each(|(i, s)| {
            *s = SVector::zeros();
            if p.kind[i] != Kind::Fluid {
                return;
            }
            let dx = disp.map_or(SVector::zeros(), |d| d[i]);
            for k in nl.start[i]..nl.start[i + 1] {
                let j = nl.j[k] as usize;
                if p.kind[j] != Kind::Wall {
                    continue;
                }
                let e = p.pos[j] - p.pos[i];
                let r = e.norm();
                let step = dt * (vel[i] - p.vel[j]) + dx + *s;
                if r - step.norm() >= r_min || r == 0.0 {
                    continue;
                }
                let e = e / r;
                let excess = step.dot(&e) - (r - r_min).max(0.0);
                if excess > 0.0 {
                    *s -= excess * e;
                }
            }
        });
    }

    /// The blow-up check (`Params::limits`) on this step's new fluid velocities `vel`
    /// (positions not yet advanced) against the energy budget `budget` (J): the
    /// largest speed, then the kinetic energy. Sums run in particle order, so the
    /// outcome does not depend on the thread count.
    fn check_limits(
        params: &Params<D>,
        p: &Particles<D>,
        vel: &[SVector<f64, D>],
        budget: f64,
        (step, time): (u64, f64),
    ) -> Result<(), SolverError> {
        let lim = params.limits;
        let (mut vmax, mut fastest, mut ek, mut n) = (0.0f64, 0, 0.0, 0usize);
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let u2 = vel[i].norm_squared();
            if u2 > vmax {
                (vmax, fastest) = (u2, i);
            }
            ek += u2;
            n += 1;
        }
        let vmax = vmax.sqrt();
        if vmax > lim.max_speed {
            return Err(SolverError::Unphysical {
                step,
                time,
                what: "fluid speed (m/s)",
                value: vmax,
                limit: lim.max_speed,
                particle: Some(p.id[fastest]),
            });
        }
        let m = params.mass();
        let ek = 0.5 * m * ek;
        // A floor for a fluid with no energy to release (no gravity, at rest): the
        // kinetic energy of a hundredth of the speed limit (of 1 m/s with no speed
        // limit, so that the energy check stays on).
        let u_floor = if lim.max_speed.is_finite() {
            0.01 * lim.max_speed
        } else {
            1.0
        };
        let floor = 0.5 * m * n as f64 * u_floor * u_floor;
        let limit = lim.energy_factor * budget.max(floor);
        if ek > limit {
            return Err(SolverError::Unphysical {
                step,
                time,
                what: if D == 2 {
                    "fluid kinetic energy (J/m)"
                } else {
                    "fluid kinetic energy (J)"
                },
                value: ek,
                limit,
                particle: None,
            });
        }
        Ok(())
    }

    /// Steps 8–9: corrector u^{n+1} = u* − (Δt/ρ0)∇p (Asai 2012, Eqs. (2.6)/(2.17)),
    /// then x^{n+1} = x^n + Δt u^{n+1}. Commits the step only when everything is finite
    /// and inside the domain. Returns the largest fluid speed.
    fn correct_and_advect(&mut self, dt: f64) -> Result<f64, SolverError> {
        let sc = &mut self.scratch;
        let st = &mut self.state;
        let p = &st.particles;
        let n = p.len();
        let nl = &sc.nl;
        let v = self.params.volume();
        let rho0 = self.params.rho0;
        let incremental = self.params.scheme.incremental();
        if incremental {
            // The velocity takes the divergence part only; the α part moves the
            // particles (below).
            sc.p_prev.resize(n, 0.0);
            sc.p_prev
                .par_iter_mut()
                .zip(sc.x.par_iter().zip(sc.x_alpha.par_iter()))
                .for_each(|(pd, (x, xa))| *pd = x - xa);
        }
        let pr = if incremental { &sc.p_prev } else { &sc.x };
        let u_star = &sc.u_star;
        sc.vel_new.resize(n, SVector::zeros());
        // The incremental correction's density-invariance part as a displacement,
        // δx = −(Δt²/ρ0) G p_α: the paper's α pressure moves the particles by this in
        // its step, and the next projection takes the velocity it leaves back out; here
        // it never enters the velocity, so the increment does not integrate it.
        sc.disp_alpha.resize(n, SVector::zeros());
        let with_disp = incremental && sc.x_alpha.iter().any(|x| *x != 0.0);
        // The surface closure of the adjoint gradient, for the displacement and the
        // corrector alike (with air ghosts only).
        let closure = SurfaceClosure {
            half_d0: 0.5 * self.params.d0,
            air: &sc.air,
        };
        if with_disp {
            let xa = &sc.x_alpha;
            let pk = |k: usize| xa[k].max(0.0);
            Self::fill_ghost_grad(v, p, &closure, &pk, &mut sc.ghost_grad);
            let gg = &*sc.ghost_grad;
            let c = dt * dt / rho0;
            sc.disp_alpha.par_iter_mut().enumerate().for_each(|(i, d)| {
                *d = if p.kind[i] == Kind::Fluid {
                    -c * Self::adjoint_gradient_at(i, v, nl, p, &closure, gg, &pk)
                } else {
                    SVector::zeros()
                };
            });
        }
        if self.params.scheme.air_ghosts() {
            Self::adjoint_gradient_correct(
                v,
                dt / rho0,
                nl,
                p,
                &closure,
                pr,
                u_star,
                &mut sc.ghost_grad,
                &mut sc.vel_new,
            );
        } else {
            Self::paper_gradient_correct(v, dt / rho0, nl, p, pr, u_star, &mut sc.vel_new);
        }
        // A fluid particle may leave the domain (it is removed at the next sort); a
        // non-finite velocity is an error and the step is not committed.
        let bad = (0..n)
            .into_par_iter()
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .find_first(|&i| !sc.vel_new[i].iter().all(|c| c.is_finite()));
        if let Some(i) = bad {
            return Err(SolverError::NonFinite {
                step: st.step,
                time: st.time,
                particle: p.id[i],
                quantity: "velocity",
            });
        }
        let guard = self.params.scheme.wall_guard();
        if guard {
            let disp = with_disp.then_some(&sc.disp_alpha[..]);
            sc.guard_shift.resize(n, SVector::zeros());
            Self::wall_guard(
                self.params.d0,
                dt,
                nl,
                p,
                &sc.vel_new,
                disp,
                &mut sc.guard_shift,
            );
        }
        let mut wall_work = st.wall_work;
        if !st.loads.is_empty() {
            // The loads take the pressure as the corrector applies it to the velocity
            // (the no-tension clamp with the air ghosts). With the increment that is
            // the divergence part only: its α part moves the particles and leaves
            // their momentum alone, so no wall takes its push. Into scratch, so that a
            // refused step leaves the last loads.
            let closure = self.params.scheme.air_ghosts().then_some(&closure);
            sc.loads.resize(st.loads.len(), BodyLoad::default());
            let power = Self::body_loads(&self.params, nl, p, pr, closure, &sc.nu_t, &mut sc.loads);
            wall_work += power * dt;
        }
        Self::check_limits(
            &self.params,
            p,
            &sc.vel_new,
            self.energy_start + wall_work,
            (st.step, st.time),
        )?;
        st.wall_work = wall_work;
        let nb = st.loads.len();
        st.loads.copy_from_slice(&sc.loads[..nb]);
        let p = &mut st.particles;
        std::mem::swap(&mut p.vel, &mut sc.vel_new);
        // The pressure kept is the one the corrector applied; with the increment its
        // α part, which only displaces the particles, is kept apart.
        p.p.copy_from_slice(pr);
        if self.params.scheme.incremental() {
            p.p_alpha.copy_from_slice(&sc.x_alpha);
        }
        let vel = &p.vel;
        let kind = &p.kind;
        let disp = &sc.disp_alpha;
        let shift = &sc.guard_shift;
        p.pos.par_iter_mut().enumerate().for_each(|(i, x)| {
            if kind[i] == Kind::Fluid {
                *x += dt * vel[i];
                if with_disp {
                    *x += disp[i];
                }
                if guard {
                    *x += shift[i];
                }
            }
        });
        let vel = &p.vel;
        let kind = &p.kind;
        st.time += dt;
        st.step += 1;
        let vmax = vel
            .iter()
            .zip(kind)
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(u, _)| u.norm())
            .fold(0.0, f64::max);
        Ok(vmax)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Aabb, CgParams, Preconditioner, Scheme};
    use crate::particles::NO_BODY;

    /// A 2D tank (0.4 m × 0.3 m, 4 dummy layers) holding 0.2 m of water at d0 = 0.02 m;
    /// fluid positions displaced by up to `jitter`·d0 (deterministic).
    fn tank(jitter: f64) -> Solver<2> {
        let d0 = 0.02;
        let mut p = Particles::<2>::default();
        let mut push = |x: f64, y: f64, kind: Kind| {
            p.pos.push(SVector::<f64, 2>::new(x, y));
            p.vel.push(SVector::zeros());
            p.rho.push(1000.0);
            p.p.push(0.0);
            p.p_alpha.push(0.0);
            p.kind.push(kind);
            p.body.push(if kind == Kind::Wall { 0 } else { NO_BODY });
            p.id.push(p.id.len() as u32);
            p.free_surface.push(false);
            p.rho_ref.push(1000.0);
        };
        for i in -4..24i32 {
            for j in -4..15i32 {
                let (x, y) = ((i as f64 + 0.5) * d0, (j as f64 + 0.5) * d0);
                if (0..20).contains(&i) && j >= 0 {
                    if j < 10 {
                        let h = ((i * 7919 + j * 104729) % 1000) as f64 / 1000.0;
                        let k = ((i * 104729 + j * 7919) % 997) as f64 / 997.0;
                        push(
                            x + jitter * d0 * (h - 0.5),
                            y + jitter * d0 * (k - 0.5),
                            Kind::Fluid,
                        );
                    }
                } else {
                    push(x, y, Kind::Wall);
                }
            }
        }
        let params = Params {
            d0,
            h: 1.3 * d0,
            rho0: 1000.0,
            nu: 1e-6,
            gravity: SVector::<f64, 2>::new(0.0, -9.81),
            alpha: 0.0,
            surface_threshold: 28,
            surface_criterion: SurfaceCriterion::Density { ratio: 0.95 },
            scheme: Scheme::Isph { memory_fade: 0.1 },
            time_stepping: TimeStepping::Fixed { dt: 1e-4 },
            cg: CgParams {
                tolerance: 1e-9,
                alpha_tolerance: 1e-9,
                divergence_error: 0.0,
                max_iterations: 1000,
                preconditioner: Preconditioner::Jacobi,
            },
            sps: None,
            eta2_over_h2: 0.01,
            domain: Aabb {
                min: SVector::<f64, 2>::new(-0.1, -0.1),
                max: SVector::<f64, 2>::new(0.5, 0.5),
            },
            limits: crate::Limits::NONE,
        };
        Solver::new(params, p).unwrap()
    }

    /// The pressure probe's MLS fit is exact for a linear field at a wall (the floor of
    /// a hydrostatic tank) and never reads below the smallest value it fits: a field
    /// that rises away from the left wall from clamped zeros next to it extrapolates to
    /// a negative value at the wall (−31 Pa here without the limit), and the probe then
    /// takes the Shepard mean.
    #[test]
    fn pressure_probe_is_exact_for_hydrostatics_and_never_below_its_inputs() {
        let mut s = tank(0.0);
        let (rho, g, depth) = (1000.0, 9.81, 0.2);
        {
            let p = &mut s.state.particles;
            for i in 0..p.len() {
                p.p[i] = if p.kind[i] == Kind::Fluid {
                    rho * g * (depth - p.pos[i][1])
                } else {
                    0.0
                };
            }
        }
        let floor = s.pressure_at(&SVector::<f64, 2>::new(0.2, 0.0));
        assert!(
            (floor - rho * g * depth).abs() < 1e-6 * rho * g * depth,
            "floor {floor}"
        );
        {
            let p = &mut s.state.particles;
            for i in 0..p.len() {
                p.p[i] = if p.kind[i] == Kind::Fluid {
                    let d = p.pos[i][0] - 0.03;
                    1e6 * d * d.abs()
                } else {
                    0.0
                };
            }
        }
        let wall = s.pressure_at(&SVector::<f64, 2>::new(0.0, 0.1));
        assert!(wall.is_finite() && wall >= 0.0, "left wall {wall}");
    }

    /// A free block of water (5 × 5 particles, no walls) that falls out of the bottom
    /// of the domain: the rows that leave are removed and counted, and the step at which
    /// the last row would leave is an error naming that, which changes nothing.
    /// The CFL rule takes the smallest of its limits: at rest the body-force limit
    /// 0.25 √(h/|g|) (Monaghan 1992) when Δt_max is larger, the Courant limit
    /// cfl·h/|u| when the fluid moves.
    #[test]
    fn cfl_step_takes_the_body_force_and_courant_limits() {
        let mut s = tank(0.0);
        let h = s.params.h;
        s.params.time_stepping = TimeStepping::Cfl {
            cfl: 0.25,
            dt_max: 1.0,
        };
        let body = 0.25 * (h / 9.81).sqrt();
        assert!((s.next_dt() - body).abs() < 1e-15, "{}", s.next_dt());
        let i = s
            .state
            .particles
            .kind
            .iter()
            .position(|k| *k == Kind::Fluid)
            .expect("fluid");
        s.state.particles.vel[i] = SVector::<f64, 2>::new(3.0, 0.0);
        let courant = 0.25 * h / 3.0;
        assert!(courant < body);
        assert!((s.next_dt() - courant).abs() < 1e-15, "{}", s.next_dt());
    }

    #[test]
    fn losing_all_the_fluid_is_an_error_that_keeps_the_last_state() {
        let d0 = 0.02;
        let mut p = Particles::<2>::default();
        for i in 0..5 {
            for j in 0..5 {
                p.pos.push(SVector::<f64, 2>::new(
                    0.1 + i as f64 * d0,
                    0.02 + j as f64 * d0,
                ));
                p.vel.push(SVector::zeros());
                p.rho.push(1000.0);
                p.p.push(0.0);
                p.p_alpha.push(0.0);
                p.kind.push(Kind::Fluid);
                p.body.push(NO_BODY);
                p.id.push(p.id.len() as u32);
                p.free_surface.push(false);
                p.rho_ref.push(1000.0);
            }
        }
        let mut params = tank(0.0).params().clone();
        params.scheme = Scheme::Asai2012;
        params.time_stepping = TimeStepping::Fixed { dt: 1e-3 };
        params.domain = Aabb {
            min: SVector::<f64, 2>::new(0.0, 0.0),
            max: SVector::<f64, 2>::new(0.3, 0.3),
        };
        let mut s = Solver::new(params, p).unwrap();
        let err = loop {
            match s.step(f64::INFINITY) {
                Ok(_) => assert!(s.time() < 1.0, "the block never left the domain"),
                Err(e) => break e,
            }
        };
        let (step, time) = (s.state().step, s.time());
        match &err {
            SolverError::FluidLost {
                step: es,
                remaining,
                lost,
                ..
            } => {
                assert_eq!(*es, step);
                // The block leaves row by row; the top row is the last.
                assert_eq!(*remaining, 5);
                assert_eq!(*lost, 20);
            }
            other => panic!("expected FluidLost, got {other}"),
        }
        assert!(err.to_string().contains("no fluid left"), "{err}");
        // Nothing was committed: the last state is intact and a retry fails the same way.
        assert_eq!(s.state().particles.len(), 5);
        assert_eq!(s.state().n_lost, 20);
        assert_eq!(s.step(f64::INFINITY).unwrap_err(), err);
        assert_eq!((s.state().step, s.time()), (step, time));
    }

    #[test]
    fn ghosts_fill_the_empty_lattice_sites_over_a_flat_surface() {
        let mut s = tank(0.0);
        s.build_air_ghosts();
        let air = &s.scratch.air;
        let p = &s.state.particles;
        // Support 3h = 3.9 d0: three layers of sites over the 20 columns.
        assert_eq!(air.len(), 60, "ghosts: {:?}", air.pos);
        for (g, y) in air.pos.iter().enumerate() {
            let k = ((y[1] - 0.2) / 0.02 - 0.5).round();
            assert!((y[1] - (0.2 + (k + 0.5) * 0.02)).abs() < 1e-12 && (0.0..3.0).contains(&k));
            // The parent is the top-row particle of the same column.
            let par = air.parent[g] as usize;
            assert!((p.pos[par][0] - y[0]).abs() < 1e-12 && (p.pos[par][1] - 0.19).abs() < 1e-12);
        }
    }

    /// Where the still surface meets a wall that stands above it, the surface normal is
    /// vertical: the dry dummies above the waterline do not tilt it.
    #[test]
    fn the_surface_normal_at_the_wall_is_vertical() {
        let mut s = tank(0.0);
        s.sort_and_search().unwrap();
        s.densities_and_flags();
        s.build_air_ghosts();
        let p = &s.state.particles;
        let air = &s.scratch.air;
        let mut checked = 0;
        for i in 0..p.len() {
            let (x, y) = (p.pos[i][0], p.pos[i][1]);
            if p.kind[i] == Kind::Fluid && (y - 0.19).abs() < 1e-9 && !(0.02..=0.38).contains(&x) {
                let nh = air.normal[i];
                assert!(
                    nh[0].abs() < 1e-9 && nh[1] > 1.0 - 1e-12,
                    "normal at x = {x}: {nh:?}"
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 2, "the two contact-line particles");
    }

    /// The corrector's gradient is the exact adjoint of the PPE's divergence with the
    /// ghosts: Σ_i V u_i·(G p)_i = −Σ_k V p_k (D u)_k for any u and any p ≥ 0 (the
    /// gradient takes no tension).
    #[test]
    fn ghost_gradient_is_the_adjoint_of_the_divergence() {
        {
            let mut s = tank(0.3);
            s.sort_and_search().unwrap();
            s.densities_and_flags();
            s.build_air_ghosts();
            assert!(!s.scratch.air.is_empty());
            let n = s.state.particles.len();
            let (dt, rho0, v) = (1e-4, 1000.0, s.params.volume());
            let noise = |i: usize, a: u64| {
                let x = (i as u64 + 1)
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(a);
                ((x >> 33) % 10_000) as f64 / 10_000.0 - 0.5
            };
            let kind = s.state.particles.kind.clone();
            s.scratch.u_star = (0..n)
                .map(|i| match kind[i] {
                    Kind::Fluid => SVector::<f64, 2>::new(noise(i, 1), noise(i, 2)),
                    Kind::Wall => SVector::zeros(),
                })
                .collect();
            s.scratch.nu_t = vec![0.0; n];
            // The incremental scheme's source is the divergence of u** (here u*).
            s.scratch.u_src = s.scratch.u_star.clone();
            s.find_air_owners();
            s.assemble(dt, 0.0);
            let sc = &mut s.scratch;
            sc.x = (0..n)
                .map(|i| {
                    if sc.active[i] {
                        1000.0 * (noise(i, 3) + 0.5)
                    } else {
                        0.0
                    }
                })
                .collect();
            let zeros = vec![SVector::<f64, 2>::zeros(); n];
            let mut vel_new = vec![SVector::<f64, 2>::zeros(); n];
            let mut gg = Vec::new();
            let p = &s.state.particles;
            let closure = SurfaceClosure {
                half_d0: 0.5 * s.params.d0,
                air: &sc.air,
            };
            Solver::<2>::adjoint_gradient_correct(
                v,
                dt / rho0,
                &sc.nl,
                p,
                &closure,
                &sc.x,
                &zeros,
                &mut gg,
                &mut vel_new,
            );
            // vel_new = −(Δt/ρ0) G p; rhs = −(ρ0/Δt) D u*.
            let (mut ug, mut pd, mut scale) = (0.0, 0.0, 0.0);
            for i in 0..n {
                if p.kind[i] == Kind::Fluid {
                    let gp = -(rho0 / dt) * vel_new[i];
                    ug += v * sc.u_star[i].dot(&gp);
                    scale += v * sc.u_star[i].norm() * gp.norm();
                }
                if sc.active[i] {
                    pd += v * sc.x[i] * (-(dt / rho0) * sc.rhs[i]);
                }
            }
            assert!(
                (ug + pd).abs() < 1e-12 * scale,
                "<u, Gp> = {ug:e}, -<p, Du> = {:e}",
                -pd
            );
        }
    }

    /// A lone drop (no particle and no ghost within 3h) is air with the air ghosts:
    /// the step solves (its empty PPE row used to stop the CG) and the drop falls
    /// freely with p = 0.
    #[test]
    fn a_lone_drop_with_air_ghosts_is_air() {
        {
            let mut s = tank(0.0);
            let p = &mut s.state.particles;
            p.push(SVector::<f64, 2>::new(0.2, 0.45), Kind::Fluid, NO_BODY);
            let last = p.len() - 1;
            let drop = p.id[last];
            p.rho_ref[last] = 1000.0;
            for _ in 0..3 {
                s.step(f64::INFINITY).expect("step with a lone drop");
            }
            let p = &s.state.particles;
            let k = (0..p.len()).find(|&i| p.id[i] == drop).expect("drop kept");
            assert_eq!(p.p[k], 0.0);
            let free_fall = -9.81 * 3e-4;
            assert!(
                (p.vel[k][1] - free_fall).abs() < 1e-9 && p.vel[k][0] == 0.0,
                "drop velocity {:?}",
                p.vel[k]
            );
        }
    }

    /// A drop 4.5 d0 over the water, beyond the kernel support of every particle but
    /// within that of the surface's ghosts, is spray with the air ghosts: p = 0 and
    /// free fall. As a PPE unknown its row coupled to the ghosts only and the α-term
    /// relaxed its whole density deficit (82 %) into suction.
    #[test]
    fn spray_with_air_ghosts_is_air() {
        let mut s = tank(0.0);
        assert!(s.params.scheme.air_ghosts());
        s.params.alpha = 0.15;
        let p = &mut s.state.particles;
        // The top row of the water is at y = 0.19 m (d0 = 0.02 m, 3h = 3.9 d0).
        p.push(
            SVector::<f64, 2>::new(0.2, 0.19 + 4.5 * 0.02),
            Kind::Fluid,
            NO_BODY,
        );
        let last = p.len() - 1;
        p.rho_ref[last] = 1000.0;
        let drop = p.id[last];
        for _ in 0..3 {
            s.step(f64::INFINITY).expect("step with spray");
        }
        let p = &s.state.particles;
        let k = (0..p.len()).find(|&i| p.id[i] == drop).expect("drop kept");
        assert!(
            s.scratch.air.r_start[k + 1] > s.scratch.air.r_start[k],
            "ghosts near the drop"
        );
        assert!(p.free_surface[k]);
        assert_eq!(p.p[k], 0.0);
        assert!(
            (p.vel[k][1] + 9.81 * 3e-4).abs() < 1e-9 && p.vel[k][0] == 0.0,
            "drop velocity {:?}",
            p.vel[k]
        );
    }

    /// From rest on the still lattice: with the shipped scheme's Neumann wall rows the
    /// hydrostatic pressure solves the rows and what is left sits in the top two rows,
    /// once the under-relaxed increment has built it (half per step; 12 steps); the
    /// paper's scheme, whose Morris rows couple the dummies to each other and whose
    /// gradient sees p = 0 at the surface, starts the bulk moving in its first step
    /// (ARCHITECTURE.md, "Wall rows").
    #[test]
    fn neumann_wall_rows_hold_the_hydrostatic_pressure() {
        let gdt = 9.81e-4;
        let after_steps = |scheme: Scheme, steps: usize| {
            let mut s = tank(0.0);
            s.params.scheme = scheme;
            for _ in 0..steps {
                s.step(f64::INFINITY).unwrap();
            }
            let p = &s.state.particles;
            let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid);
            let max = fluid.clone().map(|i| p.vel[i].norm()).fold(0.0, f64::max);
            // Mean vertical velocity below the top two rows (y < 0.16 m).
            let bulk: Vec<f64> = fluid
                .filter(|&i| p.pos[i].y < 0.16)
                .map(|i| p.vel[i].y)
                .collect();
            (
                max / gdt,
                bulk.iter().sum::<f64>() / bulk.len() as f64 / gdt,
            )
        };
        let (paper_max, paper_bulk) = after_steps(Scheme::Asai2012, 1);
        let (isph_max, isph_bulk) = after_steps(Scheme::Isph { memory_fade: 0.1 }, 12);
        let msg = format!(
            "max |u| / bulk mean u_y in g dt: Asai 2012 {paper_max:.3} / {paper_bulk:+.4}, \
             shipped {isph_max:.3} / {isph_bulk:+.4}"
        );
        eprintln!("{msg}");
        assert!(paper_bulk.abs() > 0.05 || paper_max > 0.4, "{msg}");
        // The under-relaxed build-up leaves the top rows moving (measured 0.240 g dt
        // after 12 steps, 0.070 after one full update) and the bulk still (+0.015).
        assert!(isph_bulk.abs() < 0.02 && isph_max < 0.3, "{msg}");
    }
}
