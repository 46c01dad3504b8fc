//! The wire layout: `#[repr(C)]` payloads shared with consumers in any language
//! (docs/iceoryx2.md lists every field offset). All values are SI, world axes,
//! little-endian `f64` unless the field says otherwise.

use iceoryx2::prelude::*;

/// Version of the layout below; in every [`StepHeaderV1`]. A change of any payload
/// gets a new version and new type names.
pub const LAYOUT_VERSION: u32 = 1;

/// [`BodyCommandV1::flags`] bit: the consumer's last command for this step. In
/// lockstep the adapter steps once it has received it.
pub const COMMAND_LAST: u32 = 1;
/// [`BodyCommandV1::flags`] bit: the command carries a motion for `body`. Without it
/// the command only paces the lockstep (e.g. a consumer with no body to drive).
pub const COMMAND_MOTION: u32 = 2;

/// Sent as the iceoryx2 user header of every probe, load and free-surface sample, so
/// each sample says which step it belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("isph::StepHeaderV1")]
#[repr(C)]
pub struct StepHeaderV1 {
    /// [`LAYOUT_VERSION`].
    pub layout_version: u32,
    /// 2 or 3. In 2D, z components are 0 and loads are per metre of span.
    pub dimension: u32,
    /// Coupling steps completed (0: the state after initialization).
    pub step: u64,
    /// Solver steps completed.
    pub solver_steps: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Number of probe values (the case's `[[probes]]`, in order).
    pub n_probes: u32,
    /// Number of bodies (tank walls, then obstacles, in case order).
    pub n_bodies: u32,
    /// Number of free-surface particles in this step.
    pub n_free_surface: u32,
    /// Reserved, 0.
    pub reserved: u32,
}

/// Load and pose of one body after a step; the `loads` slice holds one per body.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("isph::BodyLoadV1")]
#[repr(C)]
pub struct BodyLoadV1 {
    /// Hydrodynamic force on the body (N; N/m in 2D), averaged over the step (impulse / h).
    pub force: [f64; 3],
    /// Moment about `reference` (N m; N m/m in 2D).
    pub moment: [f64; 3],
    /// The body's reference point now (m): the point the moment is taken about.
    pub reference: [f64; 3],
    /// The body's orientation now, unit quaternion (w, x, y, z).
    pub orientation: [f64; 4],
    /// Velocity of the reference point (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s).
    pub angular_velocity: [f64; 3],
}

/// A free-surface fluid particle; the `free_surface` slice holds one per particle.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("isph::SurfaceParticleV1")]
#[repr(C)]
pub struct SurfaceParticleV1 {
    /// Position (m).
    pub position: [f64; 3],
    /// Velocity (m/s).
    pub velocity: [f64; 3],
}

/// A command from the consumer: the rigid motion of a movable body for the coming
/// coupling step, and/or the lockstep go-ahead.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("isph::BodyCommandV1")]
#[repr(C)]
pub struct BodyCommandV1 {
    /// The [`StepHeaderV1::step`] this command answers: it applies to the coupling step
    /// that starts from that state.
    pub step: u64,
    /// Body index (as in the `loads` slice); ignored without [`COMMAND_MOTION`].
    pub body: u32,
    /// [`COMMAND_LAST`] | [`COMMAND_MOTION`].
    pub flags: u32,
    /// Reference-point position at the start of the step (m).
    pub position: [f64; 3],
    /// Orientation at the start of the step, unit quaternion (w, x, y, z).
    pub orientation: [f64; 4],
    /// Velocity of the reference point over the step (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity over the step (rad/s).
    pub angular_velocity: [f64; 3],
}

/// Service names under a prefix.
#[derive(Debug, Clone, PartialEq)]
pub struct ServiceNames {
    /// `[f64]` probe values, user header [`StepHeaderV1`].
    pub probes: String,
    /// `[BodyLoadV1]`, user header [`StepHeaderV1`].
    pub loads: String,
    /// `[SurfaceParticleV1]`, user header [`StepHeaderV1`].
    pub free_surface: String,
    /// Event: notified after each coupling step's samples are sent.
    pub step_event: String,
    /// `BodyCommandV1` from the consumer.
    pub commands: String,
    /// Event the consumer notifies after sending its commands.
    pub command_event: String,
    /// `[u8]`: UTF-8 JSON naming the probes and bodies (see [`layout_json`]), sent
    /// once at initialization and kept for late joiners.
    pub layout: String,
}

impl ServiceNames {
    /// The names under `prefix`.
    pub fn new(prefix: &str) -> Self {
        let p = prefix.trim_end_matches('/');
        Self {
            probes: format!("{p}/probes"),
            loads: format!("{p}/loads"),
            free_surface: format!("{p}/free_surface"),
            step_event: format!("{p}/step"),
            commands: format!("{p}/commands"),
            command_event: format!("{p}/command"),
            layout: format!("{p}/layout"),
        }
    }
}

/// The layout document sent on `<prefix>/layout`: case name, dimension, units, and the
/// probes and bodies in slice order.
pub fn layout_json(meta: &isph_component::Metadata) -> String {
    let probes: Vec<_> = meta
        .probes
        .iter()
        .map(|p| serde_json::json!({"name": p.name, "kind": p.kind, "unit": p.unit}))
        .collect();
    let bodies: Vec<_> = meta
        .bodies
        .iter()
        .map(|b| serde_json::json!({"name": b.name, "movable": b.movable}))
        .collect();
    serde_json::json!({
        "layout_version": LAYOUT_VERSION,
        "case": meta.case_name,
        "dimension": meta.dimension,
        "force_unit": meta.force_unit,
        "moment_unit": meta.moment_unit,
        "probes": probes,
        "bodies": bodies,
    })
    .to_string()
}

/// The default prefix for a case: `isph/<case name>`.
pub fn default_prefix(case_name: &str) -> String {
    format!("isph/{case_name}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{align_of, offset_of, size_of};

    /// The offsets documented in docs/iceoryx2.md.
    #[test]
    fn layout_matches_the_documentation() {
        assert_eq!(size_of::<StepHeaderV1>(), 48);
        assert_eq!(offset_of!(StepHeaderV1, step), 8);
        assert_eq!(offset_of!(StepHeaderV1, solver_steps), 16);
        assert_eq!(offset_of!(StepHeaderV1, time), 24);
        assert_eq!(offset_of!(StepHeaderV1, n_probes), 32);
        assert_eq!(offset_of!(StepHeaderV1, n_bodies), 36);
        assert_eq!(offset_of!(StepHeaderV1, n_free_surface), 40);
        assert_eq!(size_of::<BodyLoadV1>(), 152);
        assert_eq!(offset_of!(BodyLoadV1, moment), 24);
        assert_eq!(offset_of!(BodyLoadV1, reference), 48);
        assert_eq!(offset_of!(BodyLoadV1, orientation), 72);
        assert_eq!(offset_of!(BodyLoadV1, velocity), 104);
        assert_eq!(offset_of!(BodyLoadV1, angular_velocity), 128);
        assert_eq!(size_of::<SurfaceParticleV1>(), 48);
        assert_eq!(size_of::<BodyCommandV1>(), 120);
        assert_eq!(offset_of!(BodyCommandV1, body), 8);
        assert_eq!(offset_of!(BodyCommandV1, flags), 12);
        assert_eq!(offset_of!(BodyCommandV1, position), 16);
        assert_eq!(offset_of!(BodyCommandV1, orientation), 40);
        assert_eq!(offset_of!(BodyCommandV1, velocity), 72);
        assert_eq!(offset_of!(BodyCommandV1, angular_velocity), 96);
        for a in [
            align_of::<StepHeaderV1>(),
            align_of::<BodyLoadV1>(),
            align_of::<SurfaceParticleV1>(),
            align_of::<BodyCommandV1>(),
        ] {
            assert_eq!(a, 8);
        }
    }

    #[test]
    fn type_names_are_versioned() {
        // SAFETY: type_name only reads a static string.
        unsafe {
            assert_eq!(StepHeaderV1::type_name(), "isph::StepHeaderV1");
            assert_eq!(BodyLoadV1::type_name(), "isph::BodyLoadV1");
            assert_eq!(SurfaceParticleV1::type_name(), "isph::SurfaceParticleV1");
            assert_eq!(BodyCommandV1::type_name(), "isph::BodyCommandV1");
        }
    }
}
