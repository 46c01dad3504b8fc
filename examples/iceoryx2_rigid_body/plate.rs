//! A spring-mounted plate: m dv/dt = F_x − k (x − x0) − c v, dx/dt = v, advanced once
//! per coupling step h with symplectic Euler (v first; the solver then moves the body
//! by v h). The same model and arithmetic as `examples/c_plugin_rigid_body/plate.c`.

/// Plate parameters (per metre of span in 2D) and state.
#[derive(Debug, Clone)]
pub struct SpringPlate {
    /// Mass (kg/m).
    pub mass: f64,
    /// Spring stiffness (N/m per metre of span).
    pub stiffness: f64,
    /// Damping (N s/m per metre of span).
    pub damping: f64,
    /// Rest position (m): the first position seen.
    pub x0: Option<f64>,
    /// Velocity (m/s).
    pub v: f64,
}

impl SpringPlate {
    /// A plate at rest.
    pub fn new(mass: f64, stiffness: f64, damping: f64) -> Self {
        Self {
            mass,
            stiffness,
            damping,
            x0: None,
            v: 0.0,
        }
    }

    /// Advance over a coupling step `h` from position `x` under force `fx`; returns the
    /// velocity to prescribe for the step.
    pub fn advance(&mut self, x: f64, fx: f64, h: f64) -> f64 {
        let x0 = *self.x0.get_or_insert(x);
        let a = (fx - self.stiffness * (x - x0) - self.damping * self.v) / self.mass;
        self.v += h * a;
        self.v
    }
}
