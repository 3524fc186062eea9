//! Pin compliance: a lateral tip load deflects a pin by F / k (k the cantilever's 3 E I / L^3)
//! and it springs back; a load above the onset of yield (root moment at the elastic limit)
//! leaves a permanent bend that the twin reports.

use nalgebra::Vector3;
use pintwin_core::Arm;

use crate::common::{arm_at, shifted, truth_with};

fn settle(arm: &mut pintwin_sim::SimArm, ticks: usize) {
    for _ in 0..ticks {
        arm.wait_next_cycle().expect("sim steps");
    }
}

#[test]
fn lateral_load_deflects_as_the_beam_formula_and_yields_at_its_onset() {
    let truth = truth_with(&[]);
    let c = &truth.task.component;
    let k = c.pin_stiffness_n_per_m();
    let f_damage = c.pin_damage_force_n();
    // The formulas on the paper's pin: 49 kN/m and 3.3 N.
    assert!((k - 48_965.0).abs() < 50.0, "{k}");
    assert!((f_damage - 3.332).abs() < 0.01, "{f_damage}");
    // Well above the board so nothing touches.
    let start = shifted(&truth.task.nominal_pose, 0.0, 0.0, 0.01);
    let (mut arm, _) = arm_at(&truth, &start, 7);
    settle(&mut arm, 5);
    for share in [0.15, 0.6, 0.95] {
        let load = share * f_damage;
        assert!(arm.set_pin_tip_load(2, Some(Vector3::new(load, 0.0, 0.0))));
        settle(&mut arm, 10);
        let d = arm.pin_tip_offsets_m()[2];
        let measured_k = load / d.x;
        assert!(
            (measured_k - k).abs() < 0.05 * k,
            "load {load} N: stiffness {measured_k} N/m, formula {k} N/m"
        );
        assert!(d.y.abs() < 0.01 * d.x);
        // The neighbours do not move.
        assert!(arm.pin_tip_offsets_m()[1].norm() < 1e-7);
    }
    arm.set_pin_tip_load(2, None);
    settle(&mut arm, 10);
    assert!(arm.pin_tip_offsets_m()[2].norm() < 1e-6, "springs back");
    assert!(arm.damaged_pins().is_empty());

    // Damage onset: a load raised in 1 % steps yields the pin first within 5 % of the formula.
    let mut onset = None;
    for step in 90..=120 {
        let load = f_damage * step as f64 / 100.0;
        arm.set_pin_tip_load(3, Some(Vector3::new(0.0, load, 0.0)));
        settle(&mut arm, 2);
        if arm.damaged_pins().contains(&3) {
            onset = Some(load);
            break;
        }
    }
    let onset = onset.expect("the pin yields");
    assert!(
        onset >= f_damage && onset < 1.05 * f_damage,
        "onset {onset} N, formula {f_damage} N"
    );
    arm.set_pin_tip_load(3, None);

    // Overload: 1.5 times the onset leaves (F - F_d) / k of permanent set.
    let overload = 1.5 * f_damage;
    arm.set_pin_tip_load(5, Some(Vector3::new(0.0, -overload, 0.0)));
    settle(&mut arm, 10);
    arm.set_pin_tip_load(5, None);
    settle(&mut arm, 10);
    assert_eq!(arm.damaged_pins(), vec![3, 5]);
    let set = arm.pin_tip_offsets_m()[5];
    let expected = (overload - f_damage) / k;
    assert!(
        (-set.y - expected).abs() < 0.05 * expected,
        "set {set:?}, expected {expected}"
    );
    let rest = arm.pin_rest_tip_offsets_m()[5];
    assert!((rest - set).norm() < 1e-6);
}

#[test]
fn pushed_sideways_to_twenty_newtons_in_the_holes_a_pin_against_its_wall_yields() {
    // Pin 2 bent 0.15 mm in +X (its tip inside the 0.2 mm clearance); the socket starts fully
    // inserted and is pushed in +X: pin 2 meets its hole's wall first and carries the load
    // alone until the straight pins reach theirs 0.05 mm later.
    let truth = truth_with(&[(2, nalgebra::Vector2::new(1.5e-4, 0.0))]);
    let f_damage = truth.task.component.pin_damage_force_n();
    let inserted = truth.task.nominal_pose;
    let (mut arm, q0) = arm_at(&truth, &inserted, 11);
    settle(&mut arm, 5);
    assert_eq!(arm.pins_through_board(), 8);
    assert!(arm.damaged_pins().is_empty());
    let pushed = shifted(&inserted, 6e-4, 0.0, 0.0);
    let mut lateral_at_yield = None;
    let mut lateral_n = 0.0f64;
    crate::common::straight_line(&mut arm, q0, &inserted, &pushed, 5e-4, 0, |arm, _| {
        let f = arm.true_wrench().force_n;
        lateral_n = f.x.hypot(f.y);
        if lateral_at_yield.is_none() && arm.damaged_pins().contains(&2) {
            lateral_at_yield = Some(lateral_n);
        }
        lateral_n >= 20.0
    });
    assert!(lateral_n >= 20.0, "the push reached {lateral_n} N");
    let at_yield = lateral_at_yield.expect("pin 2 yields before 20 N");
    // Alone on its wall, the bent pin yields at a wrist load of the order of its yield onset
    // (the wall's force acts on a lever shorter than the pin, so somewhat above F_d; 4.3 N
    // measured).
    assert!(
        at_yield >= f_damage && at_yield < 20.0,
        "yield at a lateral wrist force of {at_yield} N (F_d {f_damage} N)"
    );
    assert!(arm.damaged_pins().contains(&2), "{:?}", arm.damaged_pins());
    let peak = arm.pin_peak_forces_n()[2];
    assert!(peak > f_damage, "pin 2's peak tip force {peak} N");
    // The set stays: the rest shape of pin 2 moved toward -X (pushed back by its wall).
    let rest = arm.pin_rest_tip_offsets_m()[2];
    assert!(rest.x < 1.5e-4 - 1e-6, "rest tip offset {rest:?}");
}

#[test]
fn a_pin_pressed_on_the_chamfer_bends_toward_its_hole_and_slides_in() {
    // The paper's board with a 0.1 mm entry chamfer (free radius 0.2 mm in the hole, 0.3 mm at
    // the mouth) and pin 2 bent 0.24 mm in +X: its tip lands on the cone while the straight
    // pins stand over their holes. The cone's push bends pin 2 toward its hole's axis and it
    // slides in without yielding. (Bending it the 40 um past the clearance takes 2 N of lateral
    // push, and with friction 0.3 on the 45-degree cone some 3.6 N of axial force: more than
    // the stack's 2 N guard, so the test guards at 10 N.)
    let bend_m = 2.4e-4;
    let mut truth = truth_with(&[(2, nalgebra::Vector2::new(bend_m, 0.0))]);
    truth.task.board.chamfer_m = 1e-4;
    let f_damage = truth.task.component.pin_damage_force_n();
    let target = truth.task.nominal_pose;
    // Tips 0.5 mm above the board.
    let start = shifted(&target, 0.0, 0.0, crate::common::INSERTION_DEPTH_M + 5e-4);
    let (mut arm, q0) = arm_at(&truth, &start, 13);
    let board_from_world = arm.world_from_board().inverse();
    let mut least_offset_on_cone_m = f64::INFINITY;
    let mut tripped = false;
    crate::common::straight_line(&mut arm, q0, &start, &target, 5e-3, 20, |arm, r| {
        let tip = board_from_world * nalgebra::Point3::from(arm.pin_tip_positions_in_world()[2]);
        // On the cone: between the top plane and the chamfer's foot.
        if tip.z < 0.0 && tip.z > -1e-4 {
            least_offset_on_cone_m = least_offset_on_cone_m.min(arm.pin_tip_offsets_m()[2].x);
        }
        tripped |= r.measured_force_n > 10.0;
        tripped
    });
    assert!(!tripped, "the 10 N guard tripped");
    assert!(
        least_offset_on_cone_m < bend_m - 5e-6,
        "pin 2 on the cone deflected to {least_offset_on_cone_m} m (rest {bend_m} m)"
    );
    assert_eq!(arm.pins_through_board(), 8);
    assert!(arm.damaged_pins().is_empty(), "{:?}", arm.damaged_pins());
    let peak = arm.pin_peak_forces_n()[2];
    assert!(
        peak > 0.0 && peak < f_damage,
        "pin 2's peak tip force {peak} N"
    );
}
