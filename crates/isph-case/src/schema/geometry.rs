//! The geometry of a case: the tank (and its motion), water blocks, obstacles.

use crate::defaults;
use serde::{Deserialize, Serialize};

/// The tank.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Body name of the tank walls. Default "tank".
    #[serde(default = "defaults::tank_name")]
    pub name: String,
    /// Inner lower corner (m).
    pub min: Vec<f64>,
    /// Inner upper corner (m); the walls extend to this height.
    pub max: Vec<f64>,
    /// Whether the tank has a lid. Default false (open top).
    #[serde(default)]
    pub lid: bool,
    /// Report each wall as its own body, named `<name>.bottom`, `<name>.left` (x min),
    /// `<name>.right` (x max), in 3D also `<name>.front` (y min) and `<name>.back`
    /// (y max), and `<name>.lid`. Corner blocks belong to the floor (or lid). Default
    /// false: the whole tank is one body.
    #[serde(default)]
    pub split_walls: bool,
    /// Point about which the moments on the tank's bodies are given (m), and about
    /// which a moving tank rotates. Default the origin.
    #[serde(default)]
    pub reference: Option<Vec<f64>>,
    /// Whether the tank's rigid motion is an input, set before each step through every
    /// interface like a movable obstacle's (all its walls move as one body, commanded
    /// through the first: `<name>`, or `<name>.bottom` with `split_walls`). Default
    /// false. Excludes `motion`.
    #[serde(default)]
    pub movable: bool,
    /// How far a moving tank's walls may travel from their initial place (m): the
    /// computational domain is widened by this. Default: with `motion` of sines, the
    /// sum of the translation amplitudes plus each rotation amplitude (rad) times the
    /// walls' largest distance from `reference`; otherwise a quarter of the tank's
    /// largest extent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<f64>,
    /// A prescribed motion of the tank (`[tank.motion]`): sines or a CSV time series.
    /// Absent: the tank is fixed (or, with `movable`, moved by its input).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<TankMotion>,
}

/// A prescribed tank motion (`[tank.motion]`): the displacement of the reference point
/// and the rotation about it, each degree of freedom a sine or a column of a CSV file.
/// Degrees of freedom (REP-103 in 3D: x forward, y left, z up): `surge` (x), `sway`
/// (y), `heave` (z), `roll` (about x), `pitch` (about y), `yaw` (about z); rotations
/// composed as yaw · pitch · roll. In 2D (x horizontal, y up, the section of a hull):
/// `sway` (x), `heave` (y), `roll` (about z, counter-clockwise positive) only.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TankMotion {
    /// The amplitudes rise from 0 over this time (s, ≥ 0; a half-cosine ramp), and fall
    /// to 0 over it before `stop`. Default 0.
    #[serde(default)]
    pub ramp: f64,
    /// The motion ends at this time (s): the tank then rests where the motion left it
    /// (the sines at their initial place). Absent: it never ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<f64>,
    /// x displacement in 3D (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surge: Option<Sine>,
    /// Horizontal displacement: x in 2D, y in 3D (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sway: Option<Sine>,
    /// Vertical displacement: y in 2D, z in 3D (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heave: Option<Sine>,
    /// Rotation about z in 2D, about x in 3D (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll: Option<Sine>,
    /// Rotation about y in 3D (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<Sine>,
    /// Rotation about z in 3D (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw: Option<Sine>,
    /// A CSV time series instead of sines, relative to the case file: a header row
    /// `t,` then degree-of-freedom names (any of the above), then rows of time (s,
    /// increasing) and values (m, rad), interpolated linearly (velocities are the
    /// segments' slopes); before the first row the first values hold, after the last
    /// the last.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
}

/// One sinusoidal degree of freedom: amplitude · sin(2π t / period + phase).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sine {
    /// Amplitude (m, or rad for rotations).
    pub amplitude: f64,
    /// Period (s).
    pub period: f64,
    /// Phase (rad). Default 0.
    #[serde(default)]
    pub phase: f64,
}

/// An axis-aligned box region.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BoxRegion {
    /// Lower corner (m).
    pub min: Vec<f64>,
    /// Upper corner (m).
    pub max: Vec<f64>,
}

/// A solid obstacle.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Body name, unique among bodies.
    pub name: String,
    /// A box obstacle's lower corner (m); not with `polygon` or `stl`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub min: Vec<f64>,
    /// A box obstacle's upper corner (m); not with `polygon` or `stl`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub max: Vec<f64>,
    /// 2D: the obstacle is this closed polygon instead of a box (m; vertices in order,
    /// the last joined to the first), e.g. a wedge on the floor for a sloped floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// 3D: the obstacle is the solid a closed STL surface bounds (ASCII or binary, in
    /// metres; path relative to the case file), instead of a box.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stl: Option<String>,
    /// Whether external code may prescribe the body's rigid motion. Default false.
    #[serde(default)]
    pub movable: bool,
    /// Point about which its moment is given, and about which it rotates when moved
    /// (m). Default the centre of its bounding box.
    #[serde(default)]
    pub reference: Option<Vec<f64>>,
}
