//! Every default of a case file, in one place: what an absent key means. The schema's
//! serde defaults and the builder read these; `docs/cases.md` lists them by key.

use crate::schema::{SchemeKind, Stepping, SurfaceTest};

/// `constants.rho0` (kg/m³).
pub const RHO0: f64 = 1000.0;
/// `constants.nu` (m²/s): water.
pub const NU: f64 = 1.0e-6;
/// `constants.gravity` (m/s²) along the last (vertical) axis.
pub const GRAVITY: f64 = -9.81;
/// `particles.h_over_d0` (dimensionless; spec §5.1).
pub const H_OVER_D0: f64 = 1.3;
/// `particles.wall_layers` (count): ceil(3h/d0) for h = 1.3 d0.
pub const WALL_LAYERS: u32 = 4;
/// `ppe.alpha_tolerance` (dimensionless; docs/performance.md, "The α part's tolerance").
pub const ALPHA_TOLERANCE: f64 = 1e-3;
/// `ppe.max_iterations` (count).
pub const MAX_ITERATIONS: usize = 10_000;
/// `ppe.memory_fade` (s, per step): a step forgets the fraction τ_f S̄ of the memory.
/// Measured (docs/research/): at Δt = 1e-4 s the still tank's energy decays as with the
/// whole memory, and the dam break keeps its front, its volume and all its particles
/// to 4.5 s; 1e-3 s removed the energy bursts but let the settled water stay a froth
/// 10 % below its depth. Held per step, it keeps the still tank still at Δt = 1e-3 s
/// too, where the same fade per unit time made its energy grow.
pub const MEMORY_FADE: f64 = 0.1;
/// `free_surface.threshold` in 2D (count, self included).
pub const SURFACE_THRESHOLD_2D: u32 = 28;
/// `free_surface.threshold` in 3D (count, self included).
pub const SURFACE_THRESHOLD_3D: u32 = 190;
/// `free_surface.density_ratio` (dimensionless).
pub const SURFACE_DENSITY_RATIO: f64 = 0.95;
/// `turbulence.cs` (dimensionless; Lilly).
pub const SMAGORINSKY_CS: f64 = 0.17;
/// `turbulence.delta_over_h` (dimensionless).
pub const DELTA_OVER_H: f64 = 1.0;
/// `time.cfl` (dimensionless): the Courant number on h of CFL steps.
pub const CFL: f64 = 0.4;
/// `output.probe_interval` (s).
pub const PROBE_INTERVAL: f64 = 0.01;
/// `limits.energy_factor` (dimensionless).
pub const ENERGY_FACTOR: f64 = 1.25;
/// `limits.max_speed` is this many times the free-fall speed √(2 |g| L) across the
/// tank's largest extent L (dimensionless) ...
pub const MAX_SPEED_OVER_FREE_FALL: f64 = 5.0;
/// ... and at least this (m/s).
pub const MAX_SPEED_FLOOR: f64 = 10.0;
/// `tank.name`.
pub const TANK_NAME: &str = "tank";
/// `[[plugins]] kind = "ros2"`: `name`.
pub const ROS2_NAME: &str = "ros2";
/// `[[plugins]] kind = "ros2"`: `frame_id`.
pub const ROS2_FRAME_ID: &str = "isph_world";
/// `[[plugins]] kind = "iceoryx2"`: `name`.
pub const ICEORYX2_NAME: &str = "iceoryx2";
/// `[[plugins]] kind = "iceoryx2"`: `timeout` (s).
pub const ICEORYX2_TIMEOUT: f64 = 10.0;
/// Morris et al.'s (1997) regularisation η² of the Laplacian, as a fraction of h²
/// (no key).
pub const ETA2_OVER_H2: f64 = 0.01;

/// The defaults that depend on the scheme a case names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SchemeDefaults {
    /// `time.dt` (s).
    pub dt: f64,
    /// `time.stepping`.
    pub stepping: Stepping,
    /// `ppe.tolerance` (dimensionless): the increment's leftover enters the next step's
    /// source with `"isph"`; the paper's scheme solves the whole pressure each step, and
    /// at 1e-6 its still tank reads p_bottom 3.3 % low.
    pub tolerance: f64,
    /// `free_surface.criterion`.
    pub surface_test: SurfaceTest,
}

impl SchemeKind {
    /// The defaults this scheme gives the keys a case leaves out.
    pub const fn defaults(self) -> SchemeDefaults {
        match self {
            SchemeKind::Isph => SchemeDefaults {
                dt: 1e-3,
                stepping: Stepping::Cfl,
                tolerance: 1e-6,
                surface_test: SurfaceTest::Density,
            },
            SchemeKind::Asai2012 => SchemeDefaults {
                dt: 1e-4,
                stepping: Stepping::Fixed,
                tolerance: 1e-9,
                surface_test: SurfaceTest::NeighbourCount,
            },
        }
    }
}

// serde's `default = "..."` takes functions.
pub(crate) fn rho0() -> f64 {
    RHO0
}
pub(crate) fn nu() -> f64 {
    NU
}
pub(crate) fn h_over_d0() -> f64 {
    H_OVER_D0
}
pub(crate) fn wall_layers() -> u32 {
    WALL_LAYERS
}
pub(crate) fn alpha_tolerance() -> f64 {
    ALPHA_TOLERANCE
}
pub(crate) fn max_iterations() -> usize {
    MAX_ITERATIONS
}
pub(crate) fn smagorinsky_cs() -> f64 {
    SMAGORINSKY_CS
}
pub(crate) fn delta_over_h() -> f64 {
    DELTA_OVER_H
}
pub(crate) fn probe_interval() -> f64 {
    PROBE_INTERVAL
}
pub(crate) fn tank_name() -> String {
    TANK_NAME.into()
}
pub(crate) fn ros2_name() -> String {
    ROS2_NAME.into()
}
pub(crate) fn ros2_frame_id() -> String {
    ROS2_FRAME_ID.into()
}
pub(crate) fn iceoryx2_name() -> String {
    ICEORYX2_NAME.into()
}
pub(crate) fn iceoryx2_timeout() -> f64 {
    ICEORYX2_TIMEOUT
}
pub(crate) fn yes() -> bool {
    true
}
