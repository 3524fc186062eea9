//! The same seed gives the same candidates, bit for bit; another seed does not.

use pintwin_cmaes::{Bounds, Cmaes, CmaesOptions};

fn trace(seed: u64) -> Vec<u64> {
    let options = CmaesOptions {
        bounds: Some(Bounds::uniform(4, -2.0, 2.0)),
        integer_coordinates: vec![3],
        population_size: Some(12),
        parent_number: Some(4),
        ..CmaesOptions::new(0.7, seed)
    };
    let mut es = Cmaes::new(&[1.0, -1.0, 0.5, 0.0], options).unwrap();
    let mut bits = Vec::new();
    for _ in 0..40 {
        let f: Vec<f64> = es
            .ask()
            .iter()
            .map(|x| (x[0] - 0.3).powi(2) + 10.0 * (x[1] * x[2] - 0.1).powi(2) + x[3].abs())
            .collect();
        bits.extend(es.ask().iter().flat_map(|x| x.iter().map(|v| v.to_bits())));
        es.tell(&f).unwrap();
    }
    bits.push(es.sigma().to_bits());
    bits
}

#[test]
fn same_seed_same_sequence() {
    assert_eq!(trace(5), trace(5));
}

#[test]
fn different_seed_different_sequence() {
    assert_ne!(trace(5), trace(6));
}
