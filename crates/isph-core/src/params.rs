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

/// Fickian particle shifting (Xu, Stansby & Laurence 2009; Lind et al. 2012): after
/// each step a fluid particle moves by δr = −A h |u_i| Δt ∇C_i (Skillen et al. 2013;
/// capped at 0.1 d0), tangential only in the free-surface region, and its velocity is
/// corrected by δr·∇u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shifting {
    /// Dimensionless coefficient A of the diffusion coefficient A h |u| Δt.
    pub coefficient: f64,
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
    /// Iteration cap; reaching it is an error.
    pub max_iterations: usize,
    /// Preconditioner.
    pub preconditioner: Preconditioner,
}

/// How the dummy wall particles' rows enter the Morris Laplacian (Asai 2012,
/// Eq. (2.21)) of the PPE (ARCHITECTURE.md, "Wall rows").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WallRows {
    /// The paper's: a dummy is a PPE unknown coupled to every neighbour, fluid and
    /// dummy alike.
    #[default]
    Morris,
    /// A dummy's row couples to fluid (and air ghosts) only, and the fluid–dummy
    /// coefficients are halved in both rows: with zero-velocity dummies in the
    /// difference divergence, the dummy row is then a discrete Neumann condition,
    /// p_d − p_f = (ρ0/Δt)(u*_f − u_d)·(x_d − x_f) in the mean, and the hydrostatic
    /// pressure solves every row of the still lattice (the paper's rows leave the
    /// fluid's pressure gradient about 10 % short: part of the wall flux leaks along
    /// the dummy layers to the air above the waterline).
    Neumann,
}

/// The pressure that the air ghosts and the dry dummies above the waterline carry in
/// the corrector's gradient, and with it the velocity they carry in the PPE's
/// divergence (its adjoint, so that G = −Dᵀ still holds; ARCHITECTURE.md, "Linear
/// ghost pressure").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GhostPressure {
    /// p = 0; a ghost carries its parent's velocity (and its share of the gradient
    /// goes to the parent).
    #[default]
    Zero,
    /// The linear continuation through p = 0 at the surface, d0/2 outside the surface
    /// particles, along the pair's line (the ghost-fluid extrapolation the Morris
    /// Laplacian already uses): seen from particle i, p_g = −p_i (1 − θ)/θ, and in the
    /// divergence u_g = u_i (1 − θ)/θ. Then the hydrostatic pressure balances gravity
    /// in the surface rows too, and with the exact projection the still lattice is the
    /// scheme's equilibrium.
    Linear,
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
    /// Air ghosts over the free surface with the adjoint pressure gradient
    /// (`crate::ghosts`; ARCHITECTURE.md, "Air ghosts"); `false` is the paper's
    /// gradient forms (Asai 2012, Eqs. (2.14)/(2.15)).
    pub air_ghosts: bool,
    /// The exact projection (`Some(ε)`, needs `air_ghosts`): the PPE operator is
    /// −D G + ε L, the divergence of the corrector's own gradient (matrix-free) plus ε
    /// times the Morris Laplacian L (Asai 2012, Eq. (2.21)) as a regulariser of the
    /// dummy pressures that G does not see (ARCHITECTURE.md, "Exact projection").
    /// `None` is the Morris Laplacian (the paper's).
    pub exact_projection: Option<f64>,
    /// The incremental pressure correction (Goda 1979; van Kan 1986; needs
    /// `air_ghosts`, not with `exact_projection`): the predictor's velocity carries the
    /// last step's pressure gradient and the PPE solves for the pressure increment, so
    /// the scheme's fixed point is a pressure whose corrector gradient balances the
    /// forces exactly (ARCHITECTURE.md, "Incremental pressure correction"). `false` is
    /// the paper's pressure (non-incremental) projection.
    pub incremental: bool,
    /// The fade of the incremental correction's pressure memory τ_f (s, ≥ 0): each
    /// step the memory p^n is scaled by exp(−τ_f S̄), S̄ the mean strain rate of the
    /// fluid (1/s; Violeau & Issa 2007). Still water (S̄ → 0) keeps its whole memory
    /// and its fixed point; a violent flow forgets it within steps, which stops the
    /// memory from carrying pressure modes that the increment cannot correct
    /// (ARCHITECTURE.md, "Incremental pressure correction"). The fade is per step,
    /// whatever Δt: what it forgets the next PPE puts back with the Morris Laplacian's
    /// error, and a fade per unit time (τ_f ∝ Δt) made that loop grow at large Δt.
    /// 0 keeps the whole memory. Only used with `incremental`.
    pub incremental_fade: f64,
    /// How the dummy wall particles' rows enter the Morris Laplacian of the PPE.
    pub wall_rows: WallRows,
    /// The pressure of the air ghosts and the dry dummies in the gradient (with
    /// `air_ghosts`).
    pub ghost_pressure: GhostPressure,
    /// Time step selection.
    pub time_stepping: TimeStepping,
    /// Linear solver settings.
    pub cg: CgParams,
    /// Eddy viscosity; `None` is laminar.
    pub sps: Option<Smagorinsky>,
    /// Particle shifting; `None` is off (the paper's scheme).
    pub shifting: Option<Shifting>,
    /// Morris regularisation η² as a fraction of h² (0.01 in Morris et al. 1997).
    pub eta2_over_h2: f64,
    /// The computational domain; a particle leaving it is an error.
    pub domain: Aabb<D>,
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
        if let Some(sh) = self.shifting {
            if !(sh.coefficient.is_finite() && sh.coefficient >= 0.0) {
                return Err(format!(
                    "shifting coefficient must be ≥ 0, got {}",
                    sh.coefficient
                ));
            }
        }
        if let Some(eps) = self.exact_projection {
            if !(eps.is_finite() && eps > 0.0) {
                return Err(format!(
                    "exact projection regularisation must be positive and finite, got {eps}"
                ));
            }
            if !self.air_ghosts {
                return Err(
                    "the exact projection needs the air ghosts (free_surface.air_ghosts = true)"
                        .into(),
                );
            }
        }
        if !(self.incremental_fade.is_finite() && self.incremental_fade >= 0.0) {
            return Err(format!(
                "the incremental memory fade time must be finite and non-negative, got {}",
                self.incremental_fade
            ));
        }
        if self.incremental {
            if !self.air_ghosts {
                return Err(
                    "the incremental pressure correction needs the air ghosts (free_surface.air_ghosts = true)"
                        .into(),
                );
            }
            if self.exact_projection.is_some() {
                return Err(
                    "the incremental pressure correction and the exact projection exclude each other"
                        .into(),
                );
            }
        }
        if self.cg.max_iterations == 0 {
            return Err("cg max_iterations must be at least 1".into());
        }
        Ok(())
    }
}
