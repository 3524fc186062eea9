//! The UR form of the chain: checks each joint origin against the DH layout and reads the
//! DH parameters back out of the URDF.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::chain::SerialChain;
use crate::error::KinematicsError;

/// How far (m, rad) a joint origin may be from the UR form and still count as in it.
const FORM_TOLERANCE: f64 = 1e-12;

/// The standard DH parameters of a UR arm (m), as read from the URDF.
///
/// The UR layout fixes the rest: `a1 = d2 = d3 = a4 = a5 = a6 = 0` and
/// `alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]`. For a UR10 `a2` and `a3` are negative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhParameters {
    /// Base to shoulder height along joint 1's axis (m).
    pub d1_m: f64,
    /// Upper arm length (m, signed as in the UR DH table).
    pub a2_m: f64,
    /// Forearm length (m, signed as in the UR DH table).
    pub a3_m: f64,
    /// Shoulder-to-wrist offset along the parallel axes 2, 3 and 4 (m).
    pub d4_m: f64,
    /// Wrist 1 to wrist 2 offset along joint 5's axis (m).
    pub d5_m: f64,
    /// Wrist 2 to flange offset along joint 6's axis (m).
    pub d6_m: f64,
}

/// The DH parameters plus the base offset, and where they came from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct UrForm {
    pub(crate) dh: DhParameters,
    /// World (URDF root) to DH frame 0.
    pub(crate) world_from_dh0: Isometry3<f64>,
}

fn rotation_residual(actual: &UnitQuaternion<f64>, expected: &UnitQuaternion<f64>) -> f64 {
    actual.angle_to(expected)
}

fn check(joint: &str, expected: &'static str, residual: f64) -> Result<(), KinematicsError> {
    if residual.is_nan() || residual > FORM_TOLERANCE {
        return Err(KinematicsError::NotUrForm {
            joint: joint.to_owned(),
            expected,
            residual,
        });
    }
    Ok(())
}

impl UrForm {
    /// Reads the DH parameters from the chain, refusing a chain that is not in the UR form
    /// (each joint origin `Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i)`, each axis `+Z`).
    pub(crate) fn from_chain(chain: &SerialChain) -> Result<Self, KinematicsError> {
        let j = &chain.joints;
        for joint in j {
            check(
                &joint.name,
                "axis 0 0 1",
                (joint.axis.into_inner() - Vector3::z()).norm(),
            )?;
        }
        let rx = |angle: f64| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
        let identity = UnitQuaternion::identity();

        // Joint 1: any fixed base pose; d1 along its axis.
        let o1 = &j[0].parent_from_joint;
        let d1_m = o1.translation.vector.z;
        let world_from_dh0 = o1 * Translation3::new(0.0, 0.0, -d1_m);

        // Joint 2: Rx(pi/2), no offset (a1 = d2 = 0).
        let o2 = &j[1].parent_from_joint;
        check(
            &j[1].name,
            "rpy pi/2 0 0",
            rotation_residual(&o2.rotation, &rx(FRAC_PI_2)),
        )?;
        check(&j[1].name, "xyz 0 0 0", o2.translation.vector.norm())?;

        // Joint 3: Tx(a2).
        let o3 = &j[2].parent_from_joint;
        check(
            &j[2].name,
            "rpy 0 0 0",
            rotation_residual(&o3.rotation, &identity),
        )?;
        let t3 = o3.translation.vector;
        check(&j[2].name, "xyz a2 0 0", t3.y.hypot(t3.z))?;

        // Joint 4: Tx(a3) Tz(d4).
        let o4 = &j[3].parent_from_joint;
        check(
            &j[3].name,
            "rpy 0 0 0",
            rotation_residual(&o4.rotation, &identity),
        )?;
        let t4 = o4.translation.vector;
        check(&j[3].name, "xyz a3 0 d4", t4.y.abs())?;

        // Joint 5: Rx(pi/2) Tz(d5), so xyz = (0, -d5, 0).
        let o5 = &j[4].parent_from_joint;
        check(
            &j[4].name,
            "rpy pi/2 0 0",
            rotation_residual(&o5.rotation, &rx(FRAC_PI_2)),
        )?;
        let t5 = o5.translation.vector;
        check(&j[4].name, "xyz 0 -d5 0", t5.x.hypot(t5.z))?;

        // Joint 6: Rx(-pi/2) Tz(d6), so xyz = (0, d6, 0).
        let o6 = &j[5].parent_from_joint;
        check(
            &j[5].name,
            "rpy -pi/2 0 0",
            rotation_residual(&o6.rotation, &rx(-FRAC_PI_2)),
        )?;
        let t6 = o6.translation.vector;
        check(&j[5].name, "xyz 0 d6 0", t6.x.hypot(t6.z))?;

        Ok(Self {
            dh: DhParameters {
                d1_m,
                a2_m: t3.x,
                a3_m: t4.x,
                d4_m: t4.z,
                d5_m: -t5.y,
                d6_m: t6.y,
            },
            world_from_dh0,
        })
    }
}
