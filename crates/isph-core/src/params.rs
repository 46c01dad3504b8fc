//! Typed numerical and physical parameters of a run. The solver never sees a string key.

use nalgebra::SVector;

/// An axis-aligned box, `min ≤ x ≤ max` componentwise (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb<const D: usize> {
    /// Lower corner (m).
    pub min: SVector<f64, D>,
    /// Upper corner (m).
    pub max: SVector<f64, D>,
}

impl<const D: usize> Aabb<D> {
    /// Whether `x` lies inside the box (boundary included).
    pub fn contains(&self, x: &SVector<f64, D>) -> bool {
        (0..D).all(|k| x[k] >= self.min[k] && x[k] <= self.max[k])
    }
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStepping {
    /// A constant Δt (s), as in the paper (Asai 2012, Sec. 4; spec §6).
    Fixed {
        /// Δt (s).
        dt: f64,
    },
    /// Δt = min(dt_max, cfl·h/|u|max, 0.125 h²/ν_e,max, 0.25 √(h/|g|)): the Courant,
    /// viscous and body-force limits. The relaxation coefficient α is
    /// rescaled by (Δt/dt_max)² so that α/Δt² — what enters the PPE — stays the same
    /// (spec §4.4).
    Cfl {
        /// Courant number on the smoothing length.
        cfl: f64,
        /// Upper bound on Δt (s); also the Δt that α was calibrated for.
        dt_max: f64,
    },
}

impl TimeStepping {
    /// The reference Δt (s): the fixed step, or the CFL bound.
    pub fn dt_ref(&self) -> f64 {
        match *self {
            TimeStepping::Fixed { dt } => dt,
            TimeStepping::Cfl { dt_max, .. } => dt_max,
        }
    }
}

/// How free-surface particles are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceCriterion {
    /// Fewer than `threshold` neighbours (self included) within 3h (Asai 2012,
    /// Sec. 3.5).
    NeighbourCount {
        /// Neighbour-count threshold (count, ≥ 1).
        threshold: u32,
    },
    /// Kernel-summed density below `ratio` × the lattice density (as PySPH's SISPH and
    /// MPS number-density tests do); an extension, not the paper's criterion.
    Density {
        /// Density ratio threshold (dimensionless, in (0, 1)), e.g. 0.9.
        ratio: f64,
    },
}

/// Static Smagorinsky sub-particle-scale model (Asai 2012, Sec. 2.5; spec §7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smagorinsky {
    /// Smagorinsky constant C_s (dimensionless).
    pub cs: f64,
    /// Filter width Δ (m).
    pub delta: f64,
}

/// Preconditioner of the PPE's conjugate gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preconditioner {
    /// Diagonal scaling (Asai 2012, Sec. 3.6): the paper's choice.
    #[default]
    Jacobi,
    /// Geometric-aggregation AMG V-cycle (`crate::amg`): an extension.
    Amg,
}

/// Preconditioned conjugate gradient settings (Asai 2012, Sec. 3.6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgParams {
    /// Relative tolerance on ‖r‖₂/‖b‖₂.
    pub tolerance: f64,
    /// Relative tolerance of the shipped scheme's α part (its density relaxation),
    /// ‖r‖₂/‖b‖₂: the part relaxes the fraction α of the density error per step, and a
    /// relative residual ε leaves ε of that fraction.
    pub alpha_tolerance: f64,
    /// The divergence error a solve may leave, RMS of r Δt/ρ0 over the unknowns
    /// (1/s; 0: the relative tolerance alone).
    pub divergence_error: f64,
    /// Iteration cap; reaching it is an error.
    pub max_iterations: usize,
    /// Preconditioner.
    pub preconditioner: Preconditioner,
}

/// How the PPE's pressure enters the step (ARCHITECTURE.md, "The scheme").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// The pressure projection of Asai et al. (2012, Eqs. (3.4)–(3.9)): each step's PPE
    /// solves the whole pressure, which corrects u* and moves the particles.
    Pressure,
    /// The incremental pressure correction (Goda 1979; van Kan 1986): the predictor
    /// carries the last step's pressure gradient and the PPE solves for the increment,
    /// so that a pressure balancing the forces exactly is the scheme's fixed point; the
    /// α part is solved apart and only displaces the particles (ARCHITECTURE.md,
    /// "Incremental pressure correction").
    Incremental {
        /// The fade of the pressure memory τ_f (s, ≥ 0): each step the memory p^n is
        /// scaled by exp(−τ_f S̄), S̄ the fluid's mean strain rate (1/s; Violeau &
        /// Issa 2007). Still water (S̄ → 0) keeps its whole memory and its fixed
        /// point; a violent flow forgets it within steps, which stops the memory from
        /// carrying pressure modes that the increment cannot correct. The fade is per
        /// step, whatever Δt: what it forgets the next PPE puts back with the Morris
        /// Laplacian's error, and a fade per unit time made that loop grow at large
        /// Δt. 0 keeps the whole memory.
        memory_fade: f64,
    },
}

/// How the free surface closes the PPE and the pressure gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SurfaceModel {
    /// The paper's: p = 0 on the particles the surface criterion flags, and the
    /// gradient forms of Asai 2012, Eqs. (2.14)/(2.15).
    Dirichlet,
    /// Air ghosts over the free surface with p = 0 on the surface line half a spacing
    /// outside it, and the adjoint pressure gradient (`crate::ghosts`;
    /// ARCHITECTURE.md, "Air ghosts"). Surface fluid is a PPE unknown.
    AirGhosts,
}

/// The PPE rows of the dummy wall particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallRows {
    /// The paper's: dummies coupled to every neighbour in the Morris Laplacian.
    Coupled,
    /// A dummy's row couples to the fluid only and the fluid–dummy coefficients are
    /// halved in both rows, so that with zero-velocity dummies the row is a discrete
    /// Neumann condition, p_d − p_f = (ρ0/Δt)(u*_f − u_d)·(x_d − x_f) in the mean, and
    /// the hydrostatic pressure solves every row of the still lattice
    /// (ARCHITECTURE.md, "Wall rows").
    Neumann,
}

/// Whether particles are kept off the walls' surface lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallGuard {
    /// None (the paper's).
    Off,
    /// No fluid particle ends a step within a quarter spacing of a wall's surface line
    /// (`crate::solver::WALL_GUARD_DISTANCE`): the guard shifts the position and leaves
    /// the velocity to the next projection.
    QuarterSpacing,
}

/// The scheme: one choice per part of the step, each phase matching on its own. Every
/// combination runs; the two the project validates are [`Scheme::isph`] (the shipped
/// one) and [`Scheme::ASAI_2012`] (the paper's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scheme {
    /// How the pressure enters the step.
    pub projection: Projection,
    /// How the free surface closes the PPE and the gradient.
    pub surface: SurfaceModel,
    /// The dummies' PPE rows.
    pub wall_rows: WallRows,
    /// The wall guard.
    pub wall_guard: WallGuard,
}

impl Scheme {
    /// The paper's scheme (Asai et al. 2012), for reproducing it: the pressure
    /// projection, p = 0 at the flagged surface with the paper's gradient forms, coupled
    /// wall rows, no guard.
    pub const ASAI_2012: Self = Self {
        projection: Projection::Pressure,
        surface: SurfaceModel::Dirichlet,
        wall_rows: WallRows::Coupled,
        wall_guard: WallGuard::Off,
    };

    /// The shipped scheme: the α-relaxed PPE of Asai et al. (2012, Eq. (3.9)) with the
    /// incremental pressure correction fading its memory by `memory_fade` (s), air
    /// ghosts, Neumann wall rows and the wall guard.
    pub const fn isph(memory_fade: f64) -> Self {
        Self {
            projection: Projection::Incremental { memory_fade },
            surface: SurfaceModel::AirGhosts,
            wall_rows: WallRows::Neumann,
            wall_guard: WallGuard::QuarterSpacing,
        }
    }

    /// Whether the PPE solves an increment on the last pressure.
    pub fn incremental(&self) -> bool {
        matches!(self.projection, Projection::Incremental { .. })
    }

    /// Whether the free surface is closed by air ghosts.
    pub fn air_ghosts(&self) -> bool {
        self.surface == SurfaceModel::AirGhosts
    }
}

/// All parameters of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Params<const D: usize> {
    /// Initial particle spacing d0 (m).
    pub d0: f64,
    /// Smoothing length h (m); support radius is 3h.
    pub h: f64,
    /// Physical fluid density ρ0 (kg/m³); the particle mass is ρ0·d0^D.
    pub rho0: f64,
    /// Kinematic viscosity ν (m²/s).
    pub nu: f64,
    /// Gravitational acceleration (m/s²).
    pub gravity: SVector<f64, D>,
    /// Density-invariance relaxation coefficient α of the stabilized PPE; 0 is the
    /// original divergence-free ISPH (Asai 2012, Eq. (3.9)).
    pub alpha: f64,
    /// Which fluid particles are on the free surface.
    pub surface_criterion: SurfaceCriterion,
    /// The scheme: projection, surface model, wall rows, wall guard.
    pub scheme: Scheme,
    /// Time step selection.
    pub time_stepping: TimeStepping,
    /// Linear solver settings.
    pub cg: CgParams,
    /// Eddy viscosity; `None` is laminar.
    pub sps: Option<Smagorinsky>,
    /// Morris regularisation η² as a fraction of h² (0.01 in Morris et al. 1997).
    pub eta2_over_h2: f64,
    /// The computational domain; a particle leaving it is an error.
    pub domain: Aabb<D>,
    /// Past these a step is a blow-up, refused with `SolverError::Unphysical`.
    pub limits: Limits,
}

/// The bounds past which a step is taken as a blow-up (`SolverError::Unphysical`):
/// the step is refused and the state stays that of the step before. Either may be
/// `f64::INFINITY` (no check).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest fluid particle speed (m/s).
    pub max_speed: f64,
    /// Largest fluid kinetic energy as a multiple of the energy the fluid can have:
    /// its kinetic energy at the start, plus its potential energy at the start above
    /// the lowest particle (the tank's bottom dummy layer) less d0 (all of it at that
    /// level), plus the work the moving walls have done on it (dimensionless). Energy conservation
    /// allows at most 1; a flow that never releases its potential energy stays far
    /// below.
    pub energy_factor: f64,
}

impl Limits {
    /// No checks.
    pub const NONE: Self = Self {
        max_speed: f64::INFINITY,
        energy_factor: f64::INFINITY,
    };
}

impl<const D: usize> Params<D> {
    /// Particle mass m = ρ0·d0^D (kg, or kg/m in 2D).
    pub fn mass(&self) -> f64 {
        self.rho0 * self.d0.powi(D as i32)
    }
    /// Particle volume V = m/ρ0 = d0^D.
    pub fn volume(&self) -> f64 {
        self.d0.powi(D as i32)
    }

    /// Check every parameter's range: the one place these rules are written (a case
    /// file's loader maps [`InvalidParam::param`] to its key).
    pub fn validate(&self) -> Result<(), InvalidParam> {
        let bad = |param: Param, message: String| Err(InvalidParam { param, message });
        let positive = |param: Param, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(param, format!("must be positive and finite, got {v}"))
            }
        };
        let non_negative = |param: Param, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                bad(param, format!("must be finite and non-negative, got {v}"))
            }
        };
        let fraction = |param: Param, v: f64| {
            if v > 0.0 && v < 1.0 {
                Ok(())
            } else {
                bad(param, format!("must lie in (0, 1), got {v}"))
            }
        };
        positive(Param::D0, self.d0)?;
        positive(Param::H, self.h)?;
        positive(Param::Rho0, self.rho0)?;
        non_negative(Param::Nu, self.nu)?;
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return bad(Param::Gravity, "components must be finite".into());
        }
        non_negative(Param::Alpha, self.alpha)?;
        fraction(Param::Tolerance, self.cg.tolerance)?;
        fraction(Param::AlphaTolerance, self.cg.alpha_tolerance)?;
        non_negative(Param::DivergenceError, self.cg.divergence_error)?;
        if self.cg.max_iterations == 0 {
            return bad(Param::MaxIterations, "must be at least 1".into());
        }
        positive(Param::Dt, self.time_stepping.dt_ref())?;
        if let TimeStepping::Cfl { cfl, .. } = self.time_stepping {
            if !(cfl > 0.0 && cfl <= MAX_CFL) {
                return bad(Param::Cfl, format!("must lie in (0, {MAX_CFL}], got {cfl}"));
            }
        }
        if let Some(s) = self.sps {
            positive(Param::SmagorinskyCs, s.cs)?;
            positive(Param::SmagorinskyDelta, s.delta)?;
        }
        if let Projection::Incremental { memory_fade } = self.scheme.projection {
            non_negative(Param::MemoryFade, memory_fade)?;
        }
        match self.surface_criterion {
            SurfaceCriterion::NeighbourCount { threshold: 0 } => {
                return bad(Param::SurfaceThreshold, "must be at least 1".into());
            }
            SurfaceCriterion::Density { ratio } => fraction(Param::SurfaceDensityRatio, ratio)?,
            SurfaceCriterion::NeighbourCount { .. } => {}
        }
        positive(Param::Eta2OverH2, self.eta2_over_h2)?;
        for (v, param) in [
            (self.limits.max_speed, Param::MaxSpeed),
            (self.limits.energy_factor, Param::EnergyFactor),
        ] {
            if v.is_nan() || v <= 0.0 {
                return bad(param, format!("must be positive (or inf), got {v}"));
            }
        }
        Ok(())
    }
}

/// The largest Courant number on h of CFL steps: the wall guard keeps every particle
/// out of the walls up to it (tests/tests/validation.rs).
pub const MAX_CFL: f64 = 0.5;

/// A parameter of [`Params`], as named by [`InvalidParam`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// [`Params::d0`].
    D0,
    /// [`Params::h`].
    H,
    /// [`Params::rho0`].
    Rho0,
    /// [`Params::nu`].
    Nu,
    /// [`Params::gravity`].
    Gravity,
    /// [`Params::alpha`].
    Alpha,
    /// [`CgParams::tolerance`].
    Tolerance,
    /// [`CgParams::alpha_tolerance`].
    AlphaTolerance,
    /// [`CgParams::divergence_error`].
    DivergenceError,
    /// [`CgParams::max_iterations`].
    MaxIterations,
    /// The step of [`TimeStepping`] (fixed Δt or the CFL bound).
    Dt,
    /// The Courant number of [`TimeStepping::Cfl`].
    Cfl,
    /// [`Smagorinsky::cs`].
    SmagorinskyCs,
    /// [`Smagorinsky::delta`].
    SmagorinskyDelta,
    /// The memory fade of [`Projection::Incremental`].
    MemoryFade,
    /// The threshold of [`SurfaceCriterion::NeighbourCount`].
    SurfaceThreshold,
    /// The ratio of [`SurfaceCriterion::Density`].
    SurfaceDensityRatio,
    /// [`Params::eta2_over_h2`].
    Eta2OverH2,
    /// [`Limits::max_speed`].
    MaxSpeed,
    /// [`Limits::energy_factor`].
    EnergyFactor,
}

/// A parameter out of its range: which, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {param:?} {message}")]
pub struct InvalidParam {
    /// The parameter.
    pub param: Param,
    /// What is wrong with its value.
    pub message: String,
}
