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
    /// Fewer than `surface_threshold` neighbours within 3h (Asai 2012, Sec. 3.5).
    NeighbourCount,
    /// Kernel-summed density below `ratio` × the lattice density (as PySPH's SISPH and
    /// MPS number-density tests do); an extension, not the paper's criterion.
    Density {
        /// Density ratio threshold (dimensionless), e.g. 0.9.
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

/// The projection scheme (ARCHITECTURE.md, "The scheme").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// The shipped scheme: the α-relaxed PPE of Asai et al. (2012, Eq. (3.9)) with
    /// - air ghosts over the free surface and the adjoint pressure gradient
    ///   (`crate::ghosts`; ARCHITECTURE.md, "Air ghosts");
    /// - Neumann wall rows: a dummy's row couples to the fluid only and the
    ///   fluid–dummy coefficients are halved in both rows, so that with zero-velocity
    ///   dummies the row is a discrete Neumann condition,
    ///   p_d − p_f = (ρ0/Δt)(u*_f − u_d)·(x_d − x_f) in the mean, and the hydrostatic
    ///   pressure solves every row of the still lattice (ARCHITECTURE.md, "Wall rows");
    /// - the incremental pressure correction (Goda 1979; van Kan 1986): the predictor
    ///   carries the last step's pressure gradient and the PPE solves for the
    ///   increment, so that a pressure balancing the forces exactly is the scheme's
    ///   fixed point; the α part only displaces the particles (ARCHITECTURE.md,
    ///   "Incremental pressure correction");
    /// - the wall guard (`WALL_GUARD_DISTANCE`): no particle ends a step within a
    ///   quarter spacing of a wall's surface line; the guard shifts the position and
    ///   leaves the velocity to the next projection.
    Isph {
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
    /// The paper's scheme (Asai et al. 2012), for reproducing it: dummies coupled to
    /// every neighbour in the Morris Laplacian, the paper's gradient forms
    /// (Eqs. (2.14)/(2.15)) with p = 0 at the free surface, the pressure projection.
    Asai2012,
}

impl Scheme {
    /// Air ghosts and the adjoint gradient (`Isph`).
    pub fn air_ghosts(&self) -> bool {
        matches!(self, Scheme::Isph { .. })
    }
    /// The incremental pressure correction (`Isph`).
    pub fn incremental(&self) -> bool {
        matches!(self, Scheme::Isph { .. })
    }
    /// The Neumann wall rows (`Isph`); otherwise the paper's coupled rows.
    pub fn neumann_walls(&self) -> bool {
        matches!(self, Scheme::Isph { .. })
    }
    /// The wall guard (`Isph`).
    pub fn wall_guard(&self) -> bool {
        matches!(self, Scheme::Isph { .. })
    }
    /// The memory fade τ_f (s); 0 for the paper's scheme, which has no memory.
    pub fn memory_fade(&self) -> f64 {
        match self {
            Scheme::Isph { memory_fade } => *memory_fade,
            Scheme::Asai2012 => 0.0,
        }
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
    /// Free-surface neighbour-count threshold: a fluid particle with fewer neighbours
    /// (self included) within 3h is a surface particle, p = 0 (Asai 2012, Sec. 3.5).
    pub surface_threshold: u32,
    /// Which free-surface test is used.
    pub surface_criterion: SurfaceCriterion,
    /// The projection scheme.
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

    /// Check the parameters for values that cannot be simulated.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |v: f64, name: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be positive and finite, got {v}"))
            }
        };
        pos(self.d0, "d0")?;
        pos(self.h, "h")?;
        pos(self.rho0, "rho0")?;
        pos(self.cg.tolerance, "cg tolerance")?;
        pos(self.cg.alpha_tolerance, "cg alpha_tolerance")?;
        if !(self.cg.divergence_error.is_finite() && self.cg.divergence_error >= 0.0) {
            return Err(format!(
                "cg divergence_error must be finite and ≥ 0, got {}",
                self.cg.divergence_error
            ));
        }
        pos(self.time_stepping.dt_ref(), "dt")?;
        if !(self.nu.is_finite() && self.nu >= 0.0) {
            return Err(format!("nu must be non-negative, got {}", self.nu));
        }
        if !(self.alpha.is_finite() && self.alpha >= 0.0) {
            return Err(format!("alpha must be non-negative, got {}", self.alpha));
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return Err("gravity must be finite".into());
        }
        if let TimeStepping::Cfl { cfl, .. } = self.time_stepping {
            pos(cfl, "cfl")?;
        }
        if let Some(s) = self.sps {
            pos(s.cs, "smagorinsky cs")?;
            pos(s.delta, "smagorinsky delta")?;
        }
        let fade = self.scheme.memory_fade();
        if !(fade.is_finite() && fade >= 0.0) {
            return Err(format!(
                "the incremental memory fade time must be finite and non-negative, got {fade}"
            ));
        }
        for (v, name) in [
            (self.limits.max_speed, "limits max_speed"),
            (self.limits.energy_factor, "limits energy_factor"),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(format!("{name} must be positive (or infinite), got {v}"));
            }
        }
        if self.cg.max_iterations == 0 {
            return Err("cg max_iterations must be at least 1".into());
        }
        Ok(())
    }
}
