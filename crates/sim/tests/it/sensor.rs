//! The wrist sensor: tared at rest, noise as configured, bias added.

use pintwin_core::{Arm, ForceTorqueSensor, TwinParams};
use pintwin_kinematics::{READY_Q_RAD, UrKinematics};
use pintwin_sim::SimArm;

use crate::common::{ik, shifted, truth_with};

#[test]
fn static_reading_is_zero_within_the_noise_and_carries_the_bias() {
    let truth = truth_with(&[]);
    let start = shifted(&truth.task.nominal_pose, 0.0, 0.0, 0.01);
    let q = ik(&UrKinematics::ur10(), &start, &READY_Q_RAD);
    let twin = TwinParams::default();
    let mut arm = SimArm::new(&truth, &twin, q, 11).expect("valid");
    let n = 200;
    let mut mean = nalgebra::Vector3::zeros();
    let mut sq = 0.0;
    for _ in 0..n {
        arm.wait_next_cycle().expect("step");
        let w = arm.read_wrench().expect("sensor");
        mean += w.force_n;
        sq += w.force_n.norm_squared();
        assert_eq!(arm.contact_force_n(), 0.0);
    }
    mean /= n as f64;
    let sigma = twin.ft_noise_force_n;
    // The mean of 200 samples is within 4 standard errors of zero on each axis.
    for v in mean.iter() {
        assert!(v.abs() < 4.0 * sigma / (n as f64).sqrt(), "mean {mean:?}");
    }
    let rms_per_axis = (sq / (3.0 * n as f64)).sqrt();
    assert!(
        (rms_per_axis - sigma).abs() < 0.2 * sigma,
        "rms {rms_per_axis}"
    );

    let biased = TwinParams {
        ft_bias_force_n: [0.3, 0.0, -0.2],
        ft_noise_force_n: 0.0,
        ..TwinParams::default()
    };
    let mut arm = SimArm::new(&truth, &biased, q, 11).expect("valid");
    arm.wait_next_cycle().expect("step");
    let w = arm.read_wrench().expect("sensor");
    assert_eq!(w.force_n, nalgebra::Vector3::new(0.3, 0.0, -0.2));
}
