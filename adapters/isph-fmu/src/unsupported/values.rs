//! The get and set functions of the variable types this FMU has none of (float32,
//! the integers, binary, clocks): each logs and returns fmi3Error.

use super::super::{unsupported, Fmi3Status};
use std::ffi::c_void;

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
