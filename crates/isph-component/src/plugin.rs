//! The plugin interface run around each step.

use crate::{Metadata, Outputs, RigidMotion};
use isph_core::Particles;

/// Error a plugin returns; any error type converts into it.
pub type PluginError = Box<dyn std::error::Error + Send + Sync>;

/// Read-only particles of the run, in either dimension.
#[derive(Debug, Clone, Copy)]
pub enum ParticleView<'a> {
    /// A 2D run.
    D2(&'a Particles<2>),
    /// A 3D run.
    D3(&'a Particles<3>),
}

impl<'a> ParticleView<'a> {
    /// The free-surface fluid particles in particle order: (position, velocity), with
    /// z = 0 in 2D. What the adapters publish and `Component::copy_free_surface`
    /// copies; allocates nothing.
    pub fn free_surface(&self) -> FreeSurface<'a> {
        FreeSurface { view: *self, i: 0 }
    }
}

/// Iterator over the free-surface fluid particles of a [`ParticleView`].
#[derive(Debug, Clone)]
pub struct FreeSurface<'a> {
    view: ParticleView<'a>,
    i: usize,
}

impl Iterator for FreeSurface<'_> {
    type Item = ([f64; 3], [f64; 3]);
    fn next(&mut self) -> Option<Self::Item> {
        fn find<const D: usize>(p: &Particles<D>, i: &mut usize) -> Option<([f64; 3], [f64; 3])> {
            while *i < p.len() {
                let k = *i;
                *i += 1;
                if p.kind[k] == isph_core::Kind::Fluid && p.free_surface[k] {
                    let (mut x, mut u) = ([0.0; 3], [0.0; 3]);
                    x[..D].copy_from_slice(p.pos[k].as_slice());
                    u[..D].copy_from_slice(p.vel[k].as_slice());
                    return Some((x, u));
                }
            }
            None
        }
        match self.view {
            ParticleView::D2(p) => find(p, &mut self.i),
            ParticleView::D3(p) => find(p, &mut self.i),
        }
    }
}

/// Body inputs a plugin may set before a step.
pub struct Inputs<'a> {
    requests: &'a mut Vec<(usize, RigidMotion)>,
}

impl<'a> Inputs<'a> {
    pub(crate) fn new(requests: &'a mut Vec<(usize, RigidMotion)>) -> Self {
        Self { requests }
    }
    /// Prescribe the motion of movable body `body` (index in [`Metadata::bodies`]) for
    /// the coming step. It is validated when the plugin returns; a bad request fails
    /// the step with an error naming the plugin.
    pub fn set_body_motion(&mut self, body: usize, motion: RigidMotion) {
        self.requests.push((body, motion));
    }
}

/// A plugin: told of initialization, sees the outputs after every step, may set the
/// inputs of movable bodies before the next one, and is told of termination.
///
/// A plugin that returns an error or panics stops the run with
/// [`crate::ComponentError::Plugin`] naming it; the solver state stays consistent.
pub trait Plugin {
    /// Name used in errors.
    fn name(&self) -> &str;
    /// Called once by `initialize`, with the outputs of t = 0.
    fn initialize(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let _ = (meta, outputs, particles);
        Ok(())
    }
    /// Called at the start of `do_step(t, h)`, before the solver advances.
    fn before_step(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        t: f64,
        h: f64,
        inputs: &mut Inputs<'_>,
    ) -> Result<(), PluginError> {
        let _ = (meta, outputs, t, h, inputs);
        Ok(())
    }
    /// Called at the end of every `do_step` with the new outputs.
    fn after_step(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError>;
    /// Called once by `terminate`.
    fn terminate(&mut self, meta: &Metadata, outputs: &Outputs) -> Result<(), PluginError> {
        let _ = (meta, outputs);
        Ok(())
    }
}

/// Makes the plugins of a `[[plugins]]` kind that the component does not build itself
/// (the adapters: iceoryx2, ROS 2). Handed to [`crate::Component::from_case_with`].
pub trait PluginFactory: Sync {
    /// The kind it makes, as spelled in the case (`kind = "iceoryx2"`).
    fn kind(&self) -> &'static str;
    /// Make the plugin of one `[[plugins]]` entry of that kind.
    fn create(
        &self,
        spec: &isph_case::PluginSpec,
        meta: &Metadata,
    ) -> Result<Box<dyn Plugin>, PluginError>;
}
