//! The wall loads against the fluid's momentum balance (coarse dam break, d0 = 0.02 m).

use isph_core::Kind;
use isph_tests::{solver2, ASAI2012};

/// Runs the coarse dam break to `t_end` with `overrides` and returns Σ|R| / Σ|F| over
/// the steps without a lost particle, where F is the summed load on all walls and
/// R = dP/dt − M g + F the part of the fluid's momentum change that the loads and
/// gravity do not explain (N/m, per step).
fn momentum_residual(overrides: &[&str], t_end: f64) -> f64 {
    let mut all = vec!["particles.d0=0.02"];
    all.extend_from_slice(overrides);
    let (mut s, _, _) = solver2("dam_break_2d.toml", &all);
    let m = 1000.0 * 0.02 * 0.02;
    let g = s.params().gravity;
    let momentum = |s: &isph_core::Solver<2>| {
        let p = s.particles();
        let fluid = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid);
        let n = fluid.clone().count();
        (
            fluid.map(|i| m * p.vel[i]).sum::<nalgebra::Vector2<f64>>(),
            n,
        )
    };
    let (mut sum_r, mut sum_f, mut max_r) = (0.0, 0.0, 0.0f64);
    while s.time() < t_end - 1e-9 {
        let (p0, n0) = momentum(&s);
        let t0 = s.time();
        s.step(t_end - t0).unwrap();
        let dt = s.time() - t0;
        let (p1, n1) = momentum(&s);
        if n1 != n0 {
            continue;
        }
        let f = s
            .state()
            .loads
            .iter()
            .fold(nalgebra::Vector2::zeros(), |a, l| {
                a + nalgebra::Vector2::new(l.force[0], l.force[1])
            });
        let r = (p1 - p0) / dt - (m * n0 as f64) * g + f;
        sum_r += r.norm();
        sum_f += f.norm();
        max_r = max_r.max(r.norm());
    }
    let ratio = sum_r / sum_f;
    eprintln!(
        "{overrides:?}: Σ|R|/Σ|F| = {ratio:.4}, max |R| {max_r:.1} N/m, mean |F| {:.1} N/m",
        sum_f / (s.state().step as f64)
    );
    ratio
}

/// The loads on the walls are the reaction of the force the fluid feels from them, so
/// that a rigid-body code coupled to them sees the momentum the fluid loses (issue 3's
/// wall loads). The symmetric pair form is exact for that where the corrector uses it:
/// what is left of R is then the force the fluid–fluid terms do not cancel (the paper's
/// difference form in the bulk) or the air closure's net push (air ghosts); the wall
/// guard shifts positions and leaves the momentum alone. Measured to 0.6 s (past the
/// far-wall impact at about 0.35 s): the paper's scheme (Δt = 1e-4 s) 0.058, the shipped
/// one at its CFL steps 0.020 (2026-12-21; 0.338 at fixed steps of 1e-4 s, 0.820 while the
/// loads still took its α part, which moves the particles and leaves their momentum
/// alone). Before the loads took the ghost path's no-tension
/// clamp, the unclamped dummy pressures gave loads the fluid never felt, and
/// Σ|R|/Σ|F| was 1.07.
#[test]
fn wall_loads_balance_the_fluid_momentum_coarse() {
    let paper = momentum_residual(&ASAI2012, 0.6);
    assert!(paper < 0.1, "paper's scheme: Σ|R|/Σ|F| = {paper}");
    let shipped = momentum_residual(&[], 0.6);
    assert!(shipped < 0.1, "the shipped scheme: Σ|R|/Σ|F| = {shipped}");
}
