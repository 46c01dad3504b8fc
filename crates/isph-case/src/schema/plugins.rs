//! The plugins a case runs around each step (`[[plugins]]`).

use super::Case;
use crate::defaults;
use serde::{Deserialize, Serialize};

/// A plugin run around each step (`[[plugins]]`), chosen by `kind`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PluginSpec {
    /// A plugin in a shared library with the C plugin ABI (`include/isph_plugin.h`).
    C {
        /// Name used in messages and errors.
        name: String,
        /// Path of the shared library; relative paths are taken from the case file's
        /// folder.
        path: String,
        /// Free-form configuration string handed to the plugin at initialization.
        #[serde(default)]
        config: String,
    },
    /// The iceoryx2 shared-memory adapter (crate `isph-iox2`, docs/iceoryx2.md): runs
    /// in programs built with it (`isph-iox2 run`, or `isph` built with the
    /// `iceoryx2` feature).
    Iceoryx2(Iceoryx2Settings),
    /// The ROS 2 adapter (crate `isph-ros2`, docs/ros2.md): runs in programs built
    /// with it (`isph-ros2 run`, or `isph` built with the `ros2` feature).
    Ros2(Ros2Settings),
}

/// Settings of the ROS 2 adapter plugin (`[[plugins]] kind = "ros2"`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ros2Settings {
    /// Name used in messages and errors. Default `ros2`.
    #[serde(default = "defaults::ros2_name")]
    pub name: String,
    /// ROS namespace of every topic (absolute, e.g. `/isph`); absent = `/isph`.
    #[serde(default)]
    pub namespace: Option<String>,
    /// DDS domain id; absent = the `ROS_DOMAIN_ID` environment variable, else 0.
    #[serde(default)]
    pub domain_id: Option<u16>,
    /// `header.frame_id` of every message. Default `isph_world`.
    #[serde(default = "defaults::ros2_frame_id")]
    pub frame_id: String,
    /// Publish the free-surface particles as a point cloud. Default true.
    #[serde(default = "defaults::yes")]
    pub free_surface: bool,
    /// Publish `/clock` with the simulation time. Default true.
    #[serde(default = "defaults::yes")]
    pub clock: bool,
}

impl Default for Ros2Settings {
    fn default() -> Self {
        Self {
            name: defaults::ros2_name(),
            namespace: None,
            domain_id: None,
            frame_id: defaults::ros2_frame_id(),
            free_surface: true,
            clock: true,
        }
    }
}

/// Settings of the iceoryx2 adapter plugin (`[[plugins]] kind = "iceoryx2"`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Iceoryx2Settings {
    /// Name used in messages and errors. Default `iceoryx2`.
    #[serde(default = "defaults::iceoryx2_name")]
    pub name: String,
    /// Prefix of every service name; absent = `isph/<case name>`.
    #[serde(default)]
    pub prefix: Option<String>,
    /// Co-simulation handshake: before each coupling step, wait for the consumer's
    /// command marked `last` for that step. Default false (run freely, never block).
    #[serde(default)]
    pub lockstep: bool,
    /// How long lockstep waits for a command before the run stops with an error (s).
    /// Default 10.
    #[serde(default = "defaults::iceoryx2_timeout")]
    pub timeout: f64,
    /// Publish the free-surface particles after each coupling step. Default true.
    #[serde(default = "defaults::yes")]
    pub free_surface: bool,
}

impl Default for Iceoryx2Settings {
    fn default() -> Self {
        Self {
            name: defaults::iceoryx2_name(),
            prefix: None,
            lockstep: false,
            timeout: defaults::ICEORYX2_TIMEOUT,
            free_surface: true,
        }
    }
}

impl Case {
    /// The settings of the first `[[plugins]]` entry that `pick` accepts, after
    /// appending `make()` when there is none (an adapter binary adds its own plugin
    /// unless the case already has one).
    pub fn plugin_or_insert<T>(
        &mut self,
        pick: fn(&mut PluginSpec) -> Option<&mut T>,
        make: impl FnOnce() -> PluginSpec,
    ) -> &mut T {
        let i = match self.plugins.iter_mut().position(|p| pick(p).is_some()) {
            Some(i) => i,
            None => {
                self.plugins.push(make());
                self.plugins.len() - 1
            }
        };
        pick(&mut self.plugins[i]).expect("`make` builds an entry that `pick` accepts")
    }
}

impl PluginSpec {
    /// The plugin's name.
    pub fn name(&self) -> &str {
        match self {
            PluginSpec::C { name, .. } => name,
            PluginSpec::Iceoryx2(s) => &s.name,
            PluginSpec::Ros2(s) => &s.name,
        }
    }
    /// The plugin's kind, as spelled in the case (`kind = "..."`).
    pub fn kind(&self) -> &'static str {
        match self {
            PluginSpec::C { .. } => "c",
            PluginSpec::Iceoryx2(_) => "iceoryx2",
            PluginSpec::Ros2(_) => "ros2",
        }
    }
}
