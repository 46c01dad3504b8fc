//! A tank's prescribed motion (`[tank.motion]`): sines or a CSV time series of its
//! degrees of freedom, evaluated as the rigid motion of the tank's reference point at
//! any time, so that every solver sub-step places the walls where the motion has them.

use crate::{ComponentError, RigidMotion};
use isph_case::{LoadedCase, Sine, TankMotion};
use nalgebra::{UnitQuaternion, Vector3};

/// Where each named degree of freedom acts in a case of dimension `dim`: index 0–2 a
/// translation along that axis, 3–5 a rotation about axis (index − 3), in the order of
/// [`isph_case::motion_dofs`] for 3D (REP-103: surge, sway, heave, roll, pitch, yaw). In 2D (x
/// horizontal, y up) sway is x, heave y and roll a rotation about z.
fn slot(name: &str, dim: usize) -> Option<usize> {
    match (dim, name) {
        (2, "sway") => Some(0),
        (2, "heave") => Some(1),
        (2, "roll") => Some(5),
        (2, _) => None,
        (_, n) => isph_case::motion_dofs(3).iter().position(|d| *d == n),
    }
}

#[derive(Debug, Clone)]
enum Series {
    /// Sines per slot, with a half-cosine envelope: `ramp` up from 0, down before `stop`.
    Sines {
        ramp: f64,
        stop: Option<f64>,
        dofs: [Option<Sine>; 6],
    },
    /// Linear interpolation in a table: times, and per slot its values (absent: 0).
    Table {
        t: Vec<f64>,
        cols: [Option<Vec<f64>>; 6],
    },
}

/// The prescribed motion of a tank about its reference point.
#[derive(Debug, Clone)]
pub(crate) struct PrescribedMotion {
    reference: Vector3<f64>,
    series: Series,
}

/// The envelope e(t) of the sines and its rate.
fn envelope(t: f64, ramp: f64, stop: Option<f64>) -> (f64, f64) {
    let stop = stop.unwrap_or(f64::INFINITY);
    if t >= stop {
        return (0.0, 0.0);
    }
    let half_cos = |s: f64| {
        let a = std::f64::consts::PI * s / ramp;
        (
            0.5 * (1.0 - a.cos()),
            0.5 * std::f64::consts::PI / ramp * a.sin(),
        )
    };
    if ramp > 0.0 && t < ramp {
        return half_cos(t.max(0.0));
    }
    if ramp > 0.0 && t > stop - ramp {
        let (e, de) = half_cos(stop - t);
        return (e, -de);
    }
    (1.0, 0.0)
}

impl PrescribedMotion {
    /// The case's tank motion, if it has one (its CSV table read at load).
    pub(crate) fn from_case(case: &LoadedCase) -> Result<Option<Self>, ComponentError> {
        let c = &case.case;
        let Some(m): Option<&TankMotion> = c.tank.motion.as_ref() else {
            return Ok(None);
        };
        let dim = c.dimension as usize;
        let mut reference = Vector3::zeros();
        if let Some(r) = &c.tank.reference {
            for (k, v) in r.iter().enumerate().take(3) {
                reference[k] = *v;
            }
        }
        let series = match &case.motion_table {
            // Read and checked at load (`isph_case::MotionTable`).
            Some(tab) => {
                let mut cols: [Option<Vec<f64>>; 6] = Default::default();
                for (name, v) in tab.columns.iter().zip(&tab.values) {
                    let k = slot(name, dim).ok_or_else(|| {
                        ComponentError::InvalidArgument(format!(
                            "tank.motion.csv: `{name}` is not a degree of freedom of a {dim}D tank"
                        ))
                    })?;
                    cols[k] = Some(v.clone());
                }
                Series::Table {
                    t: tab.t.clone(),
                    cols,
                }
            }
            None => {
                let mut dofs: [Option<Sine>; 6] = [None; 6];
                let named = [
                    ("surge", m.surge),
                    ("sway", m.sway),
                    ("heave", m.heave),
                    ("roll", m.roll),
                    ("pitch", m.pitch),
                    ("yaw", m.yaw),
                ];
                for (name, s) in named {
                    if let (Some(s), Some(k)) = (s, slot(name, dim)) {
                        dofs[k] = Some(s);
                    }
                }
                Series::Sines {
                    ramp: m.ramp,
                    stop: m.stop,
                    dofs,
                }
            }
        };
        Ok(Some(Self { reference, series }))
    }

    /// Values (m, rad) and rates (m/s, rad/s) of the six slots at time `t`.
    fn slots(&self, t: f64) -> ([f64; 6], [f64; 6]) {
        let (mut q, mut dq) = ([0.0; 6], [0.0; 6]);
        match &self.series {
            Series::Sines { ramp, stop, dofs } => {
                let (e, de) = envelope(t, *ramp, *stop);
                for (k, s) in dofs.iter().enumerate() {
                    if let Some(s) = s {
                        let w = 2.0 * std::f64::consts::PI / s.period;
                        let (sn, cs) = (w * t + s.phase).sin_cos();
                        q[k] = s.amplitude * e * sn;
                        dq[k] = s.amplitude * (de * sn + e * w * cs);
                    }
                }
            }
            Series::Table { t: times, cols } => {
                let n = times.len();
                // The segment [t_j, t_j+1) holding t; before the first row and after
                // the last, the end values hold at rest.
                let j = times.partition_point(|&x| x <= t);
                for (k, col) in cols.iter().enumerate() {
                    let Some(v) = col else { continue };
                    if j == 0 {
                        q[k] = v[0];
                    } else if j == n {
                        q[k] = v[n - 1];
                    } else {
                        let (t0, t1) = (times[j - 1], times[j]);
                        let slope = (v[j] - v[j - 1]) / (t1 - t0);
                        q[k] = v[j - 1] + slope * (t - t0);
                        dq[k] = slope;
                    }
                }
            }
        }
        (q, dq)
    }

    /// The rigid motion of the reference point at time `t`: its position, the
    /// orientation yaw · pitch · roll (rotations about z, y, x), the velocity and the
    /// angular velocity ω = ψ̇ e_z + θ̇ R_z e_y + φ̇ R_z R_y e_x.
    pub(crate) fn at(&self, t: f64) -> RigidMotion {
        let (q, dq) = self.slots(t);
        let (rx, ry, rz) = (
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), q[3]),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[4]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[5]),
        );
        let rot = rz * ry * rx;
        let w =
            Vector3::z() * dq[5] + rz * (Vector3::y() * dq[4]) + rz * ry * (Vector3::x() * dq[3]);
        let c = self.reference + Vector3::new(q[0], q[1], q[2]);
        RigidMotion {
            position: c.into(),
            orientation: [rot.w, rot.i, rot.j, rot.k],
            velocity: [dq[0], dq[1], dq[2]],
            angular_velocity: w.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_the_derivatives_of_the_values() {
        let sine = |a, p, ph| {
            Some(Sine {
                amplitude: a,
                period: p,
                phase: ph,
            })
        };
        let m = PrescribedMotion {
            reference: Vector3::new(0.5, 0.0, 0.1),
            series: Series::Sines {
                ramp: 0.4,
                stop: Some(3.0),
                dofs: [
                    None,
                    sine(0.01, 1.2, 0.3),
                    sine(0.004, 0.7, 0.0),
                    sine(0.05, 1.1, 1.0),
                    None,
                    sine(0.02, 0.9, 0.5),
                ],
            },
        };
        for &t in &[0.1, 0.39, 0.8, 2.0, 2.75, 2.99] {
            let eps = 1e-6;
            let (a, b) = (m.at(t - eps), m.at(t + eps));
            let now = m.at(t);
            for k in 0..3 {
                let fd = (b.position[k] - a.position[k]) / (2.0 * eps);
                assert!(
                    (fd - now.velocity[k]).abs() < 1e-6,
                    "t {t} axis {k}: {fd} vs {}",
                    now.velocity[k]
                );
            }
            // ω from the quaternions: q(t+ε) q(t−ε)⁻¹ = exp(2ε ω).
            let qa = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                a.orientation[0],
                a.orientation[1],
                a.orientation[2],
                a.orientation[3],
            ));
            let qb = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                b.orientation[0],
                b.orientation[1],
                b.orientation[2],
                b.orientation[3],
            ));
            let w = (qb * qa.inverse()).scaled_axis() / (2.0 * eps);
            for k in 0..3 {
                assert!(
                    (w[k] - now.angular_velocity[k]).abs() < 1e-6,
                    "t {t}: ω {w:?} vs {:?}",
                    now.angular_velocity
                );
            }
        }
        // At rest at the start and after the stop.
        assert_eq!(m.at(0.0).velocity, [0.0; 3]);
        assert_eq!(m.at(3.5).position, [0.5, 0.0, 0.1]);
        assert_eq!(m.at(3.5).angular_velocity, [0.0; 3]);
    }

    #[test]
    fn tables_interpolate_and_hold_their_ends() {
        let m = PrescribedMotion {
            reference: Vector3::zeros(),
            series: Series::Table {
                t: vec![0.0, 1.0, 3.0],
                cols: [
                    Some(vec![0.0, 0.1, -0.1]),
                    None,
                    None,
                    None,
                    None,
                    Some(vec![0.0, 0.0, 0.2]),
                ],
            },
        };
        let a = m.at(0.5);
        assert!((a.position[0] - 0.05).abs() < 1e-15 && (a.velocity[0] - 0.1).abs() < 1e-15);
        let b = m.at(2.0);
        assert!((b.position[0] - 0.0).abs() < 1e-15 && (b.velocity[0] + 0.1).abs() < 1e-15);
        assert!((b.angular_velocity[2] - 0.1).abs() < 1e-15);
        let c = m.at(5.0);
        assert_eq!((c.position[0], c.velocity[0]), (-0.1, 0.0));
    }
}
