//! The geometric Jacobian against central finite differences of the forward kinematics.

use nalgebra::Vector3;
use pintwin_kinematics::UrKinematics;

use crate::support::{random_q, rng};

#[test]
fn jacobian_matches_central_differences_at_1000_random_configurations() {
    let k = UrKinematics::ur10();
    let mut rng = rng(2);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        let q = random_q(&mut rng);
        let jacobian = k.jacobian(&q);
        for i in 0..6 {
            let (mut plus, mut minus) = (q, q);
            plus[i] += h;
            minus[i] -= h;
            let (tp, tm) = (k.fk_tool(&plus), k.fk_tool(&minus));
            let linear = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            // World-frame angular velocity: R(q + h) = exp(2 h [w]x) R(q - h).
            let angular: Vector3<f64> =
                (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            let column = jacobian.column(i);
            let error = (column.fixed_rows::<3>(0) - linear)
                .norm()
                .max((column.fixed_rows::<3>(3) - angular).norm());
            worst = worst.max(error);
        }
    }
    eprintln!("Jacobian vs central differences: worst column error {worst:.2e}");
    assert!(worst < 1e-6, "worst column error {worst}");
}

#[test]
fn manipulability_vanishes_at_the_wrist_singularity() {
    let k = UrKinematics::ur10();
    let regular = [0.3, -1.2, 1.4, -1.6, -1.5, 0.4];
    let mut singular = regular;
    singular[4] = 0.0;
    assert!(k.manipulability(&regular) > 1e-2);
    assert!(k.manipulability(&singular) < 1e-12);
}
