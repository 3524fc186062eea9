//! Inverse kinematics: round trips, completeness, continuity along a line, typed outcomes.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use pintwin_kinematics::{IkOutcome, Joints, READY_Q_RAD, Singularity, UrKinematics};

use crate::support::{pose_error, random_q, rng};

/// Distance between joint vectors, each joint compared modulo 2 pi.
fn angular_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let d = (x - y).rem_euclid(TAU);
            d.min(TAU - d)
        })
        .fold(0.0, f64::max)
}

#[test]
fn every_branch_reproduces_10000_random_poses_and_the_source_is_found() {
    let k = UrKinematics::ur10();
    let limits = *k.limits();
    let mut rng = rng(3);
    let (mut worst_t, mut worst_r) = (0.0f64, 0.0f64);
    let mut branch_count = 0usize;
    for _ in 0..10_000 {
        let q = random_q(&mut rng);
        let pose = k.fk_tool(&q);
        let outcome = k.ik(&pose);
        let branches = outcome.branches();
        assert!(
            !branches.is_empty(),
            "no branch for a reachable pose at {q:?}: {outcome:?}"
        );
        assert!(branches.len() <= 8);
        branch_count += branches.len();
        for b in branches {
            assert!(limits.contains(b), "{b:?} outside the limits");
            assert!(
                b.iter().all(|v| v.abs() <= std::f64::consts::PI + 1e-12),
                "{b:?} not wrapped"
            );
            let (dt, dr) = pose_error(&k.fk_tool(b), &pose);
            worst_t = worst_t.max(dt);
            worst_r = worst_r.max(dr);
        }
        let found = branches
            .iter()
            .map(|b| angular_distance(b, &q))
            .fold(f64::INFINITY, f64::min);
        if outcome.is_solved() {
            assert!(
                found < 1e-7,
                "the source configuration {q:?} is not among {branches:?}"
            );
            // ik_nearest seeded at the source returns the source itself.
            let nearest = k.ik_nearest(&pose, &q);
            let n = nearest.first().unwrap();
            let closest = n
                .iter()
                .zip(&q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(closest < 1e-7, "{n:?} vs {q:?}");
        }
    }
    eprintln!(
        "IK round trip: worst {worst_t:.2e} m, {worst_r:.2e} rad, {:.3} branches per pose",
        branch_count as f64 / 10_000.0
    );
    assert!(worst_t < 1e-9, "worst translation error {worst_t} m");
    assert!(worst_r < 1e-9, "worst rotation error {worst_r} rad");
    // Generic poses have 8 branches; a few lose some to the elbow's reach.
    assert!(branch_count as f64 / 10_000.0 > 6.0, "{branch_count}");
}

#[test]
fn nearest_branch_is_continuous_along_a_straight_line() {
    let k = UrKinematics::ur10();
    let start = k.fk_tool(&READY_Q_RAD);
    let direction = Vector3::new(1.0, 2.0, -0.5).normalize();
    let mut seed = READY_Q_RAD;
    let mut max_step = 0.0f64;
    for i in 0..100 {
        let offset = direction * (0.002 * i as f64);
        let pose = Isometry3::from_parts(
            Translation3::from(start.translation.vector + offset),
            start.rotation,
        );
        let outcome = k.ik_nearest(&pose, &seed);
        let IkOutcome::Solved(branches) = &outcome else {
            panic!("point {i}: {outcome:?}");
        };
        let q = branches[0];
        let (dt, dr) = pose_error(&k.fk_tool(&q), &pose);
        assert!(dt < 1e-9 && dr < 1e-9, "point {i}: {dt} m {dr} rad");
        // Same branch: the signs of sin q3 (elbow) and sin q5 (wrist) and the shoulder side.
        assert_eq!(
            q[2].sin().signum(),
            READY_Q_RAD[2].sin().signum(),
            "elbow flip at {i}"
        );
        assert_eq!(
            q[4].sin().signum(),
            READY_Q_RAD[4].sin().signum(),
            "wrist flip at {i}"
        );
        let step = q
            .iter()
            .zip(&seed)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        max_step = max_step.max(step);
        seed = q;
    }
    eprintln!("line of 100 points 2 mm apart: max joint step {max_step:.2e} rad");
    // 2 mm at about 0.8 m of reach is a few mrad; a branch flip is a large fraction of a turn.
    assert!(max_step < 0.02, "max joint step {max_step} rad");
    assert!(max_step > 0.0);
}

#[test]
fn nearest_unwraps_each_joint_towards_the_seed() {
    let k = UrKinematics::ur10();
    let pose = k.fk_tool(&READY_Q_RAD);
    let mut seed = READY_Q_RAD;
    seed[0] += TAU;
    seed[5] -= TAU;
    let q = *k.ik_nearest(&pose, &seed).first().unwrap();
    for i in 0..6 {
        assert!(
            (q[i] - seed[i]).abs() < 1e-9,
            "joint {i}: {} vs {}",
            q[i],
            seed[i]
        );
    }
    // Past the +-2 pi limits the nearest representative inside them is taken.
    let mut far = READY_Q_RAD;
    far[0] = 7.0;
    let q = *k.ik_nearest(&pose, &far).first().unwrap();
    assert!((q[0] - TAU).abs() < 1e-9, "{}", q[0]);
}

#[test]
fn poses_out_of_reach_are_an_outcome() {
    let k = UrKinematics::ur10();
    let down = UnitQuaternion::identity();
    let far = Isometry3::from_parts(Translation3::new(2.0, 0.0, 0.5), down);
    assert_eq!(k.ik(&far), IkOutcome::OutOfReach);
    assert_eq!(k.ik_nearest(&far, &READY_Q_RAD), IkOutcome::OutOfReach);
    // The wrist point on the base axis: closer than d4 to it, unreachable.
    let on_axis = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.6), down);
    assert_eq!(k.ik(&on_axis), IkOutcome::OutOfReach);
    let nan = Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.5), down);
    assert!(k.ik(&nan).branches().is_empty());
}

#[test]
fn wrist_singular_poses_are_an_outcome_with_exact_branches() {
    let k = UrKinematics::ur10();
    let mut rng = rng(4);
    for _ in 0..100 {
        let mut q = random_q(&mut rng);
        q[4] = 0.0;
        let pose = k.fk_tool(&q);
        let outcome = k.ik(&pose);
        assert!(
            matches!(
                outcome,
                IkOutcome::Singular {
                    singularity: Singularity::Wrist,
                    ..
                }
            ),
            "{outcome:?}"
        );
        for b in outcome.branches() {
            let (dt, dr) = pose_error(&k.fk_tool(b), &pose);
            assert!(dt < 1e-9 && dr < 1e-9, "{dt} m {dr} rad");
        }
        // Seeded at the source, q6 comes from the seed and the source comes back.
        let nearest = k.ik_nearest(&pose, &q);
        assert!(matches!(
            nearest,
            IkOutcome::Singular {
                singularity: Singularity::Wrist,
                ..
            }
        ));
        let n = nearest.first().unwrap();
        let (dt, dr) = pose_error(&k.fk_tool(n), &pose);
        assert!(dt < 1e-9 && dr < 1e-9, "{dt} m {dr} rad");
        assert!(angular_distance(n, &q) < 1e-6, "{n:?} vs {q:?}");
    }
}

#[test]
fn elbow_and_shoulder_singular_poses_are_outcomes() {
    let k = UrKinematics::ur10();
    let dh = *k.dh();
    // Elbow stretched out.
    let stretched = [0.4, -0.7, 0.0, -1.0, -1.2, 0.3];
    assert!(matches!(
        k.ik_nearest(&k.fk_tool(&stretched), &stretched),
        IkOutcome::Singular {
            singularity: Singularity::Elbow,
            ..
        }
    ));
    // Shoulder: the wrist point's horizontal reach along the arm is zero:
    // a2 c2 + a3 c23 + d5 s234 = 0, solved for q2 by bisection.
    let (q3, q4) = (1.2, 0.3);
    let f =
        |q2: f64| dh.a2_m * q2.cos() + dh.a3_m * (q2 + q3).cos() + dh.d5_m * (q2 + q3 + q4).sin();
    let (mut lo, mut hi) = (-2.5f64, -0.5f64);
    assert!(f(lo).signum() != f(hi).signum());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid).signum() == f(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let shoulder = [0.2, 0.5 * (lo + hi), q3, q4, -1.0, 0.5];
    let pose = k.fk_tool(&shoulder);
    let outcome = k.ik_nearest(&pose, &shoulder);
    assert!(
        matches!(
            outcome,
            IkOutcome::Singular {
                singularity: Singularity::Shoulder,
                ..
            }
        ),
        "{outcome:?}"
    );
    let (dt, dr) = pose_error(&k.fk_tool(outcome.first().unwrap()), &pose);
    eprintln!("shoulder-singular branch: {dt:.2e} m, {dr:.2e} rad");
    assert!(dt < 1e-9 && dr < 1e-9, "{dt} m {dr} rad");
}

#[test]
fn tighter_limits_leave_only_branches_inside_them() {
    let urdf = pintwin_kinematics::UR10_URDF.replace(
        "lower=\"-6.283185307179586\" upper=\"6.283185307179586\" effort=\"150\"",
        "lower=\"0\" upper=\"3.0\" effort=\"150\"",
    );
    let k = UrKinematics::from_urdf_str(&urdf).unwrap();
    let pose = k.fk_tool(&READY_Q_RAD);
    let all = k.ik(&pose);
    assert!(!all.branches().is_empty());
    assert!(all.branches().iter().all(|b| (0.0..=3.0).contains(&b[2])));
    assert!(all.branches().len() < UrKinematics::ur10().ik(&pose).branches().len());
}
