//! `isph-core`: the stabilized incompressible SPH method of Asai, Aly, Sonoda & Sakai
//! (2012, J. Appl. Math. 139583) in two and three dimensions.
//!
//! - [`kernel`]: quintic spline (Eq. (2.16)).
//! - [`neighbours`]: cell-linked list with particles sorted by cell, CSR neighbour list.
//! - [`ghosts`]: air ghosts over the free surface for the adjoint pressure gradient.
//! - [`csr`], [`amg`], [`pcg`]: the PPE matrix, its preconditioners (Jacobi, the
//!   geometric-aggregation AMG) and the CG with deterministic reductions; pcg uses amg,
//!   neither imports the other otherwise.
//! - [`solver`]: the projection step with the α-relaxed PPE (Eq. (3.9)).
//! - [`probes`]: pressure, density, water level and surge-front probes.
//!
//! State ([`State`], [`Particles`]), parameters ([`Params`]) and scratch (inside
//! [`Solver`]) are kept apart; there is no global state, so any number of solvers may
//! live in one process.
#![warn(missing_docs)]
// Loops over the D coordinate axes read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod amg;
pub mod csr;
pub mod error;
pub mod ghosts;
pub mod kernel;
pub mod neighbours;
pub mod params;
pub mod particles;
pub mod pcg;
pub mod probes;
pub mod solver;

pub use error::SolverError;
pub use kernel::QuinticSpline;
pub use params::{
    Aabb, CgParams, InvalidParam, Limits, Param, Params, Preconditioner, Projection, Scheme,
    Smagorinsky, SurfaceCriterion, SurfaceModel, TimeStepping, WallGuard, WallRows, MAX_CFL,
};
pub use particles::{Kind, Particles, NO_BODY};
pub use probes::{Probe, ProbeKind};
pub use solver::{lattice_density, BodyLoad, PhaseTimes, Solver, State, StepReport};

/// A vector of the simulation's dimension.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;
