//! One run of either dimension: the solver, its probes and bodies, and the coupling
//! step (`advance`): sub-steps cut on the time grid, Δt-weighted means of the loads and
//! pressure probes, the bodies placed at each sub-step, and the rollback on failure.

use crate::*;
use isph_core::{Kind, Probe, ProbeKind, Solver, State};
use nalgebra::{SVector, UnitQuaternion, Vector3};

pub(crate) struct Inner<const D: usize> {
    pub(crate) solver: Solver<D>,
    pub(crate) probes: Vec<Probe<D>>,
    pub(crate) backup: State<D>,
    /// Where every sub-step sequence is cut (`time.grid`).
    pub(crate) grid: grid::TimeGrid,
    /// For each moving body: (particle id, offset from the initial reference point).
    pub(crate) local: Vec<Vec<(u32, Vector3<f64>)>>,
    /// The tank's prescribed motion (`[tank.motion]`), and per body whether its pose is
    /// that motion's.
    pub(crate) prescribed: Option<motion::PrescribedMotion>,
    pub(crate) follows_prescribed: Vec<bool>,
    /// Per probe, the body its point moves with and the point's offset from that body's
    /// initial reference point (`moves_with`).
    pub(crate) probe_attach: Vec<Option<(usize, Vector3<f64>)>>,
    /// Per body, the load (force, moment about the origin) averaged over the solver
    /// steps of the last `do_step`, weighted by their Δt: impulse / h.
    pub(crate) mean: Vec<BodyLoad>,
    /// Per probe, Σ Δt·value over the solver steps of the last `do_step` (pressure
    /// probes only).
    pub(crate) probe_sum: Vec<f64>,
    /// The time those sums span (s); 0 when the probes are to be read at `time`.
    pub(crate) probe_span: f64,
}

pub(crate) enum Sim {
    D2(Box<Inner<2>>),
    D3(Box<Inner<3>>),
}

pub(crate) fn pad3<const D: usize>(x: &SVector<f64, D>) -> Vector3<f64> {
    let mut p = Vector3::zeros();
    for k in 0..D.min(3) {
        p[k] = x[k];
    }
    p
}

pub(crate) fn unpad<const D: usize>(x: &Vector3<f64>) -> SVector<f64, D> {
    SVector::<f64, D>::from_fn(|k, _| x[k])
}

/// Reference-point position and orientation of a rigid motion `tau` seconds on, with
/// its velocities held: c + v τ and exp(ω τ) q.
pub(crate) fn advanced_pose(m: &RigidMotion, tau: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let c = Vector3::from(m.position) + Vector3::from(m.velocity) * tau;
    let q0 = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        m.orientation[0],
        m.orientation[1],
        m.orientation[2],
        m.orientation[3],
    ));
    let q = UnitQuaternion::from_scaled_axis(Vector3::from(m.angular_velocity) * tau) * q0;
    (c, q)
}

impl<const D: usize> Inner<D> {
    pub(crate) fn new(
        case: &LoadedCase,
    ) -> Result<(Self, Vec<BodyMeta>, Vec<ProbeMeta>), ComponentError> {
        let setup = case.build::<D>()?;
        let prescribed = motion::PrescribedMotion::from_case(case)?;
        let bodies: Vec<BodyMeta> = setup
            .bodies
            .iter()
            .map(|b| BodyMeta {
                name: b.name.clone(),
                index: b.index as usize,
                movable: b.movable,
                group: b.group as usize,
                reference: b.reference,
                n_particles: b.n_particles,
            })
            .collect();
        let probes = setup
            .probes
            .iter()
            .map(|p| ProbeMeta {
                name: p.name.clone(),
                kind: p.kind.name(),
                unit: p.kind.unit(),
                position: p.kind.position().map(|x| pad3(&x).into()),
            })
            .collect();
        let mut local = vec![Vec::new(); bodies.len()];
        for i in 0..setup.particles.len() {
            let b = setup.particles.body[i];
            if setup.particles.kind[i] == Kind::Wall && setup.bodies[b as usize].moving {
                let r = Vector3::from(bodies[b as usize].reference);
                local[b as usize].push((setup.particles.id[i], pad3(&setup.particles.pos[i]) - r));
            }
        }
        for l in &mut local {
            l.sort_by_key(|(id, _)| *id);
        }
        let follows_prescribed = setup
            .bodies
            .iter()
            .map(|b| prescribed.is_some() && b.moving && !setup.bodies[b.group as usize].movable)
            .collect();
        let probe_attach = setup
            .probes
            .iter()
            .zip(&setup.probe_bodies)
            .map(|(p, b)| {
                let (b, x) = ((*b)?, p.kind.position()?);
                Some((b, pad3(&x) - Vector3::from(bodies[b].reference)))
            })
            .collect();
        let solver = Solver::new(setup.params.clone(), setup.particles)?;
        let backup = solver.state().clone();
        Ok((
            Self {
                solver,
                backup,
                grid: grid::TimeGrid::new(case.case.grid()),
                local,
                prescribed,
                follows_prescribed,
                probe_attach,
                mean: vec![BodyLoad::default(); bodies.len()],
                probe_sum: vec![0.0; setup.probes.len()],
                probe_span: 0.0,
                probes: setup.probes,
            },
            bodies,
            probes,
        ))
    }

    /// Place the movable bodies at their poses advanced by `tau` seconds.
    pub(crate) fn place_bodies(
        &mut self,
        poses: &[RigidMotion],
        tau: f64,
    ) -> Result<(), ComponentError> {
        for (b, local) in self.local.iter().enumerate() {
            if local.is_empty() {
                continue;
            }
            let (c, q, v, w) = self.body_pose(poses, b, tau);
            let f = |id: u32| {
                let k = local
                    .binary_search_by_key(&id, |(i, _)| *i)
                    .expect("body particle ids are fixed");
                let r = q * local[k].1;
                let x = c + r;
                let u = v + w.cross(&r);
                (unpad::<D>(&x), unpad::<D>(&u))
            };
            self.solver.set_body_kinematics(b as u16, f)?;
        }
        Ok(())
    }

    /// Body `b`'s reference point, orientation, velocity and angular velocity `tau`
    /// seconds into the current call: its prescribed motion at the solver's time, or
    /// its commanded pose advanced by `tau`.
    fn body_pose(
        &self,
        poses: &[RigidMotion],
        b: usize,
        tau: f64,
    ) -> (
        Vector3<f64>,
        UnitQuaternion<f64>,
        Vector3<f64>,
        Vector3<f64>,
    ) {
        let m = match (&self.prescribed, self.follows_prescribed[b]) {
            (Some(p), true) => p.at(self.solver.time()),
            _ => poses[b],
        };
        let tau = if self.follows_prescribed[b] { 0.0 } else { tau };
        let (c, q) = advanced_pose(&m, tau);
        (
            c,
            q,
            Vector3::from(m.velocity),
            Vector3::from(m.angular_velocity),
        )
    }

    /// Put the probes that move with a body at their place `tau` seconds into the
    /// current call.
    pub(crate) fn move_probes(&mut self, poses: &[RigidMotion], tau: f64) {
        for k in 0..self.probes.len() {
            let Some((b, offset)) = self.probe_attach[k] else {
                continue;
            };
            let (c, q, _, _) = self.body_pose(poses, b, tau);
            let x = unpad::<D>(&(c + q * offset));
            match &mut self.probes[k].kind {
                ProbeKind::Pressure { position }
                | ProbeKind::Density { position }
                | ProbeKind::Height { position } => *position = x,
                ProbeKind::Front => {}
            }
        }
    }

    /// The poses of the bodies that follow the prescribed motion, at the solver's time.
    pub(crate) fn prescribed_poses(&self, poses: &mut [RigidMotion]) {
        if let Some(p) = &self.prescribed {
            let m = p.at(self.solver.time());
            for (pose, f) in poses.iter_mut().zip(&self.follows_prescribed) {
                if *f {
                    *pose = m;
                }
            }
        }
    }

    pub(crate) fn advance(
        &mut self,
        poses: &[RigidMotion],
        t: f64,
        h: f64,
    ) -> Result<StepReport, ComponentError> {
        self.backup.clone_from(self.solver.state());
        let r = self.advance_inner(poses, t, h);
        if r.is_err() {
            // Roll back: the component is where it was before the call, to the byte
            // (particle order, densities and flags as they were).
            self.solver.rollback(&self.backup);
            self.move_probes(poses, 0.0);
        }
        r
    }

    pub(crate) fn advance_inner(
        &mut self,
        poses: &[RigidMotion],
        t: f64,
        h: f64,
    ) -> Result<StepReport, ComponentError> {
        // The call ends on the grid point t + h lies on (up to a summed clock's
        // round-off), or at t + h itself when that is off the grid.
        let g = self.grid;
        let end = g.snap(t + h);
        if end - self.solver.time() <= g.tolerance(end) {
            return Err(ComponentError::InvalidArgument(format!(
                "step h = {h:e} s ends within the time resolution ({:e} s) of t = {t} s",
                g.tolerance(end)
            )));
        }
        let dt_ref = self.solver.params().time_stepping.dt_ref();
        let mut rep = StepReport::default();
        self.mean.iter_mut().for_each(|m| *m = BodyLoad::default());
        self.probe_sum.iter_mut().for_each(|m| *m = 0.0);
        self.probe_span = 0.0;
        // Every sub-step ends at or before the next grid point, and the clock is
        // snapped there: the sub-steps from one grid point to the next depend on the
        // state at the first alone, never on the caller's t, h or clock (grid.rs).
        let mut span = 0.0;
        loop {
            let now = self.solver.time();
            if end - now <= g.tolerance(end) {
                break;
            }
            let mut stop = g.next_after(now).min(end);
            // A call that ends or starts between grid points (off the grid, where
            // nothing is promised bit for bit) steps across a grid point that would
            // leave a sliver, a pressure spike (below), next to its end or start.
            if stop < end {
                if g.index_of(end).is_none() && end - stop < 0.5 * dt_ref {
                    stop = end;
                } else if g.index_of(now).is_none() && stop - now < 0.5 * dt_ref {
                    stop = g.next_after(stop).min(end);
                }
            }
            let rem = stop - now;
            self.place_bodies(poses, span)?;
            // Reach the grid point in steps of about the solver's own size: when what
            // is left is between one and two of its steps, take it in two halves
            // rather than a full step and a sliver.
            // (Δt never exceeds the reference step, so far from the point the solver's
            // own Δt, an O(N) scan with CFL steps, need not be asked for.)
            let near = rem < 2.0 * dt_ref;
            let limit = match near.then(|| self.solver.next_dt()) {
                Some(next) if rem > next * (1.0 + 1e-6) && rem < 2.0 * next => 0.5 * rem,
                _ => rem,
            };
            let r = self.solver.step(limit)?;
            for (m, l) in self.mean.iter_mut().zip(&self.solver.state().loads) {
                for k in 0..3 {
                    m.force[k] += r.dt * l.force[k];
                    m.moment[k] += r.dt * l.moment[k];
                }
            }
            self.move_probes(poses, span + r.dt);
            for (m, pr) in self.probe_sum.iter_mut().zip(&self.probes) {
                if matches!(pr.kind, ProbeKind::Pressure { .. }) {
                    *m += r.dt * self.solver.probe_value(&pr.kind);
                }
            }
            span += r.dt;
            if (stop - self.solver.time()).abs() <= g.tolerance(stop) {
                self.solver.align_time(stop);
            }
            rep.substeps += 1;
            rep.cg_iterations += r.cg_iterations as u64;
            rep.cg_iterations_max = rep.cg_iterations_max.max(r.cg_iterations as u32);
            rep.cg_residual = rep.cg_residual.max(r.cg_residual);
            rep.n_free_surface = r.n_free_surface as u32;
            rep.max_speed = r.max_speed;
        }
        self.probe_span = span;
        if span > 0.0 {
            for m in &mut self.mean {
                m.force.iter_mut().for_each(|f| *f /= span);
                m.moment.iter_mut().for_each(|f| *f /= span);
            }
        }
        // Leave the bodies (and the probes on them) at their end-of-step pose.
        self.place_bodies(poses, h)?;
        self.move_probes(poses, h);
        Ok(rep)
    }

    pub(crate) fn fill_outputs(&self, out: &mut Outputs, poses: &[RigidMotion]) {
        out.time = self.solver.time();
        out.solver_steps = self.solver.state().step;
        out.probes.resize(self.probes.len(), 0.0);
        self.solver.evaluate_probes(&self.probes, &mut out.probes);
        if self.probe_span > 0.0 {
            for ((o, pr), m) in out.probes.iter_mut().zip(&self.probes).zip(&self.probe_sum) {
                if matches!(pr.kind, ProbeKind::Pressure { .. }) {
                    *o = m / self.probe_span;
                }
            }
        }
        let loads = &self.solver.state().loads;
        out.loads.clear();
        out.loads
            .extend(loads.iter().zip(poses).map(|(l, m)| BodyLoad {
                force: l.force,
                moment: l.moment_about(m.position),
            }));
        out.mean_loads.clear();
        out.mean_loads
            .extend(self.mean.iter().zip(poses).map(|(l, m)| BodyLoad {
                force: l.force,
                moment: l.moment_about(m.position),
            }));
    }

    /// After a restore the step's mean is not known: take the restored last load.
    pub(crate) fn reset_mean(&mut self) {
        self.mean.clone_from(&self.solver.state().loads);
        self.probe_span = 0.0;
    }
}
