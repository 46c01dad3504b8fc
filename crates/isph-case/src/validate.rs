//! The checks of a loaded case: every value and their consistency, each error naming
//! the key and its line. The solver parameters' ranges are `isph_core::Params::validate`'s,
//! reported here by their keys.

use crate::schema::{PluginSpec, ProbeSpec, SchemeKind, Stepping};
use crate::{
    line_of, ros_namespace_absolute, ros_namespace_ok, CaseError, LoadedCase, Solid, MAX_H_OVER_D0,
    MAX_PARTICLES, MIN_H_OVER_D0,
};
use isph_core::Param;

impl LoadedCase {
    fn invalid(&self, key: &str, message: impl Into<String>) -> CaseError {
        CaseError::Invalid {
            key: key.to_string(),
            line: line_of(&self.source, key),
            message: message.into(),
        }
    }

    /// Check every value and their consistency (water and probes inside the tank, ...).
    pub fn validate(&self) -> Result<(), CaseError> {
        let c = &self.case;
        let dim = c.dimension as usize;
        if dim != 2 && dim != 3 {
            return Err(self.invalid("dimension", format!("must be 2 or 3, got {dim}")));
        }
        if c.name.trim().is_empty() {
            return Err(self.invalid("name", "must not be empty"));
        }
        let positive = |key: &str, v: f64| -> Result<(), CaseError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(self.invalid(key, format!("must be positive and finite, got {v}")))
            }
        };
        let vec_len = |key: &str, v: &[f64]| -> Result<(), CaseError> {
            if v.len() != dim {
                return Err(self.invalid(
                    key,
                    format!(
                        "needs {dim} components (dimension = {dim}), got {}",
                        v.len()
                    ),
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(self.invalid(key, "components must be finite"));
            }
            Ok(())
        };
        if let Some(g) = &c.constants.gravity {
            vec_len("constants.gravity", g)?;
        }
        vec_len("tank.min", &c.tank.min)?;
        vec_len("tank.max", &c.tank.max)?;
        let h_ratio = c.particles.h_over_d0;
        if !(MIN_H_OVER_D0..=MAX_H_OVER_D0).contains(&h_ratio) {
            return Err(self.invalid(
                "particles.h_over_d0",
                format!(
                    "must lie in [{MIN_H_OVER_D0}, {MAX_H_OVER_D0}] (the spec's 1.3; the \
                     kernel's support 3h must span the lattice), got {h_ratio}"
                ),
            ));
        }
        if c.particles.wall_layers == 0 {
            return Err(self.invalid("particles.wall_layers", "at least one layer is needed"));
        }
        // The solver's parameters: their ranges are the core's rules
        // (`isph_core::Params::validate`), named here by their keys.
        let checked = if dim == 2 {
            self.params::<2>().validate()
        } else {
            self.params::<3>().validate()
        };
        if let Err(e) = checked {
            return Err(self.invalid(param_key(e.param), e.message));
        }
        // What the case file alone can get wrong: keys that the scheme, the surface test
        // or the stepping it names has no use for.
        let test = c.surface_test();
        if c.free_surface.threshold.is_some() && test != crate::schema::SurfaceTest::NeighbourCount
        {
            return Err(self.invalid(
                "free_surface.threshold",
                "only applies to criterion = \"neighbour_count\"",
            ));
        }
        if c.free_surface.density_ratio.is_some() && test != crate::schema::SurfaceTest::Density {
            return Err(self.invalid(
                "free_surface.density_ratio",
                "only applies to criterion = \"density\"",
            ));
        }
        if c.ppe.memory_fade.is_some() && c.scheme != SchemeKind::Isph {
            return Err(self.invalid(
                "ppe.memory_fade",
                "only applies to scheme = \"isph\" (the paper's scheme has no pressure memory)",
            ));
        }
        if c.time.cfl.is_some() && c.stepping() != Stepping::Cfl {
            return Err(self.invalid(
                "time.cfl",
                "only applies to CFL steps: remove it or set time.stepping = \"cfl\"",
            ));
        }
        positive("time.end", c.time.end)?;
        if let Some(g) = c.time.grid {
            // A grid far finer than the step would only cut every step into slivers.
            if !(g.is_finite() && g >= 1e-3 * c.dt()) {
                return Err(self.invalid(
                    "time.grid",
                    format!(
                        "must be finite and at least time.dt / 1000 = {:e} s, got {g}",
                        1e-3 * c.dt()
                    ),
                ));
            }
            // Fixed steps stay fixed (and the FMU's fixedInternalStepSize true) only on
            // a grid of whole steps.
            let k = (g / c.dt()).round();
            if c.stepping() == Stepping::Fixed && !(k >= 1.0 && (g - k * c.dt()).abs() <= 1e-9 * g)
            {
                return Err(self.invalid(
                    "time.grid",
                    format!(
                        "with fixed steps must be a whole number of steps of time.dt = {} s, \
                         got {g}",
                        c.dt()
                    ),
                ));
            }
        }
        positive("output.probe_interval", c.output.probe_interval)?;
        if let Some(f) = c.output.frame_interval {
            positive("output.frame_interval", f)?;
        }
        for k in 0..dim {
            if c.tank.max[k] <= c.tank.min[k] {
                return Err(self.invalid("tank.max", "every component must exceed tank.min"));
            }
            if c.tank.max[k] - c.tank.min[k] < 2.0 * c.particles.d0 {
                return Err(self.invalid("tank.max", "the tank must be at least two spacings wide"));
            }
        }
        let eps = 1e-9 * (1.0 + c.particles.d0);
        let inside_tank = |x: &[f64]| {
            (0..dim).all(|k| x[k] >= c.tank.min[k] - eps && x[k] <= c.tank.max[k] + eps)
        };
        if c.water.is_empty() {
            return Err(self.invalid("water", "the case needs at least one [[water]] block"));
        }
        for (i, w) in c.water.iter().enumerate() {
            vec_len(&format!("water.{i}.min"), &w.min)?;
            vec_len(&format!("water.{i}.max"), &w.max)?;
            if (0..dim).any(|k| w.max[k] <= w.min[k]) {
                return Err(
                    self.invalid(&format!("water.{i}.max"), "every component must exceed min")
                );
            }
            if !inside_tank(&w.min) || !inside_tank(&w.max) {
                return Err(self.invalid(&format!("water.{i}"), "water lies outside the tank"));
            }
        }
        if let Some(r) = &c.tank.reference {
            vec_len("tank.reference", r)?;
        }
        let mut names = c.tank_body_names();
        for (i, o) in c.obstacles.iter().enumerate() {
            if let Some(r) = &o.reference {
                vec_len(&format!("obstacles.{i}.reference"), r)?;
            }
            let (lo, hi) = match self.solids.get(i).and_then(Option::as_ref) {
                Some(s) => {
                    let (lo, hi) = s.bbox();
                    (lo[..dim].to_vec(), hi[..dim].to_vec())
                }
                None => {
                    vec_len(&format!("obstacles.{i}.min"), &o.min)?;
                    vec_len(&format!("obstacles.{i}.max"), &o.max)?;
                    if (0..dim).any(|k| o.max[k] <= o.min[k]) {
                        return Err(self.invalid(
                            &format!("obstacles.{i}.max"),
                            "every component must exceed min",
                        ));
                    }
                    (o.min.clone(), o.max.clone())
                }
            };
            if !inside_tank(&lo) || !inside_tank(&hi) {
                return Err(
                    self.invalid(&format!("obstacles.{i}"), "obstacle lies outside the tank")
                );
            }
            if names.contains(&o.name) {
                return Err(self.invalid(
                    &format!("obstacles.{i}.name"),
                    format!("body name `{}` is used twice", o.name),
                ));
            }
            names.push(o.name.clone());
        }
        for (i, p) in c.plugins.iter().enumerate() {
            if p.name().trim().is_empty() {
                return Err(self.invalid(&format!("plugins.{i}.name"), "must not be empty"));
            }
            if let PluginSpec::Ros2(x) = p {
                if let Some(ns) = &x.namespace {
                    if let Err(why) = ros_namespace_ok(&ros_namespace_absolute(ns)) {
                        return Err(self.invalid(&format!("plugins.{i}.namespace"), why));
                    }
                }
                if x.frame_id.trim().is_empty() {
                    return Err(self.invalid(&format!("plugins.{i}.frame_id"), "must not be empty"));
                }
            }
            if let PluginSpec::Iceoryx2(x) = p {
                if !(x.timeout.is_finite() && x.timeout > 0.0) {
                    return Err(self.invalid(
                        &format!("plugins.{i}.timeout"),
                        format!("must be positive and finite (s), got {}", x.timeout),
                    ));
                }
                if let Some(pre) = &x.prefix {
                    if pre.trim().is_empty() || pre.len() > 200 {
                        return Err(self.invalid(
                            &format!("plugins.{i}.prefix"),
                            "must be 1 to 200 characters",
                        ));
                    }
                }
            }
        }
        self.validate_tank_motion()?;
        let mut pnames: Vec<&str> = vec![];
        for (i, p) in c.probes.iter().enumerate() {
            let name = p.name();
            if name.is_empty() || name.contains([',', '"', '\n', '\r']) || name == "t" {
                return Err(self.invalid(
                    &format!("probes.{i}.name"),
                    format!("`{name}` is not a usable column name (non-empty, no commas, quotes or newlines, not `t`)"),
                ));
            }
            if pnames.contains(&name) {
                return Err(self.invalid(
                    &format!("probes.{i}.name"),
                    format!("probe name `{name}` is used twice"),
                ));
            }
            pnames.push(name);
            if let Some(b) = p.moves_with() {
                if !names.iter().any(|n| n == b) {
                    return Err(self.invalid(
                        &format!("probes.{i}.moves_with"),
                        format!("no body is named `{b}` (the bodies: {})", names.join(", ")),
                    ));
                }
            }
            match p {
                ProbeSpec::Pressure { position, .. }
                | ProbeSpec::Density { position, .. }
                | ProbeSpec::Height { position, .. } => {
                    let key = format!("probes.{i}.position");
                    vec_len(&key, position)?;
                    // Density probes may sit in the wall layers (to watch a dummy).
                    let layers = c.particles.wall_layers as f64 * c.particles.d0;
                    let in_walls = (0..dim).all(|k| {
                        position[k] >= c.tank.min[k] - layers - eps
                            && position[k] <= c.tank.max[k] + layers + eps
                    });
                    let ok = if matches!(p, ProbeSpec::Density { .. }) {
                        in_walls
                    } else {
                        inside_tank(position)
                    };
                    if !ok {
                        return Err(self.invalid(
                            &key,
                            format!(
                                "probe `{name}` at {position:?} lies outside the tank {:?}–{:?}",
                                c.tank.min, c.tank.max
                            ),
                        ));
                    }
                }
                ProbeSpec::Front { .. } => {}
            }
        }
        // The lattice the case asks for, before anything is allocated: the tank with
        // its wall layers, at d0 (an upper bound of fluid plus dummies).
        let d0 = c.particles.d0;
        let layers = f64::from(c.particles.wall_layers);
        let n = (0..dim)
            .map(|k| (c.tank.max[k] - c.tank.min[k]) / d0 + 2.0 * layers + 1.0)
            .product::<f64>();
        if n.is_nan() || n > MAX_PARTICLES as f64 {
            return Err(self.invalid(
                "particles.d0",
                format!(
                    "d0 = {d0} m asks for up to {n:.3e} particles in the tank, more than the \
                     {MAX_PARTICLES} one run may hold"
                ),
            ));
        }
        Ok(())
    }
}

impl LoadedCase {
    /// Read the obstacles' shapes: a polygon (2D, at least 3 finite vertices, of
    /// non-zero area) or an STL surface (3D, closed); a box has neither, and no
    /// obstacle both a shape and `min`/`max`.
    pub(crate) fn read_solids(&self) -> Result<Vec<Option<Solid>>, CaseError> {
        let dim = self.case.dimension;
        self.case
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let boxed = !o.min.is_empty() || !o.max.is_empty();
                match (&o.polygon, &o.stl) {
                    (Some(_), Some(_)) => Err(self.invalid(
                        &format!("obstacles.{i}.stl"),
                        "an obstacle is a polygon, a mesh or a box: not both `polygon` and `stl`",
                    )),
                    (Some(_), _) | (_, Some(_)) if boxed => Err(self.invalid(
                        &format!("obstacles.{i}.min"),
                        "a shaped obstacle (`polygon`, `stl`) takes no `min`/`max`",
                    )),
                    (Some(v), None) => {
                        let key = format!("obstacles.{i}.polygon");
                        if dim != 2 {
                            return Err(self
                                .invalid(&key, "polygons are 2D obstacles; a 3D one is an `stl`"));
                        }
                        if v.len() < 3 || v.iter().flatten().any(|x| !x.is_finite()) {
                            return Err(self.invalid(&key, "needs at least 3 finite vertices"));
                        }
                        let s = Solid::Polygon(v.clone());
                        if s.measure() <= 0.0 {
                            return Err(self.invalid(&key, "encloses no area"));
                        }
                        Ok(Some(s))
                    }
                    (None, Some(file)) => {
                        let key = format!("obstacles.{i}.stl");
                        if dim != 3 {
                            return Err(self.invalid(
                                &key,
                                "STL meshes are 3D obstacles; a 2D one is a `polygon`",
                            ));
                        }
                        let path = match &self.base_dir {
                            Some(d) => d.join(file),
                            None => std::path::PathBuf::from(file),
                        };
                        Solid::read_stl(&path).map(Some).map_err(|why| {
                            self.invalid(&key, format!("`{}`: {why}", path.display()))
                        })
                    }
                    (None, None) => Ok(None),
                }
            })
            .collect()
    }

    /// The tank motion's CSV table, relative to the case file's folder.
    pub(crate) fn read_motion_table(&self) -> Result<Option<crate::MotionTable>, CaseError> {
        let Some(file) = self.case.tank.motion.as_ref().and_then(|m| m.csv.as_ref()) else {
            return Ok(None);
        };
        let path = match &self.base_dir {
            Some(d) => d.join(file),
            None => std::path::PathBuf::from(file),
        };
        crate::MotionTable::read(&path, self.case.dimension)
            .map(Some)
            .map_err(|why| self.invalid("tank.motion.csv", format!("`{}`: {why}", path.display())))
    }

    /// The moving tank's keys: `movable` or `motion`, a travel ≥ 0, sines with positive
    /// periods and finite amplitudes and phases, the degrees of freedom of the case's
    /// dimension, a ramp that fits before `stop`, sines or a CSV file.
    fn validate_tank_motion(&self) -> Result<(), CaseError> {
        let t = &self.case.tank;
        if let Some(v) = t.travel {
            if !(v.is_finite() && v >= 0.0) {
                return Err(self.invalid("tank.travel", format!("must be finite and ≥ 0, got {v}")));
            }
            if !t.movable && t.motion.is_none() {
                return Err(self.invalid(
                    "tank.travel",
                    "only applies to a moving tank (`movable` or `[tank.motion]`)",
                ));
            }
        }
        if t.movable || t.motion.is_some() {
            if let Some(i) = self.case.obstacles.iter().position(|o| !o.movable) {
                return Err(self.invalid(
                    &format!("obstacles.{i}.movable"),
                    "a fixed obstacle in a moving tank would stay put while the walls move: mark \
                     it movable and command it, or remove it",
                ));
            }
        }
        let Some(m) = &t.motion else {
            return Ok(());
        };
        if t.movable {
            return Err(self.invalid(
                "tank.movable",
                "a tank moves either by its input (`movable = true`) or by `[tank.motion]`, not both",
            ));
        }
        if !(m.ramp.is_finite() && m.ramp >= 0.0) {
            return Err(self.invalid(
                "tank.motion.ramp",
                format!("must be finite and ≥ 0, got {}", m.ramp),
            ));
        }
        if let Some(stop) = m.stop {
            if m.ramp == 0.0 {
                return Err(self.invalid(
                    "tank.motion.stop",
                    "needs a `ramp` > 0 to bring the sines to rest (they would stop with a jump)",
                ));
            }
            if !(stop.is_finite() && stop > 0.0 && stop >= 2.0 * m.ramp) {
                return Err(self.invalid(
                    "tank.motion.stop",
                    format!(
                        "must be positive and at least twice the ramp ({} s), got {stop}",
                        m.ramp
                    ),
                ));
            }
        }
        let dofs = [
            ("surge", &m.surge),
            ("sway", &m.sway),
            ("heave", &m.heave),
            ("roll", &m.roll),
            ("pitch", &m.pitch),
            ("yaw", &m.yaw),
        ];
        let three_d_only = ["surge", "pitch", "yaw"];
        let mut any = false;
        for (name, sine) in dofs {
            let Some(s) = sine else { continue };
            any = true;
            let key = format!("tank.motion.{name}");
            if self.case.dimension == 2 && three_d_only.contains(&name) {
                return Err(self.invalid(
                    &key,
                    "a 2D tank moves by sway (x), heave (y) and roll (about z) only",
                ));
            }
            if !(s.amplitude.is_finite() && s.phase.is_finite()) {
                return Err(self.invalid(&key, "amplitude and phase must be finite"));
            }
            if !(s.period.is_finite() && s.period > 0.0) {
                return Err(self.invalid(
                    &key,
                    format!("period must be positive and finite, got {}", s.period),
                ));
            }
            if m.ramp == 0.0 && s.phase != 0.0 {
                return Err(self.invalid(
                    &key,
                    "a phase needs a `ramp` > 0: without one the tank would start displaced from \
                     where the case builds it",
                ));
            }
        }
        match (&m.csv, any) {
            (Some(_), true) => Err(self.invalid(
                "tank.motion.csv",
                "a motion is either sines or a CSV file, not both",
            )),
            (Some(p), false) if p.trim().is_empty() => {
                Err(self.invalid("tank.motion.csv", "must name a file"))
            }
            (None, false) => {
                Err(self.invalid("tank.motion", "names no degree of freedom and no `csv`"))
            }
            _ => Ok(()),
        }
    }
}

/// The case key of a solver parameter.
fn param_key(p: Param) -> &'static str {
    match p {
        Param::D0 => "particles.d0",
        Param::H | Param::Eta2OverH2 => "particles.h_over_d0",
        Param::Rho0 => "constants.rho0",
        Param::Nu => "constants.nu",
        Param::Gravity => "constants.gravity",
        Param::Alpha => "ppe.alpha",
        Param::Tolerance => "ppe.tolerance",
        Param::AlphaTolerance => "ppe.alpha_tolerance",
        Param::DivergenceError => "ppe.divergence_error",
        Param::MaxIterations => "ppe.max_iterations",
        Param::Dt => "time.dt",
        Param::Cfl => "time.cfl",
        Param::SmagorinskyCs => "turbulence.cs",
        Param::SmagorinskyDelta => "turbulence.delta_over_h",
        Param::MemoryFade => "ppe.memory_fade",
        Param::SurfaceThreshold => "free_surface.threshold",
        Param::SurfaceDensityRatio => "free_surface.density_ratio",
        Param::MaxSpeed => "limits.max_speed",
        Param::EnergyFactor => "limits.energy_factor",
    }
}
