//! Bad configuration is an error before any evaluation; bad objective values are survived.

use afsa::*;
use std::cell::Cell;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn try_run(
    algo: &Algorithm,
    start: &[f64],
    bounds: Option<(&[f64], &[f64])>,
    t: &Termination,
) -> Result<RunResult, AfsaError> {
    let calls = Cell::new(0u64);
    let r = minimize(
        algo,
        |x| {
            calls.set(calls.get() + 1);
            sphere(x)
        },
        start,
        bounds,
        t,
        &mut run_rng(1, 0),
    );
    if r.is_err() {
        assert_eq!(
            calls.get(),
            0,
            "an invalid configuration must not evaluate f"
        );
    }
    r
}

#[test]
fn bad_configurations_are_clear_errors() {
    let t = Termination::default();
    let safsa = SafsaConfig::new(vec![1.0], vec![0.5]);
    let nafsa = NafsaConfig::new(vec![1.0]);
    let start = [0.0, 0.0];
    let cases: Vec<(Algorithm, AfsaError)> = vec![
        (
            Algorithm::Safsa(SafsaConfig {
                fish: 0,
                ..safsa.clone()
            }),
            AfsaError::NoFish,
        ),
        (
            Algorithm::Nafsa(NafsaConfig {
                fish: 0,
                ..nafsa.clone()
            }),
            AfsaError::NoFish,
        ),
        (
            Algorithm::Nafsa(NafsaConfig {
                visual: vec![1.0, -2.0],
                ..nafsa.clone()
            }),
            AfsaError::NonPositive {
                name: "visual",
                index: 1,
                value: -2.0,
            },
        ),
        (
            Algorithm::Safsa(SafsaConfig {
                visual: vec![0.0],
                ..safsa.clone()
            }),
            AfsaError::NonPositive {
                name: "visual",
                index: 0,
                value: 0.0,
            },
        ),
        (
            Algorithm::Safsa(SafsaConfig {
                crowd: 1.0,
                ..safsa.clone()
            }),
            AfsaError::CrowdFactor(1.0),
        ),
        (
            Algorithm::Oafsa(OafsaConfig {
                base: SafsaConfig {
                    crowd: 0.0,
                    ..safsa.clone()
                },
                ..OafsaConfig::new(vec![1.0], vec![0.5])
            }),
            AfsaError::CrowdFactor(0.0),
        ),
        (
            Algorithm::Nafsa(nafsa.clone().with_contraction(0.9, 0.5)),
            AfsaError::ContractionRange { min: 0.9, max: 0.5 },
        ),
        (
            Algorithm::Nafsa(NafsaConfig {
                visual: vec![1.0, 1.0, 1.0],
                ..nafsa.clone()
            }),
            AfsaError::DimensionMismatch {
                name: "visual",
                expected: 2,
                got: 3,
            },
        ),
    ];
    for (algo, expected) in cases {
        let err = try_run(&algo, &start, None, &t).unwrap_err();
        assert_eq!(err, expected);
        assert!(!err.to_string().is_empty());
    }
    let algo = Algorithm::Safsa(safsa);
    assert_eq!(
        try_run(&algo, &start, Some((&[0.0, 1.0], &[1.0, 0.5])), &t).unwrap_err(),
        AfsaError::Bounds {
            index: 1,
            lo: 1.0,
            hi: 0.5
        }
    );
    assert!(matches!(
        try_run(&algo, &start, Some((&[0.0], &[1.0])), &t),
        Err(AfsaError::DimensionMismatch { .. })
    ));
    assert_eq!(
        try_run(&algo, &[], None, &t).unwrap_err(),
        AfsaError::EmptyStart
    );
    assert!(matches!(
        try_run(&algo, &[f64::NAN], None, &t),
        Err(AfsaError::NonFiniteStart { index: 0, .. })
    ));
    let no_patience = Termination { patience: 0, ..t };
    assert!(matches!(
        try_run(&algo, &start, None, &no_patience),
        Err(AfsaError::Parameter {
            name: "patience",
            ..
        })
    ));
    let message = AfsaError::CrowdFactor(1.5).to_string();
    assert!(message.contains("(0, 1)"), "{message}");
}

#[test]
fn nan_objective_values_are_worst_and_counted() {
    // NaN on half the plane: the optimum found lies on the other half, and every NaN is
    // counted among the evaluations.
    let half = |x: &[f64]| if x[0] < 0.2 { f64::NAN } else { sphere(x) };
    let t = Termination {
        g_max: 40,
        ..Termination::default()
    };
    for algo in [
        Algorithm::Safsa(SafsaConfig::new(vec![0.5], vec![0.25])),
        Algorithm::Oafsa(OafsaConfig::new(vec![0.5], vec![0.25])),
        Algorithm::Nafsa(NafsaConfig::new(vec![0.5]).with_contraction(0.8, 1.0)),
    ] {
        let r = minimize(&algo, half, &[1.0, 1.0], None, &t, &mut run_rng(3, 0)).unwrap();
        assert!(
            r.best_f.is_finite() && r.best_x[0] >= 0.2,
            "{}: {:?}",
            algo.name(),
            r.best_x
        );
        assert!(r.nan_evaluations > 0 && r.nan_evaluations < r.evaluations);
        assert!(r.trace.iter().all(|row| !row.best_f.is_nan()));
    }
}

#[test]
fn an_objective_that_is_always_nan_or_infinite_does_not_panic() {
    let t = Termination {
        g_max: 5,
        ..Termination::default()
    };
    for f in [
        |_: &[f64]| f64::NAN,
        |_: &[f64]| f64::INFINITY,
        |_: &[f64]| f64::NEG_INFINITY,
    ] {
        for algo in [
            Algorithm::Safsa(SafsaConfig::new(vec![0.5], vec![0.25])),
            Algorithm::Oafsa(OafsaConfig::new(vec![0.5], vec![0.25])),
            Algorithm::Nafsa(NafsaConfig::new(vec![0.5])),
        ] {
            let r = minimize(&algo, f, &[1.0, 1.0], None, &t, &mut run_rng(3, 0)).unwrap();
            assert_eq!(r.best_x.len(), 2);
            assert!(!r.best_f.is_nan());
        }
    }
    let r = minimize(
        &Algorithm::Nafsa(NafsaConfig::new(vec![0.5])),
        |_| f64::NAN,
        &[1.0],
        None,
        &t,
        &mut run_rng(3, 0),
    )
    .unwrap();
    assert_eq!(r.nan_evaluations, r.evaluations);
    assert_eq!(r.best_f, f64::INFINITY);
}

#[test]
fn degenerate_but_valid_inputs_work() {
    // One fish, a zero-width box dimension, huge Visual, G_max = 0.
    let algo = Algorithm::Safsa(SafsaConfig {
        fish: 1,
        ..SafsaConfig::new(vec![1e300], vec![1e300])
    });
    let r = minimize(
        &algo,
        sphere,
        &[3.0, 0.0],
        Some((&[3.0, -1.0], &[3.0, 1.0])),
        &Termination::default(),
        &mut run_rng(0, 0),
    )
    .unwrap();
    assert!(r.best_x[0] == 3.0 && r.best_x[1].abs() <= 1.0);
    let r = minimize(
        &algo,
        sphere,
        &[3.0],
        None,
        &Termination::iterations(0),
        &mut run_rng(0, 0),
    )
    .unwrap();
    assert_eq!((r.iterations, r.evaluations, r.trace.len()), (0, 1, 1));
}
