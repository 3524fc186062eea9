//! A short OCCT/SIA phase on the rapier twin: rollouts run whole episodes, and 1 and 2 threads
//! give the same result.

use pintwin_core::{Joints, WorldTruth};
use pintwin_episode::Scenario;
use pintwin_sim::SimArm;

use crate::common::{config, run};

fn sim(truth: &WorldTruth, s: &Scenario, q0: Joints, seed: u64) -> Result<SimArm, String> {
    SimArm::new(truth, &s.twin, q0, seed).map_err(|e| e.to_string())
}

#[test]
fn twin_rollouts_are_deterministic_across_threads() {
    let c = config(
        "[train]\nphase = \"occt_sia\"\nscenario = \"../nominal.toml\"\niterations = 1\n\
         population = 2\nelite = 1\nepisodes_per_candidate = 1\neval_rollouts = 0\n\
         rollout_budget_s = 20.0\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let a = run(&c, &sim, 1, &dir.path().join("a"), false);
    let b = run(&c, &sim, 2, &dir.path().join("b"), false);
    assert_eq!(a.params.to_toml(), b.params.to_toml());
    let m = |o: &pintwin_slm::TrainOutcome| -> Vec<(String, f64, f64)> {
        o.history
            .iter()
            .flat_map(|h| &h.rollouts)
            .map(|r| {
                (
                    r.metrics.outcome.clone(),
                    r.metrics.t_insert_s,
                    r.metrics.reward,
                )
            })
            .collect()
    };
    assert_eq!(m(&a), m(&b));
    for r in a.history.iter().flat_map(|h| &h.rollouts) {
        assert!(r.metrics.t_insert_s > 0.0, "{:?}", r.metrics);
    }
}
