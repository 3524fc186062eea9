//! The pose and joint-vector types (the same aliases as pintwin-core's).

/// A rigid transform `a_from_b` in metres and radians.
pub type Pose = nalgebra::Isometry3<f64>;

/// One value per joint, base (shoulder pan) to wrist 3.
pub type Joints = [f64; 6];
