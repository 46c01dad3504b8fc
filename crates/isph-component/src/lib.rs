//! `isph-component`: the solver as a step-able co-simulation component.
//!
//! One interface for every embedding: the `isph` CLI, the C ABI (`isph-capi`), C
//! plugins and the iceoryx2 / ROS 2 / FMU adapters.
//!
//! - Lifecycle: [`Component::from_file`] / [`Component::from_toml`], then
//!   [`Component::initialize`], any number of [`Component::do_step`], then
//!   [`Component::terminate`].
//! - Outputs after each step: probe values, the force and moment on every solid body,
//!   the free-surface particles.
//! - Inputs before a step: the rigid motion of bodies marked `movable`.
//! - State: [`Component::save_state`] / [`Component::restore_state`], bit-identical.
//! - Plugins ([`Plugin`]) run around each step.
#![warn(missing_docs)]

mod cplugin;
mod error;
pub mod ffi;
mod grid;
mod motion;
mod plugin;
mod sim;
mod state;
mod types;
mod warn;
pub mod writers;

pub use cplugin::{CPlugin, ISPH_PLUGIN_ABI_VERSION, ISPH_PLUGIN_ENTRY};
pub use error::ComponentError;
pub use isph_core::{BodyLoad, SolverError};
pub use plugin::{FreeSurface, Inputs, ParticleView, Plugin, PluginError, PluginFactory};
pub use types::{
    BodyMeta, Metadata, Outputs, ProbeMeta, RigidMotion, StepReport, MOTION_QUATERNION_TOLERANCE,
};
pub use warn::WarnOnce;

use isph_case::LoadedCase;
use sim::{advanced_pose, Inner, Sim};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Life {
    Created,
    Running,
    Terminated,
}

/// The isph co-simulation component. See the crate documentation.
pub struct Component {
    case: LoadedCase,
    base_dir: Option<PathBuf>,
    sim: Sim,
    meta: Metadata,
    poses: Vec<RigidMotion>,
    outputs: Outputs,
    life: Life,
    plugins: Vec<Box<dyn Plugin>>,
    inputs: Vec<(usize, RigidMotion)>,
}

macro_rules! with_sim {
    ($self:expr, $s:ident => $body:expr) => {
        match &$self.sim {
            Sim::D2($s) => $body,
            Sim::D3($s) => $body,
        }
    };
}
macro_rules! with_sim_mut {
    ($self:expr, $s:ident => $body:expr) => {
        match &mut $self.sim {
            Sim::D2($s) => $body,
            Sim::D3($s) => $body,
        }
    };
}

impl Component {
    /// Create from a case file with `KEY=VALUE` overrides. Plugins of the case's
    /// `[[plugins]]` are loaded now, paths relative to the case file's folder.
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<Self, ComponentError> {
        let case = isph_case::load_file(path, overrides)?;
        let dir = path.parent().map(|p| p.to_path_buf());
        Self::from_case(case, dir)
    }

    /// Create from case text (TOML) with `KEY=VALUE` overrides. Relative plugin paths
    /// are taken from the current directory.
    pub fn from_toml(text: &str, overrides: &[String]) -> Result<Self, ComponentError> {
        let case = isph_case::load_str(text, overrides)?;
        Self::from_case(case, None)
    }

    /// Create from an already loaded case.
    pub fn from_case(case: LoadedCase, base_dir: Option<PathBuf>) -> Result<Self, ComponentError> {
        Self::from_case_with(case, base_dir, &[])
    }

    /// As [`Component::from_case`], with factories for the plugin kinds the component
    /// does not build itself (adapters such as iceoryx2). A `[[plugins]]` entry of a
    /// kind no factory makes is an error naming it.
    pub fn from_case_with(
        case: LoadedCase,
        base_dir: Option<PathBuf>,
        factories: &[&dyn PluginFactory],
    ) -> Result<Self, ComponentError> {
        let (sim, bodies, probes) = match case.dimension {
            2 => {
                let (i, b, p) = Inner::<2>::new(&case)?;
                (Sim::D2(Box::new(i)), b, p)
            }
            _ => {
                let (i, b, p) = Inner::<3>::new(&case)?;
                (Sim::D3(Box::new(i)), b, p)
            }
        };
        let d = case.dimension as usize;
        let meta = Metadata {
            case_name: case.name.clone(),
            dimension: d,
            probes,
            bodies,
            force_unit: if d == 2 { "N/m" } else { "N" },
            moment_unit: if d == 2 { "N m/m" } else { "N m" },
            probe_interval: case.output.probe_interval,
            frame_interval: case.output.frame_interval,
            end_time: case.time.end,
        };
        let mut poses: Vec<RigidMotion> = meta
            .bodies
            .iter()
            .map(|b| RigidMotion::at_rest(b.reference))
            .collect();
        match &sim {
            Sim::D2(s) => s.prescribed_poses(&mut poses),
            Sim::D3(s) => s.prescribed_poses(&mut poses),
        }
        let mut c = Self {
            case,
            base_dir,
            sim,
            meta,
            poses,
            outputs: Outputs::default(),
            life: Life::Created,
            plugins: Vec::new(),
            inputs: Vec::new(),
        };
        c.refresh_outputs();
        let specs = c.case.plugins.clone();
        for spec in &specs {
            let p: Box<dyn Plugin> = match spec {
                isph_case::PluginSpec::C { .. } => {
                    Box::new(CPlugin::load(spec, c.base_dir.as_deref())?)
                }
                _ => {
                    let Some(f) = factories.iter().find(|f| f.kind() == spec.kind()) else {
                        return Err(ComponentError::Plugin {
                            name: spec.name().to_string(),
                            phase: "load",
                            message: format!(
                                "plugins of kind `{k}` are not built into this program \
                                 (run `isph-{p} run`, or build `isph` with \
                                 `--features {k}`)",
                                k = spec.kind(),
                                p = if spec.kind() == "iceoryx2" {
                                    "iox2"
                                } else {
                                    spec.kind()
                                }
                            ),
                        });
                    };
                    f.create(spec, &c.meta)
                        .map_err(|e| ComponentError::Plugin {
                            name: spec.name().to_string(),
                            phase: "load",
                            message: e.to_string(),
                        })?
                }
            };
            c.plugins.push(p);
        }
        Ok(c)
    }

    fn refresh_outputs(&mut self) {
        let mut out = std::mem::take(&mut self.outputs);
        with_sim!(self, s => s.fill_outputs(&mut out, &self.poses));
        out.poses.clone_from(&self.poses);
        self.outputs = out;
    }

    /// The case.
    pub fn case(&self) -> &LoadedCase {
        &self.case
    }
    /// Case metadata: probes, bodies, units.
    pub fn metadata(&self) -> &Metadata {
        &self.meta
    }
    /// Outputs after the last step.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.outputs.time
    }
    /// Wall time per solver phase, accumulated (s): neighbours, assembly, CG, other.
    pub fn phase_times(&self) -> isph_core::PhaseTimes {
        with_sim!(self, s => s.solver.phase_times())
    }
    /// Numbers of fluid and wall particles.
    pub fn particle_counts(&self) -> (usize, usize) {
        with_sim!(self, s => (s.solver.particles().n_fluid(), s.solver.particles().n_wall()))
    }
    /// Fluid particles removed so far because they left the domain (splashes thrown
    /// out of an open tank).
    pub fn lost_particles(&self) -> u64 {
        with_sim!(self, s => s.solver.state().n_lost)
    }
    /// Read-only view of the particles.
    pub fn particles(&self) -> ParticleView<'_> {
        match &self.sim {
            Sim::D2(s) => ParticleView::D2(s.solver.particles()),
            Sim::D3(s) => ParticleView::D3(s.solver.particles()),
        }
    }

    /// Add a plugin (before `initialize`).
    pub fn add_plugin(&mut self, plugin: Box<dyn Plugin>) -> Result<(), ComponentError> {
        if self.life != Life::Created {
            return Err(ComponentError::Lifecycle {
                call: "add_plugin",
                state: "after initialize",
            });
        }
        self.plugins.push(plugin);
        Ok(())
    }

    /// Names of the plugins, in the order they run.
    pub fn plugin_names(&self) -> Vec<String> {
        self.plugins.iter().map(|p| p.name().to_string()).collect()
    }

    fn check_running(&self, call: &'static str) -> Result<(), ComponentError> {
        match self.life {
            Life::Running => Ok(()),
            Life::Created => Err(ComponentError::Lifecycle {
                call,
                state: "before initialize",
            }),
            Life::Terminated => Err(ComponentError::Lifecycle {
                call,
                state: "after terminate",
            }),
        }
    }

    /// Initialize: tell the plugins. Outputs are those of t = 0.
    pub fn initialize(&mut self) -> Result<(), ComponentError> {
        if self.life != Life::Created {
            return Err(ComponentError::Lifecycle {
                call: "initialize",
                state: "twice",
            });
        }
        self.life = Life::Running;
        self.run_plugins("initialize")
    }

    fn run_plugins(&mut self, phase: &'static str) -> Result<(), ComponentError> {
        let view = match &self.sim {
            Sim::D2(s) => ParticleView::D2(s.solver.particles()),
            Sim::D3(s) => ParticleView::D3(s.solver.particles()),
        };
        for p in self.plugins.iter_mut() {
            let name = p.name().to_string();
            let r = ffi::catch(|| match phase {
                "initialize" => p.initialize(&self.meta, &self.outputs, view),
                "after_step" => p.after_step(&self.meta, &self.outputs, view),
                _ => p.terminate(&self.meta, &self.outputs),
            });
            let message = match r {
                Ok(Ok(())) => continue,
                Ok(Err(e)) => e.to_string(),
                Err(panic) => format!("panicked: {panic}"),
            };
            return Err(ComponentError::Plugin {
                name,
                phase,
                message,
            });
        }
        Ok(())
    }

    /// Prescribe the motion of a movable body for the next step.
    pub fn set_body_motion(
        &mut self,
        body: usize,
        motion: RigidMotion,
    ) -> Result<(), ComponentError> {
        if self.life == Life::Terminated {
            return Err(ComponentError::Lifecycle {
                call: "set_body_motion",
                state: "after terminate",
            });
        }
        let b = self
            .meta
            .bodies
            .get(body)
            .ok_or_else(|| ComponentError::UnknownBody(format!("#{body}")))?;
        if !b.movable {
            return Err(ComponentError::NotMovable(b.name.clone()));
        }
        let motion = motion.checked(self.meta.dimension).map_err(|why| {
            ComponentError::InvalidArgument(format!("motion of `{}`: {why}", b.name))
        })?;
        // The walls of a tank move as one: the motion commanded for its first body is
        // every wall's.
        for (pose, b) in self.poses.iter_mut().zip(&self.meta.bodies) {
            if b.group == body {
                *pose = motion;
            }
        }
        Ok(())
    }

    /// The current pose and velocities of every body (at rest for fixed ones).
    pub fn body_motions(&self) -> &[RigidMotion] {
        &self.poses
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Result<usize, ComponentError> {
        self.meta
            .bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| ComponentError::UnknownBody(name.into()))
    }

    /// Index of a probe by name.
    pub fn probe_index(&self, name: &str) -> Result<usize, ComponentError> {
        self.meta
            .probes
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| ComponentError::UnknownProbe(name.into()))
    }

    /// Value of a probe by name.
    pub fn probe(&self, name: &str) -> Result<f64, ComponentError> {
        Ok(self.outputs.probes[self.probe_index(name)?])
    }

    /// Advance from `t` (which must be the current time) exactly to `t + h`, with as
    /// many solver sub-steps as the case's Δt needs, each ending at or before the next
    /// point of the case's time grid (`time.grid`); an end within round-off of a grid
    /// point lands on it, and a step whose end would not move the clock is refused.
    /// Plugins run before and after.
    ///
    /// On a solver error the component rolls back to `t`: nothing is lost, and the
    /// caller may retry (e.g. with a smaller `h`) or stop.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepReport, ComponentError> {
        self.check_running("do_step")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(ComponentError::InvalidArgument(format!(
                "step size h must be positive and finite, got {h}"
            )));
        }
        let now = self.outputs.time;
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(ComponentError::InvalidArgument(format!(
                "do_step from t = {t} s but the component is at t = {now} s"
            )));
        }
        // Plugins may set body inputs first.
        let mut plugins = std::mem::take(&mut self.plugins);
        let r = self.plugins_before_step(&mut plugins, t, h);
        self.plugins = plugins;
        r?;
        let poses = self.poses.clone();
        let rep = with_sim_mut!(self, s => s.advance(&poses, t, h))?;
        // Advance the commanded poses to t + h; the prescribed ones are the motion's
        // at t + h.
        let bodies = &self.meta.bodies;
        for (m, b) in self.poses.iter_mut().zip(bodies) {
            if !bodies[b.group].movable {
                continue;
            }
            let (c, q) = advanced_pose(m, h);
            m.position = c.into();
            m.orientation = [q.w, q.i, q.j, q.k];
        }
        with_sim!(self, s => s.prescribed_poses(&mut self.poses));
        self.outputs.steps += 1;
        self.outputs.report = rep;
        self.refresh_outputs();
        self.run_plugins("after_step")?;
        Ok(rep)
    }

    fn plugins_before_step(
        &mut self,
        plugins: &mut [Box<dyn Plugin>],
        t: f64,
        h: f64,
    ) -> Result<(), ComponentError> {
        let mut requests = std::mem::take(&mut self.inputs);
        let mut result = Ok(());
        for p in plugins.iter_mut() {
            let name = p.name().to_string();
            requests.clear();
            let mut inputs = Inputs::new(&mut requests);
            let r = ffi::catch(|| p.before_step(&self.meta, &self.outputs, t, h, &mut inputs));
            let message = match r {
                Ok(Ok(())) => requests
                    .iter()
                    .find_map(|(b, m)| self.set_body_motion(*b, *m).err())
                    .map(|e| e.to_string()),
                Ok(Err(e)) => Some(e.to_string()),
                Err(panic) => Some(format!("panicked: {panic}")),
            };
            if let Some(message) = message {
                result = Err(ComponentError::Plugin {
                    name,
                    phase: "before_step",
                    message,
                });
                break;
            }
        }
        requests.clear();
        self.inputs = requests;
        result
    }

    /// Number of free-surface fluid particles now.
    pub fn free_surface_count(&self) -> usize {
        self.particles().free_surface().count()
    }

    /// Copy the free-surface particles into caller buffers, 3 components each (z = 0 in
    /// 2D): positions (m) and velocities (m/s). Both buffers need at least
    /// 3·[`Self::free_surface_count`] entries; returns the particle count. Nothing is
    /// written when a buffer is short.
    pub fn copy_free_surface(
        &self,
        pos: &mut [f64],
        vel: &mut [f64],
    ) -> Result<usize, ComponentError> {
        let n = self.free_surface_count();
        if pos.len() < 3 * n || vel.len() < 3 * n {
            return Err(ComponentError::InvalidArgument(format!(
                "free-surface buffers need {} values, got {} and {}",
                3 * n,
                pos.len(),
                vel.len()
            )));
        }
        for (k, (x, u)) in self.particles().free_surface().enumerate() {
            pos[3 * k..3 * k + 3].copy_from_slice(&x);
            vel[3 * k..3 * k + 3].copy_from_slice(&u);
        }
        Ok(n)
    }

    /// Terminate: tell the plugins. Further calls fail with a lifecycle error.
    pub fn terminate(&mut self) -> Result<(), ComponentError> {
        self.check_running("terminate")?;
        self.life = Life::Terminated;
        self.run_plugins("terminate")
    }

    /// Whether `terminate` has been called.
    pub fn is_terminated(&self) -> bool {
        self.life == Life::Terminated
    }

    /// The full state as a versioned byte buffer (see `docs/c-api.md`, "State").
    pub fn save_state(&self) -> Result<Vec<u8>, ComponentError> {
        if self.life == Life::Terminated {
            return Err(ComponentError::Lifecycle {
                call: "save_state",
                state: "after terminate",
            });
        }
        let fp = state::fingerprint(&self.case);
        Ok(
            with_sim!(self, s => state::encode(s.solver.state(), &self.poses, self.outputs.steps, fp)),
        )
    }

    /// Restore a buffer from [`Self::save_state`]. A buffer of another format version,
    /// another case or a corrupted one is rejected and nothing changes.
    pub fn restore_state(&mut self, buf: &[u8]) -> Result<(), ComponentError> {
        if self.life == Life::Terminated {
            return Err(ComponentError::Lifecycle {
                call: "restore_state",
                state: "after terminate",
            });
        }
        let fp = state::fingerprint(&self.case);
        let nb = self.poses.len();
        let steps = with_sim_mut!(self, s => {
            let template = s.solver.state();
            let (st, poses, steps) = state::decode(buf, template, nb, fp)?;
            s.solver.set_state(st)?;
            s.reset_mean();
            s.move_probes(&poses, 0.0);
            self.poses = poses;
            steps
        });
        self.outputs.steps = steps;
        self.outputs.report = StepReport::default();
        self.refresh_outputs();
        Ok(())
    }
}

#[cfg(test)]
mod tests;
