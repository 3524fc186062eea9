//! The paper's insertion move: 15 mm straight down with b_u = b_v = 0.02 through sub-goals.

use nalgebra::Vector3;
use pintwin_core::{OcctParams, Pose};
use pintwin_kinematics::UrKinematics;
use pintwin_occt::{Tracker, TrackerOptions};

use crate::harness::{ready_state, run};

#[test]
fn vertical_insertion_stays_on_the_line_and_ends_at_the_goal() {
    let kin = UrKinematics::ur10();
    let start = ready_state(&kin);
    let p0 = start.world_from_tool.translation.vector;
    let goal = Pose::from_parts(
        (p0 - Vector3::new(0.0, 0.0, 0.015)).into(),
        start.world_from_tool.rotation,
    );
    let mut tracker = Tracker::new(
        kin.clone(),
        OcctParams::insertion_default(),
        1.0 / 125.0,
        TrackerOptions::default(),
    )
    .unwrap();
    let (samples, outputs) = run(&mut tracker, &kin, start, &goal, 10.0);
    let last = outputs.last().unwrap();
    assert!(
        last.motion_done,
        "motion not done after {} s",
        samples.last().unwrap().time_s
    );
    assert!(outputs.iter().all(|o| !o.infeasible));
    assert!(
        outputs.iter().any(|o| o.subgoal),
        "15 mm needs sub-goals at these bounds"
    );

    let mut max_before = 0.0_f64;
    let mut max_after = 0.0_f64;
    let mut max_speed = 0.0_f64;
    for (i, s) in samples.iter().enumerate() {
        let before = (s.cartesian_m.xy() - p0.xy()).abs().max();
        let fk = kin.fk_tool(&s.command.q_rad).translation.vector;
        let after = (fk.xy() - p0.xy()).abs().max();
        max_before = max_before.max(before);
        max_after = max_after.max(after);
        // the path never leaves the segment
        assert!(
            fk.z <= p0.z + 1e-5 && fk.z >= goal.translation.z - 1e-5,
            "z at {i}"
        );
        if i > 0 {
            let dz = (fk.z - kin.fk_tool(&samples[i - 1].command.q_rad).translation.z).abs();
            max_speed = max_speed.max(dz * 125.0);
        }
    }
    assert!(max_before <= 1e-6, "before IK: {max_before}");
    assert!(max_after <= 1e-5, "after IK and FK: {max_after}");
    assert!(max_speed <= 0.02 + 1e-6, "speed {max_speed}");
    let end = kin
        .fk_tool(&samples.last().unwrap().command.q_rad)
        .translation
        .vector;
    assert!((end - goal.translation.vector).norm() < 1e-6, "end {end:?}");
    let plans: Vec<_> = outputs
        .iter()
        .filter(|o| o.new_trajectory.is_some())
        .collect();
    let max_compute_s = plans.iter().map(|o| o.plan_compute_s).fold(0.0, f64::max);
    let max_iterations = plans.iter().map(|o| o.qp_iterations).max().unwrap();
    println!(
        "insertion: {:.2} s, {} plans, xy before IK {max_before:e}, after IK {max_after:e}, \
         max plan compute (QP + IK, debug build) {:.3} ms, max QP iterations {max_iterations}",
        samples.last().unwrap().time_s,
        plans.len(),
        max_compute_s * 1e3
    );
}
