//! The C ABI of the isph component. The header `include/isph.h` is generated from this crate
//! by cbindgen. Conventions (see docs/c-api.md):
//!
//! - every function returns an [`IsphStatus`]; outputs are written only on `ISPH_STATUS_OK`;
//! - every buffer is a pointer plus a length; a `needed` out-parameter (may be NULL)
//!   receives the length required, also when the buffer is too short;
//! - every entry point catches panics and checks its pointers;
//! - one handle must not be used from two threads at once; different handles may be
//!   used concurrently from different threads.
#![allow(clippy::missing_safety_doc)]

mod outputs;
pub use outputs::*;
mod state;
pub use state::*;

use isph_component::ffi::{self, FfiError};
use isph_component::{Component, ComponentError, RigidMotion};
use std::ffi::{c_char, CString};
use std::path::Path;

/// ABI version: bumped on any incompatible change of this header.
pub const ISPH_ABI_VERSION: u32 = 1;
/// Library major version: the crate's (build.rs writes the header's macro from the same
/// `CARGO_PKG_VERSION_*`, so the two cannot drift).
/// cbindgen:ignore
pub const ISPH_VERSION_MAJOR: u32 = parse_version(env!("CARGO_PKG_VERSION_MAJOR"));
/// Library minor version (see [`ISPH_VERSION_MAJOR`]).
/// cbindgen:ignore
pub const ISPH_VERSION_MINOR: u32 = parse_version(env!("CARGO_PKG_VERSION_MINOR"));
/// Library patch version (see [`ISPH_VERSION_MAJOR`]).
/// cbindgen:ignore
pub const ISPH_VERSION_PATCH: u32 = parse_version(env!("CARGO_PKG_VERSION_PATCH"));

/// A version component's decimal digits, at compile time.
const fn parse_version(s: &str) -> u32 {
    let b = s.as_bytes();
    let mut v = 0u32;
    let mut i = 0;
    while i < b.len() {
        assert!(
            b[i].is_ascii_digit(),
            "a version component is decimal digits"
        );
        v = v * 10 + (b[i] - b'0') as u32;
        i += 1;
    }
    v
}

/// Result of every call. A value, once assigned, keeps its meaning forever; new
/// values are only appended.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IsphStatus {
    /// Success.
    Ok = 0,
    /// A required pointer argument was NULL.
    NullPointer = 1,
    /// An argument is out of range or not finite (e.g. h <= 0, NaN, wrong t).
    InvalidArgument = 2,
    /// The caller's buffer is shorter than needed; see the `needed` out-parameter.
    BufferTooShort = 3,
    /// No probe or body of that name or index.
    UnknownName = 4,
    /// The case could not be read, parsed or validated.
    CaseError = 5,
    /// The solver failed (a non-finite state, a wall particle outside the domain, all
    /// the fluid lost); `isph_do_step` rolled back to its start time. A CG that did
    /// not converge is `ISPH_STATUS_CG_NOT_CONVERGED`.
    SolverError = 6,
    /// The call is not allowed now (before initialize, after terminate, or on a
    /// handle whose creation failed).
    LifecycleError = 7,
    /// A plugin failed or panicked.
    PluginError = 8,
    /// A saved-state buffer from another version or case, or damaged.
    StateError = 9,
    /// A panic inside the library was caught; the handle should be freed.
    Panic = 10,
    /// The body is not movable.
    NotMovable = 11,
    /// A string argument is not valid UTF-8.
    InvalidUtf8 = 12,
    /// The pressure solve's CG reached its iteration cap (`ppe.max_iterations`)
    /// without converging; `isph_do_step` rolled back to its start time. Retryable:
    /// a smaller communication step (the FMU's Discard) usually converges.
    CgNotConverged = 13,
}

/// Opaque component handle. Create with `isph_component_new_from_file` or
/// `isph_component_new_from_toml`, release with `isph_component_free`.
pub struct IsphComponent {
    inner: Option<Component>,
    /// The last error's text; in a cell so that read-only calls, which take a const
    /// handle, can record theirs.
    last_error: std::cell::RefCell<CString>,
}

/// What one `isph_do_step` did.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct IsphStepReport {
    /// Solver sub-steps taken.
    pub substeps: u32,
    /// Largest CG iteration count of one sub-step.
    pub cg_iterations_max: u32,
    /// CG iterations over all sub-steps.
    pub cg_iterations: u64,
    /// Largest final relative CG residual.
    pub cg_residual: f64,
    /// Free-surface particles after the step.
    pub n_free_surface: u32,
    /// Largest fluid speed (m/s).
    pub max_speed: f64,
}

/// Hydrodynamic load on a body: force (N; N/m in 2D) and moment about the body's
/// reference point (N m; N m/m in 2D), x, y, z.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct IsphBodyLoad {
    /// Force components.
    pub force: [f64; 3],
    /// Moment components.
    pub moment: [f64; 3],
}

/// Prescribed rigid motion of a movable body: pose of its reference point at the start
/// of the next step, and velocities held over it.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct IsphRigidMotion {
    /// Reference-point position (m).
    pub position: [f64; 3],
    /// Orientation, unit quaternion (w, x, y, z), relative to the initial one.
    pub orientation: [f64; 4],
    /// Linear velocity (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s).
    pub angular_velocity: [f64; 3],
}

fn status_of(e: &ComponentError) -> IsphStatus {
    match e {
        ComponentError::Case(_) => IsphStatus::CaseError,
        ComponentError::Solver(isph_core::SolverError::CgNotConverged { .. }) => {
            IsphStatus::CgNotConverged
        }
        ComponentError::Solver(_) => IsphStatus::SolverError,
        ComponentError::Lifecycle { .. } => IsphStatus::LifecycleError,
        ComponentError::InvalidArgument(_) => IsphStatus::InvalidArgument,
        ComponentError::UnknownProbe(_) | ComponentError::UnknownBody(_) => IsphStatus::UnknownName,
        ComponentError::NotMovable(_) => IsphStatus::NotMovable,
        ComponentError::Plugin { .. } => IsphStatus::PluginError,
        ComponentError::State(_) => IsphStatus::StateError,
    }
}

fn set_error(h: &IsphComponent, msg: String) {
    *h.last_error.borrow_mut() = CString::new(msg.replace('\0', " ")).unwrap_or_default();
}

/// Run `f` on the component of a handle: checks the handle, catches panics, records the
/// error text.
unsafe fn with_component(
    h: *mut IsphComponent,
    f: impl FnOnce(&mut Component) -> Result<(), (IsphStatus, String)>,
) -> IsphStatus {
    if h.is_null() {
        return IsphStatus::NullPointer;
    }
    // SAFETY: a non-null handle comes from isph_component_new_* and is not yet freed
    // (documented precondition); one thread uses it at a time.
    let h = unsafe { &mut *h };
    let r = ffi::catch(|| match h.inner.as_mut() {
        Some(c) => f(c),
        None => Err(not_created()),
    });
    settle(h, r)
}

/// [`with_component`] for the read-only calls: a const handle, `f` sees the component
/// shared; the error text goes to the handle's cell.
unsafe fn read_component(
    h: *const IsphComponent,
    f: impl FnOnce(&Component) -> Result<(), (IsphStatus, String)>,
) -> IsphStatus {
    if h.is_null() {
        return IsphStatus::NullPointer;
    }
    // SAFETY: a non-null handle comes from isph_component_new_* and is not yet freed
    // (documented precondition); one thread uses it at a time; read only.
    let h = unsafe { &*h };
    let r = ffi::catch(|| match h.inner.as_ref() {
        Some(c) => f(c),
        None => Err(not_created()),
    });
    settle(h, r)
}

/// The error of a call on a handle whose creation failed.
fn not_created() -> (IsphStatus, String) {
    (
        IsphStatus::LifecycleError,
        "the component was not created (see the creation error)".into(),
    )
}

/// A call's status from its outcome, recording the error text (or the panic's) in the
/// handle.
fn settle(h: &IsphComponent, r: Result<Result<(), (IsphStatus, String)>, String>) -> IsphStatus {
    match r {
        Ok(Ok(())) => IsphStatus::Ok,
        Ok(Err((s, msg))) => {
            set_error(h, msg);
            s
        }
        Err(p) => {
            set_error(h, format!("panic: {p}"));
            IsphStatus::Panic
        }
    }
}

fn err(e: ComponentError) -> (IsphStatus, String) {
    (status_of(&e), e.to_string())
}

fn null(what: &str) -> (IsphStatus, String) {
    ffi_err(FfiError::Null(what.into()))
}

/// The status and text of a pointer or buffer argument gone wrong.
fn ffi_err(e: FfiError) -> (IsphStatus, String) {
    let s = match e {
        FfiError::Null(_) => IsphStatus::NullPointer,
        FfiError::InvalidUtf8(_) => IsphStatus::InvalidUtf8,
        FfiError::BufferTooShort { .. } => IsphStatus::BufferTooShort,
    };
    (s, e.to_string())
}

/// Write `v` to a caller's out-parameter, NULL-checked.
unsafe fn put<T>(out: *mut T, v: T) -> Result<(), (IsphStatus, String)> {
    // SAFETY: forwarded precondition (NULL or a writable T).
    unsafe { ffi::put(out, v, "out") }.map_err(ffi_err)
}

unsafe fn c_str<'a>(p: *const c_char, what: &str) -> Result<&'a str, (IsphStatus, String)> {
    // SAFETY: forwarded precondition (NULL or NUL-terminated).
    unsafe { ffi::c_str(p, what) }.map_err(ffi_err)
}

/// Copy `src` into a caller buffer of `len` elements; report `needed`. A NULL `buf`
/// with `len` 0 is a size query: OK, with `needed` set and nothing copied.
unsafe fn copy_out<T: Copy>(
    src: &[T],
    buf: *mut T,
    len: usize,
    needed: *mut usize,
) -> Result<(), (IsphStatus, String)> {
    // SAFETY: forwarded precondition (buffers NULL or of their lengths).
    unsafe { ffi::copy_out(src, buf, len, needed) }.map_err(ffi_err)
}

/// The ABI version (`ISPH_ABI_VERSION` of the library actually loaded).
///
/// @post Returns the ABI version; compare with the header's `ISPH_ABI_VERSION`.
#[no_mangle]
pub extern "C" fn isph_abi_version() -> u32 {
    ISPH_ABI_VERSION
}

/// The library version.
///
/// @param major, minor, patch  out-parameters, each may be NULL.
/// @post The non-NULL ones receive the version of the loaded library.
#[no_mangle]
pub unsafe extern "C" fn isph_version(major: *mut u32, minor: *mut u32, patch: *mut u32) {
    for (p, v) in [
        (major, ISPH_VERSION_MAJOR),
        (minor, ISPH_VERSION_MINOR),
        (patch, ISPH_VERSION_PATCH),
    ] {
        // SAFETY: NULL or an out-parameter supplied by the caller.
        unsafe { ffi::put_optional(p, v) };
    }
}

unsafe fn new_with(
    out: *mut *mut IsphComponent,
    make: impl FnOnce() -> Result<Component, (IsphStatus, String)>,
) -> IsphStatus {
    if out.is_null() {
        return IsphStatus::NullPointer;
    }
    let (inner, status, msg) = match ffi::catch(make) {
        Ok(Ok(c)) => (Some(c), IsphStatus::Ok, String::new()),
        Ok(Err((s, m))) => (None, s, m),
        Err(p) => (None, IsphStatus::Panic, format!("panic: {p}")),
    };
    let h = Box::new(IsphComponent {
        inner,
        last_error: std::cell::RefCell::new(CString::default()),
    });
    set_error(&h, msg);
    // SAFETY: out is non-null (checked above).
    unsafe { *out = Box::into_raw(h) };
    status
}

/// Create a component from a case file.
///
/// @param path  NUL-terminated UTF-8 path of a case TOML file.
/// @param out   receives the new handle.
/// @pre `out` is not NULL.
/// @post `*out` holds a handle whenever `out` is not NULL, also on failure: then the
///       handle only answers `isph_last_error` and must still be freed with
///       `isph_component_free`. Returns ISPH_STATUS_CASE_ERROR for a bad case.
#[no_mangle]
pub unsafe extern "C" fn isph_component_new_from_file(
    path: *const c_char,
    out: *mut *mut IsphComponent,
) -> IsphStatus {
    // SAFETY: forwarded preconditions.
    unsafe {
        new_with(out, || {
            let p = c_str(path, "path")?;
            Component::from_file(Path::new(p), &[]).map_err(err)
        })
    }
}

/// Create a component from case text (TOML).
///
/// @param toml  NUL-terminated UTF-8 case text.
/// @param out   receives the new handle.
/// @pre `out` is not NULL.
/// @post As for `isph_component_new_from_file`.
#[no_mangle]
pub unsafe extern "C" fn isph_component_new_from_toml(
    toml: *const c_char,
    out: *mut *mut IsphComponent,
) -> IsphStatus {
    // SAFETY: forwarded preconditions.
    unsafe {
        new_with(out, || {
            let t = c_str(toml, "toml")?;
            Component::from_toml(t, &[]).map_err(err)
        })
    }
}

/// Release a handle and everything it owns. NULL is ignored.
///
/// @pre `h` is NULL or a handle not yet freed.
/// @post `h` is invalid.
#[no_mangle]
pub unsafe extern "C" fn isph_component_free(h: *mut IsphComponent) {
    if h.is_null() {
        return;
    }
    // SAFETY: h came from Box::into_raw in new_with and is freed once (precondition).
    let b = unsafe { Box::from_raw(h) };
    let _ = ffi::catch(move || drop(b));
}

/// The text of the last error on this handle, NUL-terminated.
///
/// @param buf     receives the text; NULL with `len` 0 queries `needed` (ISPH_STATUS_OK,
///                nothing copied).
/// @param len     size of `buf` in bytes.
/// @param needed  receives the size needed including the NUL; may be NULL.
/// @post On ISPH_STATUS_OK with a buffer, `buf` holds the text ("" when there was no
///       error). The last error is left as it was.
#[no_mangle]
pub unsafe extern "C" fn isph_last_error(
    h: *const IsphComponent,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> IsphStatus {
    if h.is_null() {
        return IsphStatus::NullPointer;
    }
    // SAFETY: valid handle by precondition; read only.
    let h = unsafe { &*h };
    let msg = h.last_error.borrow();
    // The last error itself is not touched: a refusal here only has its status.
    // SAFETY: buf NULL or of len bytes, needed NULL or writable (preconditions).
    match unsafe { ffi::copy_out(msg.as_bytes_with_nul(), buf.cast::<u8>(), len, needed) } {
        Ok(()) => IsphStatus::Ok,
        Err(e) => ffi_err(e).0,
    }
}

/// Initialize the component (plugins are told); outputs are those of t = 0.
///
/// @pre Created successfully, not yet initialized.
#[no_mangle]
pub unsafe extern "C" fn isph_initialize(h: *mut IsphComponent) -> IsphStatus {
    // SAFETY: handle checked inside.
    unsafe { with_component(h, |c| c.initialize().map_err(err)) }
}

/// Advance from `t` (the current time) exactly to `t + step`, or to the point of the
/// case's time grid (`time.grid`) that `t + step` lies on within round-off, so that
/// any coupling sequence on the grid gives the same results bit for bit.
///
/// @param report  receives the step report; may be NULL.
/// @pre Initialized, not terminated; `t` equals the current time; `step` > 0, finite,
///      and above the time resolution (a relative 1e-9).
/// @post On ISPH_STATUS_OK the outputs are those of `t + step`. On
///       ISPH_STATUS_CG_NOT_CONVERGED and ISPH_STATUS_SOLVER_ERROR the component is
///       back at `t`.
#[no_mangle]
pub unsafe extern "C" fn isph_do_step(
    h: *mut IsphComponent,
    t: f64,
    step: f64,
    report: *mut IsphStepReport,
) -> IsphStatus {
    // SAFETY: handle checked inside; report checked for NULL.
    unsafe {
        with_component(h, |c| {
            let r = c.do_step(t, step).map_err(err)?;
            let report_value = IsphStepReport {
                substeps: r.substeps,
                cg_iterations_max: r.cg_iterations_max,
                cg_iterations: r.cg_iterations,
                cg_residual: r.cg_residual,
                n_free_surface: r.n_free_surface,
                max_speed: r.max_speed,
            };
            ffi::put_optional(report, report_value);
            Ok(())
        })
    }
}

/// Terminate (plugins are told). Every later call except `isph_last_error` and
/// `isph_component_free` returns ISPH_STATUS_LIFECYCLE_ERROR.
#[no_mangle]
pub unsafe extern "C" fn isph_terminate(h: *mut IsphComponent) -> IsphStatus {
    // SAFETY: handle checked inside.
    unsafe { with_component(h, |c| c.terminate().map_err(err)) }
}

fn alive(c: &Component, call: &'static str) -> Result<(), (IsphStatus, String)> {
    if c.is_terminated() {
        return Err(err(ComponentError::Lifecycle {
            call,
            state: "after terminate",
        }));
    }
    Ok(())
}

/// [`with_component`] for the calls that need a component not yet terminated.
unsafe fn with_live(
    h: *mut IsphComponent,
    call: &'static str,
    f: impl FnOnce(&mut Component) -> Result<(), (IsphStatus, String)>,
) -> IsphStatus {
    // SAFETY: forwarded preconditions; the handle is checked inside.
    unsafe {
        with_component(h, |c| {
            alive(c, call)?;
            f(c)
        })
    }
}

/// [`read_component`] for the read-only calls that need a component not yet terminated.
unsafe fn read_live(
    h: *const IsphComponent,
    call: &'static str,
    f: impl FnOnce(&Component) -> Result<(), (IsphStatus, String)>,
) -> IsphStatus {
    // SAFETY: forwarded preconditions; the handle is checked inside.
    unsafe {
        read_component(h, |c| {
            alive(c, call)?;
            f(c)
        })
    }
}
