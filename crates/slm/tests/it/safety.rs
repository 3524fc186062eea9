//! Safety: a rollout that panics is penalised and logged, and training goes on.

use pintwin_core::testing::MemoryArm;
use pintwin_slm::{FAILED_INSERTION_REWARD, Progress, TrainOptions};

use crate::common::config;

#[test]
fn panicking_rollouts_are_penalised_and_training_goes_on() {
    let c = config(
        "[train]\nphase = \"occt_sia\"\nscenario = \"../nominal.toml\"\niterations = 2\n\
         population = 3\nelite = 1\nepisodes_per_candidate = 1\neval_rollouts = 1\n",
    );
    let factory = |_: &pintwin_core::WorldTruth,
                   _: &pintwin_episode::Scenario,
                   _: pintwin_core::Joints,
                   _: u64|
     -> Result<MemoryArm, String> { panic!("the arm broke") };
    let dir = tempfile::tempdir().unwrap();
    let mut logged = Vec::new();
    let options = TrainOptions {
        threads: Some(2),
        out_dir: dir.path().to_owned(),
        resume: false,
    };
    let o = pintwin_slm::train(&c, &factory, &options, &mut |p: &Progress| {
        logged.extend(p.failures.clone())
    })
    .unwrap();
    assert_eq!(o.history.len(), 2);
    for r in o.history.iter().flat_map(|h| &h.rollouts) {
        assert_eq!(r.metrics.outcome, pintwin_core::RolloutOutcome::Panicked);
        assert_eq!(r.metrics.reward, FAILED_INSERTION_REWARD);
    }
    assert_eq!(logged.len(), 6);
    assert!(logged[0].contains("the arm broke"), "{}", logged[0]);
    // Candidates stay inside the paper's ranges.
    o.params.validate().unwrap();
}
