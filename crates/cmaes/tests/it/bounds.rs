//! No candidate ever leaves the box, integer coordinates are integers, and a bounded optimum
//! on the boundary is found.

use pintwin_cmaes::{Bounds, Cmaes, CmaesOptions, StopCriteria};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    #[test]
    fn candidates_stay_inside_the_box(seed in any::<u64>(), sigma0 in 0.01f64..50.0, shift in -20.0f64..20.0) {
        let lower = vec![-1.0, 0.0, 2.0, f64::NEG_INFINITY];
        let upper = vec![1.0, 1e-3, 2.5, 0.0];
        let options = CmaesOptions {
            bounds: Some(Bounds { lower: lower.clone(), upper: upper.clone() }),
            integer_coordinates: vec![0],
            ..CmaesOptions::new(sigma0, seed)
        };
        let mut es = Cmaes::new(&[0.3, 5.0, -4.0, 1.0], options).unwrap();
        for _ in 0..30 {
            // Pulls every coordinate outside the box, hard.
            let fitness: Vec<f64> = es
                .ask()
                .iter()
                .map(|x| x.iter().map(|v| (v - shift * 100.0).powi(2)).sum())
                .collect();
            for x in es.ask() {
                for i in 0..4 {
                    prop_assert!(x[i] >= lower[i] && x[i] <= upper[i], "x[{}] = {} outside", i, x[i]);
                }
                prop_assert_eq!(x[0], x[0].round());
            }
            es.tell(&fitness).unwrap();
        }
        let m = es.mean();
        for i in 0..4 {
            prop_assert!(m[i] >= lower[i] && m[i] <= upper[i]);
        }
    }
}

#[test]
fn finds_an_optimum_on_the_boundary() {
    // min sum (x_i - 2)^2 on [-1, 1]^5: the optimum is the corner (1, ..., 1).
    let options = CmaesOptions {
        bounds: Some(Bounds::uniform(5, -1.0, 1.0)),
        stop: StopCriteria {
            max_evaluations: Some(5_000),
            ..Default::default()
        },
        ..CmaesOptions::new(0.5, 3)
    };
    let mut es = Cmaes::new(&[0.0; 5], options).unwrap();
    while es.stop_reason().is_none() {
        let f: Vec<f64> = es
            .ask()
            .iter()
            .map(|x| x.iter().map(|v| (v - 2.0).powi(2)).sum())
            .collect();
        es.tell(&f).unwrap();
    }
    let best = es.best().unwrap();
    assert!(
        best.x.iter().all(|v| (v - 1.0).abs() < 1e-6),
        "best {:?}",
        best.x
    );
}

#[test]
fn integer_coordinates_find_the_integer_optimum() {
    // f = (k - 7.3)^2 + (x - 0.25)^2 with k integer in [0, 20]: optimum k = 7, x = 0.25.
    let options = CmaesOptions {
        bounds: Some(Bounds {
            lower: vec![0.0, -5.0],
            upper: vec![20.0, 5.0],
        }),
        integer_coordinates: vec![0],
        stop: StopCriteria {
            max_evaluations: Some(3_000),
            ..Default::default()
        },
        ..CmaesOptions::new(3.0, 11)
    };
    let mut es = Cmaes::new(&[15.0, 3.0], options).unwrap();
    while es.stop_reason().is_none() {
        let f: Vec<f64> = es
            .ask()
            .iter()
            .map(|x| (x[0] - 7.3).powi(2) + (x[1] - 0.25).powi(2))
            .collect();
        es.tell(&f).unwrap();
    }
    let best = es.best().unwrap();
    assert_eq!(best.x[0], 7.0);
    assert!((best.x[1] - 0.25).abs() < 1e-4, "x = {}", best.x[1]);
    // The integer coordinate kept its minimum spread.
    assert!(es.sigma() * es.covariance()[(0, 0)].sqrt() >= 0.2 - 1e-12);
}
