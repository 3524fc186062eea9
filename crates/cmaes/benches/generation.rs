//! One CMA-ES generation (ask + tell, sphere fitness) at the PIM's default size (n = 2,
//! lambda = 50, mu = 15) and at the SLM's size (n = 6, default lambda).
//! Target: under 50 us for either size on one core.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use pintwin_cmaes::{Cmaes, CmaesOptions};
use std::hint::black_box;

fn generation(c: &mut Criterion) {
    for (name, n, lambda, mu) in [
        ("pim_n2_pop50_elite15", 2, Some(50), Some(15)),
        ("slm_n6_default", 6, None, None),
    ] {
        let options = CmaesOptions {
            population_size: lambda,
            parent_number: mu,
            ..CmaesOptions::new(0.3, 1)
        };
        let x0 = vec![0.5; n];
        let Ok(mut es) = Cmaes::new(&x0, options) else {
            return;
        };
        let mut fitness = Vec::new();
        c.bench_function(&format!("cmaes_generation_{name}"), |b| {
            b.iter(|| {
                fitness.clear();
                fitness.extend(es.ask().iter().map(|x| x.norm_squared()));
                let told = es.tell(black_box(&fitness));
                black_box(told.is_ok())
            });
        });
    }
}

criterion_group!(benches, generation);
criterion_main!(benches);
