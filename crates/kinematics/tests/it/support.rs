//! Helpers shared by the tests: seeded random configurations and pose errors.

use std::f64::consts::PI;

use nalgebra::{Isometry3, UnitQuaternion};
use pintwin_kinematics::Joints;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

pub(crate) fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A configuration with every joint uniform in [-pi, pi).
pub(crate) fn random_q(rng: &mut ChaCha8Rng) -> Joints {
    std::array::from_fn(|_| rng.random_range(-PI..PI))
}

/// Translation error (m) and rotation error (rad) between two poses.
pub(crate) fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        rotation_error(&a.rotation, &b.rotation),
    )
}

pub(crate) fn rotation_error(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    // angle_to is 2 atan2(|imag|, |w|): precise near zero.
    a.angle_to(b)
}
