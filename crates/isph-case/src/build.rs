//! From a validated case to the solver's parameters, particles and probes.

use crate::defaults;
use crate::schema::{Case, PreconditionerKind, ProbeSpec, SchemeKind, Stepping, SurfaceTest};
use crate::{CaseError, LoadedCase};
use isph_core::{
    Aabb, CgParams, Kind, Limits, Params, Particles, Preconditioner, Probe, ProbeKind, Scheme,
    Smagorinsky, SurfaceCriterion, TimeStepping, NO_BODY,
};
use nalgebra::SVector;

/// A solid body of the case (tank walls or an obstacle).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInfo {
    /// Body name.
    pub name: String,
    /// Index stored in [`Particles::body`].
    pub index: u16,
    /// Number of dummy particles.
    pub n_particles: usize,
    /// Whether its motion is an input (`set_body_motion`): a movable obstacle, or the
    /// first body of a movable tank.
    pub movable: bool,
    /// Whether its particles follow a pose (an input or the tank's prescribed motion).
    pub moving: bool,
    /// The body whose pose it follows: itself, or the tank's first body for every wall
    /// of the tank (they move as one).
    pub group: u16,
    /// Reference point of its moment (m), padded to 3 components.
    pub reference: [f64; 3],
}

/// Everything a solver needs, built from a case.
#[derive(Debug, Clone)]
pub struct Setup<const D: usize> {
    /// Parameters.
    pub params: Params<D>,
    /// Initial particles: fluid first, then walls.
    pub particles: Particles<D>,
    /// Probes, in case order.
    pub probes: Vec<Probe<D>>,
    /// Per probe, the body its point moves with (`moves_with`), by index in `bodies`.
    pub probe_bodies: Vec<Option<usize>>,
    /// Solid bodies, tank first.
    pub bodies: Vec<BodyInfo>,
    /// The tank's inner box (m).
    pub tank: Aabb<D>,
}

fn vec_of<const D: usize>(v: &[f64]) -> SVector<f64, D> {
    SVector::<f64, D>::from_fn(|k, _| v[k])
}

/// Rough peak memory of a run (bytes): particle arrays, scratch and neighbour pairs.
pub fn estimate_memory_bytes(n_particles: usize, dim: usize, h_over_d0: f64) -> usize {
    let support = 3.0 * h_over_d0;
    let pairs_per_particle = if dim == 2 {
        std::f64::consts::PI * support * support
    } else {
        4.0 / 3.0 * std::f64::consts::PI * support.powi(3)
    };
    // pos, vel, u*, new vel, sort temp: 5 vectors; ~16 scalars of state and scratch.
    let per_particle = 5 * dim * 8 + 16 * 8 + 2 * dim * 8;
    // j (4) + grad (8) + w (8) + coef (8) per pair.
    let per_pair = 28.0;
    n_particles * per_particle + (n_particles as f64 * pairs_per_particle * per_pair) as usize
}

impl LoadedCase {
    /// The solver's parameters for dimension `D` (the case's `dimension`), every absent
    /// key at its default ([`crate::defaults`]); unchecked ([`Params::validate`] checks
    /// them, and [`LoadedCase::validate`] calls it).
    pub fn params<const D: usize>(&self) -> Params<D> {
        let c: &Case = &self.case;
        let up = D - 1;
        let d0 = c.particles.d0;
        let h = c.particles.h_over_d0 * d0;
        let layers = f64::from(c.particles.wall_layers);
        let tank = Aabb {
            min: vec_of::<D>(&c.tank.min),
            max: vec_of::<D>(&c.tank.max),
        };
        let gravity = match &c.constants.gravity {
            Some(g) => vec_of::<D>(g),
            None => {
                let mut g = SVector::<f64, D>::zeros();
                g[up] = defaults::GRAVITY;
                g
            }
        };
        // Domain: the walls' outer box, two kernel supports of margin, and room above an
        // open tank for splashes as high as the tank.
        // A moving tank's walls may travel `travel` (`Case::tank_travel`).
        let margin = 6.0 * h + d0 + c.tank_travel(self.motion_table.as_ref());
        let mut domain = Aabb {
            min: tank.min.map(|v| v - layers * d0 - margin),
            max: tank.max.map(|v| v + layers * d0 + margin),
        };
        if !c.tank.lid {
            domain.max[up] += tank.max[up] - tank.min[up];
        }
        let limits = {
            let l = c.limits.clone().unwrap_or_default();
            let extent = (0..D)
                .map(|k| tank.max[k] - tank.min[k])
                .fold(0.0, f64::max);
            let free_fall = (2.0 * gravity.norm() * extent).sqrt();
            Limits {
                max_speed: l.max_speed.unwrap_or(
                    (defaults::MAX_SPEED_OVER_FREE_FALL * free_fall).max(defaults::MAX_SPEED_FLOOR),
                ),
                energy_factor: l.energy_factor.unwrap_or(defaults::ENERGY_FACTOR),
            }
        };
        Params {
            d0,
            h,
            rho0: c.constants.rho0,
            nu: c.constants.nu,
            gravity,
            alpha: c.ppe.alpha,
            scheme: match c.scheme {
                SchemeKind::Isph => {
                    Scheme::isph(c.ppe.memory_fade.unwrap_or(defaults::MEMORY_FADE))
                }
                SchemeKind::Asai2012 => Scheme::ASAI_2012,
            },
            surface_criterion: match c.surface_test() {
                SurfaceTest::NeighbourCount => SurfaceCriterion::NeighbourCount {
                    threshold: c.free_surface.threshold.unwrap_or(if D == 2 {
                        defaults::SURFACE_THRESHOLD_2D
                    } else {
                        defaults::SURFACE_THRESHOLD_3D
                    }),
                },
                SurfaceTest::Density => SurfaceCriterion::Density {
                    ratio: c
                        .free_surface
                        .density_ratio
                        .unwrap_or(defaults::SURFACE_DENSITY_RATIO),
                },
            },
            time_stepping: match c.stepping() {
                Stepping::Cfl => TimeStepping::Cfl {
                    cfl: c.cfl(),
                    dt_max: c.dt(),
                },
                Stepping::Fixed => TimeStepping::Fixed { dt: c.dt() },
            },
            cg: CgParams {
                tolerance: c.tolerance(),
                alpha_tolerance: c.ppe.alpha_tolerance,
                divergence_error: c.ppe.divergence_error,
                max_iterations: c.ppe.max_iterations,
                preconditioner: match c.ppe.preconditioner {
                    PreconditionerKind::Jacobi => Preconditioner::Jacobi,
                    PreconditionerKind::Amg => Preconditioner::Amg,
                },
            },
            sps: c.turbulence.as_ref().map(|t| Smagorinsky {
                cs: t.cs,
                delta: t.delta_over_h * h,
            }),
            eta2_over_h2: defaults::ETA2_OVER_H2,
            domain,
            limits,
        }
    }

    /// Build the parameters, particles and probes for dimension `D` (which must equal
    /// the case's `dimension`).
    pub fn build<const D: usize>(&self) -> Result<Setup<D>, CaseError> {
        let c: &Case = &self.case;
        if c.dimension as usize != D {
            return Err(CaseError::Invalid {
                key: "dimension".into(),
                line: crate::line_of(&self.source, "dimension"),
                message: format!("case is {}D but a {D}D build was requested", c.dimension),
            });
        }
        let d0 = c.particles.d0;
        let up = D - 1;
        let tank = Aabb {
            min: vec_of::<D>(&c.tank.min),
            max: vec_of::<D>(&c.tank.max),
        };
        // Lattice cell counts of the inner tank.
        let mut n_in = [0i64; D];
        for k in 0..D {
            n_in[k] = ((tank.max[k] - tank.min[k]) / d0).round() as i64;
        }
        let lattice = |idx: &[i64; D]| {
            SVector::<f64, D>::from_fn(|k, _| tank.min[k] + (idx[k] as f64 + 0.5) * d0)
        };
        // Every obstacle's bounding box (a shaped one's from its shape).
        let obstacles: Vec<Aabb<D>> = c
            .obstacles
            .iter()
            .zip(&self.solids)
            .map(|(o, solid)| match solid {
                Some(s) => {
                    let (lo, hi) = s.bbox();
                    Aabb {
                        min: vec_of::<D>(&lo),
                        max: vec_of::<D>(&hi),
                    }
                }
                None => Aabb {
                    min: vec_of::<D>(&o.min),
                    max: vec_of::<D>(&o.max),
                },
            })
            .collect();
        let p3 = |x: &SVector<f64, D>| {
            let mut p = [0.0; 3];
            p[..D].copy_from_slice(x.as_slice());
            p
        };
        let waters: Vec<Aabb<D>> = c
            .water
            .iter()
            .map(|w| Aabb {
                min: vec_of::<D>(&w.min),
                max: vec_of::<D>(&w.max),
            })
            .collect();
        let mut particles = Particles::<D>::default();
        // Fluid: interior lattice points inside a water block and clear of obstacles.
        let nl = c.particles.wall_layers as i64;
        let clear = 0.25 * d0;
        for_each_index::<D>(&[0; D], &n_in, |idx| {
            let x = lattice(idx);
            let in_water = waters.iter().any(|w| w.contains(&x));
            let in_obstacle = obstacles.iter().zip(&self.solids).any(|(o, solid)| {
                let near_box = (0..D).all(|k| x[k] > o.min[k] - clear && x[k] < o.max[k] + clear);
                match solid {
                    // Inside the shape or within `clear` of its surface.
                    Some(s) => {
                        near_box && (s.contains(p3(&x)) || s.boundary_distance(p3(&x)) < clear)
                    }
                    None => near_box,
                }
            });
            if in_water && !in_obstacle {
                particles.push(x, Kind::Fluid, NO_BODY);
            }
        });
        let n_fluid = particles.len();
        if n_fluid == 0 {
            return Err(CaseError::Invalid {
                key: "water".into(),
                line: crate::line_of(&self.source, "water"),
                message: format!("the water blocks contain no lattice point at d0 = {d0} m"),
            });
        }
        // Tank walls: lattice points outside the inner box within `layers` spacings of it;
        // open top unless `lid`.
        let mut lo = [0i64; D];
        let mut hi = [0i64; D];
        for k in 0..D {
            lo[k] = -nl;
            hi[k] = n_in[k] + nl;
        }
        if !c.tank.lid {
            hi[up] = n_in[up];
        }
        let pad = |v: &[f64]| {
            let mut r = [0.0; 3];
            r[..v.len().min(3)].copy_from_slice(&v[..v.len().min(3)]);
            r
        };
        let tank_ref = c.tank.reference.as_deref().map(pad).unwrap_or([0.0; 3]);
        // Tank bodies: one, or one per wall (floor, sides by axis, lid).
        let names = c.tank_body_names();
        let split = c.tank.split_walls;
        let n_side = 2 * (D - 1);
        let wall_body = |idx: &[i64; D]| -> u16 {
            if !split || idx[up] < 0 {
                return 0;
            }
            if idx[up] >= n_in[up] {
                return (1 + n_side) as u16;
            }
            for k in 0..up {
                if idx[k] < 0 {
                    return (1 + 2 * k) as u16;
                }
                if idx[k] >= n_in[k] {
                    return (2 + 2 * k) as u16;
                }
            }
            0
        };
        let mut bodies: Vec<BodyInfo> = names
            .iter()
            .enumerate()
            .map(|(b, name)| BodyInfo {
                name: name.clone(),
                index: b as u16,
                n_particles: 0,
                movable: c.tank.movable && b == 0,
                moving: c.tank.movable || c.tank.motion.is_some(),
                group: 0,
                reference: tank_ref,
            })
            .collect();
        for_each_index::<D>(&lo, &hi, |idx| {
            let interior = (0..D).all(|k| idx[k] >= 0 && idx[k] < n_in[k]);
            if !interior {
                let b = wall_body(idx);
                particles.push(lattice(idx), Kind::Wall, b);
                bodies[b as usize].n_particles += 1;
            }
        });
        let n_tank = bodies.len();
        // Obstacles: hollow boxes of `layers` dummy layers on their own lattice.
        for (b, (o, spec)) in obstacles.iter().zip(&c.obstacles).enumerate() {
            let before = particles.len();
            if let Some(solid) = &self.solids[b] {
                // A shaped obstacle: the points of the tank's lattice inside it within
                // `layers` spacings of its surface, so that fluid and dummies share one
                // lattice (Adami et al. 2012's dummy layers, voxelised).
                let depth = f64::from(c.particles.wall_layers) * d0;
                let (mut lo, mut hi) = ([0i64; D], [0i64; D]);
                for k in 0..D {
                    lo[k] = ((o.min[k] - tank.min[k]) / d0).floor() as i64 - 1;
                    hi[k] = ((o.max[k] - tank.min[k]) / d0).ceil() as i64 + 1;
                }
                for_each_index::<D>(&lo, &hi, |idx| {
                    let x = lattice(idx);
                    let q = p3(&x);
                    if solid.contains(q) && solid.boundary_distance(q) < depth {
                        particles.push(x, Kind::Wall, (n_tank + b) as u16);
                    }
                });
            } else {
                let mut n_o = [0i64; D];
                for k in 0..D {
                    n_o[k] = ((o.max[k] - o.min[k]) / d0).round().max(1.0) as i64;
                }
                let step = SVector::<f64, D>::from_fn(|k, _| (o.max[k] - o.min[k]) / n_o[k] as f64);
                for_each_index::<D>(&[0; D], &n_o, |idx| {
                    let shell = (0..D).any(|k| idx[k] < nl || idx[k] >= n_o[k] - nl);
                    // Faces that rest on the tank floor or a tank wall need no layers there,
                    // but keeping them is harmless (they are dry and excluded from the PPE).
                    if shell {
                        let x = SVector::<f64, D>::from_fn(|k, _| {
                            o.min[k] + (idx[k] as f64 + 0.5) * step[k]
                        });
                        particles.push(x, Kind::Wall, (n_tank + b) as u16);
                    }
                });
            }
            let centre: Vec<f64> = (0..D).map(|k| 0.5 * (o.min[k] + o.max[k])).collect();
            bodies.push(BodyInfo {
                name: spec.name.clone(),
                index: (n_tank + b) as u16,
                n_particles: particles.len() - before,
                movable: spec.movable,
                moving: spec.movable,
                group: (n_tank + b) as u16,
                reference: pad(spec.reference.as_deref().unwrap_or(&centre)),
            });
        }
        let params = self.params::<D>();
        let probes = c
            .probes
            .iter()
            .map(|p| Probe {
                name: p.name().to_string(),
                kind: match p {
                    ProbeSpec::Pressure { position, .. } => ProbeKind::Pressure {
                        position: vec_of::<D>(position),
                    },
                    ProbeSpec::Density { position, .. } => ProbeKind::Density {
                        position: vec_of::<D>(position),
                    },
                    ProbeSpec::Height { position, .. } => ProbeKind::Height {
                        position: vec_of::<D>(position),
                    },
                    ProbeSpec::Front { .. } => ProbeKind::Front,
                },
            })
            .collect();
        let probe_bodies = c
            .probes
            .iter()
            .enumerate()
            .map(|(i, p)| match p.moves_with() {
                None => Ok(None),
                Some(name) => bodies
                    .iter()
                    .position(|b| b.name == name)
                    .map(Some)
                    .ok_or_else(|| CaseError::Invalid {
                        key: format!("probes.{i}.moves_with"),
                        line: crate::line_of(&self.source, "moves_with"),
                        message: format!("no body is named `{name}`"),
                    }),
            })
            .collect::<Result<_, _>>()?;
        Ok(Setup {
            params,
            particles,
            probes,
            probe_bodies,
            bodies,
            tank,
        })
    }
}

/// Visit every integer index in the box `lo ≤ idx < hi`, x fastest.
fn for_each_index<const D: usize>(lo: &[i64; D], hi: &[i64; D], mut f: impl FnMut(&[i64; D])) {
    if (0..D).any(|k| hi[k] <= lo[k]) {
        return;
    }
    let mut idx = *lo;
    loop {
        f(&idx);
        let mut k = 0;
        loop {
            idx[k] += 1;
            if idx[k] < hi[k] {
                break;
            }
            idx[k] = lo[k];
            k += 1;
            if k == D {
                return;
            }
        }
    }
}
