//! Conversions between the project's nalgebra types and rapier's glam types.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose as RPose, Rotation as RRotation, Vector as RVector};

use pintwin_core::Pose;

/// A nalgebra vector as a rapier vector.
pub(crate) fn vec_to_rapier(v: &Vector3<f64>) -> RVector {
    RVector::new(v.x, v.y, v.z)
}

/// A rapier vector as a nalgebra vector.
pub(crate) fn vec_from_rapier(v: RVector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A nalgebra rotation as a rapier rotation.
pub(crate) fn rot_to_rapier(q: &UnitQuaternion<f64>) -> RRotation {
    RRotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// A nalgebra pose as a rapier pose.
pub(crate) fn pose_to_rapier(p: &Pose) -> RPose {
    RPose::from_parts(
        vec_to_rapier(&p.translation.vector),
        rot_to_rapier(&p.rotation),
    )
}

/// A rapier pose as a nalgebra pose.
pub(crate) fn pose_from_rapier(p: &RPose) -> Pose {
    let q = p.rotation;
    Isometry3::from_parts(
        Translation3::new(p.translation.x, p.translation.y, p.translation.z),
        UnitQuaternion::new_normalize(Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip() {
        let p = pintwin_core::pose_from_xyz_rotvec([0.3, -0.2, 0.1], [0.4, -1.1, 0.2]);
        let r = pose_to_rapier(&p);
        let q = pose_from_rapier(&r);
        assert!((p.translation.vector - q.translation.vector).norm() < 1e-15);
        assert!(p.rotation.angle_to(&q.rotation) < 1e-12);
        let v = Vector3::new(0.01, 0.02, -0.03);
        let a = p * v;
        let b = vec_from_rapier(r.transform_vector(vec_to_rapier(&v)));
        assert!((a - b).norm() < 1e-15);
    }
}
