//! A learning run recorded and decoded: rewards, metrics and parameters per iteration.

use pintwin_core::{Event, Observer};
use pintwin_viz::decode::summarize;
use pintwin_viz::synthetic::training_events;
use pintwin_viz::{ITERATION, RrdObserver, RrdOptions};

#[test]
fn a_training_run_records_rewards_metrics_and_parameters() {
    let (iterations, rollouts) = (5, 6);
    let events = training_events(iterations, rollouts);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("train.rrd");
    let mut observer = RrdObserver::save(&path, RrdOptions::default()).unwrap();
    for e in &events {
        observer.observe(e);
    }
    observer.finish().unwrap();
    let summary = summarize(&path).unwrap();
    assert!(summary.timelines.contains(ITERATION));

    let Event::SlmIteration { names, metrics, .. } = &events[0] else {
        panic!("training_events yields SlmIteration events");
    };
    let all_rollouts = iterations as usize * rollouts;
    let per_iteration = iterations as usize;
    assert_eq!(summary.temporal("train/reward/rollouts"), all_rollouts);
    assert_eq!(summary.static_rows("train/reward/rollouts"), 1);
    assert_eq!(summary.temporal("train/reward/mean"), per_iteration);
    assert_eq!(summary.temporal("train/reward/best"), per_iteration);
    for (name, _) in &metrics[0] {
        let base = format!("train/metrics/{}", name.replace(['.', ' '], "_"));
        assert_eq!(
            summary.temporal(&format!("{base}/rollouts")),
            all_rollouts,
            "{base}"
        );
        assert_eq!(
            summary.temporal(&format!("{base}/mean")),
            per_iteration,
            "{base}"
        );
    }
    for name in names {
        let path = format!("train/params/{}", name.replace('.', "_"));
        assert_eq!(summary.temporal(&path), per_iteration, "{path}");
    }
    // No episode entities in a training-only recording.
    assert_eq!(summary.entities_under("world").count(), 0);
}
