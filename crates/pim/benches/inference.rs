//! One PIM inference (one `propose`: N_gen = 10 CMA-ES generations of N_pop = 50 over
//! N_smp = 500 draws, the paper's defaults) on the paper's socket, first attempt and after five
//! failures. Target: p50 under 2 ms on one core.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use pintwin_core::{BoardSpec, ComponentSpec, PimParams};
use pintwin_pim::{GoalProposer, Pim, Proposal};
use std::hint::black_box;

fn inference(c: &mut Criterion) {
    let component = ComponentSpec::paper_dip8();
    let board = BoardSpec::paper_board();
    let Ok(fresh) = Pim::new(&component, &board, &PimParams::default(), 7) else {
        return;
    };
    let mut after_failures = fresh.clone();
    for k in 0..5 {
        let offset = match after_failures.propose() {
            Proposal::Attempt(a) => a.offset_xy_m,
            Proposal::Uninsertable { .. } => Vector2::new(0.0002 * f64::from(k), 0.0),
        };
        after_failures.report_failure(offset);
    }
    for (name, pim) in [
        ("first_attempt", fresh),
        ("after_5_failures", after_failures),
    ] {
        c.bench_function(&format!("pim_inference_default_{name}"), |b| {
            b.iter_batched(
                || pim.clone(),
                |mut p| black_box(p.propose()),
                BatchSize::SmallInput,
            );
        });
    }
}

criterion_group!(benches, inference);
criterion_main!(benches);
