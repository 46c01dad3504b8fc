//! The FMU-state functions: get, set, free, serialize and deserialize a copy of the
//! whole state (solver, bodies, inputs), which a master's rollback needs.

use super::*;

/// `fmi3GetFMUState`: a copy of the whole state (solver, bodies, inputs).
///
/// # Safety
/// `instance` is null or live; `state` is writable and holds null or a state of this
/// FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: *mut c_void,
    state: *mut *mut c_void,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3GetFMUState", |i| {
            if state.is_null() {
                return Err(Failure {
                    status: status::ERROR,
                    message: "null FMUState pointer".into(),
                });
            }
            let s = i.save()?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(s)) as *mut c_void;
            } else {
                *(*state as *mut SavedState) = s;
            }
            Ok(status::OK)
        })
    }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// `instance` is null or live; `state` is null or a state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: *mut c_void, state: *mut c_void) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SetFMUState", |i| {
            if state.is_null() {
                return Err(Failure {
                    status: status::ERROR,
                    message: "null FMUState".into(),
                });
            }
            i.restore(&*(state as *const SavedState))
                .map(|_| status::OK)
        })
    }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// `instance` is null or live; `state` is null or points at null or a state of this
/// FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: *mut c_void,
    state: *mut *mut c_void,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3FreeFMUState", |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut SavedState));
                *state = std::ptr::null_mut();
            }
            Ok(status::OK)
        })
    }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// `instance` is null or live; `state` a state of this FMU; `size` writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SerializedFMUStateSize", |_| {
            if state.is_null() {
                return Err(Failure {
                    status: status::ERROR,
                    message: "null FMUState".into(),
                });
            }
            ffi::put(
                size,
                (*(state as *const SavedState)).to_bytes().len(),
                "size",
            )?;
            Ok(status::OK)
        })
    }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// `instance` is null or live; `state` a state of this FMU; `bytes` holds `size`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: *mut c_void,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3SerializeFMUState", |_| {
            if state.is_null() {
                return Err(Failure {
                    status: status::ERROR,
                    message: "null FMUState".into(),
                });
            }
            let b = (*(state as *const SavedState)).to_bytes();
            if size != b.len() {
                return Err(Failure {
                    status: status::ERROR,
                    message: format!("buffer of {size} bytes for a state of {}", b.len()),
                });
            }
            slice_mut(bytes, size)?.copy_from_slice(&b);
            Ok(status::OK)
        })
    }
}

/// `fmi3DeserializeFMUState`.
///
/// # Safety
/// `instance` is null or live; `bytes` holds `size`; `state` writable, null or a
/// state of this FMU.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi3Status {
    // SAFETY: contract of this function.
    unsafe {
        with(instance, "fmi3DeserializeFMUState", |_| {
            if state.is_null() {
                return Err(Failure {
                    status: status::ERROR,
                    message: "null FMUState pointer".into(),
                });
            }
            let s = SavedState::from_bytes(slice(bytes, size)?).map_err(|m| Failure {
                status: status::ERROR,
                message: m,
            })?;
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(s)) as *mut c_void;
            } else {
                *(*state as *mut SavedState) = s;
            }
            Ok(status::OK)
        })
    }
}
