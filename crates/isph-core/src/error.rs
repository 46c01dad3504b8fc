//! Error values of the solver core. Numerical failure is an error, never a panic.

use thiserror::Error;

/// Everything that can go wrong while building or stepping a solver.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolverError {
    /// The pressure Poisson equation did not converge.
    #[error(
        "PPE conjugate gradient did not converge at step {step} (t = {time:.6} s): \
         {iterations} iterations, relative residual {residual:.3e} > tolerance {tolerance:.1e}"
    )]
    CgNotConverged {
        /// Index of the step that failed (0-based).
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Iterations performed.
        iterations: usize,
        /// Relative residual reached, ‖r‖₂/‖b‖₂.
        residual: f64,
        /// Requested relative tolerance.
        tolerance: f64,
    },
    /// A particle quantity became NaN or infinite.
    #[error("non-finite {quantity} at particle id {particle} in step {step} (t = {time:.6} s)")]
    NonFinite {
        /// Index of the step that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Stable particle id (its index in the initial particle set).
        particle: u32,
        /// Which quantity: "velocity", "position", "pressure", ...
        quantity: &'static str,
    },
    /// A particle left the computational domain (the tank and its margin).
    #[error(
        "particle id {particle} left the domain at step {step} (t = {time:.6} s), position {position:?}"
    )]
    LeftDomain {
        /// Index of the step that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Stable particle id.
        particle: u32,
        /// Its position (m), padded with zeros to three components.
        position: [f64; 3],
    },
    /// Every fluid particle has left the domain: the run has nothing left to simulate
    /// (a blow-up that threw the water out, or water that drained from an open tank).
    /// Raised before the step changes anything, so the state stays that of the last
    /// committed step.
    #[error(
        "no fluid left: the last {remaining} fluid particle(s) left the domain at step {step} \
         (t = {time:.6} s), {lost} removed before"
    )]
    FluidLost {
        /// Index of the step that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// Fluid particles that were still in the domain after the last committed step.
        remaining: usize,
        /// Particles removed at earlier steps.
        lost: u64,
    },
    /// A step whose result is unphysical: a fluid speed or the fluid's kinetic energy
    /// beyond its limit (`Params::limits`), a blow-up. Raised before the step is
    /// committed, so the state stays that of the step before.
    #[error(
        "blow-up at step {step} (t = {time:.6} s): {what} {value:.4e} exceeds its limit {limit:.4e}{}; \
         the state is that of the step before",
        particle.map(|i| format!(" (particle id {i})")).unwrap_or_default()
    )]
    Unphysical {
        /// Index of the step that failed.
        step: u64,
        /// Simulated time at the start of that step (s).
        time: f64,
        /// What grew: "fluid speed (m/s)" or "fluid kinetic energy (J)" ("(J/m)" in 2D).
        what: &'static str,
        /// Its value after the step.
        value: f64,
        /// Its limit.
        limit: f64,
        /// The fastest particle, for a speed.
        particle: Option<u32>,
    },
    /// Parameters or initial particles that cannot be simulated.
    #[error("invalid solver setup: {0}")]
    InvalidSetup(String),
}
