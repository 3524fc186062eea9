//! Prints a guarded descent tick by tick (tool height, forces, pin 0's tip), for tuning.
#[path = "../tests/it/common.rs"]
#[allow(dead_code)]
mod common;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let dx = args.first().copied().unwrap_or(0.0005);
    let truth = common::truth_with(&[]);
    let target = common::shifted(&truth.task.nominal_pose, dx, 0.0, 0.0);
    let start = common::shifted(&target, 0.0, 0.0, 0.0032);
    let (mut arm, q0) = common::arm_at(&truth, &start, 3);
    let board_from_world = arm.world_from_board().inverse();
    let z0 = truth.task.nominal_pose.translation.z;
    common::straight_line(&mut arm, q0, &start, &target, 0.005, 10, |a, r| {
        let tip = board_from_world * nalgebra::Point3::from(a.pin_tip_positions_in_world()[0]);
        println!(
            "tool dz {:+8.1} um  true {:7.3} N  meas {:7.3} N  tip0 {:+7.1} {:+7.1} {:+7.1} um  F {:?}",
            (r.actual.translation.z - z0) * 1e6,
            r.true_force_n,
            r.measured_force_n,
            (tip.x + 0.00381) * 1e6,
            (tip.y + 0.00381) * 1e6,
            tip.z * 1e6,
            a.true_wrench()
                .force_n
                .as_slice()
                .iter()
                .map(|v| (v * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
        r.measured_force_n > 20.0
    });
}
