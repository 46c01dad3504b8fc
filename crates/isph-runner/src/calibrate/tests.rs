use super::*;

#[test]
fn default_sweep_is_log_spaced_with_zero() {
    let a = CalibrateOptions::default_alphas();
    assert_eq!(a.len(), 12);
    assert_eq!(a[0], 0.0);
    assert_eq!(a[1], 1e-5);
    assert_eq!(a[2], 3e-5);
    assert_eq!(a[10], 0.3);
    assert_eq!(*a.last().unwrap(), 1.0);
    assert!(a.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn bad_options_are_errors_naming_the_option() {
    let src = "name = \"x\"\ndimension = 2\n[particles]\nd0 = 0.02\n[time]\nend = 1.0\n[tank]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n[[water]]\nmin = [0.0, 0.0]\nmax = [1.0, 0.5]\n";
    let case = isph_case::load_str(src, &[]).expect("case").case;
    let quiet = |_: &AlphaRun| {};
    for (o, word) in [
        (
            CalibrateOptions {
                alphas: vec![0.0, -1.0],
                ..Default::default()
            },
            "alphas",
        ),
        (
            CalibrateOptions {
                alphas: vec![f64::NAN],
                ..Default::default()
            },
            "alphas",
        ),
        (
            CalibrateOptions {
                width: 0.0,
                ..Default::default()
            },
            "width",
        ),
        (
            CalibrateOptions {
                parallel: 0,
                ..Default::default()
            },
            "parallel",
        ),
    ] {
        let e = calibrate(&case, &o, &quiet).expect_err("invalid options");
        assert!(e.to_string().contains(word), "{word}: {e}");
    }
}

/// A sweep whose stable α all score alike (the shipped scheme's still tank) names
/// no α; one whose scores differ names the best.
#[test]
fn a_sweep_whose_stable_alphas_score_alike_suggests_none() {
    let run = |alpha: f64, p_err: f64| AlphaRun {
        error: None,
        t_reached: 1.0,
        p_error_percent: p_err,
        p_rms_percent: 0.01,
        wall_density_error_percent: 0.001,
        stable: true,
        ..not_run(alpha)
    };
    let mut cal = Calibration {
        case_name: "x".into(),
        d0: 0.02,
        dt: 1e-3,
        dimension: 2,
        p_exact: 3826.0,
        particles: (200, 400),
        runs: vec![run(0.0, -0.06), run(0.15, -0.061), run(1.0, -0.062)],
        options: CalibrateOptions::default(),
    };
    assert!(!cal.discriminates());
    let snippet = cal.snippet();
    assert!(
        snippet.contains("does not choose") && !snippet.contains("alpha ="),
        "{snippet}"
    );
    assert!(cal.table().contains("score alike"));
    cal.runs[1].p_error_percent = -0.5;
    assert!(cal.discriminates());
    let snippet = cal.snippet();
    assert!(snippet.contains("alpha = 0\n"), "{snippet}");
    assert!(!cal.table().contains("score alike"));
}

#[test]
fn still_tank_rejects_sideways_gravity() {
    let src = "name = \"x\"\ndimension = 2\n[constants]\ngravity = [1.0, -9.81]\n[particles]\nd0 = 0.02\n[time]\nend = 1.0\n[tank]\nmin = [0.0, 0.0]\nmax = [1.0, 1.0]\n[[water]]\nmin = [0.0, 0.0]\nmax = [1.0, 0.5]\n";
    let case = isph_case::load_str(src, &[]).unwrap().case;
    let e = still_tank(&case, &CalibrateOptions::default()).unwrap_err();
    assert!(e.to_string().contains("gravity"), "{e}");
}
