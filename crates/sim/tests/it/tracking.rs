//! Servo tracking: a slow vertical tool motion stays on the planned X and Y.

use crate::common::{arm_at, shifted, straight_line, truth_with};

#[test]
fn slow_vertical_motion_keeps_x_and_y_on_the_plan() {
    let truth = truth_with(&[]);
    // Far above the board: free motion.
    let from = shifted(&truth.task.nominal_pose, 0.0, 0.0, 0.03);
    let to = shifted(&from, 0.0, 0.0, -0.02);
    let (mut arm, q0) = arm_at(&truth, &from, 8);
    let (ticks, _) = straight_line(&mut arm, q0, &from, &to, 0.02, 20, |_, _| false);
    let mut worst = 0.0f64;
    for t in &ticks {
        let e = t.actual.translation.vector - t.planned.translation.vector;
        worst = worst.max(e.x.abs()).max(e.y.abs());
    }
    assert!(worst < 1e-4, "worst XY error {worst} m");
    let last = ticks.last().expect("ticks");
    let ez = (last.actual.translation.vector - to.translation.vector).norm();
    assert!(ez < 1e-5, "final error {ez} m");
}
