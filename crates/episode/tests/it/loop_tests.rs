//! The episode loop with the real agent, tracker and proposer on the geometric arm.

use std::path::Path;

use pintwin_core::EventLog;
use pintwin_episode::{
    EpisodeOptions, EpisodeReport, Scenario, derive_seed, run_episode, sample_world, start_joints,
};
use pintwin_kinematics::UrKinematics;
use pintwin_pim::Proposer;

use crate::geometric_arm::GeometricArm;

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    Scenario::load(&path).unwrap()
}

fn run(s: &Scenario, seed: u64) -> (EpisodeReport, EventLog) {
    let site = s.sites()[0];
    let truth = sample_world(s, &site, seed);
    let kin = UrKinematics::ur10();
    let task = s.perceived_task(&site);
    let q0 = start_joints(&kin, &task, s.start_height_m).unwrap();
    let mut arm = GeometricArm::new(truth, q0);
    let mut proposer = Proposer::new(
        &s.component,
        &s.board,
        &s.params.pim,
        derive_seed(seed, &[2, 0]),
    )
    .unwrap();
    let mut log = EventLog::default();
    let report = run_episode(
        &mut arm,
        &task,
        &s.params,
        &mut proposer,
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
fn uninsertable_stops_within_the_attempt_limit() {
    let s = scenario("uninsertable.toml");
    let (r, _) = run(&s, 3);
    assert!(!r.success);
    assert!(r.attempts <= s.params.sia.max_attempts);
    assert!(
        r.outcome == "uninsertable" || r.outcome == "gave_up",
        "{}",
        r.outcome
    );
}

#[test]
fn same_seed_same_report() {
    let s = scenario("bent-pin.toml");
    let a = serde_json::to_string(&run(&s, 11).0).unwrap();
    let b = serde_json::to_string(&run(&s, 11).0).unwrap();
    assert_eq!(a, b);
    let c = serde_json::to_string(&run(&s, 12).0).unwrap();
    assert_ne!(a, c, "another seed draws another world");
}
