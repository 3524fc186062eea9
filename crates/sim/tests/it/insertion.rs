//! Insertion outcomes: aligned and inside-clearance offsets insert; an offset beyond the
//! clearance lands on the board, trips the 2 N guard quickly and never goes through; a bent
//! pin blocks the nominal pose but not the centre of the feasible region.

use crate::common::{arm_at, guarded_insertion, paper_task, shifted, straight_line, truth_with};
use nalgebra::Vector2;

#[test]
fn aligned_insertion_goes_through_with_low_force() {
    let truth = truth_with(&[]);
    let target = truth.task.nominal_pose;
    let run = guarded_insertion(&truth, &target, 0.003, 0.005, 2.0, 1);
    assert!(!run.collided, "max force {} N", run.max_true_force_n);
    assert_eq!(run.through, 8);
    assert!(run.max_true_force_n < 2.0, "{} N", run.max_true_force_n);
}

#[test]
fn offset_inside_clearance_inserts() {
    let truth = truth_with(&[]);
    let target = shifted(&truth.task.nominal_pose, 0.0001, 0.0, 0.0);
    let run = guarded_insertion(&truth, &target, 0.003, 0.005, 2.0, 2);
    assert!(!run.collided, "max force {} N", run.max_true_force_n);
    assert_eq!(run.through, 8);
}

#[test]
fn offset_beyond_clearance_lands_trips_quickly_and_never_passes() {
    let truth = truth_with(&[]);
    let target = shifted(&truth.task.nominal_pose, 0.0005, 0.0, 0.0);
    let start = shifted(&target, 0.0, 0.0, 0.0032);
    let (mut arm, q0) = arm_at(&truth, &start, 3);
    // Descend until the measured force passes 2 N.
    let mut first_contact_z = None;
    let mut trip_z = None;
    let (_, q) = straight_line(&mut arm, q0, &start, &target, 0.005, 10, |a, r| {
        if first_contact_z.is_none() && a.contact_force_n() > 0.0 {
            first_contact_z = Some(r.actual.translation.z);
        }
        if r.measured_force_n > 2.0 {
            trip_z = Some(r.actual.translation.z);
            return true;
        }
        false
    });
    let first = first_contact_z.expect("the tips touched the board");
    let trip = trip_z.expect("the guard tripped");
    assert!(
        first - trip < 0.0005,
        "travel after contact {} m",
        first - trip
    );
    assert_eq!(arm.pins_through_board(), 0);
    // The tips rest on the board's top surface.
    let board_from_world = arm.world_from_board().inverse();
    for tip in arm.pin_tip_positions_in_world() {
        let z = (board_from_world * nalgebra::Point3::from(tip)).z;
        let q = board_from_world * nalgebra::Point3::from(tip);
        assert!(
            z > -0.0001,
            "tip at {q:?} m in the board frame; offsets {:?}",
            arm.pin_tip_offsets_m()
        );
    }
    // Push on, slowly, to 20 N.
    let here = arm.world_from_tool();
    let deeper = shifted(&here, 0.0, 0.0, -0.001);
    let mut reached = 0.0f64;
    straight_line(&mut arm, q, &here, &deeper, 0.0002, 0, |a, _| {
        reached = reached.max(a.contact_force_n());
        reached >= 20.0
    });
    assert!(reached >= 20.0, "pushed to {reached} N");
    assert_eq!(arm.pins_through_board(), 0);
}

/// The centre of the region of tool offsets that puts every tip inside its clearance, by a
/// grid search over the offset plane (fine enough for the tests: 5 um).
pub(crate) fn feasible_centre(offsets: &[Vector2<f64>], clearance_m: f64) -> Option<Vector2<f64>> {
    let step = 5e-6;
    let mut sum = Vector2::zeros();
    let mut n = 0usize;
    let span = 100;
    for i in -span..=span {
        for j in -span..=span {
            let t = Vector2::new(i as f64 * step, j as f64 * step);
            if offsets.iter().all(|d| (t + d).norm() <= clearance_m) {
                sum += t;
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum / n as f64)
}

#[test]
fn bent_pin_blocks_the_nominal_pose_but_the_feasible_centre_inserts() {
    let bend = Vector2::new(0.0003, 0.0);
    let truth = truth_with(&[(0, bend)]);
    let task = paper_task();
    let clearance = task.component.clearance_m(&task.board);
    let nominal = truth.task.nominal_pose;
    let blocked = guarded_insertion(&truth, &nominal, 0.003, 0.005, 2.0, 4);
    assert!(blocked.collided, "nominal pose must collide");
    assert!(blocked.through < 8);

    let offsets = truth.defects.tip_offsets_m.clone();
    let centre = feasible_centre(&offsets, clearance).expect("a feasible region exists");
    assert!(
        (centre - Vector2::new(-0.00015, 0.0)).norm() < 1e-5,
        "{centre:?}"
    );
    let target = shifted(&nominal, centre.x, centre.y, 0.0);
    let run = guarded_insertion(&truth, &target, 0.003, 0.005, 2.0, 5);
    assert!(!run.collided, "max force {} N", run.max_true_force_n);
    assert_eq!(run.through, 8);
}
