//! The episode loop with the real agent, tracker and proposer on the geometric arm.

use std::path::Path;

use pintwin_core::EventLog;
use pintwin_episode::{
    EpisodeOptions, EpisodeReport, EpisodeSeeds, EpisodeSetup, Scenario, run_episode, sample_world,
};
use pintwin_kinematics::UrKinematics;

use crate::geometric_arm::GeometricArm;

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    Scenario::load(&path).unwrap()
}

fn run(s: &Scenario, seed: u64) -> (EpisodeReport, EventLog) {
    let site = s.sites()[0];
    let kin = UrKinematics::ur10();
    let mut setup = EpisodeSetup::new(s, &site, &kin, EpisodeSeeds::single(seed)).unwrap();
    let mut arm = GeometricArm::new(setup.truth.clone(), setup.q0_rad);
    let mut log = EventLog::default();
    let report = run_episode(
        &mut arm,
        &setup.task,
        &s.params,
        &mut setup.proposer,
        &kin,
        &mut log,
        &EpisodeOptions::default(),
    )
    .unwrap();
    (report, log)
}

#[test]
fn nominal_inserts_at_the_first_attempt_without_force() {
    let (r, log) = run(&scenario("nominal.toml"), 1);
    assert!(r.success, "{r:#?}");
    assert_eq!(r.attempts, 1);
    assert_eq!(r.collisions, 0);
    assert!(r.peak_force_n < 1e-9, "{}", r.peak_force_n);
    assert!(r.t_insert_s > 1.0 && r.t_insert_s < 5.0, "{}", r.t_insert_s);
    assert!(r.reward_insertion < 0.0 && r.reward_insertion > -30.0);
    assert!(!log.events.is_empty());
}

#[test]
fn bent_pin_recovers_through_the_proposer() {
    let s = scenario("bent-pin.toml");
    let mut total_attempts = 0;
    for seed in 0..20 {
        let (r, _) = run(&s, seed);
        let truth = sample_world(&s, &s.sites()[0], seed);
        let d = truth.task.perceived_pose.inverse() * truth.task.nominal_pose;
        for a in &r.attempt_log {
            eprintln!(
                "seed {seed} true ({:.5},{:.5}) attempt {} {:?} p={:.3} {} F={:.2}",
                d.translation.x,
                d.translation.y,
                a.attempt,
                a.goal_offset_xy_m,
                a.success_probability,
                a.outcome,
                a.peak_force_n
            );
        }
        assert!(r.success, "seed {seed}: {r:#?}");
        assert!(r.peak_force_n < 20.0, "seed {seed}: {}", r.peak_force_n);
        assert_eq!(r.collisions + 1, r.attempts, "seed {seed}");
        total_attempts += r.attempts;
    }
    assert!(
        total_attempts > 5,
        "the perceived pose should collide at least once"
    );
}

#[test]
fn uninsertable_is_judged_by_the_pim_before_the_attempt_limit() {
    let s = scenario("uninsertable.toml");
    let limit = s.params.sia.max_attempts;
    let mut verdicts = 0;
    let mut attempts = Vec::new();
    for seed in 0..SEEDS {
        let (r, log) = run(&s, seed);
        assert!(!r.success, "seed {seed}: {r:?}");
        assert!(r.attempts <= limit);
        // no scene from the episode: the agent never sees the truth
        assert!(
            !log.events
                .iter()
                .any(|e| matches!(e, pintwin_core::Event::Scene { .. }))
        );
        if r.outcome == pintwin_core::EpisodeOutcome::Uninsertable && r.attempts < limit {
            verdicts += 1;
        }
        attempts.push(r.attempts);
    }
    println!("PIM verdict before the limit of {limit}: {verdicts}/{SEEDS}; attempts {attempts:?}");
    assert!(
        verdicts >= MIN_VERDICTS,
        "the PIM's verdict came before the attempt limit in {verdicts}/{SEEDS} seeds \
         (attempts {attempts:?})"
    );
}

/// Seeds of the un-insertable test, and how many must end on the PIM's verdict before the
/// attempt limit.
const SEEDS: u64 = 6;
const MIN_VERDICTS: u32 = 6;

#[test]
fn same_seed_same_report() {
    let s = scenario("bent-pin.toml");
    let a = serde_json::to_string(&run(&s, 11).0).unwrap();
    let b = serde_json::to_string(&run(&s, 11).0).unwrap();
    assert_eq!(a, b);
    let c = serde_json::to_string(&run(&s, 12).0).unwrap();
    assert_ne!(a, c, "another seed draws another world");
}
