//! Rollouts per second of the SLM with 1 and 2 rayon threads: PIM tasks on the oracle and
//! episodes on the rapier twin.
//!
//! Target: a 2-thread speed-up of at least 1.8 on a 2-core machine (rollouts are independent,
//! so the only loss is the slowest rollout of a batch).

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pintwin_core::{Joints, WorldTruth};
use pintwin_episode::{Params, Scenario};
use pintwin_sim::SimArm;
use pintwin_slm::{ArmRunner, PimRunner, RolloutJob, RolloutRunner};
use rayon::prelude::*;

fn jobs(n: usize, pool: usize) -> Vec<RolloutJob> {
    (0..n)
        .map(|i| RolloutJob {
            iteration: 0,
            candidate: i,
            episode: 0,
            params: Params::default(),
            world_seed: i as u64,
            agent_seed: 100 + i as u64,
            task_index: i % pool,
        })
        .collect()
}

fn batch<R: RolloutRunner>(
    c: &mut Criterion,
    name: &str,
    runner: &R,
    (n, pool): (usize, usize),
    samples: usize,
) {
    let mut g = c.benchmark_group(name);
    g.sample_size(samples);
    g.throughput(Throughput::Elements(n as u64));
    let jobs = jobs(n, pool);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| pool.install(|| jobs.par_iter().map(|j| runner.run(j).reward).sum::<f64>()))
        });
    }
    g.finish();
}

fn sim(truth: &WorldTruth, s: &Scenario, q0: Joints, seed: u64) -> Result<SimArm, String> {
    SimArm::new(truth, &s.twin, q0, seed).map_err(|e| e.to_string())
}

fn rollouts(c: &mut Criterion) {
    // One iteration of `learn-pim.toml`: 8 candidates x 40 tasks of a 100-task pool.
    let pim = PimRunner::new(100, 0, 10.0).expect("the PIM task pool");
    batch(c, "pim_rollouts", &pim, (320, 100), 10);
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/nominal.toml");
    let scenario = Scenario::load(&path).expect("scenarios/nominal.toml");
    let twin = ArmRunner::new(&sim, &scenario, 30.0);
    batch(c, "twin_rollouts", &twin, (4, 4), 10);
}

criterion_group!(benches, rollouts);
criterion_main!(benches);
