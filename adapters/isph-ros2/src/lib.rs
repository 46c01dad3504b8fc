//! `isph-ros2`: the ROS 2 adapter of isph, over the pure-Rust `ros2-client` (DDS; no
//! ROS installation needed).
//!
//! A plugin of the component ([`Ros2Plugin`], made by [`Ros2Factory`] for
//! `[[plugins]] kind = "ros2"`). After every coupling step it publishes, under a
//! namespace `NS` (default `/isph`), with `header.stamp` = simulation time and
//! `header.frame_id` from the case (default `isph_world`):
//! - `NS/probes/<name>`: `sensor_msgs/FluidPressure` for pressure probes,
//!   `std_msgs/Float64` for height, front and density probes;
//! - `NS/bodies/<name>/wrench`: `geometry_msgs/WrenchStamped` for every body (a `.` in
//!   a body name becomes `/`: `tank.right` → `NS/bodies/tank/right/wrench`);
//! - `NS/free_surface`: `sensor_msgs/PointCloud2`, fields x, y, z, vx, vy, vz (float32);
//! - `/clock`: `rosgraph_msgs/Clock`;
//! - `NS/layout`: `std_msgs/String`, JSON naming the topics (transient local).
//!
//! It subscribes to `NS/bodies/<name>/cmd_pose` (`geometry_msgs/PoseStamped`) and
//! `NS/bodies/<name>/cmd_twist` (`geometry_msgs/TwistStamped`) of every movable body and
//! applies the latest before the next step. docs/ros2.md has the details and the QoS.
#![warn(missing_docs)]

pub mod msgs;

use isph_case::{PluginSpec, Ros2Settings};
use isph_component::{
    Inputs, Metadata, Outputs, ParticleView, Plugin, PluginError, PluginFactory, RigidMotion,
    WarnOnce,
};
use msgs::*;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher,
    QosProfile, Subscription,
};

/// What went wrong in the adapter.
#[derive(Debug, thiserror::Error)]
pub enum Ros2Error {
    /// A name that ROS 2 does not accept.
    #[error("ROS 2: {what} `{name}` is not a valid ROS name: {why}")]
    BadName {
        /// What it names ("namespace", "probe topic", ...).
        what: &'static str,
        /// The name.
        name: String,
        /// Why.
        why: String,
    },
    /// `ROS_DOMAIN_ID` is set but not a domain id.
    #[error("ROS_DOMAIN_ID=`{0}` is not a domain id (0 to 232)")]
    DomainId(String),
    /// A DDS entity could not be created.
    #[error("ROS 2: cannot create {what} `{name}`: {message}")]
    Dds {
        /// "the context", "the topic", ...
        what: &'static str,
        /// Its name.
        name: String,
        /// ros2-client's error.
        message: String,
    },
}

fn dds<'a, E: std::fmt::Debug>(
    what: &'static str,
    name: &'a str,
) -> impl FnOnce(E) -> Ros2Error + 'a {
    move |e| Ros2Error::Dds {
        what,
        name: name.to_string(),
        message: format!("{e:?}"),
    }
}

/// The default namespace.
pub const DEFAULT_NAMESPACE: &str = "/isph";

/// The ROS token for a probe or body name: `.` becomes `/`.
pub fn ros_token(name: &str) -> String {
    name.replace('.', "/")
}

/// `ns` joined with `rest` (`rest` without a leading `/`).
fn join(ns: &str, rest: &str) -> String {
    if ns == "/" {
        format!("/{rest}")
    } else {
        format!("{ns}/{rest}")
    }
}

/// The domain id: the setting, else `ROS_DOMAIN_ID`, else 0.
pub fn domain_id(setting: Option<u16>) -> Result<u16, Ros2Error> {
    if let Some(d) = setting {
        return Ok(d);
    }
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => match v.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(Ros2Error::DomainId(v)),
        },
        _ => Ok(0),
    }
}

/// Every topic of a case, by role (also in the layout message).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Topics {
    /// Namespace.
    pub namespace: String,
    /// (probe name, topic, ROS type) in case order.
    pub probes: Vec<(String, String, String)>,
    /// (body name, wrench topic, cmd_pose topic or "", cmd_twist topic or "").
    pub bodies: Vec<(String, String, String, String)>,
    /// The point-cloud topic.
    pub free_surface: String,
    /// The layout topic.
    pub layout: String,
}

impl Topics {
    /// The topics of `meta` under `ns`, checked by ros2-client's name rules.
    pub fn new(ns: &str, meta: &Metadata) -> Result<Self, Ros2Error> {
        isph_case::ros_namespace_ok(ns).map_err(|why| Ros2Error::BadName {
            what: "namespace",
            name: ns.to_string(),
            why,
        })?;
        let check = |what: &'static str, t: String| -> Result<String, Ros2Error> {
            isph_case::ros_namespace_ok(&t).map_err(|why| Ros2Error::BadName {
                what,
                name: t.clone(),
                why,
            })?;
            Name::parse(&t).map_err(|e| Ros2Error::BadName {
                what,
                name: t.clone(),
                why: e.to_string(),
            })?;
            Ok(t)
        };
        let mut probes = Vec::new();
        for p in &meta.probes {
            let t = check(
                "probe topic",
                join(ns, &format!("probes/{}", ros_token(&p.name))),
            )?;
            let ty = if p.kind == "pressure" {
                "sensor_msgs/msg/FluidPressure"
            } else {
                "std_msgs/msg/Float64"
            };
            probes.push((p.name.clone(), t, ty.to_string()));
        }
        let mut bodies = Vec::new();
        for b in &meta.bodies {
            let base = join(ns, &format!("bodies/{}", ros_token(&b.name)));
            let w = check("body topic", format!("{base}/wrench"))?;
            let (cp, ct) = if b.movable {
                (
                    check("body topic", format!("{base}/cmd_pose"))?,
                    check("body topic", format!("{base}/cmd_twist"))?,
                )
            } else {
                (String::new(), String::new())
            };
            bodies.push((b.name.clone(), w, cp, ct));
        }
        Ok(Self {
            namespace: ns.to_string(),
            probes,
            bodies,
            free_surface: check("topic", join(ns, "free_surface"))?,
            layout: check("topic", join(ns, "layout"))?,
        })
    }
}

/// Reliable, volatile, keep last 10: wrenches, probes, clock, commands (as ROS
/// drivers publish state and commands).
pub fn reliable_qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Best effort, keep last 1: the point cloud (the ROS "sensor data" profile).
pub fn sensor_qos() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

/// Reliable, transient local, keep last 1: the layout, for late joiners (as
/// `robot_description`).
pub fn latched_qos() -> QosProfile {
    reliable_qos()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

enum ProbePub {
    Pressure(Publisher<FluidPressure>),
    Scalar(Publisher<Float64>),
}

struct BodyCmd {
    body: usize,
    name: String,
    pose: Subscription<PoseStamped>,
    twist: Subscription<TwistStamped>,
    /// Latest twist received; held until the next one.
    last_twist: Option<Twist>,
}

/// The adapter plugin. See the crate documentation.
pub struct Ros2Plugin {
    name: String,
    frame_id: String,
    topics: Topics,
    dimension: usize,
    probes: Vec<ProbePub>,
    wrenches: Vec<Publisher<WrenchStamped>>,
    cloud: Option<Publisher<PointCloud2>>,
    clock: Option<Publisher<Clock>>,
    layout: Publisher<StringMsg>,
    cmds: Vec<BodyCmd>,
    warned: WarnOnce,
    _node: Node,
    _ctx: Context,
}

fn type_name(ros: &str) -> MessageTypeName {
    let pkg = ros.split('/').next().unwrap_or_default();
    let ty = ros.rsplit('/').next().unwrap_or_default();
    MessageTypeName::new(pkg, ty)
}

impl Ros2Plugin {
    /// Create the DDS participant and node, the publishers and the subscriptions.
    /// Every name is checked first: a bad one is an error before anything runs.
    pub fn new(settings: &Ros2Settings, meta: &Metadata) -> Result<Self, Ros2Error> {
        let ns = settings
            .namespace
            .as_deref()
            .map(isph_case::ros_namespace_absolute)
            .unwrap_or_else(|| DEFAULT_NAMESPACE.to_string());
        let topics = Topics::new(&ns, meta)?;
        let domain = domain_id(settings.domain_id)?;
        let ctx = Context::with_options(ContextOptions::new().domain_id(domain))
            .map_err(dds("the DDS context on domain", &domain.to_string()))?;
        let node_name = NodeName::new(&ns, "isph").map_err(|e| Ros2Error::BadName {
            what: "node name",
            name: join(&ns, "isph"),
            why: e.to_string(),
        })?;
        let mut node = ctx
            .new_node(node_name, NodeOptions::new().enable_rosout(false))
            .map_err(dds("the node", &ns))?;
        let rel = reliable_qos();
        let topic = |node: &mut Node, t: &str, ty: &str, q: &QosProfile| {
            let name = Name::parse(t).map_err(|e| Ros2Error::BadName {
                what: "topic",
                name: t.to_string(),
                why: e.to_string(),
            })?;
            node.create_topic(&name, type_name(ty), q)
                .map_err(dds("the topic", t))
        };
        let mut probes = Vec::new();
        for (_, t, ty) in &topics.probes {
            let tp = topic(&mut node, t, ty, &rel)?;
            probes.push(if ty.ends_with("FluidPressure") {
                ProbePub::Pressure(
                    node.create_publisher(&tp, None)
                        .map_err(dds("the publisher of", t))?,
                )
            } else {
                ProbePub::Scalar(
                    node.create_publisher(&tp, None)
                        .map_err(dds("the publisher of", t))?,
                )
            });
        }
        let mut wrenches = Vec::new();
        let mut cmds = Vec::new();
        for (k, (name, w, cp, ct)) in topics.bodies.iter().enumerate() {
            let tp = topic(&mut node, w, "geometry_msgs/msg/WrenchStamped", &rel)?;
            wrenches.push(
                node.create_publisher(&tp, None)
                    .map_err(dds("the publisher of", w))?,
            );
            if !cp.is_empty() {
                let tpose = topic(&mut node, cp, "geometry_msgs/msg/PoseStamped", &rel)?;
                let ttw = topic(&mut node, ct, "geometry_msgs/msg/TwistStamped", &rel)?;
                cmds.push(BodyCmd {
                    body: k,
                    name: name.clone(),
                    pose: node
                        .create_subscription(&tpose, None)
                        .map_err(dds("the subscription of", cp))?,
                    twist: node
                        .create_subscription(&ttw, None)
                        .map_err(dds("the subscription of", ct))?,
                    last_twist: None,
                });
            }
        }
        let cloud = if settings.free_surface {
            let t = &topics.free_surface;
            let tp = topic(&mut node, t, "sensor_msgs/msg/PointCloud2", &sensor_qos())?;
            Some(
                node.create_publisher(&tp, None)
                    .map_err(dds("the publisher of", t))?,
            )
        } else {
            None
        };
        let clock = if settings.clock {
            let tp = topic(&mut node, "/clock", "rosgraph_msgs/msg/Clock", &rel)?;
            Some(
                node.create_publisher(&tp, None)
                    .map_err(dds("the publisher of", "/clock"))?,
            )
        } else {
            None
        };
        let tp = topic(
            &mut node,
            &topics.layout,
            "std_msgs/msg/String",
            &latched_qos(),
        )?;
        let layout = node
            .create_publisher(&tp, None)
            .map_err(dds("the publisher of", &topics.layout))?;
        Ok(Self {
            name: settings.name.clone(),
            frame_id: settings.frame_id.clone(),
            topics,
            dimension: meta.dimension,
            probes,
            wrenches,
            cloud,
            clock,
            layout,
            cmds,
            warned: WarnOnce::default(),
            _node: node,
            _ctx: ctx,
        })
    }

    /// The topics in use.
    pub fn topics(&self) -> &Topics {
        &self.topics
    }

    /// Report a problem once per key on stderr; the run goes on.
    fn warn_once(&mut self, key: &str, msg: impl FnOnce() -> String) {
        self.warned.warn("isph-ros2", key, msg);
    }

    fn header(&self, t: f64) -> Header {
        Header {
            stamp: Time::from_seconds(t),
            frame_id: self.frame_id.clone(),
        }
    }

    fn publish(&mut self, meta: &Metadata, out: &Outputs, particles: ParticleView<'_>) {
        let mut failed: Vec<(String, String)> = Vec::new();
        let h = self.header(out.time);
        for (k, p) in self.probes.iter().enumerate() {
            let v = out.probes[k];
            let r = match p {
                ProbePub::Pressure(p) => p
                    .publish(FluidPressure {
                        header: h.clone(),
                        fluid_pressure: v,
                        variance: 0.0,
                    })
                    .map_err(|e| format!("{e:?}")),
                ProbePub::Scalar(p) => p.publish(Float64 { data: v }).map_err(|e| format!("{e:?}")),
            };
            if let Err(e) = r {
                failed.push((self.topics.probes[k].1.clone(), e));
            }
        }
        for (k, w) in self.wrenches.iter().enumerate() {
            let l = &out.mean_loads[k];
            let r = w.publish(WrenchStamped {
                header: h.clone(),
                wrench: Wrench {
                    force: Vector3::from_array(l.force),
                    torque: Vector3::from_array(l.moment),
                },
            });
            if let Err(e) = r {
                failed.push((self.topics.bodies[k].1.clone(), format!("{e:?}")));
            }
        }
        if let Some(c) = &self.cloud {
            if let Err(e) = c.publish(point_cloud(h.clone(), particles)) {
                failed.push((self.topics.free_surface.clone(), format!("{e:?}")));
            }
        }
        if let Some(c) = &self.clock {
            if let Err(e) = c.publish(Clock { clock: h.stamp }) {
                failed.push(("/clock".into(), format!("{e:?}")));
            }
        }
        let _ = meta;
        for (t, e) in failed {
            self.warn_once(&t, || format!("publishing on {t} failed, going on: {e}"));
        }
    }

    /// Take the commands waiting for every movable body; set a motion for those that
    /// got a new pose or twist.
    fn take_commands(&mut self, out: &Outputs, inputs: &mut Inputs<'_>) {
        let mut warnings: Vec<(String, String)> = Vec::new();
        for c in self.cmds.iter_mut() {
            let mut faults = Vec::new();
            let pose = take_newest(&c.pose, "cmd_pose", &mut faults).map(|m| m.pose);
            let twist = take_newest(&c.twist, "cmd_twist", &mut faults).map(|m| m.twist);
            warnings.extend(faults.into_iter().map(|f| (c.name.clone(), f)));
            let fresh = pose.is_some() || twist.is_some();
            if twist.is_some() {
                c.last_twist = twist;
            }
            if !fresh {
                continue;
            }
            let mut m: RigidMotion = out.poses[c.body];
            if let Some(p) = pose {
                let o = p.orientation;
                m.position = [p.position.x, p.position.y, p.position.z];
                m.orientation = [o.w, o.x, o.y, o.z];
            }
            let tw = c.last_twist.unwrap_or_default();
            m.velocity = tw.linear.to_array();
            m.angular_velocity = tw.angular.to_array();
            match m.checked(self.dimension) {
                Ok(m) => inputs.set_body_motion(c.body, m),
                Err(why) => warnings.push((c.name.clone(), why)),
            }
        }
        for (b, why) in warnings {
            // One report per body and kind of fault (its text up to the first digit, so
            // that a norm or a byte count does not make every message new).
            let kind = WarnOnce::kind(&why);
            self.warn_once(&format!("cmd {b} {kind}"), || {
                format!("ignoring a command for body `{b}`: {why}")
            });
        }
    }
}

/// The newest message waiting on `sub`, taking every one: a message that does not
/// decode is skipped (its fault pushed to `faults`), so that a peer publishing another
/// type under the topic's name can neither stop the run nor hide the good commands
/// behind it. At most [`MAX_TAKES`] a call: a flood cannot hold the step up.
fn take_newest<M: 'static + serde::de::DeserializeOwned>(
    sub: &Subscription<M>,
    topic: &str,
    faults: &mut Vec<String>,
) -> Option<M> {
    let mut newest = None;
    for _ in 0..MAX_TAKES {
        match sub.take() {
            Ok(Some((m, _))) => newest = Some(m),
            Ok(None) => break,
            Err(e) => {
                faults.push(format!("{topic}: {e}"));
                // Only an undecodable sample is consumed; any other error (the DDS
                // threads gone) would come back at once.
                if !matches!(e, ros2_client::ReadError::Deserialization { .. }) {
                    break;
                }
            }
        }
    }
    newest
}

/// The most messages taken from one command topic per coupling step.
const MAX_TAKES: usize = 1000;

/// The free-surface particles as a PointCloud2: x, y, z, vx, vy, vz as float32,
/// little-endian, 24 bytes a point.
pub fn point_cloud(header: Header, particles: ParticleView<'_>) -> PointCloud2 {
    let mut data = Vec::new();
    for (x, u) in particles.free_surface() {
        for c in x.iter().chain(&u) {
            data.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    let n = (data.len() / 24) as u32;
    let fields = ["x", "y", "z", "vx", "vy", "vz"]
        .iter()
        .enumerate()
        .map(|(k, f)| PointField {
            name: f.to_string(),
            offset: 4 * k as u32,
            datatype: FLOAT32,
            count: 1,
        })
        .collect();
    PointCloud2 {
        header,
        height: 1,
        width: n,
        fields,
        is_bigendian: false,
        point_step: 24,
        row_step: 24 * n,
        data,
        is_dense: true,
    }
}

impl Plugin for Ros2Plugin {
    fn name(&self) -> &str {
        &self.name
    }
    fn initialize(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        let text = serde_json::json!({
            "case": meta.case_name,
            "dimension": meta.dimension,
            "frame_id": self.frame_id,
            "topics": self.topics,
            "probe_kinds": meta.probes.iter().map(|p| p.kind).collect::<Vec<_>>(),
        })
        .to_string();
        if let Err(e) = self.layout.publish(StringMsg { data: text }) {
            let t = self.topics.layout.clone();
            self.warn_once(&t, || format!("publishing on {t} failed, going on: {e:?}"));
        }
        self.publish(meta, outputs, particles);
        Ok(())
    }
    fn before_step(
        &mut self,
        _meta: &Metadata,
        outputs: &Outputs,
        _t: f64,
        _h: f64,
        inputs: &mut Inputs<'_>,
    ) -> Result<(), PluginError> {
        self.take_commands(outputs, inputs);
        Ok(())
    }
    fn after_step(
        &mut self,
        meta: &Metadata,
        outputs: &Outputs,
        particles: ParticleView<'_>,
    ) -> Result<(), PluginError> {
        self.publish(meta, outputs, particles);
        Ok(())
    }
}

/// Makes [`Ros2Plugin`]s for `[[plugins]] kind = "ros2"`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Ros2Factory;

impl PluginFactory for Ros2Factory {
    fn kind(&self) -> &'static str {
        "ros2"
    }
    fn create(&self, spec: &PluginSpec, meta: &Metadata) -> Result<Box<dyn Plugin>, PluginError> {
        let PluginSpec::Ros2(s) = spec else {
            return Err(format!("not a ros2 plugin entry (kind `{}`)", spec.kind()).into());
        };
        Ok(Box::new(Ros2Plugin::new(s, meta)?))
    }
}
