//! Every bad input through the C ABI gives an error status and a message, never a crash.

use isph::*;
use std::ffi::{CStr, CString};
use std::path::Path;
use std::ptr::{null, null_mut};

fn case_path() -> CString {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/dam_break_2d.toml");
    CString::new(p.to_str().unwrap()).unwrap()
}

fn new() -> *mut IsphComponent {
    let mut h = null_mut();
    let s = unsafe { isph_component_new_from_file(case_path().as_ptr(), &mut h) };
    assert_eq!(s, IsphStatus::Ok);
    assert!(!h.is_null());
    h
}

fn last_error(h: *mut IsphComponent) -> String {
    let mut need = 0usize;
    let s = unsafe { isph_last_error(h, null_mut(), 0, &mut need) };
    assert_eq!(s, IsphStatus::Ok, "a size query is OK");
    let mut buf = vec![0 as std::ffi::c_char; need];
    let s = unsafe { isph_last_error(h, buf.as_mut_ptr(), buf.len(), &mut need) };
    assert_eq!(s, IsphStatus::Ok);
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn null_handle() {
    let mut v = 0.0;
    unsafe {
        assert_eq!(isph_initialize(null_mut()), IsphStatus::NullPointer);
        assert_eq!(
            isph_do_step(null_mut(), 0.0, 0.01, null_mut()),
            IsphStatus::NullPointer
        );
        assert_eq!(isph_time(null_mut(), &mut v), IsphStatus::NullPointer);
        assert_eq!(isph_terminate(null_mut()), IsphStatus::NullPointer);
        assert_eq!(
            isph_last_error(null(), null_mut(), 0, null_mut()),
            IsphStatus::NullPointer
        );
        assert_eq!(
            isph_component_new_from_file(case_path().as_ptr(), null_mut()),
            IsphStatus::NullPointer
        );
        isph_component_free(null_mut());
    }
}

#[test]
fn null_and_short_buffers() {
    let h = new();
    unsafe {
        assert_eq!(isph_initialize(h), IsphStatus::Ok);
        assert_eq!(isph_time(h, null_mut()), IsphStatus::NullPointer);
        assert!(last_error(h).contains("NULL"));
        let mut need = 0usize;
        // A size query (NULL buffer, length 0) is OK and leaves the last error alone.
        assert_eq!(
            isph_probe_values(h, null_mut(), 0, &mut need),
            IsphStatus::Ok
        );
        assert_eq!(need, 3);
        assert!(last_error(h).contains("NULL"), "{}", last_error(h));
        // A NULL buffer said to hold values is refused.
        assert_eq!(
            isph_probe_values(h, null_mut(), 3, &mut need),
            IsphStatus::NullPointer
        );
        let mut two = [7.0f64; 2];
        assert_eq!(
            isph_probe_values(h, two.as_mut_ptr(), 2, &mut need),
            IsphStatus::BufferTooShort
        );
        assert_eq!(two, [7.0, 7.0], "nothing written on failure");
        assert!(last_error(h).contains("3 needed"), "{}", last_error(h));
        let mut three = [0.0f64; 3];
        assert_eq!(
            isph_probe_values(h, three.as_mut_ptr(), 3, &mut need),
            IsphStatus::Ok
        );
        assert!((three[0] - 0.2).abs() < 0.02, "front {}", three[0]);
        // State buffer: query, short, right.
        assert_eq!(isph_save_state(h, null_mut(), 0, &mut need), IsphStatus::Ok);
        assert!(need > 0);
        let mut st = vec![0u8; need - 1];
        assert_eq!(
            isph_save_state(h, st.as_mut_ptr(), st.len(), null_mut()),
            IsphStatus::BufferTooShort
        );
        st.resize(need, 0);
        assert_eq!(
            isph_save_state(h, st.as_mut_ptr(), st.len(), null_mut()),
            IsphStatus::Ok
        );
        assert_eq!(isph_restore_state(h, st.as_ptr(), st.len()), IsphStatus::Ok);
        assert_eq!(isph_restore_state(h, null(), 10), IsphStatus::NullPointer);
        assert_eq!(
            isph_restore_state(h, st.as_ptr(), st.len() / 2),
            IsphStatus::StateError
        );
        assert!(
            last_error(h).contains("cannot restore"),
            "{}",
            last_error(h)
        );
        // Free surface: short buffer.
        let mut n = 0usize;
        assert_eq!(isph_free_surface_count(h, &mut n), IsphStatus::Ok);
        assert!(n > 0);
        let mut p = vec![0.0; 3 * n];
        let mut u = vec![0.0; 3 * n];
        assert_eq!(
            isph_free_surface(h, p.as_mut_ptr(), u.as_mut_ptr(), 3 * n - 1, &mut need),
            IsphStatus::BufferTooShort
        );
        assert_eq!(need, 3 * n);
        need = 0;
        assert_eq!(
            isph_free_surface(h, null_mut(), null_mut(), 0, &mut need),
            IsphStatus::Ok
        );
        assert_eq!(need, 3 * n);
        assert_eq!(
            isph_free_surface(h, p.as_mut_ptr(), null_mut(), 3 * n, &mut need),
            IsphStatus::NullPointer
        );
        assert_eq!(
            isph_free_surface(h, p.as_mut_ptr(), u.as_mut_ptr(), 3 * n, &mut need),
            IsphStatus::Ok
        );
        assert!(p.iter().all(|v| v.is_finite()));
        isph_component_free(h);
    }
}

#[test]
fn unknown_probe_and_body_names() {
    let h = new();
    let mut i = 0usize;
    let bogus = CString::new("no_such_probe").unwrap();
    unsafe {
        assert_eq!(isph_initialize(h), IsphStatus::Ok);
        assert_eq!(
            isph_probe_index(h, bogus.as_ptr(), &mut i),
            IsphStatus::UnknownName
        );
        assert!(last_error(h).contains("no_such_probe"));
        assert_eq!(
            isph_body_index(h, bogus.as_ptr(), &mut i),
            IsphStatus::UnknownName
        );
        let mut v = 0.0;
        assert_eq!(isph_probe_value(h, 99, &mut v), IsphStatus::UnknownName);
        let mut l = IsphBodyLoad::default();
        assert_eq!(isph_body_load(h, 99, &mut l), IsphStatus::UnknownName);
        assert_eq!(isph_probe_index(h, null(), &mut i), IsphStatus::NullPointer);
        let bad = [0xffu8, 0xfe, 0];
        assert_eq!(
            isph_probe_index(h, bad.as_ptr() as *const _, &mut i),
            IsphStatus::InvalidUtf8
        );
        // A fixed body refuses motion.
        let tank = CString::new("tank.right").unwrap();
        assert_eq!(isph_body_index(h, tank.as_ptr(), &mut i), IsphStatus::Ok);
        let m = IsphRigidMotion {
            orientation: [1.0, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        assert_eq!(isph_set_body_motion(h, i, &m), IsphStatus::NotMovable);
        assert_eq!(isph_set_body_motion(h, i, null()), IsphStatus::NullPointer);
        isph_component_free(h);
    }
}

#[test]
fn bad_step_sizes() {
    let h = new();
    unsafe {
        assert_eq!(
            isph_do_step(h, 0.0, 0.01, null_mut()),
            IsphStatus::LifecycleError
        );
        assert!(last_error(h).contains("before initialize"));
        assert_eq!(isph_initialize(h), IsphStatus::Ok);
        for step in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            assert_eq!(
                isph_do_step(h, 0.0, step, null_mut()),
                IsphStatus::InvalidArgument
            );
        }
        assert!(last_error(h).contains("positive"));
        assert_eq!(
            isph_do_step(h, 1.0, 0.01, null_mut()),
            IsphStatus::InvalidArgument
        );
        let mut r = IsphStepReport::default();
        assert_eq!(isph_do_step(h, 0.0, 0.001, &mut r), IsphStatus::Ok);
        // At rest the CFL step is the case's largest, time.dt = 1e-3 s.
        assert_eq!(r.substeps, 1);
        let mut t = 0.0;
        assert_eq!(isph_time(h, &mut t), IsphStatus::Ok);
        assert_eq!(t, 0.001);
        isph_component_free(h);
    }
}

#[test]
fn case_text_that_is_not_toml() {
    let text = CString::new("this is [not toml").unwrap();
    let mut h = null_mut();
    unsafe {
        let s = isph_component_new_from_toml(text.as_ptr(), &mut h);
        assert_eq!(s, IsphStatus::CaseError);
        assert!(
            !h.is_null(),
            "a failed creation still returns a handle for the message"
        );
        assert!(!last_error(h).is_empty());
        assert_eq!(isph_initialize(h), IsphStatus::LifecycleError);
        isph_component_free(h);
        let s = isph_component_new_from_toml(null(), &mut h);
        assert_eq!(s, IsphStatus::NullPointer);
        isph_component_free(h);
        let missing = CString::new("/nonexistent/case.toml").unwrap();
        assert_eq!(
            isph_component_new_from_file(missing.as_ptr(), &mut h),
            IsphStatus::CaseError
        );
        assert!(last_error(h).contains("nonexistent"), "{}", last_error(h));
        isph_component_free(h);
    }
}

#[test]
fn use_after_terminate() {
    let h = new();
    unsafe {
        assert_eq!(isph_initialize(h), IsphStatus::Ok);
        assert_eq!(isph_terminate(h), IsphStatus::Ok);
        let mut v = 0.0;
        let mut n = 0usize;
        assert_eq!(
            isph_do_step(h, 0.0, 0.01, null_mut()),
            IsphStatus::LifecycleError
        );
        assert!(last_error(h).contains("after terminate"));
        assert_eq!(isph_time(h, &mut v), IsphStatus::LifecycleError);
        assert_eq!(isph_probe_count(h, &mut n), IsphStatus::LifecycleError);
        assert_eq!(
            isph_save_state(h, null_mut(), 0, &mut n),
            IsphStatus::LifecycleError
        );
        assert_eq!(isph_terminate(h), IsphStatus::LifecycleError);
        isph_component_free(h);
    }
}

#[test]
fn versions() {
    assert_eq!(isph_abi_version(), ISPH_ABI_VERSION);
    let (mut a, mut b, mut c) = (9, 9, 9);
    unsafe { isph_version(&mut a, &mut b, &mut c) };
    assert_eq!(
        (a, b, c),
        (ISPH_VERSION_MAJOR, ISPH_VERSION_MINOR, ISPH_VERSION_PATCH)
    );
    unsafe { isph_version(null_mut(), null_mut(), null_mut()) };
    // The crate's version, and the committed header's macros say the same.
    assert_eq!(format!("{a}.{b}.{c}"), env!("CARGO_PKG_VERSION"));
    let header = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../include/isph.h"),
    )
    .unwrap();
    for (name, v) in [("MAJOR", a), ("MINOR", b), ("PATCH", c)] {
        let line = format!("#define ISPH_VERSION_{name} {v}\n");
        assert!(header.contains(&line), "include/isph.h lacks {line}");
    }
}

/// A CG that reaches its iteration cap is its own status (retryable with a smaller
/// step), not the generic solver error, and the step rolls back.
#[test]
fn a_cg_that_does_not_converge_has_its_own_status() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases/dam_break_2d.toml");
    let text = std::fs::read_to_string(p)
        .unwrap()
        .replace("[ppe]\n", "[ppe]\nmax_iterations = 1\n")
        .replace("d0 = 0.01", "d0 = 0.04");
    let text = CString::new(text).unwrap();
    let mut h = null_mut();
    unsafe {
        assert_eq!(
            isph_component_new_from_toml(text.as_ptr(), &mut h),
            IsphStatus::Ok
        );
        assert_eq!(isph_initialize(h), IsphStatus::Ok);
        assert_eq!(
            isph_do_step(h, 0.0, 0.01, null_mut()),
            IsphStatus::CgNotConverged
        );
        assert!(
            last_error(h).contains("did not converge"),
            "{}",
            last_error(h)
        );
        // The read calls take a const handle, and still record their errors.
        let r: *const IsphComponent = h;
        let mut t = 1.0;
        assert_eq!(isph_time(r, &mut t), IsphStatus::Ok);
        assert_eq!(t, 0.0, "the step rolled back");
        assert_eq!(isph_time(r, null_mut()), IsphStatus::NullPointer);
        assert!(last_error(h).contains("NULL"), "{}", last_error(h));
        isph_component_free(h);
    }
}
