//! What every C boundary of isph needs, in one place: the panic boundary and its
//! message, NULL-checked slices, strings and out-parameters, and the buffer convention
//! (a size query with a NULL buffer). Used by the C ABI (`isph-capi`), the FMU
//! (`isph-fmu`) and the C-plugin loader (this crate's `cplugin`), each of which maps
//! an [`FfiError`] to its own status (an `IsphStatus`, an `fmi3Status`, a plugin error).

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A pointer or buffer argument that a C caller got wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FfiError {
    /// A pointer that must not be NULL was.
    #[error("`{0}` is NULL")]
    Null(String),
    /// A string argument is not UTF-8.
    #[error("`{0}` is not UTF-8")]
    InvalidUtf8(String),
    /// The caller's buffer is shorter than the data.
    #[error("`{what}` holds {len}, {needed} needed")]
    BufferTooShort {
        /// The buffer's name.
        what: String,
        /// Its length (elements).
        len: usize,
        /// The length the data needs (elements).
        needed: usize,
    },
}

/// The text of a caught panic's payload ("panic" when it is neither `&str` nor
/// `String`).
pub fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".into()
    }
}

/// Run `f`, turning a panic into `Err` with its message: nothing unwinds across a C
/// boundary (which would abort the caller's process).
pub fn catch<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(panic_message)
}

/// A caller's NUL-terminated UTF-8 string `what`.
///
/// # Safety
/// `p` is NULL or points at a NUL-terminated string that outlives `'a`.
pub unsafe fn c_str<'a>(p: *const c_char, what: &str) -> Result<&'a str, FfiError> {
    if p.is_null() {
        return Err(FfiError::Null(what.into()));
    }
    // SAFETY: non-null and NUL-terminated by the contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| FfiError::InvalidUtf8(what.into()))
}

/// A NUL-terminated string from C, invalid UTF-8 replaced; `None` for NULL. For text a
/// peer reports (names, error messages), where a wrong byte should not hide the rest.
///
/// # Safety
/// As [`c_str`].
pub unsafe fn c_str_lossy(p: *const c_char) -> Option<String> {
    // SAFETY: non-null and NUL-terminated by the contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}

/// The caller's array `what` of `n` elements; NULL only with `n` = 0.
///
/// # Safety
/// `p` is NULL or points at `n` valid elements that outlive `'a`.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], FfiError> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(FfiError::Null(what.into()));
    }
    // SAFETY: non-null and `n` elements by the contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// As [`slice`], writable.
///
/// # Safety
/// `p` is NULL or points at `n` writable elements, not aliased, that outlive `'a`.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], FfiError> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(FfiError::Null(what.into()));
    }
    // SAFETY: non-null and `n` writable elements by the contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Read the caller's value `what`, which must not be NULL.
///
/// # Safety
/// `p` is NULL or points at a valid `T`.
pub unsafe fn read<T: Copy>(p: *const T, what: &str) -> Result<T, FfiError> {
    if p.is_null() {
        return Err(FfiError::Null(what.into()));
    }
    // SAFETY: non-null and valid by the contract.
    Ok(unsafe { p.read() })
}

/// Write `v` to the out-parameter `what`, which must not be NULL.
///
/// # Safety
/// `out` is NULL or points at a writable `T`.
pub unsafe fn put<T>(out: *mut T, v: T, what: &str) -> Result<(), FfiError> {
    if out.is_null() {
        return Err(FfiError::Null(what.into()));
    }
    // SAFETY: non-null and writable by the contract.
    unsafe { out.write(v) };
    Ok(())
}

/// Write `v` to an optional out-parameter: NULL means the caller does not want it.
///
/// # Safety
/// `out` is NULL or points at a writable `T`.
pub unsafe fn put_optional<T>(out: *mut T, v: T) {
    if !out.is_null() {
        // SAFETY: non-null and writable by the contract.
        unsafe { out.write(v) };
    }
}

/// Copy `src` into the caller's buffer `buf` of `len` elements and report its length
/// in `needed` (optional), also when the buffer is too short. A NULL `buf` with `len`
/// 0 is a size query: `Ok`, with `needed` set and nothing copied.
///
/// # Safety
/// `buf` is NULL or holds `len` writable elements; `needed` is NULL or writable.
pub unsafe fn copy_out<T: Copy>(
    src: &[T],
    buf: *mut T,
    len: usize,
    needed: *mut usize,
) -> Result<(), FfiError> {
    // SAFETY: forwarded contract.
    unsafe { put_optional(needed, src.len()) };
    if src.is_empty() || (buf.is_null() && len == 0) {
        return Ok(());
    }
    if buf.is_null() {
        return Err(FfiError::Null("buf".into()));
    }
    if len < src.len() {
        return Err(FfiError::BufferTooShort {
            what: "buf".into(),
            len,
            needed: src.len(),
        });
    }
    // SAFETY: buf is non-null and holds at least src.len() elements (len checked).
    unsafe { std::ptr::copy_nonoverlapping(src.as_ptr(), buf, src.len()) };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_short_and_query_buffers_are_told_apart() {
        let src = [1.0, 2.0, 3.0];
        let mut needed = 0usize;
        // SAFETY: every pointer below is NULL or points at a live local of its length.
        unsafe {
            assert_eq!(copy_out(&src, std::ptr::null_mut(), 0, &mut needed), Ok(()));
            assert_eq!(needed, 3);
            let mut short = [0.0; 2];
            let e = copy_out(&src, short.as_mut_ptr(), 2, &mut needed).unwrap_err();
            assert_eq!(e.to_string(), "`buf` holds 2, 3 needed");
            assert_eq!(short, [0.0; 2], "a refused copy writes nothing");
            let e = copy_out(&src, std::ptr::null_mut(), 3, std::ptr::null_mut()).unwrap_err();
            assert_eq!(e, FfiError::Null("buf".into()));
            let mut buf = [0.0; 4];
            copy_out(&src, buf.as_mut_ptr(), 4, std::ptr::null_mut()).unwrap();
            assert_eq!(buf, [1.0, 2.0, 3.0, 0.0]);
            assert_eq!(slice::<u8>(std::ptr::null(), 0, "a"), Ok(&[][..]));
            assert!(slice::<u8>(std::ptr::null(), 1, "a").is_err());
            assert_eq!(
                c_str(c"\xff".as_ptr(), "name"),
                Err(FfiError::InvalidUtf8("name".into()))
            );
            assert_eq!(
                c_str_lossy(c"ab\xff".as_ptr()).as_deref(),
                Some("ab\u{fffd}")
            );
            assert_eq!(
                put(std::ptr::null_mut(), 1u8, "out"),
                Err(FfiError::Null("out".into()))
            );
        }
        assert_eq!(catch(|| -> u8 { panic!("boom") }), Err("boom".to_string()));
    }
}
