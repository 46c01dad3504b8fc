//! Errors of the component.

use thiserror::Error;

/// Why a component call failed. The component's state is unchanged unless the variant
/// says otherwise.
#[derive(Debug, Error)]
pub enum ComponentError {
    /// The case could not be read, parsed or validated.
    #[error(transparent)]
    Case(#[from] isph_case::CaseError),
    /// The solver failed (CG not converged, non-finite state, particle left the domain).
    /// `do_step` rolls back to the state at its start.
    #[error(transparent)]
    Solver(#[from] isph_core::SolverError),
    /// A call in the wrong lifecycle state (before `initialize`, after `terminate`).
    #[error("{call} is not allowed {state}")]
    Lifecycle {
        /// The call.
        call: &'static str,
        /// Where the component is, e.g. "before initialize".
        state: &'static str,
    },
    /// A bad argument (h ≤ 0, NaN, wrong time, buffer too short, …).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// No probe of that name.
    #[error("no probe named `{0}`")]
    UnknownProbe(String),
    /// No body of that name or index.
    #[error("no body named `{0}`")]
    UnknownBody(String),
    /// The body is not marked `movable` in the case.
    #[error("body `{0}` is not movable (set `movable = true` in its [[obstacles]] entry)")]
    NotMovable(String),
    /// A plugin failed or panicked. The solver state is consistent; outputs written so
    /// far are kept.
    #[error("plugin `{name}` failed in {phase}: {message}")]
    Plugin {
        /// Plugin name.
        name: String,
        /// initialize, before_step, after_step or terminate.
        phase: &'static str,
        /// What it said, or the panic message.
        message: String,
    },
    /// A saved-state buffer that does not fit this component.
    #[error("cannot restore state: {0}")]
    State(String),
}
