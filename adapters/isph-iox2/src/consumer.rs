//! The consumer side: a Rust process that reads the adapter's outputs and sends
//! body commands back (used by `examples/iceoryx2_rigid_body` and the tests).

use crate::{
    init_logging, ipc, new_node, BodyCommandV1, BodyLoadV1, Iox2Error, ServiceNames, StepHeaderV1,
    SurfaceParticleV1, Svc, COMMAND_LAST, COMMAND_MOTION,
};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Everything the adapter published for one coupling step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepSnapshot {
    /// The step header.
    pub header: StepHeaderV1,
    /// Probe values, case order.
    pub probes: Vec<f64>,
    /// Body loads and poses, case order.
    pub loads: Vec<BodyLoadV1>,
    /// Free-surface particles (empty unless the consumer asked for them).
    pub free_surface: Vec<SurfaceParticleV1>,
}

/// A consumer connected to one adapter prefix.
pub struct Consumer {
    names: ServiceNames,
    probes: Subscriber<Svc, [f64], StepHeaderV1>,
    loads: Subscriber<Svc, [BodyLoadV1], StepHeaderV1>,
    free_surface: Option<Subscriber<Svc, [SurfaceParticleV1], StepHeaderV1>>,
    step_event: Listener<Svc>,
    commands: Publisher<Svc, BodyCommandV1, ()>,
    command_event: Notifier<Svc>,
    _node: Node<Svc>,
    q_probes: VecDeque<(StepHeaderV1, Vec<f64>)>,
    q_loads: VecDeque<(StepHeaderV1, Vec<BodyLoadV1>)>,
    q_fs: VecDeque<(StepHeaderV1, Vec<SurfaceParticleV1>)>,
    cleaned: u64,
}

/// Retry `f` every 20 ms until it succeeds or `deadline` passes.
fn retry<T, E>(deadline: Instant, mut f: impl FnMut() -> Result<T, E>) -> Result<T, E> {
    loop {
        match f() {
            Ok(v) => return Ok(v),
            Err(e) if Instant::now() >= deadline => return Err(e),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
}

impl Consumer {
    /// Open the services under `prefix`, waiting up to `timeout` for the adapter to
    /// create them.
    pub fn connect(prefix: &str, free_surface: bool, timeout: Duration) -> Result<Self, Iox2Error> {
        init_logging();
        let names = ServiceNames::new(prefix);
        // Nodes of killed processes (an adapter or an earlier consumer) are removed.
        let (node, cleaned) = new_node(&format!("isph-iox2 consumer {prefix}"))?;
        let deadline = Instant::now() + timeout;
        let sn = |n: &str| -> Result<ServiceName, Iox2Error> {
            n.try_into().map_err(ipc("name the service", n))
        };
        let (p, l, f, e, c, ce) = (
            sn(&names.probes)?,
            sn(&names.loads)?,
            sn(&names.free_surface)?,
            sn(&names.step_event)?,
            sn(&names.commands)?,
            sn(&names.command_event)?,
        );
        let probes = retry(deadline, || {
            node.service_builder(&p)
                .publish_subscribe::<[f64]>()
                .user_header::<StepHeaderV1>()
                .open()
        })
        .map_err(ipc("open", &names.probes))?
        .subscriber_builder()
        .create()
        .map_err(ipc("create the subscriber of", &names.probes))?;
        let loads = retry(deadline, || {
            node.service_builder(&l)
                .publish_subscribe::<[BodyLoadV1]>()
                .user_header::<StepHeaderV1>()
                .open()
        })
        .map_err(ipc("open", &names.loads))?
        .subscriber_builder()
        .create()
        .map_err(ipc("create the subscriber of", &names.loads))?;
        let free_surface = if free_surface {
            Some(
                retry(deadline, || {
                    node.service_builder(&f)
                        .publish_subscribe::<[SurfaceParticleV1]>()
                        .user_header::<StepHeaderV1>()
                        .open()
                })
                .map_err(ipc("open", &names.free_surface))?
                .subscriber_builder()
                .create()
                .map_err(ipc("create the subscriber of", &names.free_surface))?,
            )
        } else {
            None
        };
        let step_event = retry(deadline, || node.service_builder(&e).event().open())
            .map_err(ipc("open", &names.step_event))?
            .listener_builder()
            .create()
            .map_err(ipc("create the listener of", &names.step_event))?;
        let commands = retry(deadline, || {
            node.service_builder(&c)
                .publish_subscribe::<BodyCommandV1>()
                .open()
        })
        .map_err(ipc("open", &names.commands))?
        .publisher_builder()
        .create()
        .map_err(ipc("create the publisher of", &names.commands))?;
        let command_event = retry(deadline, || node.service_builder(&ce).event().open())
            .map_err(ipc("open", &names.command_event))?
            .notifier_builder()
            .create()
            .map_err(ipc("create the notifier of", &names.command_event))?;
        Ok(Self {
            names,
            probes,
            loads,
            free_surface,
            step_event,
            commands,
            command_event,
            _node: node,
            q_probes: VecDeque::new(),
            q_loads: VecDeque::new(),
            q_fs: VecDeque::new(),
            cleaned,
        })
    }

    /// Dead nodes this consumer removed when it connected.
    pub fn cleaned_dead_nodes(&self) -> u64 {
        self.cleaned
    }

    fn pull(&mut self) -> Result<(), Iox2Error> {
        while let Some(s) = self
            .probes
            .receive()
            .map_err(ipc("receive from", &self.names.probes))?
        {
            self.q_probes
                .push_back((*s.user_header(), s.payload().to_vec()));
        }
        while let Some(s) = self
            .loads
            .receive()
            .map_err(ipc("receive from", &self.names.loads))?
        {
            self.q_loads
                .push_back((*s.user_header(), s.payload().to_vec()));
        }
        if let Some(fs) = &self.free_surface {
            while let Some(s) = fs
                .receive()
                .map_err(ipc("receive from", &self.names.free_surface))?
            {
                self.q_fs
                    .push_back((*s.user_header(), s.payload().to_vec()));
            }
        }
        Ok(())
    }

    /// The oldest step for which every subscribed output has arrived; samples of older,
    /// incomplete steps (overwritten in a full buffer) are dropped.
    fn complete(&mut self) -> Option<StepSnapshot> {
        loop {
            let sp = self.q_probes.front()?.0.step;
            let sl = self.q_loads.front()?.0.step;
            let sf = if self.free_surface.is_some() {
                self.q_fs.front()?.0.step
            } else {
                sp
            };
            let m = sp.max(sl).max(sf);
            if sp == m && sl == m && sf == m {
                let (header, probes) = self.q_probes.pop_front()?;
                let (_, loads) = self.q_loads.pop_front()?;
                let free_surface = if self.free_surface.is_some() {
                    self.q_fs.pop_front()?.1
                } else {
                    Vec::new()
                };
                return Some(StepSnapshot {
                    header,
                    probes,
                    loads,
                    free_surface,
                });
            }
            if sp < m {
                self.q_probes.pop_front();
            }
            if sl < m {
                self.q_loads.pop_front();
            }
            if sf < m {
                self.q_fs.pop_front();
            }
        }
    }

    /// Wait up to `timeout` for the next complete step; `None` if none came.
    pub fn next_step(&mut self, timeout: Duration) -> Result<Option<StepSnapshot>, Iox2Error> {
        let deadline = Instant::now() + timeout;
        loop {
            self.pull()?;
            if let Some(s) = self.complete() {
                return Ok(Some(s));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.step_event
                .timed_wait(|_| {}, left.min(Duration::from_millis(50)))
                .map_err(ipc("wait on", &self.names.step_event))?;
        }
    }

    /// Send `commands` as they are (their steps, bodies and flags untouched) and wake
    /// the adapter: for tools that pace the adapter themselves, and for tests that
    /// send it malformed commands.
    pub fn send_raw(&self, commands: &[BodyCommandV1]) -> Result<(), Iox2Error> {
        for c in commands {
            self.commands
                .send_copy(*c)
                .map_err(ipc("send on", &self.names.commands))?;
        }
        self.command_event
            .notify()
            .map_err(ipc("notify", &self.names.command_event))?;
        Ok(())
    }

    /// Send the motions of movable bodies for the step that starts from `step`, the
    /// last one marked [`COMMAND_LAST`] (with no motions, a bare go-ahead), and wake
    /// the adapter.
    pub fn send(&self, step: u64, motions: &[(u32, BodyCommandV1)]) -> Result<(), Iox2Error> {
        let n = motions.len();
        if n == 0 {
            let go = BodyCommandV1 {
                step,
                flags: COMMAND_LAST,
                orientation: [1.0, 0.0, 0.0, 0.0],
                ..Default::default()
            };
            return self.send_raw(&[go]);
        }
        let commands: Vec<BodyCommandV1> = motions
            .iter()
            .enumerate()
            .map(|(k, (body, m))| BodyCommandV1 {
                step,
                body: *body,
                flags: COMMAND_MOTION | if k + 1 == n { COMMAND_LAST } else { 0 },
                ..*m
            })
            .collect();
        self.send_raw(&commands)
    }
}
