//! The compliant pins: each pin a small articulation of its own (an anchor body fixed to the
//! socket, the pin on a spherical joint at its root), held at its rest shape by
//! implicit angular springs of stiffness `k L^2` (so a lateral tip force F moves the tip by
//! F / k), and bent for good when its elastic tip force passes the damage threshold.

use nalgebra::{UnitQuaternion, Vector2, Vector3};
use rapier3d_f64::prelude::{MultibodyIndex, MultibodyJoint, RigidBodyHandle};

/// One pin of the socket.
#[derive(Debug, Clone)]
pub(crate) struct Pin {
    /// The pin's rigid body (the second link of its articulation).
    pub(crate) body: RigidBodyHandle,
    /// The anchor body at its root (the articulation's root, fixed to the socket).
    pub(crate) anchor: RigidBodyHandle,
    /// The pin's articulation.
    pub(crate) multibody: MultibodyIndex,
    /// The pin's link id in its articulation.
    pub(crate) link_id: usize,
    /// Root position in the tool frame (the straight pin's XY).
    pub(crate) root_in_tool: Vector2<f64>,
    /// Length below the body (m).
    pub(crate) length_m: f64,
    /// The manufacturing bend: rotation of the joint frame from the tool frame.
    pub(crate) bend: UnitQuaternion<f64>,
    /// Angular stiffness k L^2 (N m / rad).
    pub(crate) k_theta_nm_per_rad: f64,
    /// Lateral tip force above which the pin yields (N).
    pub(crate) damage_force_n: f64,
    /// Whether the pin has yielded.
    pub(crate) damaged: bool,
    /// Largest elastic tip force seen (N).
    pub(crate) peak_force_n: f64,
}

impl Pin {
    /// The elastic rotation (joint coordinates minus spring rest) about the joint frame's X, Y.
    fn elastic(joint: &MultibodyJoint) -> Vector2<f64> {
        let c = joint.coords();
        Vector2::new(c[3] - joint.spring(3).1, c[4] - joint.spring(4).1)
    }

    /// The elastic tip force (N) the joint's deflection implies.
    pub(crate) fn elastic_force_n(&self, joint: &MultibodyJoint) -> f64 {
        self.k_theta_nm_per_rad * Self::elastic(joint).norm() / self.length_m
    }

    /// Yields the pin if its elastic force passes the threshold. Bilinear with linear
    /// kinematic hardening of modulus `k` (return mapping on the spring's rest angle): under a
    /// load F above the threshold F_d the tip moves F / k + (F - F_d) / k and keeps a
    /// permanent set of (F - F_d) / k when unloaded.
    pub(crate) fn plastic_update(&mut self, joint: &mut MultibodyJoint) {
        let force = self.elastic_force_n(joint);
        self.peak_force_n = self.peak_force_n.max(force);
        let k = self.k_theta_nm_per_rad;
        let c = joint.coords();
        let rest = Vector2::new(joint.spring(3).1, joint.spring(4).1);
        let angle = Vector2::new(c[3], c[4]);
        // Relative torque: elastic torque minus the back torque of the hardening.
        let relative = (angle - rest * 2.0) * k;
        let yield_torque = self.damage_force_n * self.length_m;
        let excess = relative.norm() - yield_torque;
        if excess > 0.0 {
            let shift = relative / relative.norm() * (excess / (2.0 * k));
            let r = rest + shift;
            joint.set_spring(3, k, r.x);
            joint.set_spring(4, k, r.y);
            self.damaged = true;
        }
    }

    /// The unloaded tip offset from the straight position, in the tool frame (m): the
    /// manufacturing bend plus any permanent set.
    pub(crate) fn rest_tip_offset_in_tool(&self, joint: &MultibodyJoint) -> Vector2<f64> {
        let rest = Vector3::new(joint.spring(3).1, joint.spring(4).1, 0.0);
        let tip = self.bend
            * UnitQuaternion::from_scaled_axis(rest)
            * Vector3::new(0.0, 0.0, -self.length_m);
        Vector2::new(tip.x, tip.y)
    }
}
