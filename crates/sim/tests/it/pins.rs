//! Pin compliance: a lateral tip load deflects a pin by F / k and it springs back; a load
//! above the damage threshold leaves a permanent bend that the twin reports.

use nalgebra::Vector3;
use pintwin_core::Arm;

use crate::common::{arm_at, shifted, truth_with};

fn settle(arm: &mut pintwin_sim::SimArm, ticks: usize) {
    for _ in 0..ticks {
        arm.wait_next_cycle().expect("sim steps");
    }
}

#[test]
fn lateral_load_deflects_in_proportion_and_overload_bends_for_good() {
    let truth = truth_with(&[]);
    let k = truth.task.component.pin_bending_stiffness_n_per_m;
    let f_damage = truth.task.component.pin_damage_force_n;
    // Well above the board so nothing touches.
    let start = shifted(&truth.task.nominal_pose, 0.0, 0.0, 0.01);
    let (mut arm, _) = arm_at(&truth, &start, 7);
    settle(&mut arm, 5);
    for load in [0.5, 2.0, 4.0] {
        assert!(arm.set_pin_tip_load(2, Some(Vector3::new(load, 0.0, 0.0))));
        settle(&mut arm, 10);
        let d = arm.pin_tip_offsets_m()[2];
        let expected = load / k;
        assert!(
            (d.x - expected).abs() < 0.1 * expected,
            "load {load} N: deflection {} m, expected {expected} m",
            d.x
        );
        assert!(d.y.abs() < 0.01 * expected);
        // The neighbours do not move.
        assert!(arm.pin_tip_offsets_m()[1].norm() < 1e-7);
    }
    arm.set_pin_tip_load(2, None);
    settle(&mut arm, 10);
    assert!(arm.pin_tip_offsets_m()[2].norm() < 1e-6, "springs back");
    assert!(arm.damaged_pins().is_empty());

    // Overload: 12 N against 8 N yields (12 - 8) / k of permanent set.
    let overload = 1.5 * f_damage;
    arm.set_pin_tip_load(5, Some(Vector3::new(0.0, -overload, 0.0)));
    settle(&mut arm, 10);
    arm.set_pin_tip_load(5, None);
    settle(&mut arm, 10);
    assert_eq!(arm.damaged_pins(), vec![5]);
    let set = arm.pin_tip_offsets_m()[5];
    let expected = (overload - f_damage) / k;
    assert!(
        (-set.y - expected).abs() < 0.1 * expected,
        "set {set:?}, expected {expected}"
    );
    let rest = arm.pin_rest_tip_offsets_m()[5];
    assert!((rest - set).norm() < 1e-6);
}
