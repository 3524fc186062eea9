//! The median evaluation counts on the classic 10-D test functions must be within those of the
//! reference implementation (pycma, default population, sigma0 = 0.5, target f < 1e-8).

use pintwin_cmaes::{Cmaes, CmaesOptions, StopCriteria};

const DIM: usize = 10;
const TARGET: f64 = 1e-8;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn ellipsoid(x: &[f64]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(i, v)| 10f64.powf(6.0 * i as f64 / (DIM - 1) as f64) * v * v)
        .sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Evaluations to reach the target, or None if the run stopped first.
fn evaluations_to_target(f: fn(&[f64]) -> f64, x0: f64, seed: u64) -> Option<usize> {
    let options = CmaesOptions {
        stop: StopCriteria {
            target_fitness: Some(TARGET),
            max_evaluations: Some(100_000),
            ..Default::default()
        },
        ..CmaesOptions::new(0.5, seed)
    };
    let mut es = Cmaes::new(&[x0; DIM], options).unwrap();
    let mut fitness = Vec::new();
    while es.stop_reason().is_none() {
        fitness.clear();
        fitness.extend(es.ask().iter().map(|x| f(x.as_slice())));
        es.tell(&fitness).unwrap();
    }
    // Count evaluations up to the generation that hit the target, as pycma does.
    (es.best().unwrap().fitness < TARGET).then(|| es.evaluations())
}

fn median_over_seeds(name: &str, f: fn(&[f64]) -> f64, x0: f64) -> (usize, usize) {
    let mut counts: Vec<usize> = (0..10)
        .filter_map(|s| evaluations_to_target(f, x0, s))
        .collect();
    counts.sort_unstable();
    let reached = counts.len();
    assert!(reached > 0, "{name}: no seed reached the target");
    // Median over the successful runs (lower middle for an even count).
    let median = counts[(reached - 1) / 2];
    println!(
        "{name}: {reached}/10 reached f < {TARGET}, median {median} evaluations, all {counts:?}"
    );
    (median, reached)
}

#[test]
fn sphere_within_reference_budget() {
    let (median, reached) = median_over_seeds("sphere", sphere, 0.5);
    assert_eq!(reached, 10);
    assert!(median <= 1_600, "sphere median {median}");
}

#[test]
fn ellipsoid_within_reference_budget() {
    let (median, reached) = median_over_seeds("ellipsoid", ellipsoid, 0.5);
    assert_eq!(reached, 10);
    assert!(median <= 7_000, "ellipsoid median {median}");
}

#[test]
fn rosenbrock_within_reference_budget() {
    let (median, reached) = median_over_seeds("rosenbrock", rosenbrock, 0.0);
    assert!(
        reached >= 8,
        "rosenbrock reached the target on {reached}/10 seeds"
    );
    assert!(median <= 8_000, "rosenbrock median {median}");
}
