//! FK of the crate against the URDF chain composed here, independently, with 4x4 matrices.

use nalgebra::{Matrix3, Matrix4, Vector3};
use pintwin_kinematics::{Joints, UR10_URDF, UrKinematics};

use crate::support::{random_q, rng};

fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rodrigues: rotation by `angle` about the unit `axis`.
fn rot_axis(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let k = axis.normalize();
    let kx = Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
    Matrix3::identity() + kx * angle.sin() + kx * kx * (1.0 - angle.cos())
}

fn homogeneous(r: Matrix3<f64>, t: Vector3<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
    m
}

/// root_from_`link`, walking the URDF's joints by name from `link` up to the root.
fn urdf_fk(robot: &urdf_rs::Robot, link: &str, q: &Joints) -> Matrix4<f64> {
    let names = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ];
    let mut chain = Vec::new();
    let mut current = link.to_owned();
    while let Some(joint) = robot.joints.iter().find(|j| j.child.link == current) {
        chain.push(joint);
        current = joint.parent.link.clone();
    }
    let mut m = Matrix4::identity();
    for joint in chain.iter().rev() {
        let [x, y, z] = *joint.origin.xyz;
        let [roll, pitch, yaw] = *joint.origin.rpy;
        m *= homogeneous(
            rot_z(yaw) * rot_y(pitch) * rot_x(roll),
            Vector3::new(x, y, z),
        );
        if let Some(i) = names.iter().position(|n| *n == joint.name) {
            let axis = Vector3::from(*joint.axis.xyz);
            m *= homogeneous(rot_axis(axis, q[i]), Vector3::zeros());
        }
    }
    m
}

/// Translation (m) and rotation (rad) difference of a crate pose and a matrix.
fn difference(pose: &nalgebra::Isometry3<f64>, m: &Matrix4<f64>) -> (f64, f64) {
    let h = pose.to_homogeneous();
    let dt = (h.fixed_view::<3, 1>(0, 3) - m.fixed_view::<3, 1>(0, 3)).norm();
    // |Ra - Rb|_F = 2 sqrt(2) sin(angle / 2): precise for small angles.
    let dr_frobenius = (h.fixed_view::<3, 3>(0, 0) - m.fixed_view::<3, 3>(0, 0)).norm();
    let dr = 2.0 * (dr_frobenius / (2.0 * 2f64.sqrt())).asin();
    (dt, dr)
}

#[test]
fn fk_matches_the_urdf_chain_at_1000_random_configurations() {
    let robot = urdf_rs::read_from_string(UR10_URDF).unwrap();
    let k = UrKinematics::ur10();
    let mut rng = rng(1);
    let (mut worst_t, mut worst_r) = (0.0f64, 0.0f64);
    for _ in 0..1000 {
        let q = random_q(&mut rng);
        for (pose, link) in [(k.fk_tool(&q), "tool"), (k.fk_flange(&q), "flange")] {
            let (dt, dr) = difference(&pose, &urdf_fk(&robot, link, &q));
            worst_t = worst_t.max(dt);
            worst_r = worst_r.max(dr);
        }
    }
    eprintln!("FK vs URDF chain: worst {worst_t:.2e} m, {worst_r:.2e} rad");
    assert!(worst_t < 1e-9, "worst translation difference {worst_t} m");
    assert!(worst_r < 1e-9, "worst rotation difference {worst_r} rad");
}

#[test]
fn the_test_chain_itself_is_not_trivially_equal() {
    // Guards the comparison: a wrong joint angle must show up as a difference.
    let robot = urdf_rs::read_from_string(UR10_URDF).unwrap();
    let k = UrKinematics::ur10();
    let q = [0.1, -0.9, 1.1, -0.4, 0.7, 0.2];
    let mut q_off = q;
    q_off[1] += 1e-6;
    let (dt, dr) = difference(&k.fk_tool(&q), &urdf_fk(&robot, "tool", &q_off));
    assert!(dr > 5e-7 && dt > 1e-8, "dt {dt} dr {dr}");
}
