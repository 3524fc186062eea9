//! Times the physics step at rest far above the board with 8 pins and with 1 pin: the cost
//! follows the size of the arm-and-pins articulation. `cargo run --release -p pintwin-sim
//! --example step_cost`.
#[path = "../tests/it/common.rs"]
#[allow(dead_code)]
mod common;

use pintwin_core::Arm;

fn time(truth: &pintwin_core::WorldTruth, label: &str) {
    let start = common::shifted(&truth.task.nominal_pose, 0.0, 0.0, 0.02);
    let (mut arm, _) = common::arm_at(truth, &start, 3);
    let t = std::time::Instant::now();
    let ticks = 100;
    for _ in 0..ticks {
        arm.wait_next_cycle().expect("step");
    }
    let per_step = t.elapsed().as_secs_f64() / (ticks as f64 * arm.steps_per_tick() as f64);
    println!("{label}: {:.1} us per step", per_step * 1e6);
}

fn main() {
    let truth = common::truth_with(&[]);
    time(&truth, "8 pins");
    let mut one = truth.clone();
    one.task.component.pin_columns = 1;
    one.task.component.pin_rows = 1;
    one.task.board.hole_columns = 1;
    one.task.board.hole_rows = 1;
    one.defects = pintwin_core::PinDefects::none(1);
    time(&one, "1 pin");
}
