//! Particle state as a plain structure of arrays.

use nalgebra::SVector;

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    /// A fluid particle.
    Fluid = 0,
    /// A dummy wall particle of a solid body (Asai 2012, Sec. 2.6).
    Wall = 1,
}

/// Body index stored for fluid particles.
pub const NO_BODY: u16 = u16::MAX;

/// All particles of a run, structure of arrays. Every array has the same length.
///
/// The solver keeps the arrays sorted by neighbour-search cell; `id` is the stable
/// identity of a particle (its index in the initial set).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Particles<const D: usize> {
    /// Position (m).
    pub pos: Vec<SVector<f64, D>>,
    /// Velocity (m/s). For wall particles: the body's velocity at the particle.
    pub vel: Vec<SVector<f64, D>>,
    /// Kernel-summed density ⟨ρ⟩ (kg/m³), Asai 2012, Eq. (3.2).
    pub rho: Vec<f64>,
    /// Pressure (Pa), as the last corrector applied it to the velocity (with the air
    /// ghosts it applies max(p, 0), the no-tension clamp).
    pub p: Vec<f64>,
    /// With the incremental pressure correction, the density-invariance (α-term)
    /// pressure of the last solve (Pa), kept apart from `p`: it displaces the particles
    /// and never enters the velocity, the wall loads or the next step's memory; zero
    /// otherwise.
    pub p_alpha: Vec<f64>,
    /// Fluid or wall.
    pub kind: Vec<Kind>,
    /// Index of the solid body a wall particle belongs to; [`NO_BODY`] for fluid.
    pub body: Vec<u16>,
    /// Stable particle id.
    pub id: Vec<u32>,
    /// Free-surface flag of the last step (fluid only).
    pub free_surface: Vec<bool>,
    /// Reference density of the α-term per particle (kg/m³): its kernel-summed
    /// density in the initial configuration (spec §4.3).
    pub rho_ref: Vec<f64>,
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Keep only the first `n` particles.
    pub fn truncate(&mut self, n: usize) {
        self.pos.truncate(n);
        self.vel.truncate(n);
        self.rho.truncate(n);
        self.p.truncate(n);
        self.p_alpha.truncate(n);
        self.kind.truncate(n);
        self.body.truncate(n);
        self.id.truncate(n);
        self.free_surface.truncate(n);
        self.rho_ref.truncate(n);
    }
    /// Append one particle at rest.
    pub fn push(&mut self, pos: SVector<f64, D>, kind: Kind, body: u16) {
        let id = self.pos.len() as u32;
        self.pos.push(pos);
        self.vel.push(SVector::zeros());
        self.rho.push(0.0);
        self.p.push(0.0);
        self.p_alpha.push(0.0);
        self.kind.push(kind);
        self.body.push(body);
        self.id.push(id);
        self.free_surface.push(false);
        self.rho_ref.push(0.0);
    }
    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.kind.iter().filter(|k| **k == Kind::Fluid).count()
    }
    /// Number of wall particles.
    pub fn n_wall(&self) -> usize {
        self.len() - self.n_fluid()
    }
    /// Check that every array has the same length.
    pub fn is_consistent(&self) -> bool {
        let n = self.pos.len();
        [
            self.vel.len(),
            self.rho.len(),
            self.p.len(),
            self.p_alpha.len(),
            self.kind.len(),
            self.body.len(),
            self.id.len(),
            self.free_surface.len(),
            self.rho_ref.len(),
        ]
        .iter()
        .all(|&l| l == n)
    }
    /// Kinetic energy of the fluid, ½ Σ m |u|² (J, or J/m in 2D).
    pub fn kinetic_energy(&self, mass: f64) -> f64 {
        self.vel
            .iter()
            .zip(&self.kind)
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(v, _)| 0.5 * mass * v.norm_squared())
            .sum()
    }
}
