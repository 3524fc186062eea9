//! Cost of logging per-tick events (an `ArmState` and a `Wrench` per driver tick) into an
//! `.rrd` file. Target: well under the simulator's 45 to 130 us step, i.e. below 10 us per
//! tick pair (> 100k tick pairs per second).

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pintwin_core::{Event, Observer};
use pintwin_viz::synthetic::{EpisodeShape, episode_events};
use pintwin_viz::{RrdObserver, RrdOptions};

fn tick_events(ticks: u64) -> Vec<Event> {
    episode_events(&EpisodeShape {
        ticks,
        attempts: 1,
        ..EpisodeShape::default()
    })
    .into_iter()
    .filter(|e| matches!(e, Event::ArmState { .. } | Event::Wrench { .. }))
    .collect()
}

fn logging(c: &mut Criterion) {
    let ticks = 5000;
    let events = tick_events(ticks);
    let dir = tempfile::tempdir().expect("temp dir");
    let mut group = c.benchmark_group("rrd");
    group.throughput(Throughput::Elements(ticks));
    group.sample_size(20);
    group.bench_function("tick_pairs_to_file", |b| {
        b.iter_with_large_drop(|| {
            let mut observer =
                RrdObserver::save(dir.path().join("bench.rrd"), RrdOptions::default())
                    .expect("recording");
            for e in &events {
                observer.observe(black_box(e));
            }
            observer
        });
    });
    group.bench_function("tick_pairs_to_file_with_finish", |b| {
        b.iter(|| {
            let mut observer =
                RrdObserver::save(dir.path().join("bench.rrd"), RrdOptions::default())
                    .expect("recording");
            for e in &events {
                observer.observe(black_box(e));
            }
            observer.finish().expect("flush");
        });
    });
    group.finish();
}

criterion_group!(benches, logging);
criterion_main!(benches);
