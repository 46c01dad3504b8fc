//! The Model Exchange, Scheduled Execution, event, configuration, clock-interval and
//! derivative entry points: each logs and returns fmi3Error.

use super::super::{unsupported, Fmi3Status};
use std::ffi::c_void;

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3EnterEventMode") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: *mut c_void,
    _value_reference: u32,
    _n_dependencies: *mut usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetNumberOfVariableDependencies") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: *mut c_void,
    _dependent: u32,
    _element_indices_of_dependent: *mut usize,
    _independents: *mut u32,
    _element_indices_of_independents: *mut usize,
    _dependency_kinds: *mut i32,
    _n_dependencies: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetVariableDependencies") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: *mut c_void,
    _unknowns: *const u32,
    _n_unknowns: usize,
    _knowns: *const u32,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetDirectionalDerivative") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: *mut c_void,
    _unknowns: *const u32,
    _n_unknowns: usize,
    _knowns: *const u32,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetAdjointDerivative") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3EnterConfigurationMode") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3ExitConfigurationMode") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _intervals: *mut f64,
    _qualifiers: *mut i32,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetIntervalDecimal") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _counters: *mut u64,
    _resolutions: *mut u64,
    _qualifiers: *mut i32,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetIntervalFraction") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _shifts: *mut f64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetShiftDecimal") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _counters: *mut u64,
    _resolutions: *mut u64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetShiftFraction") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _intervals: *const f64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetIntervalDecimal") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _counters: *const u64,
    _resolutions: *const u64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetIntervalFraction") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _shifts: *const f64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetShiftDecimal") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _counters: *const u64,
    _resolutions: *const u64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetShiftFraction") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3EvaluateDiscreteStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: *mut c_void,
    _discrete_states_need_update: *mut bool,
    _terminate_simulation: *mut bool,
    _nominals_of_continuous_states_changed: *mut bool,
    _values_of_continuous_states_changed: *mut bool,
    _next_event_time_defined: *mut bool,
    _next_event_time: *mut f64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3UpdateDiscreteStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: *mut c_void) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3EnterContinuousTimeMode") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: *mut c_void,
    _no_set_f_m_u_state_prior_to_current_point: bool,
    _enter_event_mode: *mut bool,
    _terminate_simulation: *mut bool,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3CompletedIntegratorStep") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: *mut c_void, _time: f64) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetTime") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: *mut c_void,
    _continuous_states: *const f64,
    _n_continuous_states: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetContinuousStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: *mut c_void,
    _derivatives: *mut f64,
    _n_continuous_states: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetContinuousStateDerivatives") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: *mut c_void,
    _event_indicators: *mut f64,
    _n_event_indicators: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetEventIndicators") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: *mut c_void,
    _continuous_states: *mut f64,
    _n_continuous_states: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetContinuousStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: *mut c_void,
    _nominals: *mut f64,
    _n_continuous_states: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetNominalsOfContinuousStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: *mut c_void,
    _n_event_indicators: *mut usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetNumberOfEventIndicators") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: *mut c_void,
    _n_continuous_states: *mut usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetNumberOfContinuousStates") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetOutputDerivatives") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: *mut c_void,
    _clock_reference: u32,
    _activation_time: f64,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3ActivateModelPartition") }
}
