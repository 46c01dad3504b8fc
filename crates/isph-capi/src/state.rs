//! Saving and restoring the component's whole state.

use super::*;

/// Save the full state into a caller buffer (versioned, tied to the case).
///
/// @param buf     receives the bytes; NULL with `len` 0 queries `needed`
///                (ISPH_STATUS_OK, nothing copied).
/// @param needed  receives the size in bytes; may be NULL.
/// @post ISPH_STATUS_BUFFER_TOO_SHORT (nothing written) when `len` is too small.
#[no_mangle]
pub unsafe extern "C" fn isph_save_state(
    h: *const IsphComponent,
    buf: *mut u8,
    len: usize,
    needed: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; buffer checked by copy_out.
    unsafe {
        read_component(h, |c| {
            let s = c.save_state().map_err(err)?;
            copy_out(&s, buf, len, needed)
        })
    }
}

/// Restore a state saved by `isph_save_state` (same case, same format version).
///
/// @pre `buf` holds `len` bytes.
/// @post ISPH_STATUS_STATE_ERROR (nothing changed) for a foreign or damaged buffer.
#[no_mangle]
pub unsafe extern "C" fn isph_restore_state(
    h: *mut IsphComponent,
    buf: *const u8,
    len: usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; buf checked for NULL, holds len bytes.
    unsafe {
        with_component(h, |c| {
            if buf.is_null() {
                return Err(null("buf"));
            }
            let s = ffi::slice(buf, len, "buf").map_err(ffi_err)?;
            c.restore_state(s).map_err(err)
        })
    }
}
