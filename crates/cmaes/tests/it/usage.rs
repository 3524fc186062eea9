//! The ask/tell protocol, option validation and the stopping criteria.

use pintwin_cmaes::{Bounds, Cmaes, CmaesError, CmaesOptions, StopCriteria, StopReason};

#[test]
fn ask_twice_returns_the_same_population_and_tell_checks_its_input() {
    let mut es = Cmaes::new(&[0.0, 0.0], CmaesOptions::new(1.0, 0)).unwrap();
    assert_eq!(es.tell(&[0.0; 6]), Err(CmaesError::TellWithoutAsk));
    let first: Vec<_> = es.ask().to_vec();
    assert_eq!(first, es.ask().to_vec());
    assert_eq!(first.len(), 6); // 4 + floor(3 ln 2)
    assert_eq!(
        es.tell(&[0.0; 5]),
        Err(CmaesError::FitnessCount {
            got: 5,
            expected: 6
        })
    );
    es.tell(&[1.0, f64::NAN, 3.0, 0.5, 2.0, 4.0]).unwrap();
    assert_eq!(es.evaluations(), 6);
    assert_eq!(es.best().unwrap().x, first[3]);
    assert_ne!(first, es.ask().to_vec());
}

#[test]
fn population_and_parents_are_settable() {
    let options = CmaesOptions {
        population_size: Some(44),
        parent_number: Some(15),
        ..CmaesOptions::new(0.1, 0)
    };
    let mut es = Cmaes::new(&[0.0, 0.0], options).unwrap();
    assert_eq!((es.population_size(), es.parent_number()), (44, 15));
    assert_eq!(es.ask().len(), 44);
}

#[test]
fn invalid_options_are_rejected() {
    let bad = |o: CmaesOptions| Cmaes::new(&[0.0, 0.0], o).err();
    assert_eq!(
        Cmaes::new(&[], CmaesOptions::default()).err(),
        Some(CmaesError::EmptyStart)
    );
    assert_eq!(
        bad(CmaesOptions::new(0.0, 0)),
        Some(CmaesError::InvalidSigma0 { sigma0: 0.0 })
    );
    assert_eq!(
        bad(CmaesOptions {
            parent_number: Some(7),
            ..CmaesOptions::new(1.0, 0)
        }),
        Some(CmaesError::InvalidParentNumber { mu: 7, lambda: 6 })
    );
    assert_eq!(
        bad(CmaesOptions {
            bounds: Some(Bounds {
                lower: vec![0.0, 1.0],
                upper: vec![1.0, 1.0]
            }),
            ..CmaesOptions::new(1.0, 0)
        }),
        Some(CmaesError::EmptyInterval {
            index: 1,
            lower: 1.0,
            upper: 1.0
        })
    );
    assert_eq!(
        bad(CmaesOptions {
            bounds: Some(Bounds {
                lower: vec![0.1, 0.0],
                upper: vec![0.9, 1.0]
            }),
            integer_coordinates: vec![0],
            ..CmaesOptions::new(1.0, 0)
        }),
        Some(CmaesError::NoIntegerInBounds {
            index: 0,
            lower: 0.1,
            upper: 0.9
        })
    );
}

fn run(stop: StopCriteria, f: fn(&[f64]) -> f64) -> (Option<StopReason>, usize) {
    let mut es = Cmaes::new(
        &[1.0; 3],
        CmaesOptions {
            stop,
            ..CmaesOptions::new(0.5, 2)
        },
    )
    .unwrap();
    for _ in 0..100_000 {
        if es.stop_reason().is_some() {
            break;
        }
        let v: Vec<f64> = es.ask().iter().map(|x| f(x.as_slice())).collect();
        es.tell(&v).unwrap();
    }
    (es.stop_reason(), es.evaluations())
}

#[test]
fn stopping_criteria_trigger() {
    let sphere = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>();
    let (reason, evals) = run(
        StopCriteria {
            max_evaluations: Some(70),
            ..Default::default()
        },
        sphere,
    );
    assert_eq!((reason, evals), (Some(StopReason::MaxEvaluations), 70));
    let (reason, _) = run(
        StopCriteria {
            max_generations: Some(3),
            ..Default::default()
        },
        sphere,
    );
    assert_eq!(reason, Some(StopReason::MaxGenerations));
    let (reason, _) = run(
        StopCriteria {
            tol_fun: 1e-6,
            tol_x: 0.0,
            ..Default::default()
        },
        |_| 1.0,
    );
    assert_eq!(reason, Some(StopReason::TolFun));
    let (reason, _) = run(
        StopCriteria {
            tol_x: 1e-6,
            tol_fun: 0.0,
            ..Default::default()
        },
        sphere,
    );
    assert_eq!(reason, Some(StopReason::TolX));
}
