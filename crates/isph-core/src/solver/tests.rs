use super::*;
use crate::params::{Aabb, CgParams, Preconditioner, Scheme};
use crate::particles::NO_BODY;

/// A 2D tank (0.4 m × 0.3 m, 4 dummy layers) holding 0.2 m of water at d0 = 0.02 m;
/// fluid positions displaced by up to `jitter`·d0 (deterministic).
fn tank(jitter: f64) -> Solver<2> {
    let d0 = 0.02;
    let mut p = Particles::<2>::default();
    let mut push = |x: f64, y: f64, kind: Kind| {
        p.pos.push(SVector::<f64, 2>::new(x, y));
        p.vel.push(SVector::zeros());
        p.rho.push(1000.0);
        p.p.push(0.0);
        p.p_alpha.push(0.0);
        p.kind.push(kind);
        p.body.push(if kind == Kind::Wall { 0 } else { NO_BODY });
        p.id.push(p.id.len() as u32);
        p.free_surface.push(false);
        p.rho_ref.push(1000.0);
    };
    for i in -4..24i32 {
        for j in -4..15i32 {
            let (x, y) = ((i as f64 + 0.5) * d0, (j as f64 + 0.5) * d0);
            if (0..20).contains(&i) && j >= 0 {
                if j < 10 {
                    let h = ((i * 7919 + j * 104729) % 1000) as f64 / 1000.0;
                    let k = ((i * 104729 + j * 7919) % 997) as f64 / 997.0;
                    push(
                        x + jitter * d0 * (h - 0.5),
                        y + jitter * d0 * (k - 0.5),
                        Kind::Fluid,
                    );
                }
            } else {
                push(x, y, Kind::Wall);
            }
        }
    }
    let params = Params {
        d0,
        h: 1.3 * d0,
        rho0: 1000.0,
        nu: 1e-6,
        gravity: SVector::<f64, 2>::new(0.0, -9.81),
        alpha: 0.0,
        surface_criterion: SurfaceCriterion::Density { ratio: 0.95 },
        scheme: Scheme::isph(0.1),
        time_stepping: TimeStepping::Fixed { dt: 1e-4 },
        cg: CgParams {
            tolerance: 1e-9,
            alpha_tolerance: 1e-9,
            divergence_error: 0.0,
            max_iterations: 1000,
            preconditioner: Preconditioner::Jacobi,
        },
        sps: None,
        eta2_over_h2: 0.01,
        domain: Aabb {
            min: SVector::<f64, 2>::new(-0.1, -0.1),
            max: SVector::<f64, 2>::new(0.5, 0.5),
        },
        limits: crate::Limits::NONE,
    };
    Solver::new(params, p).unwrap()
}

/// The pressure probe's MLS fit is exact for a linear field at a wall (the floor of
/// a hydrostatic tank) and never reads below the smallest value it fits: a field
/// that rises away from the left wall from clamped zeros next to it extrapolates to
/// a negative value at the wall (−31 Pa here without the limit), and the probe then
/// takes the Shepard mean.
#[test]
fn pressure_probe_is_exact_for_hydrostatics_and_never_below_its_inputs() {
    let mut s = tank(0.0);
    let (rho, g, depth) = (1000.0, 9.81, 0.2);
    {
        let p = &mut s.state.particles;
        for i in 0..p.len() {
            p.p[i] = if p.kind[i] == Kind::Fluid {
                rho * g * (depth - p.pos[i][1])
            } else {
                0.0
            };
        }
    }
    let floor = s.pressure_at(&SVector::<f64, 2>::new(0.2, 0.0));
    assert!(
        (floor - rho * g * depth).abs() < 1e-6 * rho * g * depth,
        "floor {floor}"
    );
    {
        let p = &mut s.state.particles;
        for i in 0..p.len() {
            p.p[i] = if p.kind[i] == Kind::Fluid {
                let d = p.pos[i][0] - 0.03;
                1e6 * d * d.abs()
            } else {
                0.0
            };
        }
    }
    let wall = s.pressure_at(&SVector::<f64, 2>::new(0.0, 0.1));
    assert!(wall.is_finite() && wall >= 0.0, "left wall {wall}");
}

/// A free block of water (5 × 5 particles, no walls) that falls out of the bottom
/// of the domain: the rows that leave are removed and counted, and the step at which
/// the last row would leave is an error naming that, which changes nothing.
/// The CFL rule takes the smallest of its limits: at rest the body-force limit
/// 0.25 √(h/|g|) (Monaghan 1992) when Δt_max is larger, the Courant limit
/// cfl·h/|u| when the fluid moves.
#[test]
fn cfl_step_takes_the_body_force_and_courant_limits() {
    let mut s = tank(0.0);
    let h = s.params.h;
    s.params.time_stepping = TimeStepping::Cfl {
        cfl: 0.25,
        dt_max: 1.0,
    };
    let body = 0.25 * (h / 9.81).sqrt();
    assert!((s.next_dt() - body).abs() < 1e-15, "{}", s.next_dt());
    let i = s
        .state
        .particles
        .kind
        .iter()
        .position(|k| *k == Kind::Fluid)
        .expect("fluid");
    s.state.particles.vel[i] = SVector::<f64, 2>::new(3.0, 0.0);
    let courant = 0.25 * h / 3.0;
    assert!(courant < body);
    assert!((s.next_dt() - courant).abs() < 1e-15, "{}", s.next_dt());
}

#[test]
fn losing_all_the_fluid_is_an_error_that_keeps_the_last_state() {
    let d0 = 0.02;
    let mut p = Particles::<2>::default();
    for i in 0..5 {
        for j in 0..5 {
            p.pos.push(SVector::<f64, 2>::new(
                0.1 + i as f64 * d0,
                0.02 + j as f64 * d0,
            ));
            p.vel.push(SVector::zeros());
            p.rho.push(1000.0);
            p.p.push(0.0);
            p.p_alpha.push(0.0);
            p.kind.push(Kind::Fluid);
            p.body.push(NO_BODY);
            p.id.push(p.id.len() as u32);
            p.free_surface.push(false);
            p.rho_ref.push(1000.0);
        }
    }
    let mut params = tank(0.0).params().clone();
    params.scheme = Scheme::ASAI_2012;
    params.time_stepping = TimeStepping::Fixed { dt: 1e-3 };
    params.domain = Aabb {
        min: SVector::<f64, 2>::new(0.0, 0.0),
        max: SVector::<f64, 2>::new(0.3, 0.3),
    };
    let mut s = Solver::new(params, p).unwrap();
    let err = loop {
        match s.step(f64::INFINITY) {
            Ok(_) => assert!(s.time() < 1.0, "the block never left the domain"),
            Err(e) => break e,
        }
    };
    let (step, time) = (s.state().step, s.time());
    match &err {
        SolverError::FluidLost {
            step: es,
            remaining,
            lost,
            ..
        } => {
            assert_eq!(*es, step);
            // The block leaves row by row; the top row is the last.
            assert_eq!(*remaining, 5);
            assert_eq!(*lost, 20);
        }
        other => panic!("expected FluidLost, got {other}"),
    }
    assert!(err.to_string().contains("no fluid left"), "{err}");
    // Nothing was committed: the last state is intact and a retry fails the same way.
    assert_eq!(s.state().particles.len(), 5);
    assert_eq!(s.state().n_lost, 20);
    assert_eq!(s.step(f64::INFINITY).unwrap_err(), err);
    assert_eq!((s.state().step, s.time()), (step, time));
}

#[test]
fn ghosts_fill_the_empty_lattice_sites_over_a_flat_surface() {
    let mut s = tank(0.0);
    s.build_air_ghosts();
    let air = &s.scratch.air;
    let p = &s.state.particles;
    // Support 3h = 3.9 d0: three layers of sites over the 20 columns.
    assert_eq!(air.len(), 60, "ghosts: {:?}", air.pos);
    for (g, y) in air.pos.iter().enumerate() {
        let k = ((y[1] - 0.2) / 0.02 - 0.5).round();
        assert!((y[1] - (0.2 + (k + 0.5) * 0.02)).abs() < 1e-12 && (0.0..3.0).contains(&k));
        // The parent is the top-row particle of the same column.
        let par = air.parent[g] as usize;
        assert!((p.pos[par][0] - y[0]).abs() < 1e-12 && (p.pos[par][1] - 0.19).abs() < 1e-12);
    }
}

/// Where the still surface meets a wall that stands above it, the surface normal is
/// vertical: the dry dummies above the waterline do not tilt it.
#[test]
fn the_surface_normal_at_the_wall_is_vertical() {
    let mut s = tank(0.0);
    s.sort_and_search().unwrap();
    s.densities_and_flags();
    s.build_air_ghosts();
    let p = &s.state.particles;
    let air = &s.scratch.air;
    let mut checked = 0;
    for i in 0..p.len() {
        let (x, y) = (p.pos[i][0], p.pos[i][1]);
        if p.kind[i] == Kind::Fluid && (y - 0.19).abs() < 1e-9 && !(0.02..=0.38).contains(&x) {
            let nh = air.normal[i];
            assert!(
                nh[0].abs() < 1e-9 && nh[1] > 1.0 - 1e-12,
                "normal at x = {x}: {nh:?}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 2, "the two contact-line particles");
}

/// The corrector's gradient is the exact adjoint of the PPE's divergence with the
/// ghosts: Σ_i V u_i·(G p)_i = −Σ_k V p_k (D u)_k for any u and any p ≥ 0 (the
/// gradient takes no tension).
#[test]
fn ghost_gradient_is_the_adjoint_of_the_divergence() {
    {
        let mut s = tank(0.3);
        s.sort_and_search().unwrap();
        s.densities_and_flags();
        s.build_air_ghosts();
        assert!(!s.scratch.air.is_empty());
        let n = s.state.particles.len();
        let (dt, rho0, v) = (1e-4, 1000.0, s.params.volume());
        let noise = |i: usize, a: u64| {
            let x = (i as u64 + 1)
                .wrapping_mul(6364136223846793005)
                .wrapping_add(a);
            ((x >> 33) % 10_000) as f64 / 10_000.0 - 0.5
        };
        let kind = s.state.particles.kind.clone();
        s.scratch.u_star = (0..n)
            .map(|i| match kind[i] {
                Kind::Fluid => SVector::<f64, 2>::new(noise(i, 1), noise(i, 2)),
                Kind::Wall => SVector::zeros(),
            })
            .collect();
        s.scratch.nu_t = vec![0.0; n];
        // The incremental scheme's source is the divergence of u** (here u*).
        s.scratch.u_src = s.scratch.u_star.clone();
        s.find_air_owners();
        s.assemble(dt, 0.0);
        let sc = &mut s.scratch;
        sc.x = (0..n)
            .map(|i| {
                if sc.active[i] {
                    1000.0 * (noise(i, 3) + 0.5)
                } else {
                    0.0
                }
            })
            .collect();
        let zeros = vec![SVector::<f64, 2>::zeros(); n];
        let mut vel_new = vec![SVector::<f64, 2>::zeros(); n];
        let mut gg = Vec::new();
        let p = &s.state.particles;
        let closure = SurfaceClosure {
            half_d0: 0.5 * s.params.d0,
            air: &sc.air,
        };
        Solver::<2>::adjoint_gradient_correct(
            v,
            dt / rho0,
            &sc.nl,
            p,
            &closure,
            &sc.x,
            &zeros,
            &mut gg,
            &mut vel_new,
        );
        // vel_new = −(Δt/ρ0) G p; rhs = −(ρ0/Δt) D u*.
        let (mut ug, mut pd, mut scale) = (0.0, 0.0, 0.0);
        for i in 0..n {
            if p.kind[i] == Kind::Fluid {
                let gp = -(rho0 / dt) * vel_new[i];
                ug += v * sc.u_star[i].dot(&gp);
                scale += v * sc.u_star[i].norm() * gp.norm();
            }
            if sc.active[i] {
                pd += v * sc.x[i] * (-(dt / rho0) * sc.rhs[i]);
            }
        }
        assert!(
            (ug + pd).abs() < 1e-12 * scale,
            "<u, Gp> = {ug:e}, -<p, Du> = {:e}",
            -pd
        );
    }
}

/// A lone drop (no particle and no ghost within 3h) is air with the air ghosts:
/// the step solves (its empty PPE row used to stop the CG) and the drop falls
/// freely with p = 0.
#[test]
fn a_lone_drop_with_air_ghosts_is_air() {
    {
        let mut s = tank(0.0);
        let p = &mut s.state.particles;
        p.push(SVector::<f64, 2>::new(0.2, 0.45), Kind::Fluid, NO_BODY);
        let last = p.len() - 1;
        let drop = p.id[last];
        p.rho_ref[last] = 1000.0;
        for _ in 0..3 {
            s.step(f64::INFINITY).expect("step with a lone drop");
        }
        let p = &s.state.particles;
        let k = (0..p.len()).find(|&i| p.id[i] == drop).expect("drop kept");
        assert_eq!(p.p[k], 0.0);
        let free_fall = -9.81 * 3e-4;
        assert!(
            (p.vel[k][1] - free_fall).abs() < 1e-9 && p.vel[k][0] == 0.0,
            "drop velocity {:?}",
            p.vel[k]
        );
    }
}

/// A drop 4.5 d0 over the water, beyond the kernel support of every particle but
/// within that of the surface's ghosts, is spray with the air ghosts: p = 0 and
/// free fall. As a PPE unknown its row coupled to the ghosts only and the α-term
/// relaxed its whole density deficit (82 %) into suction.
#[test]
fn spray_with_air_ghosts_is_air() {
    let mut s = tank(0.0);
    assert!(s.params.scheme.air_ghosts());
    s.params.alpha = 0.15;
    let p = &mut s.state.particles;
    // The top row of the water is at y = 0.19 m (d0 = 0.02 m, 3h = 3.9 d0).
    p.push(
        SVector::<f64, 2>::new(0.2, 0.19 + 4.5 * 0.02),
        Kind::Fluid,
        NO_BODY,
    );
    let last = p.len() - 1;
    p.rho_ref[last] = 1000.0;
    let drop = p.id[last];
    for _ in 0..3 {
        s.step(f64::INFINITY).expect("step with spray");
    }
    let p = &s.state.particles;
    let k = (0..p.len()).find(|&i| p.id[i] == drop).expect("drop kept");
    assert!(
        s.scratch.air.r_start[k + 1] > s.scratch.air.r_start[k],
        "ghosts near the drop"
    );
    assert!(p.free_surface[k]);
    assert_eq!(p.p[k], 0.0);
    assert!(
        (p.vel[k][1] + 9.81 * 3e-4).abs() < 1e-9 && p.vel[k][0] == 0.0,
        "drop velocity {:?}",
        p.vel[k]
    );
}

/// From rest on the still lattice: with the shipped scheme's Neumann wall rows the
/// hydrostatic pressure solves the rows and what is left sits in the top two rows,
/// once the under-relaxed increment has built it (half per step; 12 steps); the
/// paper's scheme, whose Morris rows couple the dummies to each other and whose
/// gradient sees p = 0 at the surface, starts the bulk moving in its first step
/// (ARCHITECTURE.md, "Wall rows").
#[test]
fn neumann_wall_rows_hold_the_hydrostatic_pressure() {
    let gdt = 9.81e-4;
    let after_steps = |scheme: Scheme, steps: usize| {
        let mut s = tank(0.0);
        s.params.scheme = scheme;
        for _ in 0..steps {
            s.step(f64::INFINITY).unwrap();
        }
        let p = &s.state.particles;
        let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid);
        let max = fluid.clone().map(|i| p.vel[i].norm()).fold(0.0, f64::max);
        // Mean vertical velocity below the top two rows (y < 0.16 m).
        let bulk: Vec<f64> = fluid
            .filter(|&i| p.pos[i].y < 0.16)
            .map(|i| p.vel[i].y)
            .collect();
        (
            max / gdt,
            bulk.iter().sum::<f64>() / bulk.len() as f64 / gdt,
        )
    };
    let (paper_max, paper_bulk) = after_steps(Scheme::ASAI_2012, 1);
    let (isph_max, isph_bulk) = after_steps(Scheme::isph(0.1), 12);
    let msg = format!(
        "max |u| / bulk mean u_y in g dt: Asai 2012 {paper_max:.3} / {paper_bulk:+.4}, \
         shipped {isph_max:.3} / {isph_bulk:+.4}"
    );
    eprintln!("{msg}");
    assert!(paper_bulk.abs() > 0.05 || paper_max > 0.4, "{msg}");
    // The under-relaxed build-up leaves the top rows moving (measured 0.240 g dt
    // after 12 steps, 0.070 after one full update) and the bulk still (+0.015).
    assert!(isph_bulk.abs() < 0.02 && isph_max < 0.3, "{msg}");
}
