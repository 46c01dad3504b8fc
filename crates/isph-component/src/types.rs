//! What the component shows the outside world: its metadata, its outputs after a step,
//! and the rigid motion a movable body is commanded.

use isph_core::BodyLoad;

/// A probe as the outside world sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeMeta {
    /// Name (CSV column, lookup key).
    pub name: String,
    /// `pressure`, `density`, `height` or `front`.
    pub kind: &'static str,
    /// SI unit of its value.
    pub unit: &'static str,
    /// Position (m), padded to 3 components; `None` for `front`.
    pub position: Option<[f64; 3]>,
}

/// A solid body as the outside world sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMeta {
    /// Name (lookup key).
    pub name: String,
    /// Index in [`Outputs::loads`].
    pub index: usize,
    /// Whether its motion is an input (`Component::set_body_motion`): a movable obstacle,
    /// or the first body of a movable tank.
    pub movable: bool,
    /// The body whose motion it follows (index in [`Metadata::bodies`]): itself, or the
    /// tank's first body for each wall of a moving tank.
    pub group: usize,
    /// Initial reference point (m): moments are about the body's current reference point.
    pub reference: [f64; 3],
    /// Number of dummy particles.
    pub n_particles: usize,
}

/// Case metadata handed to plugins at initialization.
#[derive(Debug, Clone, PartialEq)]
pub struct Metadata {
    /// Case name.
    pub case_name: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Probes in case order.
    pub probes: Vec<ProbeMeta>,
    /// Bodies in index order.
    pub bodies: Vec<BodyMeta>,
    /// Unit of body forces: "N" in 3D, "N/m" (per metre of span) in 2D.
    pub force_unit: &'static str,
    /// Unit of body moments: "N m" in 3D, "N m/m" in 2D.
    pub moment_unit: &'static str,
    /// Probe output interval of the case (s), a natural coupling step.
    pub probe_interval: f64,
    /// Particle-frame interval of the case (s), if any.
    pub frame_interval: Option<f64>,
    /// End time of the case (s).
    pub end_time: f64,
}

/// What one `do_step` did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Solver sub-steps taken.
    pub substeps: u32,
    /// CG iterations over all sub-steps.
    pub cg_iterations: u64,
    /// Largest CG iteration count of one sub-step.
    pub cg_iterations_max: u32,
    /// Largest final relative CG residual of the sub-steps.
    pub cg_residual: f64,
    /// Free-surface particles after the last sub-step.
    pub n_free_surface: u32,
    /// Largest fluid speed after the step (m/s).
    pub max_speed: f64,
}

/// Outputs after the last step (or after initialization).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Outputs {
    /// Simulated time (s).
    pub time: f64,
    /// Coupling steps taken.
    pub steps: u64,
    /// Solver steps taken since t = 0.
    pub solver_steps: u64,
    /// Probe values in case order, SI units. A pressure probe reports its mean over
    /// the solver steps of the last `do_step`, weighted by their Δt, as a pressure
    /// sensor integrates over its sampling interval: a sample of the last sub-step
    /// carries the step-to-step noise of the projection (ARCHITECTURE.md, "Pressure
    /// probes"). The other probes are read at `time`. After initialization and after
    /// `restore_state` every probe is read at `time`.
    pub probes: Vec<f64>,
    /// Load on each body of its last sub-step, the moment about the body's current
    /// reference point.
    pub loads: Vec<BodyLoad>,
    /// Load on each body averaged over the solver steps of the last `do_step`,
    /// weighted by their Δt (the impulse over the step divided by h), the moment about
    /// the body's reference point at the end of the step. This is the load a rigid-body
    /// code should integrate over the coupling step: it carries the step's momentum
    /// exchange, where a sample of the last sub-step aliases the impact noise. After
    /// `restore_state` it equals `loads` until the next step; zero before the first.
    pub mean_loads: Vec<BodyLoad>,
    /// Pose and velocities of every body at `time` (fixed bodies at rest).
    pub poses: Vec<RigidMotion>,
    /// Report of the last step.
    pub report: StepReport,
}

/// Prescribed rigid motion of a movable body, set before a step.
///
/// The pose is that of the body's reference point at the start of the step; the
/// velocities hold during the step, so the body ends the step at
/// `position + velocity·h`, rotated by `angular_velocity·h`, and keeps moving that way
/// until the next call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// Position of the reference point (m); in 2D z must be 0.
    pub position: [f64; 3],
    /// Orientation relative to the initial one, a unit quaternion (w, x, y, z); in 2D
    /// a rotation about z only.
    pub orientation: [f64; 4],
    /// Linear velocity (m/s); in 2D z must be 0.
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s); in 2D only z may be non-zero.
    pub angular_velocity: [f64; 3],
}

impl RigidMotion {
    /// At rest at `position` in the initial orientation.
    pub fn at_rest(position: [f64; 3]) -> Self {
        Self {
            position,
            orientation: [1.0, 0.0, 0.0, 0.0],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
        }
    }

    /// This motion checked for a run of `dimension` (2 or 3), its orientation scaled to
    /// unit length: every value finite, the quaternion's norm within
    /// [`MOTION_QUATERNION_TOLERANCE`] of 1 (float32 arithmetic upstream passes), and
    /// in 2D in the x–y plane, rotating about z. The one check of every commanded
    /// motion: the component's, the C ABI's, the FMU's and the adapters'. The error
    /// says what is wrong.
    pub fn checked(mut self, dimension: usize) -> Result<Self, String> {
        let all = self
            .position
            .iter()
            .chain(&self.orientation)
            .chain(&self.velocity)
            .chain(&self.angular_velocity);
        if !all.clone().all(|v| v.is_finite()) {
            return Err("it is not finite".into());
        }
        let n = self.orientation.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (n - 1.0).abs() > MOTION_QUATERNION_TOLERANCE {
            return Err(format!(
                "its orientation is not a unit quaternion (norm {n})"
            ));
        }
        self.orientation.iter_mut().for_each(|q| *q /= n);
        if dimension == 2 {
            let o = self.orientation;
            if self.position[2] != 0.0
                || self.velocity[2] != 0.0
                || self.angular_velocity[0] != 0.0
                || self.angular_velocity[1] != 0.0
                || o[1] != 0.0
                || o[2] != 0.0
            {
                return Err(
                    "a 2D case takes motions in the x–y plane only (z = 0, rotation about z)"
                        .into(),
                );
            }
        }
        Ok(self)
    }
}

/// How far a commanded orientation's norm may lie from 1 ([`RigidMotion::checked`]
/// scales it to 1).
pub const MOTION_QUATERNION_TOLERANCE: f64 = 1e-3;
