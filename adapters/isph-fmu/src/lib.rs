//! `isph-fmu`: the isph component as an FMI 3.0 Co-Simulation FMU.
//!
//! The shared library exports every `fmi3*` function of the standard (those outside
//! Co-Simulation return fmi3Error); [`model`] derives the variables from the bundled
//! case, for both the modelDescription.xml that `isph-fmu-bundle` writes and the value
//! references the binary serves. docs/fmu.md describes the FMU.
//!
//! Why not `fmi-export`: its derive macro fixes the variables at compile time, while
//! this FMU's come from its case (one output per probe, per body load component), and
//! fmi-export 0.3 leaves the FMU-state functions unimplemented (`todo!`), which
//! rollback needs. The C API here is small and checked by fmpy and the `fmi` crate.
#![warn(missing_docs)]

mod fmu_state;
pub mod instance;
pub mod model;
mod unsupported;

use instance::{status, Failure, Instance, SavedState};
use isph_component::ffi;
use std::ffi::{c_char, c_void, CString};
use std::path::PathBuf;

/// fmi3Status as returned over the C ABI.
pub type Fmi3Status = i32;

/// fmi3LogMessageCallback.
pub type LogCallback = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        status: i32,
        category: *const c_char,
        message: *const c_char,
    ),
>;

const MAGIC: u64 = 0x4953_5048_464d_5533; // "ISPHFMU3"

struct Handle {
    magic: u64,
    env: *mut c_void,
    log: LogCallback,
    inst: Instance,
}

fn send_log(env: *mut c_void, log: LogCallback, name: &str, st: i32, category: &str, msg: &str) {
    let Some(cb) = log else { return };
    let c = CString::new(category).unwrap_or_default();
    let m = CString::new(format!("[{name}] {msg}").replace('\0', " ")).unwrap_or_default();
    // SAFETY: the master gave this callback and environment at instantiation; the
    // strings live until it returns.
    unsafe { cb(env, st, c.as_ptr(), m.as_ptr()) };
}

impl Handle {
    fn log(&self, st: i32, msg: &str) {
        // Errors are always reported; other messages only with logging on.
        if st >= status::WARNING || self.inst.logging_on {
            let cat = if st >= status::WARNING {
                "logStatusError"
            } else {
                "logEvents"
            };
            send_log(self.env, self.log, &self.inst.name, st, cat, msg);
        }
    }
}

/// The handle behind an instance pointer, if it is one of ours.
///
/// # Safety
/// `p` is null or a pointer returned by `fmi3InstantiateCoSimulation` and not freed.
unsafe fn handle<'a>(p: *mut c_void) -> Option<&'a mut Handle> {
    if p.is_null() {
        return None;
    }
    // SAFETY: by the contract above `p` points at a live `Handle`.
    let h = unsafe { &mut *(p as *mut Handle) };
    (h.magic == MAGIC).then_some(h)
}

/// Log and return fmi3Error for an entry point this FMU does not support.
///
/// # Safety
/// As [`handle`].
unsafe fn unsupported(instance: *mut c_void, name: &str) -> Fmi3Status {
    // SAFETY: forwarded contract.
    if let Some(h) = unsafe { handle(instance) } {
        h.log(
            status::ERROR,
            &format!("{name} is not supported: this FMU is Co-Simulation only"),
        );
    }
    status::ERROR
}

/// Run `f` on the instance behind `instance`, catching panics; failures are logged and
/// turned into their status.
///
/// # Safety
/// As [`handle`].
unsafe fn with<F>(instance: *mut c_void, call: &str, f: F) -> Fmi3Status
where
    F: FnOnce(&mut Instance) -> Result<Fmi3Status, Failure>,
{
    // SAFETY: forwarded contract.
    let Some(h) = (unsafe { handle(instance) }) else {
        return status::ERROR;
    };
    match ffi::catch(|| f(&mut h.inst)) {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => {
            h.log(e.status, &format!("{call}: {}", e.message));
            e.status
        }
        Err(m) => {
            h.log(status::FATAL, &format!("{call}: internal error: {m}"));
            status::FATAL
        }
    }
}

/// A slice from a C array, checked: null is only allowed for length 0.
///
/// # Safety
/// `p` is null or points at `n` valid elements.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], Failure> {
    // SAFETY: forwarded contract.
    Ok(unsafe { ffi::slice(p, n, "array") }?)
}

/// As [`slice`], mutable.
///
/// # Safety
/// `p` is null or points at `n` writable elements.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Result<&'a mut [T], Failure> {
    // SAFETY: forwarded contract.
    Ok(unsafe { ffi::slice_mut(p, n, "array") }?)
}

fn same_len(n_vr: usize, n_v: usize) -> Result<(), Failure> {
    if n_vr != n_v {
        return Err(Failure {
            status: status::ERROR,
            message: format!("{n_vr} value references but {n_v} values (all are scalars)"),
        });
    }
    Ok(())
}

/// `fmi3GetVersion`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`: switches non-error messages on or off (categories ignored).
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SetDebugLogging", |i| {
            i.logging_on = logging_on;
            Ok(status::OK)
        })
    }
}

/// `fmi3InstantiateCoSimulation`: reads `resources/case.toml`. Returns null on failure
/// (the reason goes to `logMessage`).
///
/// # Safety
/// String arguments are null or NUL-terminated; the callback is null or callable.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: LogCallback,
    _intermediate_update: *const c_void,
) -> *mut c_void {
    let r = ffi::catch(|| {
        // SAFETY: NUL-terminated or null by the contract.
        let s = |p: *const c_char| -> Option<String> { unsafe { ffi::c_str_lossy(p) } };
        let name = s(instance_name).unwrap_or_else(|| "isph".into());
        let fail = |m: String| {
            send_log(
                instance_environment,
                log_message,
                &name,
                status::ERROR,
                "logStatusError",
                &m,
            );
            std::ptr::null_mut::<c_void>()
        };
        if event_mode_used {
            return fail("event mode is not supported by this FMU".into());
        }
        let Some(token) = s(instantiation_token) else {
            return fail("no instantiation token".into());
        };
        let Some(res) = s(resource_path) else {
            return fail("no resource path: the FMU needs resources/case.toml".into());
        };
        let res = res.strip_prefix("file://").unwrap_or(&res).to_string();
        match Instance::new(&name, &token, &PathBuf::from(res), logging_on) {
            Ok(inst) => Box::into_raw(Box::new(Handle {
                magic: MAGIC,
                env: instance_environment,
                log: log_message,
                inst,
            })) as *mut c_void,
            Err(m) => fail(m),
        }
    });
    r.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateModelExchange`: not supported (returns null).
#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _instance_environment: *mut c_void,
    _log_message: LogCallback,
) -> *mut c_void {
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: not supported (returns null).
#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _instance_environment: *mut c_void,
    _log_message: LogCallback,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> *mut c_void {
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `instance` is null or a live instance, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    // SAFETY: contract of this function.
    if unsafe { handle(instance) }.is_some() {
        // SAFETY: created by Box::into_raw in fmi3InstantiateCoSimulation.
        let mut h = unsafe { Box::from_raw(instance as *mut Handle) };
        h.magic = 0;
        let _ = ffi::catch(move || drop(h));
    }
}

/// `fmi3EnterInitializationMode`.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3EnterInitializationMode", |i| {
            i.enter_initialization(start_time).map(|_| status::OK)
        })
    }
}

/// `fmi3ExitInitializationMode`: builds and initializes the simulation.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3ExitInitializationMode", |i| {
            i.exit_initialization().map(|_| status::OK)
        })
    }
}

/// `fmi3EnterStepMode`: nothing to do (no event mode).
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe { with(instance, "fmi3EnterStepMode", |_| Ok(status::OK)) }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3Terminate", |i| {
            i.terminate().map(|_| status::OK)
        })
    }
}

/// `fmi3Reset`.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3Reset", |i| {
            i.reset();
            Ok(status::OK)
        })
    }
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3GetFloat64", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let out = slice_mut(values, n_values)?;
            i.get_f64(vr, out).map(|_| status::OK)
        })
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SetFloat64", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let v = slice(values, n_values)?;
            i.set_f64(vr, v).map(|_| status::OK)
        })
    }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *mut bool,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3GetBoolean", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let out = slice_mut(values, n_values)?;
            i.get_bool(vr, out).map(|_| status::OK)
        })
    }
}

/// `fmi3SetBoolean`.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *const bool,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SetBoolean", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let v = slice(values, n_values)?;
            i.set_bool(vr, v).map(|_| status::OK)
        })
    }
}

/// `fmi3GetString`: pointers valid until the next call on this instance.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3GetString", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let out = slice_mut(values, n_values)?;
            let ptrs = i.get_str(vr)?;
            out.copy_from_slice(&ptrs);
            Ok(status::OK)
        })
    }
}

/// `fmi3SetString`.
///
/// # Safety
/// `instance` is null or live; the arrays hold their lengths; strings NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SetString", |i| {
            same_len(n_value_references, n_values)?;
            let vr = slice(value_references, n_value_references)?;
            let v = slice(values, n_values)?;
            let mut s = Vec::with_capacity(v.len());
            for &p in v {
                // SAFETY: null or NUL-terminated by the contract.
                s.push(ffi::c_str_lossy(p).ok_or_else(|| Failure {
                    status: status::ERROR,
                    message: "null string".into(),
                })?);
            }
            i.set_str(vr, &s).map(|_| status::OK)
        })
    }
}

/// `fmi3DoStep`.
///
/// # Safety
/// `instance` is null or live; the out-pointers are null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    // SAFETY: contract of this function; each out-pointer is checked for null.
    unsafe {
        let put = |p: *mut bool, v: bool| ffi::put_optional(p, v);
        put(event_handling_needed, false);
        put(early_return, false);
        put(terminate_simulation, false);
        with(instance, "fmi3DoStep", |i| {
            let r = i.do_step(current_communication_point, communication_step_size);
            let (st, t, term) = match &r {
                Ok(d) => (status::OK, d.time, d.terminate),
                Err(f) => (f.status, current_communication_point, false),
            };
            ffi::put_optional(last_successful_time, t);
            put(terminate_simulation, term);
            r.map(|_| st)
        })
    }
}
