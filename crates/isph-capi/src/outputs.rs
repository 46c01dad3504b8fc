//! The outputs after a step (time, probes, body loads, free surface) and the one input
//! before it (a body's commanded motion).

use super::*;

/// The current simulated time (s).
///
/// @pre `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_time(h: *const IsphComponent, out: *mut f64) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe { read_live(h, "isph_time", |c| put(out, c.time())) }
}

/// Number of probes.
///
/// @pre `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_probe_count(h: *const IsphComponent, out: *mut usize) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe {
        read_live(h, "isph_probe_count", |c| {
            put(out, c.metadata().probes.len())
        })
    }
}

/// Index of a probe by name.
///
/// @pre `name` NUL-terminated, `out` not NULL.
/// @post ISPH_STATUS_UNKNOWN_NAME when there is no such probe.
#[no_mangle]
pub unsafe extern "C" fn isph_probe_index(
    h: *const IsphComponent,
    name: *const c_char,
    out: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; pointers checked for NULL.
    unsafe {
        read_live(h, "isph_probe_index", |c| {
            let n = c_str(name, "name")?;
            put(out, c.probe_index(n).map_err(err)?)
        })
    }
}

/// Value of probe `index` after the last step (SI units).
///
/// @pre `index` < probe count, `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_probe_value(
    h: *const IsphComponent,
    index: usize,
    out: *mut f64,
) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe {
        read_live(h, "isph_probe_value", |c| {
            let v = c.outputs().probes.get(index).copied().ok_or_else(|| {
                (
                    IsphStatus::UnknownName,
                    format!("no probe #{index} (there are {})", c.outputs().probes.len()),
                )
            })?;
            put(out, v)
        })
    }
}

/// All probe values, in case order.
///
/// @param buf     receives `count` values; NULL with `len` 0 queries `needed`
///                (ISPH_STATUS_OK, nothing copied).
/// @param len     capacity of `buf` (values).
/// @param needed  receives the probe count; may be NULL.
/// @post ISPH_STATUS_BUFFER_TOO_SHORT (nothing written) when `len` < count.
#[no_mangle]
pub unsafe extern "C" fn isph_probe_values(
    h: *const IsphComponent,
    buf: *mut f64,
    len: usize,
    needed: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; buffer checked by copy_out.
    unsafe {
        read_live(h, "isph_probe_values", |c| {
            copy_out(&c.outputs().probes, buf, len, needed)
        })
    }
}

/// Number of solid bodies (tank walls, obstacles).
///
/// @pre `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_body_count(h: *const IsphComponent, out: *mut usize) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe {
        read_live(h, "isph_body_count", |c| {
            put(out, c.metadata().bodies.len())
        })
    }
}

/// Index of a body by name (e.g. "tank.right" with `split_walls`).
///
/// @pre `name` NUL-terminated, `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_body_index(
    h: *const IsphComponent,
    name: *const c_char,
    out: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; pointers checked for NULL.
    unsafe {
        read_live(h, "isph_body_index", |c| {
            let n = c_str(name, "name")?;
            put(out, c.body_index(n).map_err(err)?)
        })
    }
}

/// The body of `isph_body_load` and `isph_body_mean_load`: the load `pick` selects.
///
/// # Safety
/// `h` is NULL or a handle of this library; `out` is NULL or writable.
unsafe fn body_load_into(
    h: *const IsphComponent,
    index: usize,
    out: *mut IsphBodyLoad,
    call: &'static str,
    pick: fn(&isph_component::Outputs) -> &Vec<isph_component::BodyLoad>,
) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe {
        read_live(h, call, |c| {
            let l = pick(c.outputs())
                .get(index)
                .ok_or_else(|| (IsphStatus::UnknownName, format!("no body #{index}")))?;
            put(
                out,
                IsphBodyLoad {
                    force: l.force,
                    moment: l.moment,
                },
            )
        })
    }
}

/// Load on body `index` in the last sub-step.
///
/// @pre `index` < body count, `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_body_load(
    h: *const IsphComponent,
    index: usize,
    out: *mut IsphBodyLoad,
) -> IsphStatus {
    // SAFETY: the caller's handle and `out`, both checked inside.
    unsafe { body_load_into(h, index, out, "isph_body_load", |o| &o.loads) }
}

/// Load on body `index` averaged over the last `isph_do_step` (its impulse divided by
/// the step size h; moment about the body's reference point at the end of the step):
/// the load to integrate over a coupling step. Equals `isph_body_load` right after
/// `isph_restore_state`.
///
/// @pre `index` < body count, `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_body_mean_load(
    h: *const IsphComponent,
    index: usize,
    out: *mut IsphBodyLoad,
) -> IsphStatus {
    // SAFETY: the caller's handle and `out`, both checked inside.
    unsafe { body_load_into(h, index, out, "isph_body_mean_load", |o| &o.mean_loads) }
}

/// Prescribe the rigid motion of movable body `index` for the next step.
///
/// @pre `motion` not NULL, finite, unit quaternion; in 2D planar.
/// @post ISPH_STATUS_NOT_MOVABLE for a body not marked `movable` in the case.
#[no_mangle]
pub unsafe extern "C" fn isph_set_body_motion(
    h: *mut IsphComponent,
    index: usize,
    motion: *const IsphRigidMotion,
) -> IsphStatus {
    // SAFETY: handle checked inside; motion checked for NULL.
    unsafe {
        with_live(h, "isph_set_body_motion", |c| {
            let m = ffi::read(motion, "motion").map_err(ffi_err)?;
            c.set_body_motion(
                index,
                RigidMotion {
                    position: m.position,
                    orientation: m.orientation,
                    velocity: m.velocity,
                    angular_velocity: m.angular_velocity,
                },
            )
            .map_err(err)
        })
    }
}

/// Number of free-surface particles now.
///
/// @pre `out` not NULL.
#[no_mangle]
pub unsafe extern "C" fn isph_free_surface_count(
    h: *const IsphComponent,
    out: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; out checked for NULL.
    unsafe {
        read_live(h, "isph_free_surface_count", |c| {
            put(out, c.free_surface_count())
        })
    }
}

/// Free-surface particles: positions (m) and velocities (m/s), 3 values per particle
/// (z = 0 in 2D).
///
/// @param pos, vel  buffers of `len` doubles each; both NULL with `len` 0 query `needed`
///                  (ISPH_STATUS_OK, nothing copied).
/// @param needed    receives 3 × count; may be NULL.
/// @post ISPH_STATUS_BUFFER_TOO_SHORT (nothing written) when `len` < 3 × count.
#[no_mangle]
pub unsafe extern "C" fn isph_free_surface(
    h: *const IsphComponent,
    pos: *mut f64,
    vel: *mut f64,
    len: usize,
    needed: *mut usize,
) -> IsphStatus {
    // SAFETY: handle checked inside; buffers checked before use.
    unsafe {
        read_live(h, "isph_free_surface", |c| {
            let n = 3 * c.free_surface_count();
            ffi::put_optional(needed, n);
            if n == 0 || (pos.is_null() && vel.is_null() && len == 0) {
                return Ok(());
            }
            if pos.is_null() || vel.is_null() {
                return Err(null("pos/vel"));
            }
            if len < n {
                return Err((
                    IsphStatus::BufferTooShort,
                    format!("buffers hold {len}, {n} needed"),
                ));
            }
            // SAFETY: both buffers hold len >= n doubles (precondition, checked size).
            let p = ffi::slice_mut(pos, n, "pos").map_err(ffi_err)?;
            let v = ffi::slice_mut(vel, n, "vel").map_err(ffi_err)?;
            c.copy_free_surface(p, v).map_err(err)?;
            Ok(())
        })
    }
}
