//! SPHERIC Test 2 (Kleefsman et al. 2005, the 3D MARIN dam break with a box) at the
//! coarse d0 = 0.05 m (CI-sized): the first impact on the box's front sensor P1 falls
//! between 0.35 s and 0.50 s (experiment: P1 ≥ 1 kPa at 0.394 s,
//! ../shared/reference/spheric_test2_kleefsman2005_exp.csv; the paper: about 0.42 s).
//! Measured here: 0.479 s (the coarse front arrives late; the first-sample peak,
//! 58 kPa against the measured 11 kPa, is not asserted).

use isph_tests::case;

/// α for d0 = 0.05 m, Δt = 1e-3 s from the hydrostatic preanalysis (the one stable α of
/// the default sweep: p_A +1.5 %, RMS 4.2 %):
/// `isph calibrate cases/spheric_test2.toml --set particles.d0=0.05 --set time.dt=1e-3
/// --width 0.5 --depth 0.55` (docs/validation.md, "Hydrostatic preanalysis").
const ALPHA_D0_0P05: &str = "ppe.alpha=0.3";

#[test]
fn spheric_test2_first_impact_on_p1_coarse() {
    let c = case(
        "spheric_test2.toml",
        &[
            "particles.d0=0.05",
            "time.dt=1e-3",
            ALPHA_D0_0P05,
            "ppe.preconditioner=\"amg\"",
        ],
    );
    let s = c.build::<3>().expect("case builds");
    let p1 = s
        .probes
        .iter()
        .position(|p| p.name == "P1")
        .expect("probe P1");
    let mut v = vec![0.0; s.probes.len()];
    let mut solver = isph_core::Solver::new(s.params.clone(), s.particles).expect("solver");
    let mut impact = None;
    let mut peak: (f64, f64) = (0.0, 0.0);
    while solver.time() < 0.5 - 1e-9 {
        solver.step(0.5 - solver.time()).expect("step");
        if solver.time() < 0.2 {
            continue;
        }
        solver.evaluate_probes(&s.probes, &mut v);
        if v[p1] > peak.1 {
            peak = (solver.time(), v[p1]);
        }
        if impact.is_none() && v[p1] >= 1000.0 {
            impact = Some(solver.time());
        }
    }
    eprintln!(
        "SPHERIC Test 2, d0 = 0.05 m: P1 ≥ 1 kPa at {impact:?} s (experiment 0.394 s); \
         peak {:.0} Pa at {:.3} s (experiment 11 239 Pa at 0.415 s); {} lost",
        peak.1,
        peak.0,
        solver.state().n_lost
    );
    let t = impact.expect("P1 never reached 1 kPa by 0.5 s");
    assert!(
        (0.35..=0.50).contains(&t),
        "first impact on P1 at {t:.3} s, expected 0.35–0.50 s"
    );
}
