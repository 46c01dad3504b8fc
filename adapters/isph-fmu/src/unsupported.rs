//! The fmi3 entry points this FMU does not support (Model Exchange, Scheduled Execution,
//! clocks, derivatives, other variable types): each logs and returns fmi3Error.
//! Generated from fmi3FunctionTypes.h (FMI 3.0) so every symbol the standard names exists.

use super::{unsupported, Fmi3Status};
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
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut f32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetFloat32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut i8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetInt8") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut u8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetUInt8") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut i16,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetInt16") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut u16,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetUInt16") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut i32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetInt32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut u32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetUInt32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut i64,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetInt64") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut u64,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetUInt64") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _value_sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetBinary") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *mut bool,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3GetClock") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const f32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetFloat32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const i8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetInt8") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const u8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetUInt8") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const i16,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetInt16") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const u16,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetUInt16") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const i32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetInt32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const u32,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetUInt32") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const i64,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetInt64") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const u64,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetUInt64") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _value_sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetBinary") }
}

/// Not supported: returns fmi3Error.
///
/// # Safety
/// `instance` is null or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: *mut c_void,
    _value_references: *const u32,
    _n_value_references: usize,
    _values: *const bool,
) -> Fmi3Status {
    // SAFETY: `unsupported` only checks and reads the instance handle.
    unsafe { unsupported(instance, "fmi3SetClock") }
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
