//! Scripted runs of the agent, checking goals, actions, events and statistics.

use pintwin_core::{AttemptOutcome, Event, GoalKind, Pose, SiaParams};

use crate::{
    Action, AttemptResult, GiveUpReason, Sia, SiaError, SiaInput, SiaOutcome, SiaOutput, SiaState,
    is_collision,
};

/// Tick period; a power of two so that sums of tick times are exact.
const DT_S: f64 = 0.125;

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose::translation(x, y, z)
}

fn xyz(p: &Pose) -> [f64; 3] {
    let v = p.translation.vector;
    [v.x, v.y, v.z]
}

/// Drives an agent and checks, at every step, that each state change emits exactly one
/// transition event with the right from/to, and no event is emitted without a change.
struct Run {
    sia: Sia,
    k: u32,
    events: Vec<Event>,
}

impl Run {
    fn new(params: SiaParams, min_p: f64) -> Self {
        Self {
            sia: Sia::new(params, min_p).unwrap(),
            k: 0,
            events: Vec::new(),
        }
    }

    fn time(&self) -> f64 {
        f64::from(self.k) * DT_S
    }

    fn step(&mut self, input: SiaInput) -> SiaOutput {
        let before = self.sia.state();
        let out = self.sia.step(input).unwrap();
        let after = self.sia.state();
        let transitions: Vec<(String, String)> = out
            .events
            .iter()
            .filter_map(|e| match e {
                Event::SiaTransition { from, to, .. } => Some((from.clone(), to.clone())),
                _ => None,
            })
            .collect();
        if before == after {
            assert!(
                transitions.is_empty(),
                "no state change but {transitions:?}"
            );
        } else {
            assert_eq!(transitions.len(), 1, "{before} -> {after}: {transitions:?}");
            assert_eq!(
                transitions[0],
                (before.name().to_owned(), after.name().to_owned())
            );
        }
        assert_eq!(out.goal, self.sia.goal());
        self.events.extend(out.events.iter().cloned());
        out
    }

    fn tick(&mut self, pose: Pose, force_n: f64, motion_done: bool) -> SiaOutput {
        self.k += 1;
        let time_s = self.time();
        self.step(SiaInput::Tick {
            time_s,
            world_from_tool: pose,
            force_n,
            motion_done,
        })
    }

    fn propose(&mut self, pose: Pose, p: f64) -> SiaOutput {
        self.step(SiaInput::Proposal {
            pose,
            success_probability: p,
        })
    }

    /// Ticks `n` times without motion finishing, then once with it finished.
    fn move_to(&mut self, pose: Pose, n: u32) -> SiaOutput {
        for _ in 0..n {
            self.tick(pose, 0.1, false);
        }
        self.tick(pose, 0.1, true)
    }

    fn attempts_events(&self) -> Vec<(u32, AttemptOutcome, f64)> {
        self.events
            .iter()
            .filter_map(|e| match e {
                Event::Attempt {
                    attempt,
                    outcome,
                    peak_force_n,
                    ..
                } => Some((*attempt, *outcome, *peak_force_n)),
                _ => None,
            })
            .collect()
    }

    /// Runs Init -> Alignment -> Insertion for `x_hat`, ending at the start of insertion.
    fn start(&mut self, x_hat: Pose) {
        let out = self.tick(at(0.4, 0.1, 0.3), 0.0, false);
        assert_eq!(out.actions, vec![Action::RequestProposal]);
        self.propose(x_hat, 0.9);
        let x_a = self.sia.goal().unwrap().1;
        self.move_to(x_a, 3);
        assert_eq!(self.sia.state(), SiaState::Insertion);
    }
}

fn x_hat() -> Pose {
    at(0.5, 0.2, 0.1)
}

#[test]
fn nominal_run_inserts_in_one_attempt() {
    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    let out = run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    assert_eq!(run.sia.state(), SiaState::Init);
    assert_eq!(out.actions, vec![Action::RequestProposal]);
    assert_eq!(out.goal, None);
    // Ticks while waiting ask only once.
    assert!(run.tick(at(0.4, 0.1, 0.3), 0.0, false).actions.is_empty());

    let out = run.propose(x_hat(), 0.9);
    assert_eq!(run.sia.state(), SiaState::Alignment);
    let (kind, x_a) = out.goal.unwrap();
    assert_eq!(kind, GoalKind::Alignment);
    assert_eq!(xyz(&x_a), [0.5, 0.2, 0.1 + params.dz_m]);
    assert_eq!(run.sia.attempt(), 1);

    let out = run.move_to(x_a, 4);
    assert_eq!(run.sia.state(), SiaState::Insertion);
    assert_eq!(out.goal, Some((GoalKind::Insertion, x_hat())));

    let reached = at(
        0.5 + 0.5 * params.xy_tolerance_m,
        0.2,
        0.1 - 0.5 * params.z_tolerance_m,
    );
    let out = run.move_to(reached, 5);
    assert_eq!(run.sia.state(), SiaState::Release);
    assert_eq!(out.actions, vec![Action::OpenGripper]);
    assert_eq!(out.goal, Some((GoalKind::Release, x_hat())));

    let out = run.tick(reached, 0.0, true);
    assert_eq!(run.sia.outcome(), Some(SiaOutcome::Inserted));
    assert!(run.sia.is_done());
    assert_eq!(out.goal, None);
    assert_eq!(run.sia.attempt(), 1);
    let stats = run.sia.stats();
    assert_eq!(stats.collisions, 0);
    assert_eq!(stats.records.len(), 1);
    assert_eq!(stats.records[0].result, Some(AttemptResult::Inserted));
    assert_eq!(
        run.attempts_events(),
        vec![(1, AttemptOutcome::Inserted, 0.1)]
    );
    let goals: Vec<GoalKind> = run
        .events
        .iter()
        .filter_map(|e| match e {
            Event::Goal { kind, .. } => Some(*kind),
            _ => None,
        })
        .collect();
    assert_eq!(
        goals,
        vec![GoalKind::Alignment, GoalKind::Insertion, GoalKind::Release]
    );
    // Ticks after done change nothing.
    let out = run.tick(reached, 0.0, true);
    assert!(out.actions.is_empty() && out.events.is_empty());
}

#[test]
fn collision_lifts_reports_and_retries_at_lifted_height() {
    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    run.start(x_hat());
    run.tick(at(0.5, 0.2, 0.108), 0.5, false);
    let contact = at(0.5003, 0.2001, 0.1042);
    let out = run.tick(contact, 3.5, false);
    assert_eq!(run.sia.state(), SiaState::Safe);
    let (kind, lift) = out.goal.unwrap();
    assert_eq!(kind, GoalKind::Lift);
    assert_eq!(xyz(&lift), [0.5003, 0.2001, 0.1042 + params.lift_m]);
    assert_eq!(run.sia.stats().collisions, 1);
    assert!(
        out.actions.is_empty(),
        "no report before the lift is reached"
    );

    // Force stays high while lifting: no second collision, the peak is kept.
    run.tick(contact, 7.25, false);
    run.tick(lift, 1.0, false);
    assert_eq!(run.sia.stats().collisions, 1);
    let out = run.tick(lift, 0.2, true);
    assert_eq!(
        out.actions,
        vec![
            Action::ReportFailure {
                pose: x_hat(),
                outcome: AttemptOutcome::Collision
            },
            Action::RequestProposal
        ]
    );
    assert_eq!(
        run.attempts_events(),
        vec![(1, AttemptOutcome::Collision, 7.25)]
    );
    // Waiting for the proposal: the lift goal is held and nothing happens.
    let out = run.tick(lift, 0.0, true);
    assert!(out.actions.is_empty() && out.events.is_empty());
    assert_eq!(out.goal, Some((GoalKind::Lift, lift)));

    let x2 = at(0.5004, 0.1998, 0.1);
    let out = run.propose(x2, 0.6);
    assert_eq!(run.sia.state(), SiaState::Alignment);
    assert_eq!(run.sia.attempt(), 2);
    let (kind, realign) = out.goal.unwrap();
    assert_eq!(kind, GoalKind::Alignment);
    assert_eq!(xyz(&realign), [0.5004, 0.1998, 0.1042 + params.lift_m]);

    let out = run.move_to(realign, 2);
    assert_eq!(out.goal, Some((GoalKind::Insertion, x2)));
    run.move_to(x2, 3);
    assert_eq!(run.sia.state(), SiaState::Release);
    run.tick(x2, 0.0, true);
    assert_eq!(run.sia.outcome(), Some(SiaOutcome::Inserted));
    let stats = run.sia.stats();
    assert_eq!(stats.attempts, 2);
    assert_eq!(stats.collisions, 1);
    assert_eq!(stats.peak_force_n, 7.25);
    assert_eq!(
        stats.records[0].result,
        Some(AttemptResult::Collision {
            collision_point: contact
        })
    );
    assert_eq!(stats.records[1].result, Some(AttemptResult::Inserted));
    assert_eq!(stats.failed_attempts(), 1);
    assert_eq!(
        run.attempts_events(),
        vec![
            (1, AttemptOutcome::Collision, 7.25),
            (2, AttemptOutcome::Inserted, 0.1)
        ]
    );
}

#[test]
fn collision_in_alignment_also_lifts() {
    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    run.propose(x_hat(), 0.9);
    let out = run.tick(at(0.45, 0.15, 0.2), 2.5, false);
    assert_eq!(run.sia.state(), SiaState::Safe);
    assert_eq!(xyz(&out.goal.unwrap().1), [0.45, 0.15, 0.2 + params.lift_m]);
}

#[test]
fn gives_up_after_max_attempts() {
    let params = SiaParams {
        max_attempts: 2,
        ..SiaParams::default()
    };
    let mut run = Run::new(params, 0.05);
    run.start(x_hat());
    for attempt in 1..=2 {
        run.tick(at(0.5, 0.2, 0.104), 2.5, false);
        let lift = run.sia.goal().unwrap().1;
        let out = run.tick(lift, 0.0, true);
        let report = Action::ReportFailure {
            pose: x_hat(),
            outcome: AttemptOutcome::Collision,
        };
        if attempt == 1 {
            assert_eq!(out.actions, vec![report, Action::RequestProposal]);
            run.propose(x_hat(), 0.5);
            run.move_to(run.sia.goal().unwrap().1, 1);
            assert_eq!(run.sia.state(), SiaState::Insertion);
        } else {
            assert_eq!(out.actions, vec![report]);
            assert_eq!(out.goal, None);
        }
    }
    assert_eq!(
        run.sia.outcome(),
        Some(SiaOutcome::GaveUp {
            reason: GiveUpReason::MaxAttempts
        })
    );
    assert_eq!(run.sia.attempt(), 2);
    assert_eq!(run.sia.stats().collisions, 2);
    assert!(
        run.sia
            .step(SiaInput::Proposal {
                pose: x_hat(),
                success_probability: 1.0
            })
            .is_err()
    );
}

#[test]
fn low_probability_is_uninsertable() {
    let mut run = Run::new(SiaParams::default(), 0.3);
    run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    let out = run.propose(x_hat(), 0.2);
    assert_eq!(
        run.sia.outcome(),
        Some(SiaOutcome::Uninsertable { probability: 0.2 })
    );
    assert_eq!(out.goal, None);
    assert_eq!(run.sia.attempt(), 0);

    // Exactly at the threshold is accepted; after a failure a low proposal ends it.
    let mut run = Run::new(SiaParams::default(), 0.3);
    run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    run.propose(x_hat(), 0.3);
    assert_eq!(run.sia.state(), SiaState::Alignment);
    run.tick(at(0.5, 0.2, 0.11), 9.0, false);
    let lift = run.sia.goal().unwrap().1;
    run.tick(lift, 0.0, true);
    run.propose(at(0.501, 0.2, 0.1), 0.1);
    assert_eq!(
        run.sia.outcome(),
        Some(SiaOutcome::Uninsertable { probability: 0.1 })
    );
    assert_eq!(run.sia.attempt(), 1);
}

#[test]
fn non_finite_proposal_gives_up() {
    let mut run = Run::new(SiaParams::default(), 0.3);
    run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    run.propose(x_hat(), f64::NAN);
    assert_eq!(
        run.sia.outcome(),
        Some(SiaOutcome::GaveUp {
            reason: GiveUpReason::InvalidProposal
        })
    );
}

#[test]
fn collision_threshold_edges() {
    assert!(!is_collision(2.0, 2.0));
    assert!(is_collision(2.0f64.next_up(), 2.0));
    assert!(is_collision(f64::NAN, 2.0));
    assert!(is_collision(f64::INFINITY, 2.0));
    assert!(!is_collision(-1.0, 2.0));

    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    run.start(x_hat());
    run.tick(at(0.5, 0.2, 0.105), params.collision_threshold_n, false);
    assert_eq!(run.sia.state(), SiaState::Insertion);
    run.tick(at(0.5, 0.2, 0.104), f64::NAN, false);
    assert_eq!(run.sia.state(), SiaState::Safe);
    assert_eq!(run.sia.stats().collisions, 1);
    // A NaN reading is not a force: the peak keeps the last number.
    assert_eq!(
        run.sia.stats().records[0].peak_force_n,
        params.collision_threshold_n
    );
}

#[test]
fn time_in_insertion_sums_over_attempts() {
    let mut run = Run::new(SiaParams::default(), 0.05);
    run.start(x_hat());
    let t0 = run.time();
    for _ in 0..5 {
        run.tick(at(0.5, 0.2, 0.106), 0.3, false);
    }
    assert_eq!(run.sia.time_in_insertion_s(), run.time() - t0);
    run.tick(at(0.5, 0.2, 0.104), 4.0, false);
    let first = run.time() - t0;
    assert_eq!(run.sia.time_in_insertion_s(), first);
    assert_eq!(run.sia.stats().records[0].insertion_time_s, first);
    // Safe and re-alignment do not count.
    let lift = run.sia.goal().unwrap().1;
    run.move_to(lift, 3);
    run.propose(x_hat(), 0.9);
    run.move_to(run.sia.goal().unwrap().1, 2);
    assert_eq!(run.sia.time_in_insertion_s(), first);
    let t1 = run.time();
    run.move_to(x_hat(), 7);
    let second = run.time() - t1;
    assert_eq!(run.sia.state(), SiaState::Release);
    assert_eq!(run.sia.time_in_insertion_s(), first + second);
    assert_eq!(run.sia.stats().records[1].insertion_time_s, second);
    run.tick(x_hat(), 0.0, true);
    assert_eq!(run.sia.time_in_insertion_s(), first + second);
}

#[test]
fn out_of_tolerance_is_a_failed_attempt_without_collision() {
    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    run.start(x_hat());
    let resting = at(0.5, 0.2, 0.1 + 2.0 * params.z_tolerance_m);
    let out = run.move_to(resting, 2);
    assert_eq!(run.sia.state(), SiaState::Safe);
    assert_eq!(
        xyz(&out.goal.unwrap().1),
        [0.5, 0.2, resting.translation.z + params.lift_m]
    );
    assert_eq!(run.sia.stats().collisions, 0);
    match run.sia.stats().records[0].result {
        Some(AttemptResult::OutOfTolerance {
            xy_error_m,
            z_error_m,
        }) => {
            assert_eq!(xy_error_m, 0.0);
            assert!((z_error_m - 2.0 * params.z_tolerance_m).abs() < 1e-15);
        }
        other => panic!("expected out of tolerance, got {other:?}"),
    }
    let out = run.tick(run.sia.goal().unwrap().1, 0.0, true);
    assert_eq!(
        out.actions,
        vec![
            Action::ReportFailure {
                pose: x_hat(),
                outcome: AttemptOutcome::Collision
            },
            Action::RequestProposal
        ]
    );

    // XY out of tolerance at the right depth fails too.
    let mut run = Run::new(params, 0.05);
    run.start(x_hat());
    run.move_to(at(0.5 + 1.5 * params.xy_tolerance_m, 0.2, 0.1), 1);
    assert_eq!(run.sia.state(), SiaState::Safe);
}

#[test]
fn infeasible_plan_fails_the_attempt_and_realigns_from_here() {
    let params = SiaParams::default();
    let mut run = Run::new(params, 0.05);
    run.tick(at(0.4, 0.1, 0.3), 0.0, false);
    run.propose(x_hat(), 0.9);
    let here = at(0.42, 0.12, 0.25);
    run.tick(here, 0.0, false);
    let out = run.step(SiaInput::PlanInfeasible);
    assert_eq!(run.sia.state(), SiaState::Safe);
    assert_eq!(out.goal, Some((GoalKind::Lift, here)));
    assert_eq!(
        out.actions,
        vec![
            Action::ReportFailure {
                pose: x_hat(),
                outcome: AttemptOutcome::Infeasible
            },
            Action::RequestProposal
        ]
    );
    assert_eq!(
        run.attempts_events(),
        vec![(1, AttemptOutcome::Infeasible, 0.0)]
    );
    assert_eq!(run.sia.stats().infeasible, 1);
    let x2 = at(0.5, 0.2005, 0.1);
    let out = run.propose(x2, 0.8);
    assert_eq!(xyz(&out.goal.unwrap().1), [0.5, 0.2005, 0.25]);
    assert_eq!(run.sia.attempt(), 2);
}

#[test]
fn infeasible_lift_gives_up() {
    let mut run = Run::new(SiaParams::default(), 0.05);
    run.start(x_hat());
    run.tick(at(0.5, 0.2, 0.104), 3.0, false);
    let out = run.step(SiaInput::PlanInfeasible);
    assert_eq!(
        run.sia.outcome(),
        Some(SiaOutcome::GaveUp {
            reason: GiveUpReason::LiftInfeasible
        })
    );
    assert_eq!(
        out.actions,
        vec![Action::ReportFailure {
            pose: x_hat(),
            outcome: AttemptOutcome::Collision
        }]
    );
}

#[test]
fn misuse_is_an_error_and_changes_nothing() {
    let mut sia = Sia::new(SiaParams::default(), 0.05).unwrap();
    let proposal = SiaInput::Proposal {
        pose: x_hat(),
        success_probability: 0.9,
    };
    assert_eq!(
        sia.step(proposal),
        Err(SiaError::UnexpectedInput {
            input: "proposal",
            state: "init"
        })
    );
    assert!(sia.step(SiaInput::PlanInfeasible).is_err());
    let tick = |time_s| SiaInput::Tick {
        time_s,
        world_from_tool: x_hat(),
        force_n: 0.0,
        motion_done: false,
    };
    sia.step(tick(1.0)).unwrap();
    assert!(matches!(sia.step(tick(0.5)), Err(SiaError::Time { .. })));
    assert!(matches!(
        sia.step(tick(f64::NAN)),
        Err(SiaError::Time { .. })
    ));
    assert!(sia.awaiting_proposal());
    assert_eq!(sia.state(), SiaState::Init);
    assert!(Sia::new(SiaParams::default(), 1.5).is_err());
    assert!(
        Sia::new(
            SiaParams {
                lift_m: -0.01,
                ..SiaParams::default()
            },
            0.1
        )
        .is_err()
    );
}
