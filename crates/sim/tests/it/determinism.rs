//! Determinism: one seed, one outcome, bit for bit.

use nalgebra::Vector2;

use crate::common::{guarded_insertion, shifted, truth_with};

#[test]
fn same_seed_same_final_state() {
    let truth = truth_with(&[(3, Vector2::new(0.0001, -0.0002))]);
    let target = shifted(&truth.task.nominal_pose, 0.00012, 0.0, 0.0);
    let a = guarded_insertion(&truth, &target, 0.0032, 0.01, 2.0, 42);
    let b = guarded_insertion(&truth, &target, 0.0032, 0.01, 2.0, 42);
    assert_eq!(a.ticks.len(), b.ticks.len());
    for (x, y) in a.ticks.iter().zip(&b.ticks) {
        assert_eq!(x.actual, y.actual);
        assert_eq!(x.measured_force_n.to_bits(), y.measured_force_n.to_bits());
        assert_eq!(x.true_force_n.to_bits(), y.true_force_n.to_bits());
    }
    assert_eq!(a.through, b.through);
}
