//! Third-party plugins in C: a shared library exporting [`ISPH_PLUGIN_ENTRY`], which
//! returns a table of callbacks ([`IsphPluginV1`], declared for C in
//! `include/isph_plugin.h`).

use crate::RigidMotion;
use crate::{ComponentError, Inputs, Metadata, Outputs, ParticleView, Plugin, PluginError};
use isph_case::PluginSpec;
use std::ffi::{c_char, c_void, CString};
use std::path::Path;

/// ABI version of the C plugin table; a library reporting another is refused.
pub const ISPH_PLUGIN_ABI_VERSION: u32 = 1;
/// Name of the entry point a C plugin library exports.
pub const ISPH_PLUGIN_ENTRY: &str = "isph_plugin_v1";

/// Outputs handed to C callbacks. `loads` has 6 values per body: fx, fy, fz, mx, my, mz.
#[repr(C)]
pub struct IsphPluginOutputs {
    time: f64,
    steps: u64,
    probes: *const f64,
    n_probes: usize,
    loads: *const f64,
    n_bodies: usize,
}

/// A rigid motion in C layout (see [`RigidMotion`]).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct IsphPluginMotion {
    position: [f64; 3],
    orientation: [f64; 4],
    velocity: [f64; 3],
    angular_velocity: [f64; 3],
}

/// The callback table (ABI version 1). Callbacks return 0 on success.
#[repr(C)]
pub struct IsphPluginV1 {
    abi_version: u32,
    create: Option<
        unsafe extern "C" fn(
            config: *const c_char,
            case_name: *const c_char,
            dimension: u32,
            n_probes: usize,
            probe_names: *const *const c_char,
            n_bodies: usize,
            body_names: *const *const c_char,
        ) -> *mut c_void,
    >,
    before_step: Option<
        unsafe extern "C" fn(
            user: *mut c_void,
            out: *const IsphPluginOutputs,
            t: f64,
            h: f64,
            motions: *mut IsphPluginMotion,
            set: *mut u8,
        ) -> i32,
    >,
    after_step:
        Option<unsafe extern "C" fn(user: *mut c_void, out: *const IsphPluginOutputs) -> i32>,
    terminate:
        Option<unsafe extern "C" fn(user: *mut c_void, out: *const IsphPluginOutputs) -> i32>,
    destroy: Option<unsafe extern "C" fn(user: *mut c_void)>,
    last_error: Option<unsafe extern "C" fn(user: *mut c_void) -> *const c_char>,
}

/// A loaded C plugin.
pub struct CPlugin {
    name: String,
    config: CString,
    table: *const IsphPluginV1,
    user: *mut c_void,
    loads: Vec<f64>,
    motions: Vec<IsphPluginMotion>,
    set: Vec<u8>,
    // Kept last so that it is dropped after the table and user data are released.
    _lib: libloading::Library,
}

impl CPlugin {
    /// Load the library of a `[[plugins]]` entry of kind `c`, relative paths from
    /// `base`.
    pub fn load(spec: &PluginSpec, base: Option<&Path>) -> Result<Self, ComponentError> {
        let PluginSpec::C { name, path, config } = spec else {
            return Err(ComponentError::Plugin {
                name: spec.name().to_string(),
                phase: "load",
                message: format!("kind `{}` is not a C plugin", spec.kind()),
            });
        };
        let err = |m: String| ComponentError::Plugin {
            name: name.clone(),
            phase: "load",
            message: m,
        };
        let mut p = std::path::PathBuf::from(path);
        if p.is_relative() {
            if let Some(b) = base {
                p = b.join(p);
            }
        }
        // SAFETY: loading a library runs its initialisers; the path comes from the case,
        // whose author chose to run this plugin.
        let lib = unsafe { libloading::Library::new(&p) }
            .map_err(|e| err(format!("cannot load {}: {e}", p.display())))?;
        // SAFETY: the symbol is declared in include/isph_plugin.h with this signature.
        let entry: libloading::Symbol<unsafe extern "C" fn() -> *const IsphPluginV1> =
            unsafe { lib.get(ISPH_PLUGIN_ENTRY.as_bytes()) }
                .map_err(|e| err(format!("{} has no `{ISPH_PLUGIN_ENTRY}`: {e}", p.display())))?;
        // SAFETY: calling the entry point as declared; it returns a static table or null.
        let table = unsafe { entry() };
        if table.is_null() {
            return Err(err(format!("`{ISPH_PLUGIN_ENTRY}` returned null")));
        }
        // SAFETY: non-null pointer to a table the library keeps alive while loaded.
        let v = unsafe { (*table).abi_version };
        if v != ISPH_PLUGIN_ABI_VERSION {
            return Err(err(format!(
                "plugin ABI version {v}, this build needs {ISPH_PLUGIN_ABI_VERSION}"
            )));
        }
        let config =
            CString::new(config.as_str()).map_err(|_| err("config contains a NUL byte".into()))?;
        Ok(Self {
            name: name.clone(),
            config,
            table,
            user: std::ptr::null_mut(),
            loads: Vec::new(),
            motions: Vec::new(),
            set: Vec::new(),
            _lib: lib,
        })
    }

    fn table(&self) -> &IsphPluginV1 {
        // SAFETY: checked non-null at load; valid while `_lib` is loaded.
        unsafe { &*self.table }
    }

    fn c_outputs(&mut self, out: &Outputs) -> IsphPluginOutputs {
        self.loads.clear();
        for l in &out.loads {
            self.loads.extend_from_slice(&l.force);
            self.loads.extend_from_slice(&l.moment);
        }
        IsphPluginOutputs {
            time: out.time,
            steps: out.steps,
            probes: out.probes.as_ptr(),
            n_probes: out.probes.len(),
            loads: self.loads.as_ptr(),
            n_bodies: out.loads.len(),
        }
    }

    fn failure(&self, code: i32) -> PluginError {
        let msg = match self.table().last_error {
            Some(f) => {
                // SAFETY: the plugin's own error accessor on its own user data; it
                // returns NULL or a NUL-terminated string it owns.
                unsafe { crate::ffi::c_str_lossy(f(self.user)) }.unwrap_or_default()
            }
            None => String::new(),
        };
        format!(
            "returned {code}{}{msg}",
            if msg.is_empty() { "" } else { ": " }
        )
        .into()
    }
}

impl Plugin for CPlugin {
    fn name(&self) -> &str {
        &self.name
    }
    fn initialize(
        &mut self,
        meta: &Metadata,
        _: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let Some(create) = self.table().create else {
            return Err("the table has no `create`".into());
        };
        let cs = |s: &str| CString::new(s).unwrap_or_default();
        let case = cs(&meta.case_name);
        let probes: Vec<CString> = meta.probes.iter().map(|p| cs(&p.name)).collect();
        let bodies: Vec<CString> = meta.bodies.iter().map(|b| cs(&b.name)).collect();
        let pp: Vec<*const c_char> = probes.iter().map(|s| s.as_ptr()).collect();
        let bp: Vec<*const c_char> = bodies.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: every pointer is valid for the duration of the call, lengths match.
        let user = unsafe {
            create(
                self.config.as_ptr(),
                case.as_ptr(),
                meta.dimension as u32,
                pp.len(),
                pp.as_ptr(),
                bp.len(),
                bp.as_ptr(),
            )
        };
        if user.is_null() {
            return Err("`create` returned null".into());
        }
        self.user = user;
        Ok(())
    }
    fn before_step(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        t: f64,
        h: f64,
        inputs: &mut Inputs<'_>,
    ) -> Result<(), PluginError> {
        let Some(f) = self.table().before_step else {
            return Ok(());
        };
        let o = self.c_outputs(out);
        let n = out.loads.len();
        // Pre-filled with the current poses, so a plugin can integrate from them.
        self.motions.clear();
        self.motions
            .extend(out.poses.iter().map(|m| IsphPluginMotion {
                position: m.position,
                orientation: m.orientation,
                velocity: m.velocity,
                angular_velocity: m.angular_velocity,
            }));
        self.set.clear();
        self.set.resize(n, 0);
        // SAFETY: `o` points into buffers alive for the call; `motions` and `set` hold
        // n_bodies entries each.
        let code = unsafe {
            f(
                self.user,
                &o,
                t,
                h,
                self.motions.as_mut_ptr(),
                self.set.as_mut_ptr(),
            )
        };
        if code != 0 {
            return Err(self.failure(code));
        }
        for (b, m) in self.motions.iter().enumerate() {
            if self.set[b] != 0 {
                inputs.set_body_motion(
                    b,
                    RigidMotion {
                        position: m.position,
                        orientation: m.orientation,
                        velocity: m.velocity,
                        angular_velocity: m.angular_velocity,
                    },
                );
            }
        }
        Ok(())
    }
    fn after_step(
        &mut self,
        _: &Metadata,
        out: &Outputs,
        _: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let f = self.table().after_step;
        self.call_with_outputs(f, out)
    }
    fn terminate(&mut self, _: &Metadata, out: &Outputs) -> Result<(), PluginError> {
        let f = self.table().terminate;
        self.call_with_outputs(f, out)
    }
}

type OutputsCallback = unsafe extern "C" fn(*mut c_void, *const IsphPluginOutputs) -> i32;

impl CPlugin {
    fn call_with_outputs(
        &mut self,
        f: Option<OutputsCallback>,
        out: &Outputs,
    ) -> Result<(), PluginError> {
        let Some(f) = f else {
            return Ok(());
        };
        let o = self.c_outputs(out);
        // SAFETY: `o` points into buffers alive for the call; user data is the plugin's.
        let code = unsafe { f(self.user, &o) };
        if code != 0 {
            return Err(self.failure(code));
        }
        Ok(())
    }
}

impl Drop for CPlugin {
    fn drop(&mut self) {
        if self.user.is_null() {
            return;
        }
        if let Some(f) = self.table().destroy {
            // SAFETY: releasing the plugin's own user data exactly once.
            unsafe { f(self.user) };
        }
    }
}
