//! One FMU instance: parameters, inputs, the component, the FMI life cycle. Safe Rust;
//! `ffi.rs` holds the C entry points around it.

use crate::model::{self, Kind, Param, Start, Var};
use isph_case::{LoadedCase, Turbulence, TurbulenceModel};
use isph_component::SolverError;
use isph_component::{Component, ComponentError, Metadata, RigidMotion};
use std::ffi::CString;
use std::path::{Path, PathBuf};

/// fmi3Status values.
pub mod status {
    /// fmi3OK.
    pub const OK: i32 = 0;
    /// fmi3Warning.
    pub const WARNING: i32 = 1;
    /// fmi3Discard.
    pub const DISCARD: i32 = 2;
    /// fmi3Error.
    pub const ERROR: i32 = 3;
    /// fmi3Fatal.
    pub const FATAL: i32 = 4;
}

/// Where the instance is in the FMI life cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After instantiation (or reset): parameters may be set.
    Instantiated,
    /// Between enter and exit of initialization mode.
    Initialization,
    /// Step mode: `DoStep` advances.
    Step,
    /// After terminate.
    Terminated,
}

/// An error to report: the status to return and the message to log.
#[derive(Debug)]
pub struct Failure {
    /// fmi3Status.
    pub status: i32,
    /// The message.
    pub message: String,
}

impl From<isph_component::ffi::FfiError> for Failure {
    fn from(e: isph_component::ffi::FfiError) -> Self {
        err(e.to_string())
    }
}

fn err(message: impl Into<String>) -> Failure {
    Failure {
        status: status::ERROR,
        message: message.into(),
    }
}

/// The result of a successful step.
#[derive(Debug, Clone, Copy)]
pub struct StepDone {
    /// Time reached.
    pub time: f64,
    /// The end time is reached: the master should terminate.
    pub terminate: bool,
}

/// A saved FMU state: the component's state buffer and the inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct SavedState {
    component: Vec<u8>,
    inputs: Vec<f64>,
    dirty: Vec<bool>,
}

const STATE_MAGIC: &[u8; 8] = b"ISPHFMU1";

impl SavedState {
    /// Serialized: magic, input count, inputs, dirty flags, component length and bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(32 + 9 * self.inputs.len() + self.component.len());
        b.extend_from_slice(STATE_MAGIC);
        b.extend_from_slice(&(self.inputs.len() as u64).to_le_bytes());
        for v in &self.inputs {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend(self.dirty.iter().map(|&d| d as u8));
        b.extend_from_slice(&(self.component.len() as u64).to_le_bytes());
        b.extend_from_slice(&self.component);
        b
    }

    /// Parse [`Self::to_bytes`]; the component part is checked when restored.
    pub fn from_bytes(b: &[u8]) -> Result<Self, String> {
        let bad = || "not a serialized isph FMU state (or truncated)".to_string();
        if b.len() < 16 || &b[..8] != STATE_MAGIC {
            return Err(bad());
        }
        let u64_at = |o: usize| -> Result<u64, String> {
            b.get(o..o + 8)
                .map(|s| u64::from_le_bytes(s.try_into().expect("8 bytes")))
                .ok_or_else(bad)
        };
        let n = u64_at(8)? as usize;
        let mut o = 16;
        if n > b.len() / 9 {
            return Err(bad());
        }
        let mut inputs = Vec::with_capacity(n);
        for _ in 0..n {
            inputs.push(f64::from_bits(u64_at(o)?));
            o += 8;
        }
        let dirty = b
            .get(o..o + n)
            .ok_or_else(bad)?
            .iter()
            .map(|&x| x != 0)
            .collect();
        o += n;
        let m = u64_at(o)? as usize;
        o += 8;
        let component = b.get(o..o + m).ok_or_else(bad)?.to_vec();
        if o + m != b.len() {
            return Err(bad());
        }
        Ok(Self {
            component,
            inputs,
            dirty,
        })
    }
}

/// One instance.
pub struct Instance {
    /// Instance name (for messages).
    pub name: String,
    /// Logging of non-error messages on.
    pub logging_on: bool,
    resources: PathBuf,
    base: LoadedCase,
    meta: Metadata,
    vars: Vec<Var>,
    d0: f64,
    alpha: f64,
    smagorinsky: bool,
    end_time: f64,
    case_file: CString,
    /// Input values by variable index (only input variables used).
    inputs: Vec<f64>,
    dirty: Vec<bool>,
    phase: Phase,
    comp: Option<Component>,
    start_time: f64,
    strings: Vec<CString>,
}

/// Load the FMU's bundled case (plugins removed: an FMU runs none).
pub fn load_case(path: &Path, overrides: &[String]) -> Result<LoadedCase, String> {
    let mut c = isph_case::load_file(path, overrides)
        .map_err(|e| format!("case {}: {e}", path.display()))?;
    c.case.plugins.clear();
    Ok(c)
}

/// The metadata (probes, bodies) of a case.
pub fn metadata(case: &LoadedCase, dir: &Path) -> Result<Metadata, String> {
    Component::from_case(case.clone(), Some(dir.to_path_buf()))
        .map(|c| c.metadata().clone())
        .map_err(|e| e.to_string())
}

fn is_cg_failure(e: &ComponentError) -> bool {
    matches!(
        e,
        ComponentError::Solver(SolverError::CgNotConverged { .. })
    )
}

impl Instance {
    /// Instantiate from the resources folder; the token must be this FMU's.
    pub fn new(
        name: &str,
        token: &str,
        resources: &Path,
        logging_on: bool,
    ) -> Result<Self, String> {
        let base = load_case(&resources.join("case.toml"), &[])?;
        let meta = metadata(&base, resources)?;
        let vars = model::variables(&base, &meta);
        let want = model::token(&vars);
        if token != want {
            return Err(format!(
                "instantiation token {token} does not match this FMU's {want} \
                 (modelDescription.xml from another build?)"
            ));
        }
        let mut inputs = vec![0.0; vars.len()];
        for v in &vars {
            if let (Kind::Input { .. }, Start::F64(s)) = (v.kind, &v.start) {
                inputs[v.vr as usize] = *s;
            }
        }
        Ok(Self {
            name: name.to_string(),
            logging_on,
            resources: resources.to_path_buf(),
            d0: base.particles.d0,
            alpha: base.ppe.alpha,
            smagorinsky: base.turbulence.is_some(),
            end_time: base.time.end,
            case_file: CString::default(),
            dirty: vec![false; vars.len()],
            inputs,
            base,
            meta,
            vars,
            phase: Phase::Instantiated,
            comp: None,
            start_time: 0.0,
            strings: Vec::new(),
        })
    }

    /// Back to the state after instantiation.
    pub fn reset(&mut self) {
        let fresh = Self {
            name: std::mem::take(&mut self.name),
            logging_on: self.logging_on,
            resources: std::mem::take(&mut self.resources),
            d0: self.base.particles.d0,
            alpha: self.base.ppe.alpha,
            smagorinsky: self.base.turbulence.is_some(),
            end_time: self.base.time.end,
            case_file: CString::default(),
            inputs: Vec::new(),
            dirty: vec![false; self.vars.len()],
            base: self.base.clone(),
            meta: self.meta.clone(),
            vars: self.vars.clone(),
            phase: Phase::Instantiated,
            comp: None,
            start_time: 0.0,
            strings: Vec::new(),
        };
        *self = fresh;
        self.inputs = vec![0.0; self.vars.len()];
        for v in &self.vars {
            if let (Kind::Input { .. }, Start::F64(s)) = (v.kind, &v.start) {
                self.inputs[v.vr as usize] = *s;
            }
        }
    }

    fn var(&self, vr: u32) -> Result<&Var, Failure> {
        self.vars
            .get(vr as usize)
            .ok_or_else(|| err(format!("no variable with value reference {vr}")))
    }

    /// Enter initialization mode at `start_time`.
    pub fn enter_initialization(&mut self, start_time: f64) -> Result<(), Failure> {
        if self.phase != Phase::Instantiated {
            return Err(err(format!(
                "EnterInitializationMode in phase {:?}",
                self.phase
            )));
        }
        if !start_time.is_finite() {
            return Err(err(format!("start time {start_time} is not finite")));
        }
        self.start_time = start_time;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// Build the case with the parameters, check it fits the FMU, initialize.
    pub fn exit_initialization(&mut self) -> Result<(), Failure> {
        if self.phase != Phase::Initialization {
            return Err(err(format!(
                "ExitInitializationMode in phase {:?}",
                self.phase
            )));
        }
        let file = self.case_file.to_string_lossy().to_string();
        let path = if file.is_empty() {
            self.resources.join("case.toml")
        } else {
            let p = PathBuf::from(&file);
            if p.is_absolute() {
                p
            } else {
                self.resources.join(p)
            }
        };
        let sets = vec![
            format!("particles.d0={:?}", self.d0),
            format!("ppe.alpha={:?}", self.alpha),
            format!("time.end={:?}", self.end_time),
        ];
        let mut case = load_case(&path, &sets).map_err(err)?;
        case.case.turbulence = match (self.smagorinsky, case.case.turbulence.take()) {
            (false, _) => None,
            (true, Some(t)) => Some(t),
            (true, None) => Some(Turbulence {
                model: TurbulenceModel::Smagorinsky,
                cs: 0.17,
                delta_over_h: 1.0,
            }),
        };
        let dir = path.parent().map(Path::to_path_buf);
        let mut comp = Component::from_case(case, dir).map_err(|e| err(e.to_string()))?;
        let m = comp.metadata();
        let names = |m: &Metadata| {
            (
                m.probes
                    .iter()
                    .map(|p| (p.name.clone(), p.kind))
                    .collect::<Vec<_>>(),
                m.bodies
                    .iter()
                    .map(|b| (b.name.clone(), b.movable))
                    .collect::<Vec<_>>(),
                m.dimension,
            )
        };
        if names(m) != names(&self.meta) {
            return Err(err(format!(
                "case file {} has probes/bodies {:?}, but this FMU was built for {:?}",
                path.display(),
                names(m),
                names(&self.meta)
            )));
        }
        comp.initialize().map_err(|e| err(e.to_string()))?;
        self.comp = Some(comp);
        self.phase = Phase::Step;
        Ok(())
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Result<(), Failure> {
        if let Some(c) = self.comp.as_mut() {
            if self.phase == Phase::Step {
                c.terminate().map_err(|e| err(e.to_string()))?;
            }
        }
        self.phase = Phase::Terminated;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.start_time + self.comp.as_ref().map(|c| c.time()).unwrap_or(0.0)
    }

    /// Values of Float64 variables.
    pub fn get_f64(&self, vrs: &[u32], out: &mut [f64]) -> Result<(), Failure> {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr)?;
            let comp = self.comp.as_ref();
            out[k] = match v.kind {
                Kind::Time => self.time(),
                Kind::Param(Param::D0) => self.d0,
                Kind::Param(Param::Alpha) => self.alpha,
                Kind::Param(Param::EndTime) => self.end_time,
                Kind::Param(_) => return Err(err(format!("`{}` is not a Float64", v.name))),
                Kind::Probe(p) => comp.map(|c| c.outputs().probes[p]).unwrap_or(0.0),
                Kind::Load { body, comp: i } => comp
                    .map(|c| {
                        let l = &c.outputs().mean_loads[body];
                        if i < 3 {
                            l.force[i]
                        } else {
                            l.moment[i - 3]
                        }
                    })
                    .unwrap_or(0.0),
                Kind::Input { .. } => self.inputs[vr as usize],
            };
        }
        Ok(())
    }

    /// Set Float64 variables: parameters before initialization ends, inputs any time
    /// after instantiation.
    pub fn set_f64(&mut self, vrs: &[u32], vals: &[f64]) -> Result<(), Failure> {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr)?.clone();
            let x = vals[k];
            if !x.is_finite() {
                return Err(err(format!("`{}` = {x} is not finite", v.name)));
            }
            match v.kind {
                Kind::Param(p) => {
                    if !matches!(self.phase, Phase::Instantiated | Phase::Initialization) {
                        return Err(err(format!(
                            "parameter `{}` is fixed: set it before ExitInitializationMode",
                            v.name
                        )));
                    }
                    match p {
                        Param::D0 if x > 0.0 => self.d0 = x,
                        Param::Alpha if x >= 0.0 => self.alpha = x,
                        Param::EndTime if x > 0.0 => self.end_time = x,
                        Param::D0 | Param::Alpha | Param::EndTime => {
                            return Err(err(format!("`{}` = {x} is out of range", v.name)))
                        }
                        _ => return Err(err(format!("`{}` is not a Float64", v.name))),
                    }
                }
                Kind::Input { .. } => {
                    self.inputs[vr as usize] = x;
                    self.dirty[vr as usize] = true;
                }
                _ => return Err(err(format!("`{}` cannot be set", v.name))),
            }
        }
        Ok(())
    }

    /// Boolean variables (the Smagorinsky switch).
    pub fn get_bool(&self, vrs: &[u32], out: &mut [bool]) -> Result<(), Failure> {
        for (k, &vr) in vrs.iter().enumerate() {
            match self.var(vr)?.kind {
                Kind::Param(Param::Smagorinsky) => out[k] = self.smagorinsky,
                _ => return Err(err(format!("value reference {vr} is not a Boolean"))),
            }
        }
        Ok(())
    }

    /// Set Boolean variables.
    pub fn set_bool(&mut self, vrs: &[u32], vals: &[bool]) -> Result<(), Failure> {
        for (k, &vr) in vrs.iter().enumerate() {
            match self.var(vr)?.kind {
                Kind::Param(Param::Smagorinsky)
                    if matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
                {
                    self.smagorinsky = vals[k]
                }
                _ => {
                    return Err(err(format!(
                        "value reference {vr} is not a settable Boolean now"
                    )))
                }
            }
        }
        Ok(())
    }

    /// String variables (the case file); the pointers live until the next call.
    pub fn get_str(&mut self, vrs: &[u32]) -> Result<Vec<*const std::ffi::c_char>, Failure> {
        self.strings.clear();
        for &vr in vrs {
            match self.var(vr)?.kind {
                Kind::Param(Param::CaseFile) => self.strings.push(self.case_file.clone()),
                _ => return Err(err(format!("value reference {vr} is not a String"))),
            }
        }
        Ok(self.strings.iter().map(|s| s.as_ptr()).collect())
    }

    /// Set String variables.
    pub fn set_str(&mut self, vrs: &[u32], vals: &[String]) -> Result<(), Failure> {
        for (k, &vr) in vrs.iter().enumerate() {
            match self.var(vr)?.kind {
                Kind::Param(Param::CaseFile)
                    if matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
                {
                    self.case_file = CString::new(vals[k].clone())
                        .map_err(|_| err("case_file contains a NUL byte"))?
                }
                _ => {
                    return Err(err(format!(
                        "value reference {vr} is not a settable String now"
                    )))
                }
            }
        }
        Ok(())
    }

    /// Apply the inputs set since the last step to the movable bodies.
    fn apply_inputs(&mut self) -> Result<(), Failure> {
        let comp = self.comp.as_mut().expect("step mode has a component");
        let n = self.meta.bodies.len();
        for b in 0..n {
            let mut m: RigidMotion = comp.body_motions()[b];
            let mut touched = false;
            for v in &self.vars {
                if let Kind::Input { body, axis, vel } = v.kind {
                    if body == b && self.dirty[v.vr as usize] {
                        touched = true;
                        let x = self.inputs[v.vr as usize];
                        if vel {
                            m.velocity[axis] = x;
                        } else {
                            m.position[axis] = x;
                        }
                    }
                }
            }
            if touched {
                // Velocities not set this time keep their last input value.
                for v in &self.vars {
                    if let Kind::Input {
                        body,
                        axis,
                        vel: true,
                    } = v.kind
                    {
                        if body == b && !self.dirty[v.vr as usize] {
                            m.velocity[axis] = self.inputs[v.vr as usize];
                        }
                    }
                }
                comp.set_body_motion(b, m).map_err(|e| err(e.to_string()))?;
            }
        }
        self.dirty.iter_mut().for_each(|d| *d = false);
        Ok(())
    }

    /// `fmi3DoStep`: advance from `t` by `h` with internal sub-steps. A CG that does
    /// not converge is a Discard (the component rolled back to `t`: retry with a
    /// smaller step); a non-finite state and every other failure is an Error.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepDone, Failure> {
        if self.phase != Phase::Step {
            return Err(err(format!("DoStep in phase {:?}", self.phase)));
        }
        let now = self.time();
        let end = self.start_time + self.end_time;
        if t + h > end + 1e-9 * end.abs().max(1.0) {
            return Err(err(format!(
                "DoStep to t = {} s goes past end_time = {} s",
                t + h,
                self.end_time
            )));
        }
        self.apply_inputs()?;
        let comp = self.comp.as_mut().expect("step mode has a component");
        match comp.do_step(t - self.start_time, h) {
            Ok(_) => {
                let time = self.time();
                Ok(StepDone {
                    time,
                    terminate: time >= end - 1e-9 * end.abs().max(1.0),
                })
            }
            Err(e) if is_cg_failure(&e) => Err(Failure {
                status: status::DISCARD,
                message: format!(
                    "step from t = {t} s by {h} s discarded, state kept at t = {now} s: {e}"
                ),
            }),
            Err(e) => Err(err(format!("step from t = {t} s by {h} s failed: {e}"))),
        }
    }

    /// `fmi3GetFMUState`.
    pub fn save(&self) -> Result<SavedState, Failure> {
        let comp = self
            .comp
            .as_ref()
            .filter(|_| self.phase == Phase::Step)
            .ok_or_else(|| err("FMU state can be saved in step mode only"))?;
        Ok(SavedState {
            component: comp.save_state().map_err(|e| err(e.to_string()))?,
            inputs: self.inputs.clone(),
            dirty: self.dirty.clone(),
        })
    }

    /// `fmi3SetFMUState`.
    pub fn restore(&mut self, s: &SavedState) -> Result<(), Failure> {
        if self.phase != Phase::Step {
            return Err(err("FMU state can be restored in step mode only"));
        }
        if s.inputs.len() != self.inputs.len() {
            return Err(err("FMU state of another FMU"));
        }
        let comp = self.comp.as_mut().expect("step mode has a component");
        comp.restore_state(&s.component)
            .map_err(|e| err(e.to_string()))?;
        self.inputs.clone_from(&s.inputs);
        self.dirty.clone_from(&s.dirty);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saved_state_round_trips_and_rejects_damage() {
        let s = SavedState {
            component: vec![1, 2, 3, 4, 5],
            inputs: vec![0.38, -0.5],
            dirty: vec![true, false],
        };
        let b = s.to_bytes();
        assert_eq!(SavedState::from_bytes(&b).unwrap(), s);
        assert!(
            SavedState::from_bytes(&b[..b.len() - 1]).is_err(),
            "truncated"
        );
        let mut extra = b.clone();
        extra.push(0);
        assert!(SavedState::from_bytes(&extra).is_err(), "trailing bytes");
        let mut magic = b.clone();
        magic[0] = b'X';
        assert!(SavedState::from_bytes(&magic).is_err(), "foreign");
        assert!(SavedState::from_bytes(&[]).is_err());
    }
}
