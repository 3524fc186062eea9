//! Writes a synthetic episode and a synthetic learning run to `.rrd` files and prints how
//! fast the per-tick events were logged.
//!
//! `cargo run -p pintwin-viz --example synthetic -- [OUT_DIR] [TICKS]` writes
//! `OUT_DIR/episode.rrd` and `OUT_DIR/training.rrd` (default: the current directory, 20000
//! ticks); open them with `rerun OUT_DIR/episode.rrd`.

use std::path::PathBuf;
use std::time::Instant;

use pintwin_core::{Event, Observer};
use pintwin_viz::synthetic::{EpisodeShape, episode_events, training_events};
use pintwin_viz::{RrdObserver, RrdOptions, VizError};

fn main() -> Result<(), VizError> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| ".".to_owned()));
    let ticks: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(20_000);
    let events = episode_events(&EpisodeShape {
        ticks,
        ..EpisodeShape::default()
    });
    let tick_events = events
        .iter()
        .filter(|e| matches!(e, Event::ArmState { .. } | Event::Wrench { .. }))
        .count();

    let episode = dir.join("episode.rrd");
    let start = Instant::now();
    let mut observer = RrdObserver::save(&episode, RrdOptions::default())?;
    let opened = start.elapsed();
    let start = Instant::now();
    for e in &events {
        observer.observe(e);
    }
    let logged = start.elapsed();
    let start = Instant::now();
    observer.finish()?;
    let finished = start.elapsed();
    let per_tick_us = logged.as_secs_f64() * 1e6 / ticks as f64;
    println!(
        "episode: {} events ({tick_events} per-tick) in {:.1} ms: {per_tick_us:.2} us per tick \
         (ArmState + Wrench), {:.0} tick events/s; open {:.1} ms, finish {:.1} ms -> {}",
        events.len(),
        logged.as_secs_f64() * 1e3,
        tick_events as f64 / logged.as_secs_f64(),
        opened.as_secs_f64() * 1e3,
        finished.as_secs_f64() * 1e3,
        episode.display()
    );

    let training = dir.join("training.rrd");
    let mut observer = RrdObserver::save(&training, RrdOptions::default())?;
    for e in training_events(30, 12) {
        observer.observe(&e);
    }
    observer.finish()?;
    println!(
        "training: 30 iterations x 12 rollouts -> {}",
        training.display()
    );
    Ok(())
}
