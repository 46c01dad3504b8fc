//! `isph._isph`: the isph component as a Python extension module (PyO3), re-exported by
//! the `isph` package (`python/isph/__init__.py`, stubs in `__init__.pyi`).
//!
//! The same component as the C ABI, with Python's conventions: names and exceptions
//! (`isph.IsphError` carries the component's message; a bad argument is a
//! `ValueError`, an unknown probe or body a `KeyError`, a malformed case an
//! `isph.CaseError`), SI units, NumPy float64 arrays. Stepping releases the GIL.

use isph_component::{BodyLoad, Component, ComponentError, RigidMotion};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::Path;

create_exception!(
    _isph,
    IsphError,
    PyException,
    "An error of the isph component: the message names what failed and why. After a \
     failed `do_step` the component is back at the step's start time."
);
create_exception!(
    _isph,
    CaseError,
    IsphError,
    "A case file (or an override) that does not parse or validate; the message names the \
     key and its line."
);

fn py_err(e: ComponentError) -> PyErr {
    let msg = e.to_string();
    match e {
        ComponentError::Case(_) => CaseError::new_err(msg),
        ComponentError::UnknownProbe(_) | ComponentError::UnknownBody(_) => {
            PyKeyError::new_err(msg)
        }
        ComponentError::InvalidArgument(_) | ComponentError::NotMovable(_) => {
            PyValueError::new_err(msg)
        }
        _ => IsphError::new_err(msg),
    }
}

/// A Python value as the TOML value of an override (`KEY=VALUE`): bool, int, float,
/// str, or a list/tuple of those; toml_edit writes it (quoting and escaping strings,
/// floats with their shortest round-trip text, `nan` and `inf`), as `apply_overrides`
/// reads it.
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<toml_edit::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(v.extract::<bool>()?.into());
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(v.extract::<i64>()?.into());
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(v.extract::<f64>()?.into());
    }
    if v.is_instance_of::<PyString>() {
        return Ok(v.extract::<String>()?.into());
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items = v
            .try_iter()?
            .map(|x| toml_value(&x?))
            .collect::<PyResult<toml_edit::Array>>()?;
        return Ok(items.into());
    }
    Err(PyValueError::new_err(format!(
        "an override value must be a bool, int, float, str or a list of those, got {}",
        v.get_type().name()?
    )))
}

/// `set={"time.end": 0.5}` as the component's `KEY=VALUE` overrides, in dict order.
fn overrides(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(set) = set else {
        return Ok(vec![]);
    };
    set.iter()
        .map(|(k, v)| {
            let key: String = k
                .extract()
                .map_err(|_| PyValueError::new_err("override keys must be strings"))?;
            Ok(format!("{key}={}", toml_value(&v)?))
        })
        .collect()
}

/// `T` declared `Send` so that a closure holding it may run while the GIL is released.
///
/// `Component` is not `Send` (its plugins may be C libraries with thread affinity), and
/// `Python::allow_threads` asks for `Send` only because it cannot tell that it runs its
/// closure on the calling thread, which it does: the component is used by the thread
/// that holds it and by no other (the class is `unsendable`, so PyO3 refuses calls from
/// any thread but the one that created it).
struct OnThisThread<T>(T);
// SAFETY: only constructed in `Component::step_released`, around a `&mut Component` of
// an `unsendable` pyclass, and consumed by `allow_threads` on the same thread.
unsafe impl<T> Send for OnThisThread<T> {}

/// The isph co-simulation component: a case's solver, stepped by the caller.
///
/// Lifecycle: `Component.from_file(path)` or `Component.from_toml(text)`, then
/// `initialize()`, any number of `do_step(t, h)`, then `terminate()`. Outputs after each
/// step: `probes`, `body_load(name)`, `free_surface()`. Input before a step:
/// `set_body_motion(name, ...)` for bodies marked `movable`. `save_state()` and
/// `restore_state(b)` give back the same results bit for bit.
#[pyclass(name = "Component", module = "isph", unsendable)]
struct PyComponent {
    inner: Component,
}

impl PyComponent {
    fn step_released(&mut self, py: Python<'_>, t: f64, h: f64) -> Result<(), ComponentError> {
        let c = OnThisThread(&mut self.inner);
        py.allow_threads(move || {
            let c = c;
            c.0.do_step(t, h).map(|_| ())
        })
    }
}

/// An (N, 3) float64 NumPy array.
type Points<'py> = Bound<'py, PyArray2<f64>>;

fn load_tuple(l: &BodyLoad) -> ([f64; 3], [f64; 3]) {
    (l.force, l.moment)
}

#[pymethods]
impl PyComponent {
    /// Load a case file; `set` maps dotted keys to values (`{"time.end": 0.5}`), applied
    /// and validated as `isph run --set` does.
    #[staticmethod]
    #[pyo3(signature = (path, set = None))]
    fn from_file(path: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner = Component::from_file(Path::new(path), &overrides(set)?).map_err(py_err)?;
        Ok(Self { inner })
    }

    /// Load a case from TOML text, with optional overrides as in `from_file`. Relative
    /// paths in it are taken from the working directory.
    #[staticmethod]
    #[pyo3(signature = (text, set = None))]
    fn from_toml(text: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let inner = Component::from_toml(text, &overrides(set)?).map_err(py_err)?;
        Ok(Self { inner })
    }

    /// Set up the particles and the plugins; the outputs are then those of t = 0.
    fn initialize(&mut self) -> PyResult<()> {
        self.inner.initialize().map_err(py_err)
    }

    /// Advance from `t` (the current time, s) to `t + h` (s > 0) with as many solver
    /// sub-steps as the case needs; the GIL is released meanwhile. On an error the
    /// component is back at `t` and the exception says why.
    fn do_step(&mut self, py: Python<'_>, t: f64, h: f64) -> PyResult<()> {
        self.step_released(py, t, h).map_err(py_err)
    }

    /// End the run (plugins are told); later calls raise `IsphError`.
    fn terminate(&mut self) -> PyResult<()> {
        self.inner.terminate().map_err(py_err)
    }

    /// The simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The spatial dimension of the case (2 or 3).
    #[getter]
    fn dimension(&self) -> usize {
        self.inner.metadata().dimension
    }

    /// Probe values after the last step, name → value (SI: Pa, kg/m³, m), in case
    /// order. Pressure probes are the Δt-weighted mean over the last `do_step`.
    #[getter]
    fn probes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (m, v) in self
            .inner
            .metadata()
            .probes
            .iter()
            .zip(&self.inner.outputs().probes)
        {
            d.set_item(&m.name, *v)?;
        }
        Ok(d)
    }

    /// The probes' units by name ("Pa", "kg/m^3", "m").
    #[getter]
    fn probe_units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for m in &self.inner.metadata().probes {
            d.set_item(&m.name, m.unit)?;
        }
        Ok(d)
    }

    /// The solid bodies' names, tank first.
    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.inner
            .metadata()
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }

    /// The load on a body in the last solver sub-step: `(force, moment)`, each (x, y,
    /// z); N and N·m in 3D, per metre of span in 2D (z force and x, y moment 0); the
    /// moment about the body's reference point. `KeyError` for an unknown name.
    fn body_load(&self, name: &str) -> PyResult<([f64; 3], [f64; 3])> {
        let b = self.inner.body_index(name).map_err(py_err)?;
        Ok(load_tuple(&self.inner.outputs().loads[b]))
    }

    /// The load on a body averaged over the last `do_step` (its impulse over h), the
    /// one to integrate over a coupling step: `(force, moment)` as in `body_load`.
    fn body_mean_load(&self, name: &str) -> PyResult<([f64; 3], [f64; 3])> {
        let b = self.inner.body_index(name).map_err(py_err)?;
        Ok(load_tuple(&self.inner.outputs().mean_loads[b]))
    }

    /// Prescribe a movable body's motion for the next step: its reference point's
    /// `position` (m) and `orientation` (unit quaternion w, x, y, z, relative to the
    /// initial one) at the step's start, and the `velocity` (m/s) and
    /// `angular_velocity` (rad/s) it holds over the step. In 2D: z = 0, rotation about z
    /// only. `ValueError` for a body that is not movable or a motion that is not finite.
    #[pyo3(signature = (name, position, orientation = [1.0, 0.0, 0.0, 0.0], velocity = [0.0; 3], angular_velocity = [0.0; 3]))]
    fn set_body_motion(
        &mut self,
        name: &str,
        position: [f64; 3],
        orientation: [f64; 4],
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
    ) -> PyResult<()> {
        let b = self.inner.body_index(name).map_err(py_err)?;
        self.inner
            .set_body_motion(
                b,
                RigidMotion {
                    position,
                    orientation,
                    velocity,
                    angular_velocity,
                },
            )
            .map_err(py_err)
    }

    /// The free-surface fluid particles now: `(positions, velocities)`, two float64
    /// NumPy arrays of shape (N, 3) (m, m/s; z = 0 in 2D), filled in one pass and handed
    /// over without a further copy.
    fn free_surface<'py>(&self, py: Python<'py>) -> PyResult<(Points<'py>, Points<'py>)> {
        let n = self.inner.free_surface_count();
        let (mut pos, mut vel) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
        self.inner
            .copy_free_surface(&mut pos, &mut vel)
            .map_err(py_err)?;
        let shape = |v: Vec<f64>| {
            Array2::from_shape_vec((n, 3), v)
                .map_err(|e| IsphError::new_err(e.to_string()))
                .map(|a| a.into_pyarray(py))
        };
        Ok((shape(pos)?, shape(vel)?))
    }

    /// The whole state as bytes (versioned, tied to the case).
    fn save_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let b = self.inner.save_state().map_err(py_err)?;
        Ok(PyBytes::new(py, &b))
    }

    /// Restore a state from `save_state` (same case); `IsphError`, with nothing changed,
    /// for a foreign or damaged one.
    fn restore_state(&mut self, state: &[u8]) -> PyResult<()> {
        self.inner.restore_state(state).map_err(py_err)
    }

    fn __repr__(&self) -> String {
        format!(
            "<isph.Component {:?}, {}D, t = {} s>",
            self.inner.metadata().case_name,
            self.inner.metadata().dimension,
            self.inner.time()
        )
    }
}

/// The isph component as a Python extension module.
#[pymodule]
fn _isph(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyComponent>()?;
    m.add("IsphError", m.py().get_type::<IsphError>())?;
    m.add("CaseError", m.py().get_type::<CaseError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
