//! The case-file schema. Every table rejects unknown keys; enums are chosen by name;
//! optional features are `Option`s (absent = off). Units are SI and given per field.

use crate::defaults;
use serde::{Deserialize, Serialize};

mod geometry;
mod plugins;
pub use geometry::*;
pub use plugins::*;

/// A whole case file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name, used in output metadata and default service names.
    pub name: String,
    /// Spatial dimension: 2 or 3. The vertical axis is the last one (y in 2D, z in 3D).
    pub dimension: u8,
    /// The projection scheme: `"isph"` (default, the project's: ARCHITECTURE.md, "The
    /// scheme") or `"asai2012"` (the paper's own, for reproducing Asai et al. 2012).
    #[serde(default)]
    pub scheme: SchemeKind,
    /// Physical constants.
    #[serde(default)]
    pub constants: Constants,
    /// Particle spacing, smoothing length and wall layers.
    pub particles: ParticleSettings,
    /// Pressure Poisson equation.
    #[serde(default)]
    pub ppe: Ppe,
    /// Free-surface detection.
    #[serde(default)]
    pub free_surface: FreeSurface,
    /// Eddy viscosity; absent = laminar.
    #[serde(default)]
    pub turbulence: Option<Turbulence>,
    /// Time stepping and end time.
    pub time: Time,
    /// The tank: an axis-aligned box of dummy-particle walls.
    pub tank: Tank,
    /// Water blocks (`[[water]]`), filled with fluid particles on the tank's lattice.
    #[serde(default)]
    pub water: Vec<BoxRegion>,
    /// Solid obstacles (`[[obstacles]]`), each a named body of dummy particles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Probes (`[[probes]]`).
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Outputs.
    #[serde(default)]
    pub output: Output,
    /// Plugins (`[[plugins]]`) run around each step, in order.
    #[serde(default)]
    pub plugins: Vec<PluginSpec>,
    /// Blow-up limits (`[limits]`); defaults when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsSpec>,
}

/// The bounds past which a step is a blow-up: the run stops with an error naming what
/// grew, keeping the last good state and every row written (docs/reliability.md).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Largest fluid speed (m/s; `inf` for no check). Default: 5 √(2 |g| L) with L the
    /// tank's largest extent, at least 10 m/s (five times the free-fall speed across
    /// the tank).
    pub max_speed: Option<f64>,
    /// Largest fluid kinetic energy as a multiple of what the fluid can have (its
    /// initial kinetic energy, its initial potential energy above the lowest particle,
    /// the tank's bottom dummy layer, less d0, and the walls' work on it)
    /// (dimensionless; `inf` for no check).
    /// Default 1.25.
    pub energy_factor: Option<f64>,
}

impl Case {
    /// `time.dt` or its scheme's default (s).
    pub fn dt(&self) -> f64 {
        self.time.dt.unwrap_or(self.scheme.defaults().dt)
    }
    /// `time.stepping` or its scheme's default.
    pub fn stepping(&self) -> Stepping {
        self.time
            .stepping
            .unwrap_or(self.scheme.defaults().stepping)
    }
    /// `time.grid` or `time.dt` (s).
    pub fn grid(&self) -> f64 {
        self.time.grid.unwrap_or_else(|| self.dt())
    }
    /// `time.cfl` or [`defaults::CFL`].
    pub fn cfl(&self) -> f64 {
        self.time.cfl.unwrap_or(defaults::CFL)
    }
    /// `ppe.tolerance` or its scheme's default.
    pub fn tolerance(&self) -> f64 {
        self.ppe
            .tolerance
            .unwrap_or(self.scheme.defaults().tolerance)
    }
    /// The tank's body names, in body order: the tank's name, or with `split_walls`
    /// `<name>.bottom`, `.left`, `.right`, in 3D `.front`, `.back`, and `.lid` with a lid.
    pub fn tank_body_names(&self) -> Vec<String> {
        let t = &self.tank;
        if !t.split_walls {
            return vec![t.name.clone()];
        }
        let mut walls = vec!["bottom", "left", "right"];
        if self.dimension == 3 {
            walls.extend(["front", "back"]);
        }
        if t.lid {
            walls.push("lid");
        }
        walls.iter().map(|w| format!("{}.{w}", t.name)).collect()
    }

    /// How far the tank's walls may travel from their initial place (m): `tank.travel`,
    /// or its default (see the key's documentation); 0 for a fixed tank. `table`: the
    /// motion's CSV table, whose largest values then set the default.
    pub fn tank_travel(&self, table: Option<&crate::MotionTable>) -> f64 {
        let t = &self.tank;
        if !t.movable && t.motion.is_none() {
            return 0.0;
        }
        if let Some(v) = t.travel {
            return v;
        }
        // The walls' largest distance from the reference point: a corner of the box
        // the wall layers fill.
        let pad = f64::from(self.particles.wall_layers) * self.particles.d0;
        let r0 = |k: usize| {
            t.reference
                .as_ref()
                .map_or(0.0, |r| r.get(k).copied().unwrap_or(0.0))
        };
        let radius = (0..t.min.len())
            .map(|k| {
                let a = (t.min[k] - pad - r0(k)).abs();
                let b = (t.max[k] + pad - r0(k)).abs();
                a.max(b).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        let extent = t
            .min
            .iter()
            .zip(&t.max)
            .map(|(a, b)| b - a)
            .fold(0.0, f64::max);
        match (&t.motion, table) {
            (Some(_), Some(tab)) => {
                let (tr, rot) = tab.amplitudes();
                tr + radius * rot
            }
            (Some(m), None) if m.csv.is_none() => {
                let amp = |s: &Option<Sine>| s.map_or(0.0, |s| s.amplitude.abs());
                amp(&m.surge)
                    + amp(&m.sway)
                    + amp(&m.heave)
                    + radius * (amp(&m.roll) + amp(&m.pitch) + amp(&m.yaw))
            }
            _ => 0.25 * extent,
        }
    }

    /// `free_surface.criterion` or its scheme's default.
    pub fn surface_test(&self) -> SurfaceTest {
        self.free_surface
            .criterion
            .unwrap_or(self.scheme.defaults().surface_test)
    }
}

/// Physical constants.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Constants {
    /// Fluid density ρ0 (kg/m³). Default 1000.
    #[serde(default = "defaults::rho0")]
    pub rho0: f64,
    /// Kinematic viscosity ν (m²/s). Default 1.0e-6 (water).
    #[serde(default = "defaults::nu")]
    pub nu: f64,
    /// Gravity vector (m/s²), one component per dimension. Default −9.81 along the last axis.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
}

impl Default for Constants {
    fn default() -> Self {
        Self {
            rho0: defaults::RHO0,
            nu: defaults::NU,
            gravity: None,
        }
    }
}

/// Particle settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSettings {
    /// Initial particle spacing d0 (m).
    pub d0: f64,
    /// Smoothing length over spacing, h/d0 (dimensionless). Default 1.3 (spec §5.1).
    #[serde(default = "defaults::h_over_d0")]
    pub h_over_d0: f64,
    /// Layers of dummy wall particles (count). Default 4 = ceil(3h/d0) for h = 1.3 d0.
    #[serde(default = "defaults::wall_layers")]
    pub wall_layers: u32,
}

/// PPE settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ppe {
    /// Density-invariance relaxation coefficient α (dimensionless), calibrated for
    /// `time.dt`; 0 is the original divergence-free ISPH. Default 0.
    #[serde(default)]
    pub alpha: f64,
    /// CG relative tolerance ‖r‖/‖b‖ (dimensionless). Default 1e-6 with
    /// `scheme = "isph"` (the increment's: its leftover enters the next step's
    /// source), 1e-9 with `scheme = "asai2012"` (the whole pressure each step: at 1e-6
    /// the paper's still tank reads p_bottom 3.3 % low). See [`Case::tolerance`].
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// With `scheme = "isph"`: the CG relative tolerance of the α part, the density
    /// relaxation solved apart each step (dimensionless). The part relaxes the
    /// fraction α of the density error per step; a relative residual ε leaves ε of
    /// that fraction; the looser of this and `tolerance` applies. Default 1e-3
    /// (docs/performance.md, "The α part's tolerance").
    #[serde(default = "defaults::alpha_tolerance")]
    pub alpha_tolerance: f64,
    /// The divergence error the PPE solve may leave (1/s, ≥ 0; 0: off): with
    /// `scheme = "isph"` each solve also stops once the RMS of its residual r over the
    /// unknowns, as the velocity divergence it leaves, r Δt/ρ0, is at most this (the
    /// increment's leftover enters the next step's source). The paper's scheme keeps
    /// the relative tolerance alone. Default 0: the rule is 2.7× faster over the
    /// standard case's first 0.1 s at 1e-4 but roughens the wall pressure
    /// (docs/performance.md, "The PPE's stopping rule").
    #[serde(default)]
    pub divergence_error: f64,
    /// CG iteration cap (count); reaching it stops the run with an error. Default 10000.
    #[serde(default = "defaults::max_iterations")]
    pub max_iterations: usize,
    /// CG preconditioner: `"jacobi"` (the paper's, default) or `"amg"` (geometric
    /// aggregation multigrid, an extension; same tolerance, fewer iterations).
    #[serde(default)]
    pub preconditioner: PreconditionerKind,
    /// With `scheme = "isph"`: the fade time τ_f of the pressure memory (s, ≥ 0).
    /// Each step the last pressure is scaled by exp(−τ_f S̄), S̄ the fluid's mean
    /// strain rate (1/s): still water keeps its whole memory, a violent flow forgets
    /// it within steps. Per step, whatever Δt. Absent: 0.1 s ([`defaults::MEMORY_FADE`]);
    /// 0 keeps the whole memory.
    #[serde(default)]
    pub memory_fade: Option<f64>,
}

/// The projection scheme, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SchemeKind {
    /// The project's scheme: the α-relaxed PPE with air ghosts, Neumann wall rows,
    /// the incremental pressure correction and the wall guard; CFL steps by default.
    #[default]
    Isph,
    /// The paper's scheme (Asai et al. 2012): coupled wall rows, the paper's gradient
    /// forms, the pressure projection; fixed steps by default.
    Asai2012,
}

/// The CG preconditioner, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PreconditionerKind {
    /// Diagonal scaling (Asai 2012, Sec. 3.6).
    #[default]
    Jacobi,
    /// Geometric-aggregation AMG V-cycle.
    Amg,
}

impl Default for Ppe {
    fn default() -> Self {
        Self {
            alpha: 0.0,
            tolerance: None,
            alpha_tolerance: defaults::ALPHA_TOLERANCE,
            divergence_error: 0.0,
            max_iterations: defaults::MAX_ITERATIONS,
            preconditioner: PreconditionerKind::Jacobi,
            memory_fade: None,
        }
    }
}

/// Free-surface test by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceTest {
    /// Neighbour count below `threshold` (the paper's test).
    NeighbourCount,
    /// Kernel-summed density below `density_ratio` × the lattice density.
    Density,
}

/// Free-surface detection.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSurface {
    /// The test: `"density"` (the default with `scheme = "isph"`) or
    /// `"neighbour_count"` (the paper's, the default with `scheme = "asai2012"`).
    #[serde(default)]
    pub criterion: Option<SurfaceTest>,
    /// Neighbour-count threshold, self included (count). Default 28 in 2D, 190 in 3D.
    #[serde(default)]
    pub threshold: Option<u32>,
    /// Density ratio of the `"density"` test (dimensionless). Default 0.95.
    #[serde(default)]
    pub density_ratio: Option<f64>,
}

/// Turbulence model by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TurbulenceModel {
    /// Static Smagorinsky eddy viscosity ν_T = (C_s Δ)²|S|.
    Smagorinsky,
}

/// Eddy-viscosity settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Turbulence {
    /// The model (`"smagorinsky"`).
    pub model: TurbulenceModel,
    /// Smagorinsky constant C_s (dimensionless). Default 0.17 (Lilly).
    #[serde(default = "defaults::smagorinsky_cs")]
    pub cs: f64,
    /// Filter width over smoothing length, Δ/h (dimensionless). Default 1.
    #[serde(default = "defaults::delta_over_h")]
    pub delta_over_h: f64,
}

/// Time stepping.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// End time (s).
    pub end: f64,
    /// Time step Δt (s): with `"cfl"` stepping the largest step and the one `ppe.alpha`
    /// is calibrated for (α is rescaled by (Δt/dt)² at smaller steps); with `"fixed"`
    /// the step. Default 1e-3 with `scheme = "isph"`, 1e-4 with `"asai2012"`.
    #[serde(default)]
    pub dt: Option<f64>,
    /// How Δt is chosen: `"cfl"` (the default with `scheme = "isph"`: the Courant,
    /// viscous and body-force limits, at most `dt`) or `"fixed"` (the default with
    /// `scheme = "asai2012"`).
    #[serde(default)]
    pub stepping: Option<Stepping>,
    /// Courant number on h (dimensionless, in (0, 0.5]) of `"cfl"` stepping:
    /// Δt ≤ cfl·h/|u|_max. Default 0.4.
    #[serde(default)]
    pub cfl: Option<f64>,
    /// Coupling grid G (s): the solver's sub-steps end on every multiple k·G, so any
    /// coupling sequence (C, FMU, iceoryx2, ROS 2, `isph run`) whose points lie on it
    /// gives the same results bit for bit, whatever its coupling step. Default
    /// `time.dt`; a coarser grid (e.g. the coupling step itself) saves the steps cut
    /// short at grid points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<f64>,
}

/// Time-step selection, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stepping {
    /// Δt = min(cfl·h/|u|_max, 0.125 h²/ν_max, 0.25 √(h/|g|), dt).
    Cfl,
    /// Δt = dt.
    Fixed,
}

/// The largest Courant number a case may set (`time.cfl`).
pub use isph_core::MAX_CFL;

/// A probe, chosen by `kind`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProbeSpec {
    /// Pressure at a point (Pa).
    Pressure {
        /// Probe name (CSV column).
        name: String,
        /// Point (m).
        position: Vec<f64>,
        /// A body the point is fixed to (e.g. the tank's name for a sensor on a moving
        /// tank's wall): the point moves with the body's pose. Absent: fixed in space.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moves_with: Option<String>,
    },
    /// Density of the particle nearest a point (kg/m³).
    Density {
        /// Probe name.
        name: String,
        /// Point (m).
        position: Vec<f64>,
        /// A body the point is fixed to (e.g. the tank's name for a sensor on a moving
        /// tank's wall): the point moves with the body's pose. Absent: fixed in space.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moves_with: Option<String>,
    },
    /// Water level above a base point along the vertical axis (m).
    Height {
        /// Probe name.
        name: String,
        /// Base point (m); the level is measured from its vertical coordinate.
        position: Vec<f64>,
        /// A body the point is fixed to (e.g. the tank's name for a sensor on a moving
        /// tank's wall): the point moves with the body's pose. Absent: fixed in space.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moves_with: Option<String>,
    },
    /// Surge front: the largest x of the fluid (m).
    Front {
        /// Probe name.
        name: String,
    },
}

impl ProbeSpec {
    /// The body the probe's point moves with, if any.
    pub fn moves_with(&self) -> Option<&str> {
        match self {
            ProbeSpec::Pressure { moves_with, .. }
            | ProbeSpec::Density { moves_with, .. }
            | ProbeSpec::Height { moves_with, .. } => moves_with.as_deref(),
            ProbeSpec::Front { .. } => None,
        }
    }
    /// The probe's name.
    pub fn name(&self) -> &str {
        match self {
            ProbeSpec::Pressure { name, .. }
            | ProbeSpec::Density { name, .. }
            | ProbeSpec::Height { name, .. }
            | ProbeSpec::Front { name } => name,
        }
    }
}

/// Particle-frame file format by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameFormat {
    /// VTK XML PolyData (`.vtp`) with a `.pvd` time collection, the arrays appended
    /// raw (binary; Float32 positions and fields), as ParaView's own writers do.
    #[default]
    Vtp,
    /// The same with ASCII arrays (Float64, about three times larger).
    VtpAscii,
}

/// Outputs.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Probe sampling interval (s). Default 0.01.
    #[serde(default = "defaults::probe_interval")]
    pub probe_interval: f64,
    /// Particle-frame interval (s); absent = no frames.
    #[serde(default)]
    pub frame_interval: Option<f64>,
    /// Particle-frame format: `"vtp"` (binary, default) or `"vtp_ascii"`.
    #[serde(default)]
    pub frame_format: FrameFormat,
}

impl Default for Output {
    fn default() -> Self {
        Self {
            probe_interval: defaults::PROBE_INTERVAL,
            frame_interval: None,
            frame_format: FrameFormat::Vtp,
        }
    }
}
