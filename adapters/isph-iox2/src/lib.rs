//! `isph-iox2`: the iceoryx2 shared-memory adapter of isph.
//!
//! A plugin of the component ([`Iox2Plugin`], made by [`Iox2Factory`] for
//! `[[plugins]] kind = "iceoryx2"`). After every coupling step it publishes, zero-copy,
//! under a service prefix (default `isph/<case name>`):
//! - `<prefix>/probes`: `[f64]`, the probe values in case order;
//! - `<prefix>/loads`: `[BodyLoadV1]`, force, moment and pose of every body;
//! - `<prefix>/free_surface`: `[SurfaceParticleV1]`, a dynamic slice;
//!
//! each sample with a [`StepHeaderV1`] user header (step, time, counts, layout
//! version), then notifies the event `<prefix>/step`. It takes [`BodyCommandV1`]
//! motions of movable bodies from `<prefix>/commands` and applies the latest before the
//! next step; in lockstep mode it waits for the consumer's command marked
//! [`COMMAND_LAST`] before each step, and stops with an error after the timeout.
//!
//! [`Consumer`] is the other side, for Rust consumers and the tests. The layout is
//! documented with offsets in `docs/iceoryx2.md`.
#![warn(missing_docs)]

mod consumer;
pub mod wire;

pub use consumer::{Consumer, StepSnapshot};
pub use wire::*;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use isph_case::{Iceoryx2Settings, PluginSpec};
use isph_component::{
    Inputs, Metadata, Outputs, ParticleView, Plugin, PluginError, PluginFactory, RigidMotion,
    WarnOnce,
};
use std::fmt::Display;
use std::time::{Duration, Instant};

/// What went wrong in the adapter.
#[derive(Debug, thiserror::Error)]
pub enum Iox2Error {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: cannot {what} `{service}`: {message}")]
    Ipc {
        /// What was being done ("create the publisher of", ...).
        what: &'static str,
        /// The service or node.
        service: String,
        /// iceoryx2's error.
        message: String,
    },
    /// Lockstep: no command for the step arrived in time.
    #[error(
        "lockstep: no command marked last for step {step} (t = {time:.6} s) on `{service}` \
         within {timeout:.3} s; is the consumer running?"
    )]
    Timeout {
        /// The step waited for.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// The command service.
        service: String,
        /// The timeout (s).
        timeout: f64,
    },
}

fn ipc<'a, E: Display>(what: &'static str, service: &'a str) -> impl FnOnce(E) -> Iox2Error + 'a {
    move |e| Iox2Error::Ipc {
        what,
        service: service.to_string(),
        message: e.to_string(),
    }
}

/// Silence iceoryx2's "no config file" notice unless `IOX2_LOG_LEVEL` asks otherwise.
pub fn init_logging() {
    set_log_level_from_env_or(LogLevel::Error);
}

/// Ring-buffer depth of each subscriber (samples a consumer may fall behind before the
/// oldest is overwritten: the adapter never blocks on a slow reader).
pub const SUBSCRIBER_BUFFER: usize = 16;
/// Subscribers per output service.
pub const MAX_SUBSCRIBERS: usize = 4;
/// Publishers of commands (consumers driving bodies).
pub const MAX_COMMAND_PUBLISHERS: usize = 4;

pub(crate) type Svc = ipc::Service;

/// Open or create one output service of slices with a step header.
fn output_service<T: std::fmt::Debug + ZeroCopySend + 'static>(
    node: &Node<Svc>,
    name: &str,
) -> Result<
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, [T], StepHeaderV1>,
    Iox2Error,
> {
    let sn: ServiceName = name.try_into().map_err(ipc("name the service", name))?;
    node.service_builder(&sn)
        .publish_subscribe::<[T]>()
        .user_header::<StepHeaderV1>()
        .history_size(1)
        .subscriber_max_buffer_size(SUBSCRIBER_BUFFER)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_publishers(1)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(ipc("open or create the service", name))
}

fn event_service(
    node: &Node<Svc>,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, Iox2Error> {
    let sn: ServiceName = name.try_into().map_err(ipc("name the service", name))?;
    node.service_builder(&sn)
        .event()
        .open_or_create()
        .map_err(ipc("open or create the event", name))
}

fn command_service(
    node: &Node<Svc>,
    name: &str,
) -> Result<
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, BodyCommandV1, ()>,
    Iox2Error,
> {
    let sn: ServiceName = name.try_into().map_err(ipc("name the service", name))?;
    node.service_builder(&sn)
        .publish_subscribe::<BodyCommandV1>()
        .history_size(0)
        .subscriber_max_buffer_size(64)
        .max_subscribers(2)
        .max_publishers(MAX_COMMAND_PUBLISHERS)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(ipc("open or create the service", name))
}

/// Nodes of dead processes now registered.
fn dead_nodes() -> u64 {
    let mut n = 0;
    let _ = Node::<Svc>::list(Config::global_config(), |s| {
        if matches!(s, NodeState::Dead(_)) {
            n += 1;
        }
        CallbackProgression::Continue
    });
    n
}

/// A node that does not take over SIGINT/SIGTERM (the program keeps its own handling),
/// after removing the nodes of killed processes (iceoryx2 does so when a node is
/// created; the explicit call covers a configuration that turns that off). Returns the
/// node and the number of dead nodes removed.
fn new_node(name: &str) -> Result<(Node<Svc>, u64), Iox2Error> {
    let nn = NodeName::new(name).map_err(ipc("name the node", name))?;
    let before = dead_nodes();
    let node = NodeBuilder::new()
        .name(&nn)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(ipc("create the node", name))?;
    node.try_cleanup_dead_nodes();
    Ok((node, before.saturating_sub(dead_nodes())))
}

/// The adapter plugin. See the crate documentation.
pub struct Iox2Plugin {
    name: String,
    settings: Iceoryx2Settings,
    names: ServiceNames,
    // Ports before the node: they are dropped first.
    probes: Publisher<Svc, [f64], StepHeaderV1>,
    loads: Publisher<Svc, [BodyLoadV1], StepHeaderV1>,
    free_surface: Option<Publisher<Svc, [SurfaceParticleV1], StepHeaderV1>>,
    step_event: Notifier<Svc>,
    layout: Publisher<Svc, [u8], ()>,
    commands: Subscriber<Svc, BodyCommandV1, ()>,
    command_event: Listener<Svc>,
    _node: Node<Svc>,
    /// Latest motion per body not yet applied.
    pending: Vec<Option<RigidMotion>>,
    /// Bodies (or bad indices) already reported as not movable.
    warned: WarnOnce,
    load_buf: Vec<BodyLoadV1>,
    cleaned: u64,
}

impl Iox2Plugin {
    /// Create the node, clean up nodes of dead processes, open or create the services.
    pub fn new(settings: &Iceoryx2Settings, meta: &Metadata) -> Result<Self, Iox2Error> {
        init_logging();
        let prefix = settings
            .prefix
            .clone()
            .unwrap_or_else(|| default_prefix(&meta.case_name));
        let names = ServiceNames::new(&prefix);
        // A killed adapter or consumer leaves its node and ports behind; they are
        // removed so that the services can be reopened and stale ports do not fill the
        // limits.
        let (node, cleaned) = new_node(&format!("isph-iox2 {prefix}"))?;
        if cleaned > 0 {
            eprintln!("isph-iox2: cleaned up {cleaned} dead node(s) left by killed processes");
        }
        let probes = output_service::<f64>(&node, &names.probes)?
            .publisher_builder()
            .initial_max_slice_len(meta.probes.len().max(1))
            .create()
            .map_err(ipc("create the publisher of", &names.probes))?;
        let loads = output_service::<BodyLoadV1>(&node, &names.loads)?
            .publisher_builder()
            .initial_max_slice_len(meta.bodies.len().max(1))
            .create()
            .map_err(ipc("create the publisher of", &names.loads))?;
        let free_surface = if settings.free_surface {
            Some(
                output_service::<SurfaceParticleV1>(&node, &names.free_surface)?
                    .publisher_builder()
                    .initial_max_slice_len(256)
                    .allocation_strategy(AllocationStrategy::PowerOfTwo)
                    .create()
                    .map_err(ipc("create the publisher of", &names.free_surface))?,
            )
        } else {
            None
        };
        let step_event = event_service(&node, &names.step_event)?
            .notifier_builder()
            .create()
            .map_err(ipc("create the notifier of", &names.step_event))?;
        let layout = {
            let sn: ServiceName = names
                .layout
                .as_str()
                .try_into()
                .map_err(ipc("name the service", &names.layout))?;
            let text = layout_json(meta);
            node.service_builder(&sn)
                .publish_subscribe::<[u8]>()
                .history_size(1)
                .subscriber_max_buffer_size(1)
                .max_subscribers(MAX_SUBSCRIBERS)
                .max_publishers(1)
                .open_or_create()
                .map_err(ipc("open or create the service", &names.layout))?
                .publisher_builder()
                .initial_max_slice_len(text.len())
                .create()
                .map_err(ipc("create the publisher of", &names.layout))?
        };
        let commands = command_service(&node, &names.commands)?
            .subscriber_builder()
            .create()
            .map_err(ipc("create the subscriber of", &names.commands))?;
        let command_event = event_service(&node, &names.command_event)?
            .listener_builder()
            .create()
            .map_err(ipc("create the listener of", &names.command_event))?;
        Ok(Self {
            name: settings.name.clone(),
            settings: settings.clone(),
            names,
            probes,
            loads,
            free_surface,
            step_event,
            layout,
            commands,
            command_event,
            _node: node,
            pending: vec![None; meta.bodies.len()],
            warned: WarnOnce::default(),
            load_buf: Vec::with_capacity(meta.bodies.len()),
            cleaned,
        })
    }

    /// The service names in use.
    pub fn service_names(&self) -> &ServiceNames {
        &self.names
    }

    /// Dead nodes removed when the adapter started.
    pub fn cleaned_dead_nodes(&self) -> u64 {
        self.cleaned
    }

    fn header(&self, meta: &Metadata, out: &Outputs, n_fs: usize) -> StepHeaderV1 {
        StepHeaderV1 {
            layout_version: LAYOUT_VERSION,
            dimension: meta.dimension as u32,
            step: out.steps,
            solver_steps: out.solver_steps,
            time: out.time,
            n_probes: out.probes.len() as u32,
            n_bodies: out.loads.len() as u32,
            n_free_surface: n_fs as u32,
            reserved: 0,
        }
    }

    /// Publish the outputs of this step, then notify.
    fn publish(
        &mut self,
        meta: &Metadata,
        out: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), Iox2Error> {
        // Deliver the layout (sent once, kept as history) to consumers that joined since.
        self.layout
            .update_connections()
            .map_err(ipc("update the connections of", &self.names.layout))?;
        let n_fs = particles.free_surface().count();
        let head = self.header(
            meta,
            out,
            if self.free_surface.is_some() { n_fs } else { 0 },
        );

        let mut s = self
            .probes
            .loan_slice_uninit(out.probes.len())
            .map_err(ipc("loan a sample of", &self.names.probes))?;
        *s.user_header_mut() = head;
        s.write_from_slice(&out.probes)
            .send()
            .map_err(ipc("send on", &self.names.probes))?;

        self.load_buf.clear();
        self.load_buf.extend(
            out.mean_loads
                .iter()
                .zip(&out.poses)
                .map(|(l, m)| BodyLoadV1 {
                    force: l.force,
                    moment: l.moment,
                    reference: m.position,
                    orientation: m.orientation,
                    velocity: m.velocity,
                    angular_velocity: m.angular_velocity,
                }),
        );
        let mut s = self
            .loads
            .loan_slice_uninit(self.load_buf.len())
            .map_err(ipc("loan a sample of", &self.names.loads))?;
        *s.user_header_mut() = head;
        s.write_from_slice(&self.load_buf)
            .send()
            .map_err(ipc("send on", &self.names.loads))?;

        if let Some(fs) = &self.free_surface {
            let mut s = fs
                .loan_slice_uninit(n_fs)
                .map_err(ipc("loan a sample of", &self.names.free_surface))?;
            *s.user_header_mut() = head;
            let mut it = particles
                .free_surface()
                .map(|(position, velocity)| SurfaceParticleV1 { position, velocity });
            s.write_from_fn(|_| it.next().unwrap_or_default())
                .send()
                .map_err(ipc("send on", &self.names.free_surface))?;
        }
        self.step_event
            .notify()
            .map_err(ipc("notify", &self.names.step_event))?;
        Ok(())
    }

    /// Take every command waiting; note the latest motion per movable body. Returns
    /// whether a command marked last for `step` was among them.
    fn drain_commands(&mut self, meta: &Metadata, step: u64) -> Result<bool, Iox2Error> {
        let mut go = false;
        while let Some(sample) = self
            .commands
            .receive()
            .map_err(ipc("receive from", &self.names.commands))?
        {
            let c = *sample.payload();
            if self.settings.lockstep && c.step < step {
                continue; // an answer to an earlier step, already superseded
            }
            if c.step > step {
                // No consumer can answer a step not yet published: a malformed command
                // (it would also count as this step's go in lockstep).
                self.warned.warn("isph-iox2", "future step", || {
                    format!(
                        "ignoring a command for step {}, which is not published yet (the \
                         newest is step {step})",
                        c.step
                    )
                });
                continue;
            }
            if c.flags & COMMAND_MOTION != 0 {
                match meta.bodies.get(c.body as usize) {
                    Some(b) if b.movable => {
                        let m = RigidMotion {
                            position: c.position,
                            orientation: c.orientation,
                            velocity: c.velocity,
                            angular_velocity: c.angular_velocity,
                        };
                        // A bad motion is ignored and reported once per body and
                        // fault, as the ROS 2 adapter does: a consumer's fault must
                        // not stop the run.
                        match m.checked(meta.dimension) {
                            Ok(m) => self.pending[c.body as usize] = Some(m),
                            Err(why) => {
                                let key = format!("motion {} {}", c.body, WarnOnce::kind(&why));
                                self.warned.warn("isph-iox2", &key, || {
                                    format!(
                                        "ignoring a command for body {} `{}`: {why}",
                                        c.body, b.name
                                    )
                                });
                            }
                        }
                    }
                    other => {
                        let n = meta.bodies.len();
                        self.warned.warn(
                            "isph-iox2",
                            &format!("body {}", c.body),
                            || match other {
                                Some(b) => format!(
                                    "ignoring commands for body {} `{}`: it is not movable (set \
                                 `movable = true` in the case)",
                                    c.body, b.name
                                ),
                                None => format!(
                                    "ignoring commands for body {}: the case has {n} bodies",
                                    c.body
                                ),
                            },
                        );
                    }
                }
            }
            if c.flags & COMMAND_LAST != 0 && c.step >= step {
                go = true;
            }
        }
        Ok(go)
    }

    fn deliver_history(&self) -> Result<(), Iox2Error> {
        let n = &self.names;
        self.probes
            .update_connections()
            .map_err(ipc("update the connections of", &n.probes))?;
        self.loads
            .update_connections()
            .map_err(ipc("update the connections of", &n.loads))?;
        if let Some(fs) = &self.free_surface {
            fs.update_connections()
                .map_err(ipc("update the connections of", &n.free_surface))?;
        }
        self.layout
            .update_connections()
            .map_err(ipc("update the connections of", &n.layout))?;
        self.step_event
            .notify()
            .map_err(ipc("notify", &n.step_event))?;
        Ok(())
    }

    fn wait_for_go(&mut self, meta: &Metadata, step: u64, time: f64) -> Result<(), Iox2Error> {
        let timeout = Duration::from_secs_f64(self.settings.timeout);
        let start = Instant::now();
        loop {
            if self.drain_commands(meta, step)? {
                return Ok(());
            }
            let left = timeout.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Err(Iox2Error::Timeout {
                    step,
                    time,
                    service: self.names.commands.clone(),
                    timeout: self.settings.timeout,
                });
            }
            // A consumer that joined after this step was published gets it from the
            // history now (iceoryx2 delivers history when the publisher updates its
            // connections), and a wake-up.
            self.deliver_history()?;
            // Sleep until the consumer's event, but look again at least every 50 ms in
            // case a notification raced with the drain above.
            self.command_event
                .timed_wait(|_| {}, left.min(Duration::from_millis(50)))
                .map_err(ipc("wait on", &self.names.command_event))?;
        }
    }
}

impl Plugin for Iox2Plugin {
    fn name(&self) -> &str {
        &self.name
    }

    fn initialize(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let text = layout_json(meta);
        self.layout
            .loan_slice_uninit(text.len())
            .map_err(ipc("loan a sample of", &self.names.layout))?
            .write_from_slice(text.as_bytes())
            .send()
            .map_err(ipc("send on", &self.names.layout))?;
        self.publish(meta, outputs, particles)?;
        Ok(())
    }

    fn before_step(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        _t: f64,
        _h: f64,
        inputs: &mut Inputs<'_>,
    ) -> Result<(), PluginError> {
        if self.settings.lockstep {
            self.wait_for_go(meta, outputs.steps, outputs.time)?;
        } else {
            self.drain_commands(meta, outputs.steps)?;
        }
        for (b, m) in self.pending.iter_mut().enumerate() {
            if let Some(m) = m.take() {
                inputs.set_body_motion(b, m);
            }
        }
        Ok(())
    }

    fn after_step(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.publish(meta, outputs, particles)?;
        Ok(())
    }
}

/// Makes [`Iox2Plugin`]s for `[[plugins]] kind = "iceoryx2"`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Iox2Factory;

impl PluginFactory for Iox2Factory {
    fn kind(&self) -> &'static str {
        "iceoryx2"
    }
    fn create(&self, spec: &PluginSpec, meta: &Metadata) -> Result<Box<dyn Plugin>, PluginError> {
        let PluginSpec::Iceoryx2(s) = spec else {
            return Err(format!("not an iceoryx2 plugin entry (kind `{}`)", spec.kind()).into());
        };
        Ok(Box::new(Iox2Plugin::new(s, meta)?))
    }
}
